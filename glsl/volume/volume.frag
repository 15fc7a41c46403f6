#version 330 core
// One channel's slices (FluoRender VolShader assembly, reference §2.4–2.8).
// Variants (defines): USE_GRADIENT, USE_SHADING, USE_FOG, USE_CLIP, USE_MASK, SOLID,
// MAIN_COLORMAP / MASK_COLORMAP (colormap mode), MAIN_COMPONENT / MASK_COMPONENT (label colours,
// with USE_LABEL), COLORMAP_ID, COLORMAP_PROJ (10 and 11 read the brick at t - 1 from tex10),
// MIP_COLORMAP
// (MIP with a colormap, main or mask mode: encode intensity and colormap value for MAX
// blending, §2.10).
#include "volume/transfer.glsl"
#include "volume/colormap.glsl"

#ifndef COLORMAP_ID
#define COLORMAP_ID 0
#endif
#ifndef COLORMAP_PROJ
#define COLORMAP_PROJ 1
#endif

in vec3 v_tex;
in vec4 v_eye;
out vec4 frag_color;

uniform sampler3D tex0;   // data brick
uniform sampler3D tex2;   // mask brick
uniform usampler3D tex3;  // label brick (R32UI)
#if COLORMAP_PROJ == 10 || COLORMAP_PROJ == 11
uniform sampler3D tex10;  // the same brick at t - 1 (VOL_UNIFORMS_4D_CACHE)
#endif
uniform vec4 loc0;        // light = view direction (x, y, z, 0)
uniform vec4 loc1;        // (shading strength, shine, shadow dir x, y)
uniform vec4 loc2;        // (±scalar_scale, gm_scale, lo_thresh, hi_thresh)
uniform vec4 loc3;        // (1/gamma3d, lo_offset, hi_offset, soft threshold)
uniform vec4 loc4;        // (1/brick nx, 1/brick ny, 1/brick nz, 1/rate or 1 for MIP)
uniform vec4 loc5;        // (spacing x, y, z, label shuffle)
uniform vec4 loc6;        // (colormap low, high, high-low, ±1)
uniform vec4 loc8;        // fog (intensity, start, end, 0)
uniform vec4 loc9;        // main colour
uniform vec4 loc16;       // mask colour
uniform vec4 loc10;       // clip planes (unit space): dot(p, n) + d < 0 is clipped
uniform vec4 loc11;
uniform vec4 loc12;
uniform vec4 loc13;
uniform vec4 loc14;
uniform vec4 loc15;
uniform vec4 loc17;       // (gm_low, gm_high, gm_max, 0)
uniform vec4 loc18;       // (alpha, alpha_power, luminance, 0)
uniform vec4 loc19;       // fog colour
uniform mat4 matrix2;     // brick texture -> unit volume coordinates (dbox)

uniform vec4 loc22;       // radial colormap: centre (physical), radius
uniform vec4 loc23;       // linear colormap: plane 0 (n, d), physical
uniform vec4 loc25;       // linear colormap: plane 1
uniform vec4 loc24;       // (time point, time points, 0, 0)
uniform vec4 loc26;       // the volume's physical extent (unit -> physical)

// The colormap value of §2.6: projections 1 (intensity), 2/3/4 (Z/Y/X), 8 (gradient magnitude)
// through the range loc6; 5 (time), 6 (radial), 7 (linear), 9 (normal) direct; 10 (intensity
// delta vs t - 1) and 11 (speed) from v4d as FluoRender's VOL_TRANSFER_FUNCTION_COLORMAP9/10.
// Before the clamp to [0, 1]: FluoRender's `cm_value`, which the colormapped MIP encodes as it is.
float fr_colormap_value_raw(float tf, float g, vec3 grad, vec3 p, float v4d) {
    vec3 pp = p * loc26.xyz;
#if COLORMAP_PROJ == 10
    float e10 = max(loc6.z / 10.0, 0.01);
    float d = v4d < 0.0 ? -pow(-v4d, e10) : pow(v4d, e10);
    return ((d + 1.0) / 2.0 - loc6.x) / loc6.z;
#elif COLORMAP_PROJ == 11
    return (pow(v4d, max(loc6.z, 0.01)) - loc6.x) / loc6.z;
#elif COLORMAP_PROJ == 5
    return clamp(loc24.x / max(loc24.y, 1.0), 0.0, 1.0);
#elif COLORMAP_PROJ == 6
    return clamp(1.0 - length(pp - loc22.xyz) / loc22.w, 0.0, 1.0);
#elif COLORMAP_PROJ == 7
    float d0 = dot(pp, loc23.xyz) + loc23.w;
    float d1 = dot(pp, loc25.xyz) + loc25.w;
    return clamp(d0 / (d0 - d1), 0.0, 1.0);
#elif COLORMAP_PROJ == 9
    vec3 n = length(grad) > 0.0 ? normalize(grad) : vec3(0.0);
    return clamp(0.5 * (dot(n, loc0.xyz) + 1.0), 0.0, 1.0);
#else
    float val;
#if COLORMAP_PROJ == 2
    val = p.z;
#elif COLORMAP_PROJ == 3
    val = p.y;
#elif COLORMAP_PROJ == 4
    val = p.x;
#elif COLORMAP_PROJ == 8
    val = g;
#else
    val = tf;
#endif
    return (val - loc6.x) / loc6.z;
#endif
}

