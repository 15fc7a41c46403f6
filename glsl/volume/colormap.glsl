// Colormaps of FluoRender 2.34 (VolShaderCode.h, reference §2.6). `cm` in [0,1], `w` = ±1
// (loc6.w: inversion), `main`/`alt` the channel's main and mask colours. Output clamped.
vec3 fr_colormap(int id, float cm, float w, vec3 main, vec3 alt) {
    vec3 c;
    if (id == 0) {            // rainbow
        c = vec3((4.0 * cm - 2.0) * w, cm < 0.5 ? 4.0 * cm : 4.0 - 4.0 * cm, (2.0 - 4.0 * cm) * w);
    } else if (id == 1) {     // primary -> secondary
        c = mix(w > 0.0 ? alt : main, w > 0.0 ? main : alt, cm);
    } else if (id == 2) {     // hot
        c = vec3(2.0 * w * cm + (w > 0.0 ? 0.0 : 2.0), w * (4.0 * cm - 2.0), 4.0 * w * cm + (w > 0.0 ? -3.0 : 1.0));
    } else if (id == 3) {     // cool
        c = vec3(w > 0.0 ? cm : 1.0 - cm, w > 0.0 ? 1.0 - cm : cm, 1.0);
    } else if (id == 4) {     // diverging (mirrored for w < 0)
        float x = w > 0.0 ? cm : 1.0 - cm;
        c = vec3(x < 0.5 ? 0.9 * x + 0.25 : 0.7,
                 x < 0.5 ? 0.8 * x + 0.3 : 1.4 - 1.4 * x,
                 x < 0.5 ? 0.75 - 0.1 * x : 1.25 - 1.1 * x);
    } else if (id == 5) {     // monochrome
        c = vec3((w > 0.0 ? 0.0 : 1.0) + w * cm);
    } else if (id == 6) {     // high-key
        c = mix(w > 0.0 ? vec3(1.0) : main, w > 0.0 ? main : vec3(1.0), cm);
    } else if (id == 7) {     // low-key
        c = mix(w > 0.0 ? main : 0.1 * main, w > 0.0 ? 0.1 * main : main, cm);
    } else {                  // 8: increased transparency
        c = mix(w > 0.0 ? vec3(0.0) : main, w > 0.0 ? main : vec3(0.0), cm);
    }
    return clamp(c, vec3(0.0), vec3(1.0));
}

// Label (component) colour (VOL_OUT_COLOR_COMPONENT, reference §2.11): cv = label % 253 rotated
// left by `shuffle` bits in 8 bits, hue = cv / 45 on a 6-sector ramp; label 0 -> (0.2, 0.4, 0.4).
vec3 fr_label_color(uint label, uint shuffle) {
    if (label == 0u) return vec3(0.2, 0.4, 0.4);
    uint cv = label % 253u;
    uint s = shuffle % 8u;
    cv = ((cv << s) | (cv >> (8u - s))) & 255u;
    float hue = float(cv) / 45.0;
    float p3 = fract(hue);
    float p2 = 1.0 - p3;
    int sector = int(floor(hue));
    if (sector == 0) return vec3(1.0, p3, 0.0);
    if (sector == 1) return vec3(p2, 1.0, 0.0);
    if (sector == 2) return vec3(0.0, 1.0, p3);
    if (sector == 3) return vec3(0.0, p2, 1.0);
    if (sector == 4) return vec3(p3, 0.0, 1.0);
    return vec3(1.0, 0.0, p2);
}
