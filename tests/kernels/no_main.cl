// Test fixture: the entry point is misspelled.
#define DWL unsigned char
__kernel void kernel_mian(read_only image3d_t data, __global DWL* result,
                          unsigned int x, unsigned int y, unsigned int z)
{
	result[0] = 0;
}
