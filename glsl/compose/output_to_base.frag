#version 330 core
// @vertex util/fullscreen.vert
// The output buffer onto the background with the view's 2-D adjustment
// (FluoRender IMG_SHDR_BLEND_BRIGHT_BACKGROUND_HDR, reference §2.15): a' = clamp(2a − a², 0, 1),
// blended SRC_ALPHA / ONE_MINUS_SRC_ALPHA over the background.
uniform sampler2D tex0;
uniform vec4 loc0;   // (γr, γg, γb, 1)
uniform vec4 loc1;   // effective brightness b'
uniform vec4 loc2;   // equalization e
in vec2 v_uv;
out vec4 frag_color;
void main() {
    vec4 c = texture(tex0, v_uv);
    float a = clamp(c.a, 0.0, 1.0);
    a = clamp(2.0 * a - a * a, 0.0, 1.0);
    c = pow(max(c, vec4(0.0)), loc0) * loc1;
    frag_color = c * (vec4(1.0) - loc2) + loc2 * (vec4(1.0) - vec4(1.0) / (c + vec4(1.0)));
    frag_color.a = a;
}
