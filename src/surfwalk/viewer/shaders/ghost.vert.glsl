#version 330 core
// The lab's compared walkers: the unit walker mesh, instanced; per instance its local_from_body
// (scale = radius) and its colour. Shaded as the walker (object.frag.glsl, object_shading.glsl).
#include "object_shading.glsl"
#include "object_vertex.glsl"
in mat4 in_local_from_body;
in vec3 in_color;

void main() {
    place_object(in_local_from_body, in_color);
}
