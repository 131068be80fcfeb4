#version 330 core
// One colour (straight alpha) for a plot's background, axis or series.
uniform vec4 color;
out vec4 f_color;

void main() {
    f_color = color;
}
