#version 330 core
// The lab's compared walkers: the unit walker mesh, instanced; per instance its position
// relative to the first walker (the GPU's local frame), its orientation (a unit quaternion
// w, x, y, z), its radius and its colour. Shaded as the walker (object.frag.glsl,
// object_shading.glsl).
#include "object_shading.glsl"
#include "object_vertex.glsl"
in vec3 in_offset;
in vec4 in_quat;
in float in_radius;
in vec3 in_color;

// local_from_body: the rotation of q (as pose.matrix_from_quat) scaled by r, then the offset.
mat4 local_from_body(vec3 offset, vec4 q, float r) {
    q = normalize(q);
    float w = q.x, x = q.y, y = q.z, z = q.w;
    mat3 rot = mat3(
        1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y),
        2.0 * (x * y - w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + w * x),
        2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y));
    mat3 s = rot * r;
    return mat4(vec4(s[0], 0.0), vec4(s[1], 0.0), vec4(s[2], 0.0), vec4(offset, 1.0));
}

void main() {
    place_object(local_from_body(in_offset, in_quat, in_radius), in_color);
}