// The colormap value in [0, 1], as the colormaps take it.
float fr_colormap_value(float tf, float g, vec3 grad, vec3 p, float v4d) {
    return clamp(fr_colormap_value_raw(tf, g, grad, p, v4d), 0.0, 1.0);
}

float fr_gradient(vec3 tc, out vec3 grad) {
    vec3 d = loc4.xyz;
    grad = 0.5 * vec3(
        texture(tex0, clamp(tc + vec3(d.x, 0.0, 0.0), 0.0, 1.0)).r - texture(tex0, clamp(tc - vec3(d.x, 0.0, 0.0), 0.0, 1.0)).r,
        texture(tex0, clamp(tc + vec3(0.0, d.y, 0.0), 0.0, 1.0)).r - texture(tex0, clamp(tc - vec3(0.0, d.y, 0.0), 0.0, 1.0)).r,
        texture(tex0, clamp(tc + vec3(0.0, 0.0, d.z), 0.0, 1.0)).r - texture(tex0, clamp(tc - vec3(0.0, 0.0, d.z), 0.0, 1.0)).r);
    grad /= loc5.xyz;
    float g = length(grad);
    float s = loc2.x;
    return 0.5 * (s < 0.0 ? 1.0 + g * s : g * s);
}

void main() {
    vec3 tc = v_tex;
    vec4 p = matrix2 * vec4(tc, 1.0);
#ifdef USE_CLIP
    if (dot(p.xyz, loc10.xyz) + loc10.w < 0.0 || dot(p.xyz, loc11.xyz) + loc11.w < 0.0 ||
        dot(p.xyz, loc12.xyz) + loc12.w < 0.0 || dot(p.xyz, loc13.xyz) + loc13.w < 0.0 ||
        dot(p.xyz, loc14.xyz) + loc14.w < 0.0 || dot(p.xyz, loc15.xyz) + loc15.w < 0.0)
        discard;
#endif
    float v = texture(tex0, tc).r;
    float g = 0.0;
    vec3 grad = vec3(0.0);
#ifdef USE_GRADIENT
    g = fr_gradient(tc, grad);
#endif
    // VOL_DATA_4D_INTENSITY_DELTA / VOL_DATA_4D_SPEED: raw texture values at t and t - 1; the
    // speed is the normal-flow magnitude |∇t| / (|∇s|² + 1e-4) · |∇s| with ∇s in texels.
    float v4d = 0.0;
#if COLORMAP_PROJ == 10
    v4d = v - texture(tex10, tc).r;
#elif COLORMAP_PROJ == 11
    {
        float grad_t = v - texture(tex10, tc).r;
        vec3 grad_s = grad * loc5.xyz;
        float denom = dot(grad_s, grad_s) + 1e-4;
        v4d = length(-grad_s * grad_t / denom);
    }
#endif
    vec2 ta = fr_transfer(v, g, loc2, loc3, loc17, loc18);
    float tf = ta.x;
    float alpha = ta.y;

    bool masked = false;
#ifdef USE_MASK
    masked = texture(tex2, tc).r > 0.0;
#endif
    vec3 color = masked ? loc16.rgb : loc9.rgb;
#ifdef USE_LABEL
    {
        bool comp = false;
#ifdef MAIN_COMPONENT
        comp = comp || !masked;
#endif
#ifdef MASK_COMPONENT
        comp = comp || masked;
#endif
        if (comp) color = fr_label_color(texture(tex3, tc).r, uint(loc5.w));
    }
#endif
#ifdef MIP_COLORMAP
    {
        // FluoRender 2.34's colormapped MIP (VolShader.cpp, §2.10): MAX keeps the brightest
        // sample's value in b and, through the large multipliers, its colormap value in r and g.
        // The colour stage runs before the encode and leaves its factor in tf_val: the main mode
        // is colormap (single colour is turned into colormap on this path); the colormap mode
        // recomputes tf from the thresholded value (so voxels outside the thresholds still
        // reach the encode) and takes cm from it; masked voxels whose mask mode is not colormap
        // keep cm = 0. Then, where alpha > 0, tf_val = luminance·pa·tf (solid: luminance·tf).
#ifdef MAIN_COMPONENT
        bool main_cmap = false;
#else
        bool main_cmap = true;
#endif
#ifdef MASK_COLORMAP
        bool mask_cmap = true;
#else
        bool mask_cmap = false;
#endif
        bool cmap_here = masked ? mask_cmap : main_cmap;
        float t = tf;
        float cm = 0.0;
        if (cmap_here) {
            t = fr_tf_recomputed(v, tf, loc2, loc3);
            cm = fr_colormap_value_raw(t, g, grad, p.xyz, v4d);
        }
#ifdef SOLID
        if (alpha > 0.0)
            t = loc18.z * t;
        frag_color = vec4(256.3 * t + cm, 1053.1 * t + cm, t, 1.0);
#else
        if (alpha > 0.0) {
            float pa = 1.0 - pow(1.0 - alpha, loc4.w);
            t = loc18.z * pa * (loc18.y > 1.1 ? 1.0 : t);
        }
        frag_color = vec4(256.3 * t + cm, 1053.1 * t + cm, t, t);
#endif
        return;
    }
#endif
#if defined(MAIN_COLORMAP) || defined(MASK_COLORMAP)
    bool use_cmap = false;
#ifdef MAIN_COLORMAP
    use_cmap = use_cmap || !masked;
#endif
#ifdef MASK_COLORMAP
    use_cmap = use_cmap || masked;
#endif
    if (use_cmap) {
        float cm = fr_colormap_value(tf, g, grad, p.xyz, v4d);
        color = fr_colormap(COLORMAP_ID, cm, loc6.w, loc9.rgb, loc16.rgb);
    }
#endif

    vec4 c;
    float tfp;   // the factor after the colour stage (tf' of §2.5), also used by fog
#ifdef SOLID
    tfp = loc18.z * tf;
    c = alpha > 0.0 ? vec4(color * tfp, 1.0) : vec4(0.0, 0.0, 0.0, 1.0);
#else
    float pa = 1.0 - pow(1.0 - alpha, loc4.w);
    tfp = loc18.z * pa * (loc18.y > 1.1 ? 1.0 : tf);
    c = vec4(color * tfp, pa);
#endif

#if defined(USE_SHADING) && defined(LEGACY_SHADING)
    // FluoRender <= 2.24 model (VOL_BODY_SHADING of v2.24), loc1 = (2 - ambient, diffuse,
    // specular, shininess).
    {
        vec3 n = length(grad) > 0.0 ? normalize(grad) : vec3(0.0);
        float ka = loc1.x;
        float kd = loc1.y;
        float lambert = abs(dot(loc0.xyz, n));
        float nw = lambert * kd + ka;
        float nz = loc1.z * pow(lambert, loc1.w);
        float shd = ka < 1.0 ? ka * (nw + nz) + 1.0 - ka : (ka - 1.0) * lambert + (2.0 - ka) * (nw + nz);
        c.rgb *= kd > 0.0 ? shd : 1.0;
    }
#elif defined(USE_SHADING)
    // FluoRender 2.34 "modernized lighting" (VOL_BODY_SHADING), reference §2.7.
    {
        vec3 eye = loc0.xyz;
        vec3 n = length(grad) > 0.0 ? normalize(grad) : vec3(0.0);
        vec3 side = normalize(cross(eye, vec3(0.0, 1.0, 0.0)));
        vec3 up2 = normalize(cross(side, eye));
        vec3 l_dir = normalize(eye + side * loc1.z + up2 * loc1.w + 0.2 * eye);
        float lam = max(dot(n, l_dir), 0.0);
        float shade = 0.5 * (1.0 - smoothstep(0.0, 0.5, lam)) + 0.7 * smoothstep(0.3, 1.0, lam) + 0.3;
        float diffuse = shade + smoothstep(0.0, 0.1, g);
        vec3 l_high = normalize(eye - side * loc1.z - up2 * loc1.w + 5.0 * eye);
        vec3 h = normalize(l_high + eye);
        float key = 6.0 * pow(smoothstep(0.9, 1.0, abs(dot(h, n))), mix(10.0, 100.0, loc1.y));
        vec3 l_diff = normalize(eye + side * loc1.z + up2 * loc1.w + 3.0 * eye);
        vec3 h2 = normalize(l_diff + eye);
        float dh = 3.0 * pow(abs(dot(h2, n)), mix(1.0, 10.0, loc1.y));
        float all_l = mix(1.0, (diffuse + key + dh) * 0.5, loc1.x);
        c.rgb *= all_l;
    }
#endif

#ifdef USE_FOG
    {
        float z = abs(v_eye.z / v_eye.w);
        float f = clamp((loc8.y - z) / (loc8.y - loc8.z), 0.0, 1.0);
        c.rgb = mix(c.rgb, loc19.rgb * tfp, f * loc8.x);
        if (loc19.r > 0.5 || loc19.g > 0.5 || loc19.b > 0.5)
            c.a = mix(c.a, 0.0, f * loc8.x);
    }
#endif

#ifdef DEPTH_ACC
    // Depth accumulation for screen-space effects (VOL_RASTER_BLEND_DMAP, §2.9), drawn in a pass
    // of its own with additive blending: (curz, 1)·w_d·w_a; r/g is the weighted mean depth.
    {
        float curz = (loc8.y - abs(v_eye.z / v_eye.w)) / (loc8.y - loc8.z);
        float w_a = alpha * loc18.x;
        float w_t = 0.3 * loc3.z;
        w_a = w_a > w_t ? w_a : w_t * smoothstep(0.1 * w_t, w_t, w_a);
        float w_d = pow(1.0 - curz, 3.0);
        frag_color = vec4(curz * w_d * w_a, w_d * w_a, 0.0, 0.0);
        return;
    }
#endif
#ifdef SOLID
    frag_color = c;
#else
    frag_color = c * loc18.x;
#endif
}
