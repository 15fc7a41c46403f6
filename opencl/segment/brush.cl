// Brush segmentation kernels (FluoRender §4.5 init pass with the occlusion test, §4.6
// diffusion, §4.9 histogram). A line-for-line port of src/segment/field.rs in double
// precision with contraction off, sampling the data from a plain buffer (the occlusion ray
// with a nearest lookup, as FluoRender binds the brick GL_NEAREST in draw_mask), so that
// masks equal the Rust reference voxel for voxel.
//
// Build options: -D SAMPLE_T=uchar|ushort|float -D SAMPLE_NORM=255.0|65535.0|1.0
//
// Parameter block P (doubles), see Field::cl_params:
//  0..15 pixel_from_voxel (column-major)   16 width  17 height
//  18 s (±scalar_scale) 19 lo 20 hi 21 soft 22 1/gamma 23 lo_off 24 hi_off 25 gl 26 gh 27 gm
//  29 ini_thresh 30 gm_falloff 31 scl_falloff 32 scl_translate 33 mode id 34 hidden removal
//  35 perspective 36 tf uses gradient 37 gradient needed 38..40 ortho ray step (unit)
//  41..43 eye (unit) 44..46 spacing 47..49 dims 50,51 grow point 52 grow radius (<0 none)
//  53 has grow dir 54..56 grow dir 57..80 clip planes (n.xyz, d) x 6

#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#pragma OPENCL FP_CONTRACT OFF

#ifndef SAMPLE_T
#define SAMPLE_T uchar
#endif
#ifndef SAMPLE_NORM
#define SAMPLE_NORM 255.0
#endif

#define KEEP (-1.0)
#define ZERO (-2.0)

typedef struct {
    __global const SAMPLE_T* data;
    __global const double* P;
    long nx, ny, nz;
} Vol;

inline double tv(const Vol* v, long i) { return (double)v->data[i] / SAMPLE_NORM; }

inline long vidx(const Vol* v, long x, long y, long z) {
    x = clamp(x, 0L, v->nx - 1);
    y = clamp(y, 0L, v->ny - 1);
    z = clamp(z, 0L, v->nz - 1);
    return (z * v->ny + y) * v->nx + x;
}

double transfer_tf(double x, double g, __global const double* P) {
    double s = P[18];
    x = s < 0.0 ? 1.0 + x * s : x * s;
    double lo = P[19], hi = P[20], sw = P[21];
    if (x >= lo - sw && (hi >= 1.0 || x <= hi + sw)) {
        x *= x < lo ? (sw - lo + x) / sw : ((hi < 1.0 && x > hi) ? (sw - x + hi) / sw : 1.0);
        double gl = P[25], gh = P[26], gm = P[27];
        double gmf = 5.0 * (g - gl) * (gm - gh) / gm / (gh - gl);
        x *= g < gl ? g / gl : 1.0 + gmf * gmf;
        double gi = P[22];
        double lo_clamp = gi < 1.0 ? -(gi - 1.0) * 0.00001 : 0.0;
        double t = (x - P[23]) / (P[24] - P[23]);
        t = t < lo_clamp ? lo_clamp : (t > 1.0 ? 1.0 : t);
        return pow(t, gi);
    }
    return 0.0;
}

inline double scale_gradient(double g, __global const double* P) {
    double s = P[18];
    return 0.5 * (s < 0.0 ? 1.0 + g * s : g * s);
}

double gradient_voxel(const Vol* v, long x, long y, long z) {
    __global const double* P = v->P;
    double gx = 0.5 * (tv(v, vidx(v, x + 1, y, z)) - tv(v, vidx(v, x - 1, y, z))) / P[44];
    double gy = 0.5 * (tv(v, vidx(v, x, y + 1, z)) - tv(v, vidx(v, x, y - 1, z))) / P[45];
    double gz = 0.5 * (tv(v, vidx(v, x, y, z + 1)) - tv(v, vidx(v, x, y, z - 1))) / P[46];
    return scale_gradient(sqrt(gx * gx + gy * gy + gz * gz), P);
}

// The texel whose cell holds unit position p (clamp to edge), as texture() on a GL_NEAREST brick.
double sample_nearest(const Vol* v, double3 p) {
    __global const double* P = v->P;
    long i = (long)floor(p.x * P[47]), j = (long)floor(p.y * P[48]), k = (long)floor(p.z * P[49]);
    return tv(v, vidx(v, i, j, k));
}

