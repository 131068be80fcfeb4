#version 330 core
// The HUD panel's pixels: the Pillow-rendered RGBA image (straight alpha), blended over the scene.
uniform sampler2D panel;
in vec2 uv;
out vec4 color;

void main() {
    color = texture(panel, uv);
}
