#version 330 core
// Slice polygons of one brick (FluoRender VTX_SHADER_CODE_FOG).
layout(location = 0) in vec3 a_pos;   // unit volume coordinates
layout(location = 1) in vec3 a_tex;   // brick texture coordinates
uniform mat4 matrix0;                 // projection
uniform mat4 matrix1;                 // model-view (incl. the texture scale res*spacing)
out vec3 v_tex;
out vec4 v_eye;                       // eye-space position (fog coordinate)
void main() {
    v_tex = a_tex;
    v_eye = matrix1 * vec4(a_pos, 1.0);
    gl_Position = matrix0 * v_eye;
}
