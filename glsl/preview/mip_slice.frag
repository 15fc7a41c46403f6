#version 330 core
// Maximum-intensity preview: premultiplied colour × intensity, blended with MAX.
uniform sampler3D u_volume;
uniform vec3 u_color;
in vec3 v_tex;
out vec4 frag_color;
void main() {
    float v = texture(u_volume, v_tex).r;
    frag_color = vec4(u_color * v, v);
}
