#version 330 core
// Crowd walkers only a few pixels across: one round dot each, in the colour of the sphere's point
// facing the eye (lit and fogged as object_shading.glsl lights it); the heading is too small to see.
// The depth is that of the sphere's point nearest the eye, as for sprites.
#include "object_shading.glsl"
#include "crowd_common.glsl"
uniform mat4 u_view_from_local;
uniform mat4 u_clip_from_view;
uniform float u_radius;      // sphere radius (m)
uniform float u_focal_px;    // pixels per unit of y / distance

in vec3 in_offset;
in float in_index;

flat out vec3 v_rgb;

void main() {
    vec4 c = u_view_from_local * vec4(in_offset, 1.0);
    vec4 view_fog = object_view_fog(in_offset);
    vec3 view = view_fog.xyz;
    vec4 light = object_light(view, view, object_half(view));
    v_rgb = object_color(crowd_color(in_index), light, view_fog.w);
    float radius_px = u_focal_px * u_radius / max(-c.z, 1e-6);
    gl_PointSize = max(2.0 * radius_px, 1.0);
    vec4 clip = u_clip_from_view * c;
    vec4 front = u_clip_from_view * vec4(c.xyz - u_radius * normalize(c.xyz), 1.0);
    gl_Position = vec4(clip.xy, front.z / front.w * clip.w, clip.w);
}
