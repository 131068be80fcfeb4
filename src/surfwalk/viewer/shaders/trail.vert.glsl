#version 330 core
// Trail ribbon: positions in the local frame, age 0 (oldest) .. 1 (newest).
uniform mat4 u_clip_from_local;

in vec3 in_position;
in float in_age;

out float v_age;

void main() {
    v_age = in_age;
    gl_Position = u_clip_from_local * vec4(in_position, 1.0);
}
