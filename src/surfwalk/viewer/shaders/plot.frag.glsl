#version 330 core
// A plot's background or line, in its vertex colour (straight alpha).
in vec4 v_color;
out vec4 f_color;

void main() {
    f_color = v_color;
}
