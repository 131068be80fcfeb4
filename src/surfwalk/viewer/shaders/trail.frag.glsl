#version 330 core
// Trail: one colour, fading in from the oldest point to the newest.
uniform vec3 u_color;
uniform vec2 u_alpha_range;  // alpha at age 0 and at age 1

in float v_age;

out vec4 f_color;

void main() {
    f_color = vec4(u_color, mix(u_alpha_range.x, u_alpha_range.y, v_age));
}
