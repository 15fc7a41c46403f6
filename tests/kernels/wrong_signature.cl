// Test fixture: kernel_main without the brick dimensions.
#define DWL unsigned char
__kernel void kernel_main(read_only image3d_t data, __global DWL* result)
{
	result[get_global_id(0)] = 0;
}
