// Exact connected-component labelling by label equivalence on the label array itself
// (union-find with hooking and pointer jumping). Host side: src/analysis/components.rs.
//
// label[i] holds the index of a voxel of the same component that is <= i (a parent pointer);
// a root has label[i] == i; background holds BACKGROUND. Rounds of cc_link + cc_compress run
// until cc_link reports no change. At convergence every voxel holds its component's smallest
// index, i.e. its first voxel in raster order.

#define BACKGROUND 0xFFFFFFFFu

// label[i] = i for foreground, BACKGROUND otherwise.
__kernel void cc_init(__global const uchar* fg, __global uint* label, uint n)
{
    uint i = (uint)get_global_id(0);
    if (i >= n)
        return;
    label[i] = fg[i] ? i : BACKGROUND;
}

// Hooks the root of each voxel under the smallest label among its foreground neighbours
// (|dx|+|dy|+|dz| <= reach: 1, 2, 3 for 6-, 18-, 26-connectivity).
__kernel void cc_link(__global const uchar* fg, __global uint* label,
                      uint nx, uint ny, uint nz, int reach, __global uint* changed)
{
    int x = (int)get_global_id(0);
    int y = (int)get_global_id(1);
    int z = (int)get_global_id(2);
    if (x >= (int)nx || y >= (int)ny || z >= (int)nz)
        return;
    uint i = ((uint)z * ny + (uint)y) * nx + (uint)x;
    if (!fg[i])
        return;
    uint l = label[i];
    uint m = l;
    for (int dz = -1; dz <= 1; ++dz) {
        int zz = z + dz;
        if (zz < 0 || zz >= (int)nz)
            continue;
        for (int dy = -1; dy <= 1; ++dy) {
            int yy = y + dy;
            if (yy < 0 || yy >= (int)ny)
                continue;
            for (int dx = -1; dx <= 1; ++dx) {
                int xx = x + dx;
                int d = abs(dx) + abs(dy) + abs(dz);
                if (d == 0 || d > reach || xx < 0 || xx >= (int)nx)
                    continue;
                uint j = ((uint)zz * ny + (uint)yy) * nx + (uint)xx;
                if (fg[j])
                    m = min(m, label[j]);
            }
        }
    }
    if (m < l) {
        atomic_min(&label[l], m);
        atomic_min(&label[i], m);
        *changed = 1u;
    }
}

// Pointer jumping: every voxel points straight at its current root. Pointers only decrease,
// so the chase terminates even while other work-items write.
__kernel void cc_compress(__global uint* label, uint n)
{
    uint i = (uint)get_global_id(0);
    if (i >= n)
        return;
    uint l = label[i];
    if (l == BACKGROUND)
        return;
    uint p = label[l];
    while (p != l) {
        l = p;
        p = label[l];
    }
    label[i] = l;
}