double gradient_at(const Vol* v, double3 p) {
    __global const double* P = v->P;
    double g2 = 0.0;
    for (int a = 0; a < 3; a++) {
        double3 hi = p, lo = p;
        double n = P[47 + a];
        double pa = a == 0 ? p.x : (a == 1 ? p.y : p.z);
        double h = clamp(pa + 1.0 / n, 0.0, 1.0), l = clamp(pa - 1.0 / n, 0.0, 1.0);
        if (a == 0) { hi.x = h; lo.x = l; }
        if (a == 1) { hi.y = h; lo.y = l; }
        if (a == 2) { hi.z = h; lo.z = l; }
        double d = 0.5 * (sample_nearest(v, hi) - sample_nearest(v, lo)) / P[44 + a];
        g2 += d * d;
    }
    return scale_gradient(sqrt(g2), P);
}

inline bool clipped(__global const double* P, double3 p) {
    for (int c = 0; c < 6; c++) {
        __global const double* q = P + 57 + 4 * c;
        if (p.x * q[0] + p.y * q[1] + p.z * q[2] + q[3] < 0.0) return true;
    }
    return false;
}

inline double3 unit_centre(__global const double* P, long x, long y, long z) {
    return (double3)(((double)x + 0.5) / P[47], ((double)y + 0.5) / P[48], ((double)z + 0.5) / P[49]);
}

// Paint value at the pixel a voxel centre projects into; returns false outside the view.
bool project(__global const double* P, __global const float* paint, long x, long y, long z,
             float* pv, double* px, double* py) {
    double vx = (double)x + 0.5, vy = (double)y + 0.5, vz = (double)z + 0.5;
    double w = P[3] * vx + P[7] * vy + P[11] * vz + P[15];
    if (w <= 0.0) return false;
    double X = (P[0] * vx + P[4] * vy + P[8] * vz + P[12]) / w;
    double Y = (P[1] * vx + P[5] * vy + P[9] * vz + P[13]) / w;
    double W = P[16], H = P[17];
    if (!(X >= 0.0 && X <= W && Y >= 0.0 && Y <= H)) return false;
    long ix = min((long)floor(X), (long)W - 1);
    long iy = min((long)floor(Y), (long)H - 1);
    *pv = paint[iy * (long)W + ix];
    *px = X;
    *py = Y;
    return true;
}

inline double tf_voxel(const Vol* v, long x, long y, long z, double* g) {
    __global const double* P = v->P;
    *g = P[37] > 0.5 ? gradient_voxel(v, x, y, z) : 0.0;
    return transfer_tf(tv(v, vidx(v, x, y, z)), *g, P);
}

bool occluded(const Vol* v, long x, long y, long z) {
    __global const double* P = v->P;
    double3 ray = unit_centre(P, x, y, z);
    double3 step;
    if (P[35] > 0.5) {
        double d0 = P[41] - ray.x, d1 = P[42] - ray.y, d2 = P[43] - ray.z;
        double l = sqrt(d0 * d0 + d1 * d1 + d2 * d2);
        if (l <= 0.0) return false;
        d0 = d0 / l; d1 = d1 / l; d2 = d2 / l;
        double s0 = d0 * (1.0 / P[47]), s1 = d1 * (1.0 / P[48]), s2 = d2 * (1.0 / P[49]);
        double len = sqrt(s0 * s0 + s1 * s1 + s2 * s2);
        step = (double3)(d0 * len, d1 * len, d2 * len);
    } else {
        step = (double3)(P[38], P[39], P[40]);
    }
    double th = max(P[29], 0.01);
    bool flag = false;
    for (int n = 0; n < 256; n++) {
        ray = (double3)(ray.x + step.x, ray.y + step.y, ray.z + step.z);
        if (!(ray.x >= 0.0 && ray.x <= 1.0 && ray.y >= 0.0 && ray.y <= 1.0 && ray.z >= 0.0 && ray.z <= 1.0))
            break;
        if (clipped(P, ray)) break;
        double s = sample_nearest(v, ray);
        double g = P[36] > 0.5 ? gradient_at(v, ray) : 0.0;
        double c = transfer_tf(s, g, P);
        if (c > th && flag) return true;
        if (c <= th) flag = true;
    }
    return false;
}

