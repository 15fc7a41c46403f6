#version 330 core
// @vertex util/fullscreen.vert
// Decodes a colormapped MIP channel buffer (FluoRender IMG_SHDR_GRADIENT_PROJ_MAP, §2.10):
// cm = 0.7(r − 256.3 b) + 0.3(g − 1053.1 b), then the colormap range (cm − lo)/(hi − lo) a second
// time (the encode applied it already; 2.34 does both); out = (colormap(cm)·luminance·α'·
// (a<.5 ? 2a : 1), a·α'), α' = alpha^alpha_power. The colormaps take cm clamped to [0, 1].
#include "volume/colormap.glsl"
#ifndef COLORMAP_ID
#define COLORMAP_ID 0
#endif
uniform sampler2D tex0;
uniform vec4 loc6;    // (colormap low, high, high-low, ±1)
uniform vec4 loc9;    // main colour
uniform vec4 loc16;   // mask (secondary) colour
uniform vec4 loc18;   // (alpha, alpha_power, luminance, 0)
in vec2 v_uv;
out vec4 frag_color;
void main() {
    vec4 c = textureLod(tex0, v_uv, 0.0);
    float cm = 0.7 * (c.r - 256.3 * c.b) + 0.3 * (c.g - 1053.1 * c.b);
    cm = clamp((cm - loc6.x) / loc6.z, 0.0, 1.0);
    vec3 rb = fr_colormap(COLORMAP_ID, cm, loc6.w, loc9.rgb, loc16.rgb);
    float ap = pow(loc18.x, loc18.y);
    float a = c.a;
    frag_color = vec4(rb * loc18.z * ap * (a < 0.5 ? 2.0 * a : 1.0), a * ap);
}
