// Test fixture: a syntax error on line 10 (after the defines the 16-bit rewriting changes).
#define DWL unsigned char
#define VSCL 255
const sampler_t samp = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_NEAREST;
__kernel void kernel_main(read_only image3d_t data, __global DWL* result,
                          unsigned int x, unsigned int y, unsigned int z)
{
	int4 c = (int4)(get_global_id(0), get_global_id(1), get_global_id(2), 1);
	float v = read_imagef(data, samp, c).x;
	result[x*y*c.z + x*c.y + c.x] = v * VSCL +* undeclared_thing;
}
