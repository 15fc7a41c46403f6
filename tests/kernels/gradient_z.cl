// Test fixture: |v(z+2) - v(z-2)| on the integer sample values; reads two voxels away in z,
// so bricked runs need a halo of at least 2 to match the single-brick result.
#define DWL unsigned char
#define VSCL 255
const sampler_t samp = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_NEAREST;
__kernel void kernel_main(read_only image3d_t data, __global DWL* result,
                          unsigned int x, unsigned int y, unsigned int z)
{
	int4 c = (int4)(get_global_id(0), get_global_id(1), get_global_id(2), 1);
	float a = rint(read_imagef(data, samp, c + (int4)(0, 0, 2, 0)).x * VSCL);
	float b = rint(read_imagef(data, samp, c - (int4)(0, 0, 2, 0)).x * VSCL);
	result[x*y*c.z + x*c.y + c.x] = (DWL)fabs(a - b);
}
