#version 330 core
// Terrain pixels: the lit vertex colour, a faint world grid, the walker's blob shadow, fog.
uniform vec3 u_sky;            // sky / fog colour
uniform vec2 u_grid_offset;    // world xy of the local origin, modulo the grid spacing
uniform float u_grid_spacing;  // metres between grid lines
uniform float u_grid_strength; // how much a grid line darkens
uniform vec3 u_walker;         // walker centre, local frame
uniform float u_walker_radius; // metres
uniform float u_shadow_strength;

in vec3 v_local;
in vec3 v_color;
in float v_fog;

out vec4 f_color;

void main() {
    // Grid lines every u_grid_spacing metres, antialiased, faded out where they get too dense.
    vec2 g = (v_local.xy + u_grid_offset) / u_grid_spacing;
    vec2 fw = fwidth(g);
    vec2 d = abs(fract(g - 0.5) - 0.5) / max(fw, vec2(1e-6));
    float line = (1.0 - min(min(d.x, d.y), 1.0)) * (1.0 - smoothstep(0.08, 0.35, max(fw.x, fw.y)));

    // Blob shadow: a soft dark disc under the walker, on the ground near its feet.
    float r = u_walker_radius;
    vec3 off = v_local - u_walker + vec3(0.0, 0.0, r);
    float shadow = 1.0 - smoothstep(0.35 * r * r, 1.3 * r * r, dot(off, off));

    vec3 color = v_color * (1.0 - u_grid_strength * line) * (1.0 - u_shadow_strength * shadow);
    f_color = vec4(mix(color, u_sky, v_fog), 1.0);
}
