#version 330 core
// The walker's blob shadow: the few terrain triangles under it drawn again (same positions, a
// small polygon offset towards the eye), multiplying the colour already there.
uniform mat4 u_clip_from_local;

in vec3 in_position;

out vec3 v_local;

void main() {
    v_local = in_position;
    gl_Position = u_clip_from_local * vec4(in_position, 1.0);
}
