#version 330 core
// @vertex util/fullscreen.vert
// Copies a texture (the streaming snapshot of the output buffer, FluoRender gstRBTemporary).
uniform sampler2D tex0;
in vec2 v_uv;
out vec4 frag_color;
void main() {
    frag_color = textureLod(tex0, v_uv, 0.0);
}
