#version 330 core
// The lab's compared walkers: the unit walker mesh, instanced; per instance its local_from_body
// (scale = radius) and its colour. Shaded as the walker (object.frag.glsl, object_shading.glsl).
#include "object_shading.glsl"
uniform mat4 u_clip_from_local;

in vec3 in_position;
in vec3 in_normal;
in float in_mark;
in mat4 in_local_from_body;
in vec3 in_color;

out vec3 v_normal;
out vec3 v_body;
out vec3 v_color;
out float v_mark;
out vec4 v_view_fog;

void main() {
    vec4 p = in_local_from_body * vec4(in_position, 1.0);
    v_normal = mat3(in_local_from_body) * in_normal;  // uniform scale: normalized in the fragment
    v_body = in_position;
    v_color = in_color;
    v_mark = in_mark;
    v_view_fog = object_view_fog(p.xyz);
    gl_Position = u_clip_from_local * p;
}
