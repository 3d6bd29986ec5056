#version 450 core
// Yarn pass, vertex stage: one control point per vertex, passed on to the patch.
layout(location = 0) in vec4 cp_position_z; // world position, yarn-space z
layout(location = 1) in vec4 cp_normal_curve; // rotation-minimizing normal, curve index
layout(location = 2) in vec2 cp_speeds; // rest-pose |P'| (yarn units): segment starting here, ending here
out vec4 v_position_z;
out vec4 v_normal_curve;
out vec2 v_speeds;

void main() {
    v_position_z = cp_position_z;
    v_normal_curve = cp_normal_curve;
    v_speeds = cp_speeds;
}
