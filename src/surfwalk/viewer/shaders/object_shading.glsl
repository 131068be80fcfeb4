// Walker, ghost and crowd shading, included by the object and crowd shaders, so that a crowd
// walker looks the same as a mesh and as a sprite: body colour with a heading stripe over the
// front, the bright nose, hemisphere + sun + fill + specular light, distance fog.
uniform vec3 u_eye;
uniform vec3 u_sun;
uniform vec3 u_sky;
uniform float u_fog_distance;
uniform float u_fog_max;
uniform vec3 u_mark_color;
uniform float u_stripe_half_width;  // stripe half width, in unit-sphere units (body y)

// The unit direction from p (local frame) to the eye (xyz) and the fog there (w, 0..u_fog_max).
vec4 object_view_fog(vec3 p) {
    vec3 to_eye = u_eye - p;
    float d2 = dot(to_eye, to_eye);
    float fog = u_fog_max * (1.0 - exp(-d2 / (u_fog_distance * u_fog_distance)));
    return vec4(to_eye * inversesqrt(max(d2, 1e-12)), fog);
}

// The light on a unit normal n (local frame) seen from the unit direction view, with half the unit
// half-way vector between view and the sun (object_half): the factor for the albedo (rgb) and the
// specular highlight added to it (a).
vec4 object_light(vec3 n, vec3 view, vec3 half_way) {
    vec3 ambient = mix(vec3(0.30, 0.27, 0.24), vec3(0.62, 0.70, 0.85), 0.5 + 0.5 * n.z) * 0.5;
    float lambert = max(dot(n, u_sun), 0.0);
    // A soft fill light from the eye, so the side away from the sun still reads as round.
    float fill = 0.3 * max(dot(n, view), 0.0);
    // Specular: cos^48 of the half-angle, by squaring (cheaper than pow on a software renderer).
    float c1 = max(dot(n, half_way), 0.0);
    float c2 = c1 * c1;
    float c4 = c2 * c2;
    float c16 = c4 * c4 * c4 * c4;
    float spec = c16 * c16 * c16 * step(0.0, lambert);
    return vec4(ambient + fill + 0.8 * lambert * vec3(1.0, 0.95, 0.85), 0.35 * spec);
}

// The half-way vector of the specular highlight for the unit direction view to the eye.
vec3 object_half(vec3 view) {
    return normalize(view + u_sun);
}

// The surface colour at body (the point on the unit sphere, body frame): the heading stripe runs
// over the top from the back pole to the front, widest at the front half; the nose is marked.
vec3 object_albedo(vec3 body, bool nose, vec3 base) {
    bool stripe = body.x > -0.2 && abs(body.y) < u_stripe_half_width && body.z > -0.3;
    return (nose || stripe) ? u_mark_color : base;
}

// The lit, fogged colour.
vec3 object_color(vec3 albedo, vec4 light, float fog) {
    return mix(albedo * light.rgb + light.a, u_sky, fog);
}
