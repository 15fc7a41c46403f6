// Built-in filter: background — background removal after FluoRender's CL_code/remove_backg_3d.cl:
// local mean m and standard deviation s over a 40×40×10 window (offsets −20..19, −20..19, −5..4),
// v = 0 where s < VTH or v − m < GTH·s; then v − m where v − m > GTH2·s.
// Not in kernel_main form: the 16000-voxel window is summed separably (x, y, then z) in exact
// integers (float channels, built with FLUORENDER_FLOAT: in floats, summed in the same order as
// the Rust implementation), three kernels per brick (src/compute/filter/opencl.rs runs them).
// FluoRender samples with MIRRORED_REPEAT and unnormalized coordinates, which
// OpenCL leaves undefined; here the border is clamped to edge, as every other filter.
#define DWL unsigned char
#define VSCL 255
#pragma OPENCL FP_CONTRACT OFF
#define KN 16000
#define VTH 0.0001f
#define GTH 2.0f
#define GTH2 4.0f
const sampler_t samp = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_NEAREST;

#ifdef FLUORENDER_FLOAT
#define ACC1 float
#define ACC2 float
#else
#define ACC1 uint
#define ACC2 ulong
#endif

#define IDX(i, j, k) (((size_t)(k) * ny + (j)) * nx + (i))

// Pass 1, every voxel of the brick image: sums of v and v² over x offsets −20..19.
__kernel void background_sum_x(read_only image3d_t data, __global ACC1* s1, __global ACC2* s2,
                               unsigned int nx, unsigned int ny, unsigned int nz)
{
    int4 c = (int4)(get_global_id(0), get_global_id(1), get_global_id(2), 1);
    ACC1 a1 = 0;
    ACC2 a2 = 0;
    for (int i = -20; i < 20; ++i) {
#ifdef FLUORENDER_FLOAT
        float a = read_imagef(data, samp, c + (int4)(i, 0, 0, 0)).x * VSCL;
        a1 += a;
        a2 += a * a;
#else
        uint a = (uint)rint(read_imagef(data, samp, c + (int4)(i, 0, 0, 0)).x * VSCL);
        a1 += a;
        a2 += (ulong)a * a;
#endif
    }
    s1[IDX(c.x, c.y, c.z)] = a1;
    s2[IDX(c.x, c.y, c.z)] = a2;
}

// Pass 2, every voxel: the x sums summed over y offsets −20..19 (clamped to the brick).
__kernel void background_sum_y(__global const ACC1* s1, __global const ACC2* s2,
                               __global ACC1* t1, __global ACC2* t2,
                               unsigned int nx, unsigned int ny, unsigned int nz)
{
    int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    ACC1 a1 = 0;
    ACC2 a2 = 0;
    for (int d = -20; d < 20; ++d) {
        int jj = clamp(j + d, 0, (int)ny - 1);
        a1 += s1[IDX(i, jj, k)];
        a2 += s2[IDX(i, jj, k)];
    }
    t1[IDX(i, j, k)] = a1;
    t2[IDX(i, j, k)] = a2;
}

// Pass 3, the brick's own voxels only (global offset = its place in the image): z sums and
// the rule. result is indexed like kernel_main's (x*y*k + x*j + i over the image).
__kernel void background_final(read_only image3d_t data, __global const ACC1* t1,
                               __global const ACC2* t2, __global DWL* result,
                               unsigned int nx, unsigned int ny, unsigned int nz)
{
    int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
    ACC1 a1 = 0;
    ACC2 a2 = 0;
    for (int d = -5; d < 5; ++d) {
        int kk = clamp(k + d, 0, (int)nz - 1);
        a1 += t1[IDX(i, j, kk)];
        a2 += t2[IDX(i, j, kk)];
    }
    float n = (float)KN;
#ifdef FLUORENDER_FLOAT
    float c = read_imagef(data, samp, (int4)(i, j, k, 1)).x * VSCL;
    float mean = a1 / n;
    float sd = sqrt(fmax(a2 / n - mean * mean, 0.0f));
#else
    float c = rint(read_imagef(data, samp, (int4)(i, j, k, 1)).x * VSCL);
    float mean = (float)a1 / n;
    ulong d2 = (ulong)KN * a2 - (ulong)a1 * a1;  // n² · variance, exact
    float sd = sqrt((float)d2) / n;
#endif
    float r = (sd < VTH * VSCL || c - mean < GTH * sd) ? 0.0f : c;
    r = (r - mean > GTH2 * sd) ? r - mean : r;
    result[IDX(i, j, k)] = (DWL)clamp(r, 0.0f, (float)VSCL);
}
