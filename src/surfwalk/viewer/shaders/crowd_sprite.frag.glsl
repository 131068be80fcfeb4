#version 330 core
// A crowd walker as a point sprite: the sphere and its heading nose found per fragment (in the view
// plane, orthographic within the sprite), lit by object_light as the mesh is.
#include "object_shading.glsl"
uniform mat3 u_local_from_view;
uniform vec3 u_nose;         // nose cone: base x, base radius, tip x (sphere radii, body frame)

flat in vec4 v_view_fog;
flat in vec3 v_half;
flat in mat3 v_body_from_view;
flat in vec3 v_axis_view;
flat in vec3 v_color;
flat in float v_extent;
flat in vec2 v_shift;

out vec4 f_color;

void main() {
    // The fragment in the view plane through the centre, in sphere radii (+y up).
    vec2 s = (gl_PointCoord * 2.0 - 1.0) * vec2(1.0, -1.0) * v_extent + v_shift;
    float r2 = dot(s, s);
    bool sphere = r2 < 1.0;
    float z_sphere = sqrt(max(1.0 - r2, 0.0));  // towards the eye
    // The nose: its slice (a disc across the axis, radius shrinking to the tip) nearest the
    // fragment along the projected axis a; where it covers the fragment, the slice farthest towards
    // the tip that still does gives the nose's depth there.
    vec2 a = v_axis_view.xy;
    float taper = u_nose.y / (u_nose.z - u_nose.x);  // radius lost per unit of x
    float x = clamp(dot(s, a) / max(dot(a, a), 1e-12), u_nose.x, u_nose.z);
    vec2 d = s - x * a;
    float off_axis = length(d);
    bool nose = off_axis <= taper * (u_nose.z - x);
    float x_front = clamp(u_nose.z - off_axis / taper, u_nose.x, u_nose.z);
    bool nose_front = nose && (!sphere || x_front * v_axis_view.z > z_sphere);
    if (!sphere && !nose_front) discard;
    vec3 n_view = nose_front ? normalize(vec3(d, 0.5 * u_nose.y) + 0.45 * v_axis_view)
                             : vec3(s, z_sphere);
    vec3 n_local = u_local_from_view * n_view;
    vec3 body = v_body_from_view * n_view;
    vec4 light = object_light(n_local, v_view_fog.xyz, v_half);
    vec3 albedo = object_albedo(body, nose_front, v_color);
    f_color = vec4(object_color(albedo, light, v_view_fog.w), 1.0);
}
