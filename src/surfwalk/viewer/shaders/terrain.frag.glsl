#version 330 core
// Terrain pixels: the lit, fogged vertex colour with a faint world grid (lines antialiased by
// their screen-space width, faded out where they would crowd closer than a few pixels).
uniform float u_grid_strength; // how much a grid line darkens

in vec2 v_grid;
in vec3 v_color;

out vec4 f_color;

void main() {
    vec2 fw = fwidth(v_grid);
    vec2 d = abs(fract(v_grid - 0.5) - 0.5) / max(fw, vec2(1e-6));
    float line = (1.0 - min(min(d.x, d.y), 1.0)) * (1.0 - smoothstep(0.08, 0.35, max(fw.x, fw.y)));
    f_color = vec4(v_color * (1.0 - u_grid_strength * line), 1.0);
}
