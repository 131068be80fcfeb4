#version 330 core
// The live plots: 2-D points in framebuffer pixels (origin top-left), each with its colour
// (straight alpha): the backgrounds' triangles and every line's segments.
uniform vec2 viewport_px;
in vec2 in_px;
in vec4 in_color;
out vec4 v_color;

void main() {
    v_color = in_color;
    gl_Position = vec4(in_px.x / viewport_px.x * 2.0 - 1.0, 1.0 - in_px.y / viewport_px.y * 2.0,
                       0.0, 1.0);
}
