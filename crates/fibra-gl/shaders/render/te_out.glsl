// The members of the TeOut block that yarn.tese.glsl and lines.vert.glsl write and
// yarn.geom.glsl reads: one list, included inside each stage's block declaration.
    vec3 position;
    vec3 tangent;
    float kind;
    float period;
    float ply;
    float radial;
    float z;
    float curve;       // the curve's index, + FREE_END_MARK where the yarn ends freely (read rounded)
    float lambda;
    float fiber;
    float t;
    float patch_id;
    vec3 offset;
    vec3 yarn_offset;  // from the yarn axis, world directions, yarn units (ambient table)
    vec3 yarn_tangent;
    vec3 tangent_rate; // d(tangent)/dz, per yarn unit; 0: unknown (yarn.geom.glsl blends linearly)
