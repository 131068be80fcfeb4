#version 330 core
// Crowd: the unit walker mesh, instanced; per instance a position and a quaternion (w, x, y, z).
uniform mat4 u_clip_from_local;
uniform float u_radius;

in vec3 in_position;
in vec3 in_normal;
in float in_mark;
in vec3 in_offset;   // instance centre, local frame
in vec4 in_quat;     // instance orientation (w, x, y, z), world_from_body

out vec3 v_local;
out vec3 v_normal;
out vec3 v_body;
out vec3 v_color;
out float v_mark;

vec3 rotate(vec4 q, vec3 v) {
    // v' = v + 2w (u x v) + 2 u x (u x v), u = (x, y, z): the rotation of a unit quaternion.
    vec3 u = q.yzw;
    vec3 t = 2.0 * cross(u, v);
    return v + q.x * t + cross(u, t);
}

vec3 hue(float h) {
    return clamp(abs(mod(h * 6.0 + vec3(0.0, 4.0, 2.0), 6.0) - 3.0) - 1.0, 0.0, 1.0);
}

void main() {
    vec4 q = normalize(in_quat);
    vec3 p = in_offset + u_radius * rotate(q, in_position);
    v_local = p;
    v_normal = rotate(q, in_normal);
    v_body = in_position;
    // A stable colour per instance: golden-ratio steps around the hue circle, muted.
    v_color = mix(vec3(0.85), hue(fract(float(gl_InstanceID) * 0.618034)), 0.65);
    v_mark = in_mark;
    gl_Position = u_clip_from_local * vec4(p, 1.0);
}
