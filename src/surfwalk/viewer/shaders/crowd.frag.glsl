#version 330 core
// Crowd walkers drawn as meshes: the light from the vertices, the stripe and nose per fragment.
#include "object_shading.glsl"

in vec3 v_body;
in vec4 v_light;
in float v_mark;
in float v_fog;
flat in vec3 v_color;

out vec4 f_color;

void main() {
    f_color = vec4(object_color(object_albedo(v_body, v_mark > 0.5, v_color), v_light, v_fog), 1.0);
}