// Per-voxel memo of the projection and the transfer function (as VoxelCache in field.rs).
typedef struct {
    int have_proj, in_view, have_tf;
    float pv;
    double px, py, t, g;
} Cache;

inline bool c_project(__global const double* P, __global const float* paint, long x, long y, long z, Cache* c) {
    if (!c->have_proj) {
        c->have_proj = 1;
        c->in_view = project(P, paint, x, y, z, &c->pv, &c->px, &c->py);
    }
    return c->in_view;
}

inline double c_tf(const Vol* v, long x, long y, long z, Cache* c) {
    if (!c->have_tf) {
        c->have_tf = 1;
        c->t = tf_voxel(v, x, y, z, &c->g);
    }
    return c->t;
}

uchar seed_value(const Vol* v, long x, long y, long z, uchar old, Cache* ca) {
    __global const double* P = v->P;
    double c = c_tf(v, x, y, z, ca);
    if (P[34] < 0.5) return (c > 0.0 && c > P[29]) ? 255 : 0;
    if (c <= P[29]) return old;
    if (occluded(v, x, y, z)) return old;  // 2.34 discards, ortho and perspective alike
    return 255;
}

uchar init_voxel(const Vol* v, __global const float* paint, long x, long y, long z, uchar old,
                 bool clip, Cache* ca) {
    __global const double* P = v->P;
    int mode = (int)P[33];
    if (mode != 6 && clip) return old;
    switch (mode) {
    case 6: return 0;
    case 7: return 255;
    case 0: return (uchar)(255 - old);
    case 5: {
        double c = c_tf(v, x, y, z, ca);
        return (c > 0.0 && c > P[29]) ? 255 : 0;
    }
    case 4: return old;
    case 3: return (c_project(P, paint, x, y, z, ca) && ca->pv >= 0.45f) ? 0 : old;
    case 8: return (c_project(P, paint, x, y, z, ca) && ca->pv >= 0.95f) ? 255 : old;
    case 1:
    case 2:
        if (c_project(P, paint, x, y, z, ca) && ca->pv >= 0.95f) return seed_value(v, x, y, z, old, ca);
        return old;
    case 9:
        if (P[52] >= 0.0 && c_project(P, paint, x, y, z, ca)) {
            double dx = ca->px - P[50], dy = ca->py - P[51];
            if (sqrt(dx * dx + dy * dy) <= P[52]) return seed_value(v, x, y, z, old, ca);
        }
        return old;
    }
    return old;
}

double stop_voxel(const Vol* v, __global const float* paint, long x, long y, long z, bool clip,
                  Cache* ca) {
    __global const double* P = v->P;
    int mode = (int)P[33];
    if (clip) return KEEP;
    if (mode != 5 && mode != 9) {
        if (!(c_project(P, paint, x, y, z, ca) && ca->pv >= 0.45f)) return KEEP;
    }
    if (mode == 3) return ZERO;
    double c = c_tf(v, x, y, z, ca);
    double g = ca->g;
    if (c == 0.0) return KEEP;
    double vx = min(c, 1.0), vy = g;
    double gmf = P[30], sf = P[31], st = P[32];
    double g_grad = gmf >= 1.0 ? 1.0 : (vy > sqrt(gmf) * 2.12 ? 0.0 : exp(-vy * vy / gmf));
    double g_scal = vx > st ? 1.0
        : (sf > 0.0 ? (vx < st - sqrt(sf) * 2.12 ? 0.0 : exp(-(vx - st) * (vx - st) / sf)) : 0.0);
    double stop = g_grad * g_scal;
    return stop == 0.0 ? KEEP : stop;
}

inline uchar quantize(double v) {
    return (uchar)floor(clamp(v, 0.0, 1.0) * 255.0 + 0.5);
}

// Region-local index of a (clamped) global voxel.
#define RIDX(x, y, z) ((((z) - roz) * (long)rsy + ((y) - roy)) * (long)rsx + ((x) - rox))

