#version 330 core
// The walker and its ghost (object_shading.glsl), lit per fragment; alpha for the ghost.
#include "object_shading.glsl"
uniform float u_alpha;

in vec3 v_normal;
in vec3 v_body;
in vec3 v_color;
in float v_mark;
in vec4 v_view_fog;

out vec4 f_color;

void main() {
    vec3 view = v_view_fog.xyz;
    vec4 light = object_light(normalize(v_normal), view, object_half(view));
    vec3 albedo = object_albedo(v_body, v_mark > 0.5, v_color);
    f_color = vec4(object_color(albedo, light, v_view_fog.w), u_alpha);
}
