// Test fixture: writes 7 to the voxels with i < x/2 and nothing else, so the rest of the
// result shows what the result buffer started as (zeros for a new channel, the data in place).
#define DWL unsigned char
#define VSCL 255
const sampler_t samp = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_NEAREST;
__kernel void kernel_main(read_only image3d_t data, __global DWL* result,
                          unsigned int x, unsigned int y, unsigned int z)
{
	int4 c = (int4)(get_global_id(0), get_global_id(1), get_global_id(2), 1);
	if (c.x >= x / 2) return;
	result[x*y*c.z + x*c.y + c.x] = 7;
}
