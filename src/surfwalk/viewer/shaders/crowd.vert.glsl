#version 330 core
// Crowd walkers near and at middle distance: a unit walker mesh (full or coarse), instanced; per
// instance a position, a quaternion (w, x, y, z) and the walker's index (for its colour). Lit per
// vertex (object_light), the stripe and nose marked per fragment (crowd.frag.glsl).
#include "object_shading.glsl"
#include "crowd_common.glsl"
uniform mat4 u_clip_from_local;
uniform float u_radius;

in vec3 in_position;
in vec3 in_normal;
in float in_mark;
in vec3 in_offset;   // instance centre, local frame
in vec4 in_quat;     // instance orientation (w, x, y, z), world_from_body
in float in_index;   // the walker's index in the crowd

out vec3 v_body;
out vec4 v_light;
out float v_mark;
out float v_fog;
flat out vec3 v_color;

void main() {
    vec4 q = normalize(in_quat);
    vec3 p = in_offset + u_radius * rotate(q, in_position);
    vec4 view_fog = object_view_fog(p);
    vec3 view = view_fog.xyz;
    v_light = object_light(rotate(q, in_normal), view, object_half(view));
    v_fog = view_fog.w;
    v_body = in_position;
    v_color = crowd_color(in_index);
    v_mark = in_mark;
    gl_Position = u_clip_from_local * vec4(p, 1.0);
}
