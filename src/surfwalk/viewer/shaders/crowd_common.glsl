// Crowd helpers shared by the mesh and sprite shaders.

vec3 rotate(vec4 q, vec3 v) {
    // v' = v + 2w (u x v) + 2 u x (u x v), u = (x, y, z): the rotation of a unit quaternion.
    vec3 u = q.yzw;
    vec3 t = 2.0 * cross(u, v);
    return v + q.x * t + cross(u, t);
}

vec3 hue(float h) {
    return clamp(abs(mod(h * 6.0 + vec3(0.0, 4.0, 2.0), 6.0) - 3.0) - 1.0, 0.0, 1.0);
}

// A stable colour per walker (its index in the crowd): golden-ratio steps around the hue circle,
// muted.
vec3 crowd_color(float index) {
    return mix(vec3(0.85), hue(fract(index * 0.618034)), 0.65);
}
