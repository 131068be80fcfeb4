#version 330 core
// Terrain vertex: position relative to the terrain centre (local frame) and its colour, already
// lit (the height ramp, rock and sun are fixed, so the renderer computes them once per vertex).
// Only the fog, which depends on the eye, is computed here. Software rasterizers pay per pixel
// for every value interpolated across a triangle, so the fragment stage gets just the fogged
// colour and the grid coordinates.
uniform mat4 u_clip_from_local;
uniform vec3 u_eye;            // camera position, local frame
uniform float u_fog_distance;  // distance (m) at which fog reaches 1 - 1/e of its maximum
uniform float u_fog_max;       // fog never hides more than this fraction
uniform vec3 u_sky;            // sky / fog colour
uniform vec2 u_grid_offset;    // world xy of the local origin, modulo the grid spacing
uniform float u_grid_spacing;  // metres between grid lines

in vec3 in_position;
in float in_drop;  // skirt vertices hang this far (m) below the surface vertex they copy
in vec4 in_color;  // lit colour, RGBA 0..1

out vec2 v_grid;   // world xy in grid spacings
out vec3 v_color;  // lit and fogged

void main() {
    float dist = length(in_position - u_eye);
    float fog = u_fog_max * (1.0 - exp(-(dist * dist) / (u_fog_distance * u_fog_distance)));
    v_color = mix(in_color.rgb, u_sky, fog);
    v_grid = (in_position.xy + u_grid_offset) / u_grid_spacing;
    gl_Position = u_clip_from_local * vec4(in_position - vec3(0.0, 0.0, in_drop), 1.0);
}
