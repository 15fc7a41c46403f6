// The per-sample transfer function of FluoRender 2.34 (VOL_TRANSFER_FUNCTION, reference §2.5),
// bit for bit. Returns (tf, alpha). `x` is the raw texture value, `g` the gradient magnitude.
// loc2 = (±scalar_scale, gm_scale, lo_thresh, hi_thresh); loc3 = (1/gamma3d, lo_off, hi_off, soft);
// loc17 = (gm_low, gm_high, gm_max, 0); loc18 = (alpha, alpha_power, luminance, 0).
vec2 fr_transfer(float x, float g, vec4 loc2, vec4 loc3, vec4 loc17, vec4 loc18) {
    float s = loc2.x;
    x = s < 0.0 ? 1.0 + x * s : x * s;
    float lo = loc2.z;
    float hi = loc2.w;
    float sw = loc3.w;
    if (x >= lo - sw && (hi >= 1.0 || x <= hi + sw)) {
        x *= x < lo ? (sw - lo + x) / sw : (hi < 1.0 && x > hi ? (sw - x + hi) / sw : 1.0);
        float gl = loc17.x;
        float gh = loc17.y;
        float gm = loc17.z;
        float gmf = 5.0 * (g - gl) * (gm - gh) / gm / (gh - gl);
        x *= g < gl ? g / gl : 1.0 + gmf * gmf;
        float gi = loc3.x;
        float tf = pow(clamp((x - loc3.y) / (loc3.z - loc3.y), gi < 1.0 ? -(gi - 1.0) * 0.00001 : 0.0, 1.0), gi);
        return vec2(tf, pow(tf, loc18.y));
    }
    return vec2(0.0);
}

// FluoRender's VOL_COMMON_TRANSFER_FUNCTION_CALC, run by the colormap colour mode: the tf again,
// from the value VOL_TRANSFER_FUNCTION left in v.x. Inside the thresholds that value carries the
// soft ramp and boundary factors, so the result is `tf` itself; outside them v.x is only scaled,
// so a voxel the transfer function dropped still gets a tf here (2.34's colormapped MIP encodes
// it, §2.10). `tf` is fr_transfer's first component for the same sample.
float fr_tf_recomputed(float x, float tf, vec4 loc2, vec4 loc3) {
    float s = loc2.x;
    x = s < 0.0 ? 1.0 + x * s : x * s;
    if (x >= loc2.z - loc3.w && (loc2.w >= 1.0 || x <= loc2.w + loc3.w))
        return tf;
    float gi = loc3.x;
    return pow(clamp((x - loc3.y) / (loc3.z - loc3.y), gi < 1.0 ? -(gi - 1.0) * 0.00001 : 0.0, 1.0), gi);
}
