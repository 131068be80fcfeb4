#version 330 core
// Walker, ghost and crowd shading: body colour with a heading stripe over the front, a bright
// nose, hemisphere + sun + specular light, distance fog, alpha for the ghost.
uniform vec3 u_eye;
uniform vec3 u_sun;
uniform vec3 u_sky;
uniform float u_fog_distance;
uniform float u_fog_max;
uniform vec3 u_mark_color;
uniform float u_alpha;
uniform float u_stripe_half_width;  // stripe half width, in unit-sphere units (body y)

in vec3 v_local;
in vec3 v_normal;
in vec3 v_body;
in vec3 v_color;
in float v_mark;

out vec4 f_color;

void main() {
    vec3 n = normalize(v_normal);
    vec3 albedo = v_color;
    // The stripe runs over the top from the back pole to the front, widest at the front half.
    bool stripe = v_body.x > -0.2 && abs(v_body.y) < u_stripe_half_width && v_body.z > -0.3;
    if (v_mark > 0.5 || stripe) albedo = u_mark_color;
    vec3 ambient = mix(vec3(0.30, 0.27, 0.24), vec3(0.62, 0.70, 0.85), 0.5 + 0.5 * n.z) * 0.5;
    float lambert = max(dot(n, u_sun), 0.0);
    vec3 view = normalize(u_eye - v_local);
    // A soft fill light from the eye, so the side away from the sun still reads as round.
    float fill = 0.3 * max(dot(n, view), 0.0);
    float spec = pow(max(dot(n, normalize(view + u_sun)), 0.0), 48.0) * step(0.0, lambert);
    vec3 color = albedo * (ambient + fill + 0.8 * lambert * vec3(1.0, 0.95, 0.85)) + 0.35 * spec;
    float dist = length(v_local - u_eye);
    float fog = u_fog_max * (1.0 - exp(-(dist * dist) / (u_fog_distance * u_fog_distance)));
    f_color = vec4(mix(color, u_sky, fog), u_alpha);
}
