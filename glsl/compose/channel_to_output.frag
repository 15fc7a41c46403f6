#version 330 core
// @vertex util/fullscreen.vert
// A channel buffer into the output buffer with the channel's 2-D adjustment
// (FluoRender IMG_SHDR_BRIGHTNESS_CONTRAST_HDR, reference §2.15). Equalization reads the
// channel buffer's mip pyramid (levels 1..5 = local averages).
uniform sampler2D tex0;
uniform vec4 loc0;   // (γr, γg, γb, 1)
uniform vec4 loc1;   // effective brightness b' (r, g, b, 1)
uniform vec4 loc2;   // equalization e (r, g, b, 0)
in vec2 v_uv;
out vec4 frag_color;
void main() {
    vec4 c = textureLod(tex0, v_uv, 0.0);
    c = pow(c, loc0);
    if (loc2.x + loc2.y + loc2.z > 0.0) {
        vec4 r1 = c / pow(max(textureLod(tex0, v_uv, 1.0), vec4(0.001)), loc0);
        vec4 r2 = c / pow(max(textureLod(tex0, v_uv, 2.0), vec4(0.001)), loc0);
        vec4 r3 = c / pow(max(textureLod(tex0, v_uv, 3.0), vec4(0.001)), loc0);
        vec4 r4 = c / pow(max(textureLod(tex0, v_uv, 4.0), vec4(0.001)), loc0);
        vec4 r5 = c / pow(max(textureLod(tex0, v_uv, 5.0), vec4(0.001)), loc0);
        c *= loc1;
        vec4 avg = 0.43 * r1 + 0.26 * r2 + 0.17 * r3 + 0.10 * r4 + 0.04 * r5;
        c = c * (vec4(1.0) - loc2) + loc2 * avg;
    } else {
        c *= loc1;
    }
    frag_color = c * (vec4(1.0) - loc2) + loc2 * (vec4(1.0) - vec4(1.0) / (c + vec4(1.0)));
}
