// FluoRender's growth-based component generator (CompGenerator::ShuffleID and Grow, kernels
// str_cl_shuffle_id_3d / str_cl_brainbow_3d), on buffers instead of images. Host side and the
// Rust reference: src/analysis/growth.rs.
//
// value: texture values (raw / type range, as read_imagef returns them), mask: 0 = outside.

uint reverse_bit(uint val, uint len)
{
    uint res = val;
    int s = (int)len - 1;
    for (val >>= 1; val; val >>= 1) {
        res <<= 1;
        res |= val & 1u;
        s--;
    }
    res <<= s;
    res <<= 32 - len;
    res >>= 32 - len;
    return res;
}

// Unique seed ids: bit-reversed Morton interleave of (i, j), k above, + 1; 0 below 1e-4,
// outside the mask and on the x/y border.
__kernel void growth_seed(__global const float* value, __global const uchar* mask,
                          __global uint* label, uint nx, uint ny, uint nz, uint lenx, uint lenz)
{
    uint i = (uint)get_global_id(0);
    uint j = (uint)get_global_id(1);
    uint k = (uint)get_global_id(2);
    if (i >= nx || j >= ny || k >= nz)
        return;
    uint index = nx * ny * k + nx * j + i;
    if (!mask[index] || value[index] < 1e-4f || i < 1 || i > nx - 2 || j < 1 || j > ny - 2) {
        label[index] = 0;
        return;
    }
    uint x = reverse_bit(i, lenx);
    uint y = reverse_bit(j, lenx);
    uint z = reverse_bit(k, lenz);
    uint res = 0;
    for (uint ii = 0; ii < lenx; ++ii) {
        res |= (1u << ii & x) << ii;
        res |= (1u << ii & y) << (ii + 1);
    }
    res |= z << lenx * 2;
    label[index] = res + 1;
}

float at(__global const float* value, int x, int y, int z, uint nx, uint ny, uint nz)
{
    x = clamp(x, 0, (int)nx - 1);
    y = clamp(y, 0, (int)ny - 1);
    z = clamp(z, 0, (int)nz - 1);
    return value[(uint)z * nx * ny + (uint)y * nx + (uint)x];
}

// One round of stochastic max-label growth with the stop function.
__kernel void growth_step(__global const float* value, __global const uchar* mask,
                          __global uint* label, uint nx, uint ny, uint nz,
                          __global uint* rcnt, uint seed, float value_t, float value_f,
                          float grad_f, float sscale)
{
    int3 c = (int3)((int)get_global_id(0), (int)get_global_id(1), (int)get_global_id(2));
    if (c.x >= (int)nx || c.y >= (int)ny || c.z >= (int)nz)
        return;
    uint index = nx * ny * (uint)c.z + nx * (uint)c.y + (uint)c.x;
    if (!mask[index])
        return;
    uint label_v = label[index];
    if (label_v == 0 || label_v & 0x80000000u)
        return;
    atomic_inc(rcnt);
    float v = value[index] * sscale;
    float3 g = (float3)(at(value, c.x + 1, c.y, c.z, nx, ny, nz) - at(value, c.x - 1, c.y, c.z, nx, ny, nz),
                        at(value, c.x, c.y + 1, c.z, nx, ny, nz) - at(value, c.x, c.y - 1, c.z, nx, ny, nz),
                        at(value, c.x, c.y, c.z + 1, nx, ny, nz) - at(value, c.x, c.y, c.z - 1, nx, ny, nz));
    float grad = length(sscale * g);
    float stop =
        (grad_f > 0.0f ? (grad > sqrt(grad_f) * 2.12f ? 0.0f : exp(-grad * grad / grad_f)) : 1.0f) *
        (v > value_t ? 1.0f : (value_f > 0.0f ? (v < value_t - sqrt(value_f) * 2.12f ? 0.0f :
            exp(-(v - value_t) * (v - value_t) / value_f)) : 0.0f));
    float random = (float)((*rcnt) % seed) / (float)seed + 1e-4f;
    if (stop < random)
        return;
    for (int i = -1; i < 2; ++i)
    for (int j = -1; j < 2; ++j)
    for (int k = -1; k < 2; ++k) {
        int3 n = (int3)(c.x + i, c.y + j, c.z + k);
        if (n.x < 0 || n.x > (int)nx - 1 || n.y < 0 || n.y > (int)ny - 1 || n.z < 0 || n.z > (int)nz - 1)
            continue;
        uint ni = nx * ny * (uint)n.z + nx * (uint)n.y + (uint)n.x;
        if (!mask[ni])
            continue;
        uint m = label[ni];
        if (m <= label_v || m & 0x80000000u)
            continue;
        label_v = m;
    }
    label[index] = label_v;
}
