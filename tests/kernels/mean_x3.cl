// Test fixture: mean of three voxels along x, written the way FluoRender's CL_code kernels are.
#define DWL unsigned char
#define VSCL 255
const sampler_t samp =
	CLK_NORMALIZED_COORDS_FALSE|
	CLK_ADDRESS_CLAMP_TO_EDGE|
	CLK_FILTER_NEAREST;
__kernel void kernel_main(
	read_only image3d_t data,
	__global DWL* result,
	unsigned int x,
	unsigned int y,
	unsigned int z)
{
	int4 coord = (int4)(get_global_id(0),
		get_global_id(1), get_global_id(2), 1);
	float s = 0.0f;
	for (int i = -1; i <= 1; ++i)
		s += read_imagef(data, samp, coord + (int4)(i, 0, 0, 0)).x;
	unsigned int index = x*y*coord.z + x*coord.y + coord.x;
	result[index] = clamp(s / 3.0f, 0.0f, 1.0f)*VSCL;
}