__kernel void brush_init(__global const SAMPLE_T* data, __global const double* P,
                         __global const float* paint, __global uchar* mask,
                         __global double* stop, int do_stop,
                         int wox, int woy, int woz, int rox, int roy, int roz, int rsx, int rsy) {
    Vol v = { data, P, (long)P[47], (long)P[48], (long)P[49] };
    long lx = get_global_id(0), ly = get_global_id(1), lz = get_global_id(2);
    long x = wox + lx, y = woy + ly, z = woz + lz;
    long r = RIDX(x, y, z);
    Cache ca = { 0, 0, 0, 0.0f, 0.0, 0.0, 0.0, 0.0 };
    bool clip = clipped(P, unit_centre(P, x, y, z));
    mask[r] = init_voxel(&v, paint, x, y, z, mask[r], clip, &ca);
    if (do_stop) {
        long wi = (lz * (long)get_global_size(1) + ly) * (long)get_global_size(0) + lx;
        stop[wi] = stop_voxel(&v, paint, x, y, z, clip, &ca);
    }
}

__kernel void brush_diffuse(__global const SAMPLE_T* data, __global const double* P,
                            __global const uchar* src, __global uchar* dst,
                            __global const double* stop,
                            int wox, int woy, int woz, int rox, int roy, int roz, int rsx, int rsy) {
    Vol v = { data, P, (long)P[47], (long)P[48], (long)P[49] };
    long lx = get_global_id(0), ly = get_global_id(1), lz = get_global_id(2);
    long x = wox + lx, y = woy + ly, z = woz + lz;
    long r = RIDX(x, y, z);
    long wi = (lz * (long)get_global_size(1) + ly) * (long)get_global_size(0) + lx;
    double s = stop[wi];
    uchar old = src[r];
    if (s == KEEP) { dst[r] = old; return; }
    if (s == ZERO) { dst[r] = 0; return; }
    double cc = (double)old / 255.0;
    double best = cc;
    long bx0 = x, by0 = y, bz0 = z;
    bool dir = P[53] > 0.5;
    if (!dir && x > 0 && y > 0 && z > 0 && x + 1 < v.nx && y + 1 < v.ny && z + 1 < v.nz) {
        // Inside the volume: no clamping; bytes compare as the shader's floats do.
        uchar bm = old;
        int bn = 13;
        int n = 0;
        for (int i = -1; i <= 1; i++)
        for (int j = -1; j <= 1; j++)
        for (int k = -1; k <= 1; k++, n++) {
            uchar m = src[r + i + j * (long)rsx + k * (long)rsx * rsy];
            if (m > bm) { bm = m; bn = n; }
        }
        best = (double)bm / 255.0;
        bx0 = x + bn / 9 - 1;
        by0 = y + (bn / 3) % 3 - 1;
        bz0 = z + bn % 3 - 1;
    } else
    for (int i = -1; i <= 1; i++)
    for (int j = -1; j <= 1; j++)
    for (int k = -1; k <= 1; k++) {
        if (dir) {
            double l = sqrt((double)(i * i + j * j + k * k));
            double ang = ((double)i / l) * P[54] + ((double)j / l) * P[55] + ((double)k / l) * P[56];
            if (ang < 0.5) continue;
        }
        long bx = clamp(x + i, 0L, v.nx - 1);
        long by = clamp(y + j, 0L, v.ny - 1);
        long bz = clamp(z + k, 0L, v.nz - 1);
        double m = (double)src[RIDX(bx, by, bz)] / 255.0;
        if (m > best) { best = m; bx0 = bx; by0 = by; bz0 = bz; }
    }
    double gmf = P[30];
    if (gmf > 0.0) {
        double m = tv(&v, vidx(&v, bx0, by0, bz0)) + gmf;
        double mx = tv(&v, vidx(&v, x, y, z));
        if (m < mx || m - mx > 2.0 * gmf) { dst[r] = old; return; }
    }
    dst[r] = quantize((1.0 - s) * cc + best * s);
}

// One histogram row per work item over `chunk` voxels (no atomics; the host sums the rows).
__kernel void brush_histogram(__global const SAMPLE_T* data, __global const uchar* mask,
                              int use_mask, __global uint* rows, long n, long chunk, int bins,
                              double scale) {
    long g = get_global_id(0);
    __global uint* h = rows + g * (long)bins;
    for (int b = 0; b < bins; b++) h[b] = 0;
    long end = min(n, (g + 1) * chunk);
    for (long i = g * chunk; i < end; i++) {
        if (use_mask && mask[i] == 0) continue;
        double val = (double)data[i] / SAMPLE_NORM * scale;
        double b = floor(val * (double)bins);
        int bi = (isnan(b) || b < 0.0) ? 0 : (int)min(b, (double)(bins - 1));
        h[bi] += 1;
    }
}
