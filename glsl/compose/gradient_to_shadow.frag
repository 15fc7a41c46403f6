#version 330 core
// @vertex util/fullscreen.vert
// Screen-space shadow factor from the depth gradient's mip pyramid (FluoRender
// IMG_SHADER_CODE_GRAD2SHADOW, volume head): drawn with blend (DST_COLOR, ZERO) it darkens the
// channel buffer where nearer structures stand in front.
uniform sampler2D tex0;   // gradient (x, y, strength) with mips
uniform sampler2D tex1;   // the channel buffer
uniform vec4 loc0;        // (1/width, 1/height, zoom, 0)
uniform vec4 loc1;        // (darkness, 0, 0, 0)
in vec2 v_uv;
out vec4 frag_color;
void main() {
    vec2 uv = v_uv;
    vec4 c0 = texture(tex1, uv);
    if (c0.w == 0.0) {
        frag_color = vec4(1.0);
        return;
    }
    vec2 texel = loc0.xy;
    float zoom = clamp(loc0.z, 0.4, 3.0);
    float darkness = loc1.x;
    float c = 0.0;
    const int mip_levels = 6;
    const int base_radius = 10;
    for (int level = 0; level < mip_levels; ++level) {
        float scale = pow(2.0, float(level));
        vec2 scaled_texel = texel * scale;
        int radius = int(float(base_radius) / (float(level) / 2.0 + 1.0));
        for (int i = -radius; i <= radius; ++i)
        for (int j = -radius; j <= radius; ++j) {
            if (i == 0 && j == 0) continue;
            vec2 delta = vec2(float(i), float(j)) * scaled_texel;
            vec4 g = textureLod(tex0, uv + delta, float(level));
            if (g.z < 0.01) continue;
            float ang = dot(normalize(delta), normalize(g.xy));
            if (ang > 0.9) continue;
            float dist = 1.0 / pow(float(i * i + j * j) + 1.0, 0.5) * zoom;
            float dense = clamp(0.02 + (3.0 - zoom) * 0.02, 0.02, 0.08);
            c += dense * (ang < -0.3 ? 1.0 : max(-ang + 0.7, 0.0)) * g.z * dist;
        }
    }
    c = clamp(1.0 - clamp(c, 0.0, 1.0) * darkness, 0.01, 1.0);
    frag_color = vec4(vec3(c), 1.0);
}
