// The members of the GsOut block that yarn.geom.glsl writes and yarn.frag.glsl reads.
// What the geometry stage writes a vertex is copied for every vertex: the tangent's bulge and
// where the point lies between the segment's ends ride in members already there (tangent.w,
// tangent_bulge.w holds the curve's index), 4 floats more (yarn.geom.glsl segment_bulge).
    vec3 position;
    vec4 tangent;      // xyz: the ends' tangents blended linearly; w: 0 at the segment's first end, 1 at its second (yarn_shading.glsl segment_tangent)
    vec3 side;
    centroid vec2 uv; // u along the ply (per fiber pitch), v across the ribbon in [−1, 1]
    flat float kind;
    float radial;
    flat vec4 tangent_bulge; // xyz: the tangent's bulge between the ends (segment_tangent); w: the curve's index (read rounded; gs_curve)
    flat float ply;
    vec3 offset;
    vec3 yarn_offset;  // from the yarn axis (a core: its ply center), world, yarn units
    vec3 yarn_tangent;
    flat float lambda;
    float core_lambda; // a core's λ at this point (per vertex: no step between patches)
#ifdef FIBRA_HALO_PASS
    float halo_weight; // the halo pass: its profile's weight and level (yarn.geom.glsl)
    float halo_level;
    float halo_v;      // uv.y alone, not centroid: interpolated at each sample (yarn.frag.glsl)
    vec3 halo_color;   // the strips past cores: lit per vertex (yarn.geom.glsl)
#endif
