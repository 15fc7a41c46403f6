// Built-in filter: median — 3×3×3 median, the 14th of 27 sorted values (CL_code/median.cl takes the 13th).
// FluoRender kernel_main form: runs as a user kernel too (fluorender filter --kernel THIS_FILE).
// DWL / VSCL are rewritten for 16-bit and float channels. Computes on the stored sample values
// RAW(v) = v * VSCL (rounded for integer channels), so integer sums are exact and the Rust
// implementation (src/compute/filter/rust.rs) matches bit for bit.
#define DWL unsigned char
#define VSCL 255
#pragma OPENCL FP_CONTRACT OFF
#ifdef FLUORENDER_FLOAT
#define RAW(v) ((v) * VSCL)
#else
#define RAW(v) rint((v) * VSCL)
#endif
const sampler_t samp = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_NEAREST;
#define AT(dx, dy, dz) RAW(read_imagef(data, samp, c + (int4)((dx), (dy), (dz), 0)).x)
#define STORE(r) result[x * y * c.z + x * c.y + c.x] = (DWL)clamp((r), 0.0f, (float)VSCL)
__kernel void kernel_main(read_only image3d_t data, __global DWL* result,
                          unsigned int x, unsigned int y, unsigned int z)
{
    int4 c = (int4)(get_global_id(0), get_global_id(1), get_global_id(2), 1);
    float w[27];
    int n = 0;
    for (int k = -1; k <= 1; ++k)
        for (int j = -1; j <= 1; ++j)
            for (int i = -1; i <= 1; ++i) {
                float v = AT(i, j, k);
                int p = n++;
                while (p > 0 && w[p - 1] > v) {
                    w[p] = w[p - 1];
                    --p;
                }
                w[p] = v;
            }
    STORE(w[13]);
}
