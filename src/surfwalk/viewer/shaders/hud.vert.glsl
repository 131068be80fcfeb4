#version 330 core
// The HUD panel: one screen-aligned quad from gl_VertexID (no vertex buffer).
// rect_px = (left, top, right, bottom) in framebuffer pixels, origin at the top-left corner.
uniform vec4 rect_px;
uniform vec2 viewport_px;
out vec2 uv;  // (0, 0) at the panel's top-left, where the texture's first row is

void main() {
    vec2 corner = vec2(float(gl_VertexID & 1), float((gl_VertexID >> 1) & 1));  // strip order
    vec2 px = mix(rect_px.xy, rect_px.zw, corner);
    vec2 ndc = vec2(px.x / viewport_px.x * 2.0 - 1.0, 1.0 - px.y / viewport_px.y * 2.0);
    uv = corner;
    gl_Position = vec4(ndc, 0.0, 1.0);
}
