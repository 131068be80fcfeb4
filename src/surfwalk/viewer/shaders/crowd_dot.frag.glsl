#version 330 core
// A crowd walker as a round dot of one colour.
flat in vec3 v_rgb;

out vec4 f_color;

void main() {
    vec2 s = gl_PointCoord * 2.0 - 1.0;
    if (dot(s, s) > 1.0) discard;
    f_color = vec4(v_rgb, 1.0);
}
