// Inverts an 8-bit channel: out = 255 - in. Reads the channel as a CL_R / UNORM_INT8 image
// (the format FluoRender hands to kernels), writes bytes. Used by the GL<->CL bridge tests.
__constant sampler_t samp = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_NEAREST;

__kernel void invert_u8(read_only image3d_t data, __global uchar* result,
                        unsigned int nx, unsigned int ny, unsigned int nz)
{
    unsigned int i = get_global_id(0);
    unsigned int j = get_global_id(1);
    unsigned int k = get_global_id(2);
    if (i >= nx || j >= ny || k >= nz) return;
    float v = read_imagef(data, samp, (int4)(i, j, k, 1)).x;
    result[(k * ny + j) * nx + i] = (uchar)(255 - (uint)round(v * 255.0f));
}
