// The walker mesh's vertex (unit body frame) placed by local_from_body (scale = radius) in its
// colour: the one body of object.vert.glsl (a walker from uniforms) and ghost.vert.glsl (the lab's
// walkers, instanced). Needs object_shading.glsl included first.
uniform mat4 u_clip_from_local;

in vec3 in_position;
in vec3 in_normal;
in float in_mark;

out vec3 v_normal;
out vec3 v_body;
out vec3 v_color;
out float v_mark;
out vec4 v_view_fog;

void place_object(mat4 local_from_body, vec3 color) {
    vec4 p = local_from_body * vec4(in_position, 1.0);
    v_normal = mat3(local_from_body) * in_normal;  // uniform scale: normalized in the fragment
    v_body = in_position;
    v_color = color;
    v_mark = in_mark;
    v_view_fog = object_view_fog(p.xyz);
    gl_Position = u_clip_from_local * p;
}
