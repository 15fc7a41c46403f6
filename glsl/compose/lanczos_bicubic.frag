#version 330 core
// @vertex util/fullscreen.vert
// Noise reduction (FluoRender IMG_SHDR_FILTER_LANCZOS_BICUBIC, reference §2.14): the channel's
// blend buffer, drawn at the denoise size, resampled to the full view. A Lanczos (a = 5) sum
// over taps zoom/w apart and an 8-sample jittered Catmull-Rom bicubic, mixed by
// smoothstep(0.6, 1.6, zoom). Mirrored in Rust by render::denoise::lanczos_bicubic.
uniform sampler2D tex0;   // blend buffer (LINEAR, clamp to edge)
uniform vec4 loc0;        // (zoom / w, zoom / h, zoom, 0); w, h = full view size
in vec2 v_uv;
out vec4 frag_color;

const int A = 5;
const int NS = 8;
const vec2 JITTER[NS] = vec2[NS](
    vec2(0.125, 0.375), vec2(-0.375, 0.125), vec2(0.375, -0.125), vec2(-0.125, -0.375),
    vec2(0.25, 0.25), vec2(-0.25, 0.25), vec2(0.25, -0.25), vec2(-0.25, -0.25));

float sinc(float x) {
    if (abs(x) < 1e-5) return 1.0;
    float px = x * 3.14159265;
    return sin(px) / px;
}

float lanczos(float x) {
    return abs(x) >= float(A) ? 0.0 : sinc(x) * sinc(x / float(A));
}

vec4 lanczos_filter(vec2 uv) {
    vec4 sum = vec4(0.0);
    float wsum = 0.0;
    for (int j = 1 - A; j <= A; ++j) {
        for (int i = 1 - A; i <= A; ++i) {
            float w = lanczos(float(i) * loc0.z) * lanczos(float(j) * loc0.z);
            sum += texture(tex0, uv + vec2(float(i), float(j)) * loc0.xy) * w;
            wsum += w;
        }
    }
    return sum / wsum;
}

float catmull_rom(float x) {
    x = abs(x);
    if (x <= 1.0) return (1.5 * x - 2.5) * x * x + 1.0;
    if (x < 2.0) return ((-0.5 * x + 2.5) * x - 4.0) * x + 2.0;
    return 0.0;
}

vec4 bicubic_filter(vec2 uv) {
    vec2 cell = loc0.xy;
    vec4 acc = vec4(0.0);
    for (int s = 0; s < NS; ++s) {
        vec2 pc = (uv + JITTER[s] * cell) / cell;
        vec2 base = floor(pc);
        vec2 f = fract(pc);
        vec4 c = vec4(0.0);
        float wsum = 0.0;
        for (int j = -1; j <= 2; ++j) {
            for (int i = -1; i <= 2; ++i) {
                float w = catmull_rom(float(i) - f.x) * catmull_rom(float(j) - f.y);
                c += texture(tex0, (base + vec2(float(i), float(j))) * cell) * w;
                wsum += w;
            }
        }
        acc += c / wsum;
    }
    acc /= float(NS);
    vec4 centre = texture(tex0, uv);
    float keep = smoothstep(0.0, 1.0, max(max(centre.r, centre.g), centre.b));
    return mix(acc, max(centre, acc), keep);
}

void main() {
    float t = smoothstep(0.6, 1.6, loc0.z);
    frag_color = max(mix(lanczos_filter(v_uv), bicubic_filter(v_uv), t), 0.0);
}
