#version 330 core
// Crowd walkers far away: one point sprite each, the square around the sphere and its nose as seen
// from the eye (centred on that box, which lies off the sphere's centre towards the nose by at most
// (tip x - 1) / 2 radii, crowd_lod.SPRITE_SHIFT_RADII), shaded as the sphere by
// crowd_sprite.frag.glsl. The sprite's depth is that of the sphere's point nearest the eye (flat: no
// per-fragment depth, so the depth test can run before the fragment shader).
#include "object_shading.glsl"
#include "crowd_common.glsl"
uniform mat4 u_view_from_local;
uniform mat4 u_clip_from_view;
uniform float u_radius;      // sphere radius (m)
uniform float u_focal_px;    // pixels per unit of y / distance
uniform vec3 u_nose;         // nose cone: base x, base radius, tip x (sphere radii, body frame)

in vec3 in_offset;
in vec4 in_quat;
in float in_index;

flat out vec4 v_view_fog;  // object_view_fog of the centre
flat out vec3 v_half;      // object_half of the centre
flat out mat3 v_body_from_view;
flat out vec3 v_axis_view;   // body x (the heading) in the view frame
flat out vec3 v_color;
flat out float v_extent;     // the sprite's half size in sphere radii
flat out vec2 v_shift;       // the sprite's centre from the sphere's, view plane, sphere radii

void main() {
    vec4 q = normalize(in_quat);
    vec4 c = u_view_from_local * vec4(in_offset, 1.0);
    v_view_fog = object_view_fog(in_offset);
    v_half = object_half(v_view_fog.xyz);
    mat3 local_from_view = transpose(mat3(u_view_from_local));
    vec4 body_from_local = vec4(q.x, -q.yzw);
    v_body_from_view = mat3(
        rotate(body_from_local, local_from_view[0]),
        rotate(body_from_local, local_from_view[1]),
        rotate(body_from_local, local_from_view[2]));
    vec3 axis = mat3(u_view_from_local) * rotate(q, vec3(1.0, 0.0, 0.0));
    v_axis_view = axis;
    v_color = crowd_color(in_index);
    // The box around the unit disc, the nose's base disc (radius u_nose.y around base_x · axis) and
    // its tip (tip_x · axis): the nose's outline is the hull of the last two.
    vec2 a = axis.xy;
    vec2 lo = min(vec2(-1.0), min(u_nose.z * a, u_nose.x * a - u_nose.y));
    vec2 hi = max(vec2(1.0), max(u_nose.z * a, u_nose.x * a + u_nose.y));
    v_shift = 0.5 * (lo + hi);
    v_extent = 0.5 * max(hi.x - lo.x, hi.y - lo.y);
    float radius_px = u_focal_px * u_radius / max(-c.z, 1e-6);
    gl_PointSize = max(2.0 * v_extent * radius_px, 1.0);
    vec4 clip = u_clip_from_view * vec4(c.xy + u_radius * v_shift, c.zw);
    vec4 front = u_clip_from_view * vec4(c.xyz - u_radius * normalize(c.xyz), 1.0);
    gl_Position = vec4(clip.xy, front.z / front.w * clip.w, clip.w);
}
