#version 330 core
// The walker and its ghost: a unit body-frame mesh placed by u_local_from_body (scale = radius).
#include "object_shading.glsl"
#include "object_vertex.glsl"
uniform mat4 u_local_from_body;
uniform vec3 u_color;

void main() {
    place_object(u_local_from_body, u_color);
}
