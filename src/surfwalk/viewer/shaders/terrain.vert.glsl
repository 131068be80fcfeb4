#version 330 core
// Terrain vertex: position relative to the terrain centre (local frame), unit normal.
// The smooth terms (height colour ramp, rock on steep slopes, hemisphere + sun light, fog) are
// computed here per vertex: software rasterizers pay per pixel, for every value interpolated
// across a triangle too, so the fragment stage gets just a colour and the grid coordinates.
uniform mat4 u_clip_from_local;
uniform vec3 u_eye;            // camera position, local frame
uniform vec3 u_sun;            // unit vector towards the sun
uniform vec2 u_z_range;        // lowest and highest terrain z, local frame
uniform float u_fog_distance;  // distance (m) at which fog reaches 1 - 1/e of its maximum
uniform float u_fog_max;       // fog never hides more than this fraction
uniform vec3 u_sky;            // sky / fog colour
uniform vec2 u_grid_offset;    // world xy of the local origin, modulo the grid spacing
uniform float u_grid_spacing;  // metres between grid lines

in vec3 in_position;
in vec3 in_normal;
in float in_drop;  // skirt vertices hang this far (m) below the surface vertex they copy

out vec2 v_grid;   // world xy in grid spacings
out vec3 v_color;  // lit and fogged

vec3 height_ramp(float h) {
    const vec3 c0 = vec3(0.22, 0.42, 0.17);  // deep green
    const vec3 c1 = vec3(0.40, 0.58, 0.24);  // meadow
    const vec3 c2 = vec3(0.58, 0.52, 0.32);  // dry grass / brown
    const vec3 c3 = vec3(0.50, 0.42, 0.33);  // earth
    const vec3 c4 = vec3(0.62, 0.61, 0.60);  // rock grey
    const vec3 c5 = vec3(0.96, 0.96, 0.98);  // snow
    if (h < 0.30) return mix(c0, c1, h / 0.30);
    if (h < 0.55) return mix(c1, c2, (h - 0.30) / 0.25);
    if (h < 0.72) return mix(c2, c3, (h - 0.55) / 0.17);
    if (h < 0.88) return mix(c3, c4, (h - 0.72) / 0.16);
    return mix(c4, c5, (h - 0.88) / 0.12);
}

void main() {
    vec3 n = in_normal;
    if (n.z < 0.0) n = -n;  // two-sided: meshes with faces pointing down (Ralph's trees)
    float h = clamp((in_position.z - u_z_range.x) / max(u_z_range.y - u_z_range.x, 1e-6), 0.0, 1.0);
    vec3 albedo = height_ramp(h);
    // Steep ground shows rock: full rock where the normal is about 45 degrees from vertical.
    float steep = smoothstep(0.92, 0.70, n.z);
    albedo = mix(albedo, vec3(0.47, 0.43, 0.39), steep * 0.8);
    vec3 sky_light = vec3(0.60, 0.70, 0.85);
    vec3 ground_light = vec3(0.35, 0.30, 0.25);
    vec3 ambient = mix(ground_light, sky_light, 0.5 + 0.5 * n.z) * 0.55;
    vec3 sun = vec3(1.0, 0.95, 0.85) * 0.75 * max(dot(n, u_sun), 0.0);
    float dist = length(in_position - u_eye);
    float fog = u_fog_max * (1.0 - exp(-(dist * dist) / (u_fog_distance * u_fog_distance)));
    v_color = mix(albedo * (ambient + sun), u_sky, fog);
    v_grid = (in_position.xy + u_grid_offset) / u_grid_spacing;
    gl_Position = u_clip_from_local * vec4(in_position - vec3(0.0, 0.0, in_drop), 1.0);
}
