#version 330 core
// A soft dark disc under the walker, on the ground near its feet: output is a multiplier.
uniform vec3 u_walker;           // walker centre, local frame
uniform float u_walker_radius;   // metres
uniform float u_shadow_strength; // darkest multiplier is 1 - this

in vec3 v_local;

out vec4 f_color;

void main() {
    float r = u_walker_radius;
    vec3 off = v_local - u_walker + vec3(0.0, 0.0, r);  // from the walker's feet
    float shadow = 1.0 - smoothstep(0.35 * r * r, 1.3 * r * r, dot(off, off));
    f_color = vec4(vec3(1.0 - u_shadow_strength * shadow), 1.0);
}
