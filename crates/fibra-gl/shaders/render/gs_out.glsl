// The members of the GsOut block that yarn.geom.glsl writes and yarn.frag.glsl reads.
    vec3 position;
    vec3 tangent;
    vec3 side;
    centroid vec2 uv; // u along the ply (per fiber pitch), v across the ribbon in [−1, 1]
    flat float kind;
    float radial;
    flat float curve;
    flat float ply;
    vec3 offset;
    vec3 yarn_offset;  // from the yarn axis (a core: its ply center), world, yarn units
    vec3 yarn_tangent;
    float segment_s;         // 0 at the segment's first end, 1 at its second
    flat vec3 tangent_bend_a; // the tangent's cubic terms between the ends (yarn_shading.glsl segment_tangent)
    flat vec3 tangent_bend_b;
    flat float lambda;
    float core_lambda; // a core's λ at this point (per vertex: no step between patches)
#ifdef FIBRA_HALO_PASS
    float halo_weight; // the halo pass: its profile's weight and level (yarn.geom.glsl)
    float halo_level;
    float halo_v;      // uv.y alone, not centroid: interpolated at each sample (yarn.frag.glsl)
    vec3 halo_color;   // the strips past cores: lit per vertex (yarn.geom.glsl)
#endif
