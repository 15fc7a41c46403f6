//! Undo and redo of mask edits, bounded in steps and memory by storing only the dirty box of
//! each operation, before and after (FluoRender keeps whole-mask copies, `hist_depth` 1).

use super::rust::{read_box, write_box};
use crate::volume::{Mask, VoxelBox};
use std::collections::VecDeque;

/// One operation: the box it changed and the voxels of that box before and after.
#[derive(Clone, Debug, PartialEq)]
pub struct Delta {
    /// The changed box.
    pub region: VoxelBox,
    /// Voxels of `region` before (x fastest).
    pub before: Vec<u8>,
    /// Voxels of `region` after.
    pub after: Vec<u8>,
}

impl Delta {
    fn bytes(&self) -> usize {
        self.before.len() + self.after.len()
    }
}

/// The undo and redo stacks.
#[derive(Clone, Debug)]
pub struct History {
    undo: VecDeque<Delta>,
    redo: Vec<Delta>,
    /// Most undo steps kept (default 20).
    pub max_steps: usize,
    /// Most bytes kept over both stacks (default 512 MiB).
    pub max_bytes: usize,
}

impl Default for History {
    fn default() -> Self {
        Self {
            undo: VecDeque::new(),
            redo: Vec::new(),
            max_steps: 20,
            max_bytes: 512 << 20,
        }
    }
}

impl History {
    /// Records an operation (`before` = the box's voxels before it; the mask is already
    /// changed). Clears the redo stack, then drops the oldest steps beyond the limits.
    pub fn record(&mut self, mask: &Mask, region: VoxelBox, before: Vec<u8>) {
        if region.is_empty() || self.max_steps == 0 {
            return;
        }
        let after = read_box(mask, &region);
        self.redo.clear();
        self.undo.push_back(Delta {
            region,
            before,
            after,
        });
        while self.undo.len() > self.max_steps
            || (self.bytes() > self.max_bytes && !self.undo.is_empty())
        {
            self.undo.pop_front();
        }
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.undo.iter().chain(&self.redo).map(Delta::bytes).sum()
    }

    /// Steps that can be undone.
    pub fn undo_len(&self) -> usize {
        self.undo.len()
    }

    /// Steps that can be redone.
    pub fn redo_len(&self) -> usize {
        self.redo.len()
    }

    /// Undoes the last operation; returns the box it restored.
    pub fn undo(&mut self, mask: &mut Mask) -> Option<VoxelBox> {
        let d = self.undo.pop_back()?;
        write_box(mask, &d.region, &d.before);
        let r = d.region;
        self.redo.push(d);
        Some(r)
    }

    /// Redoes the last undone operation; returns its box.
    pub fn redo(&mut self, mask: &mut Mask) -> Option<VoxelBox> {
        let d = self.redo.pop()?;
        write_box(mask, &d.region, &d.after);
        let r = d.region;
        self.undo.push_back(d);
        Some(r)
    }
}

/// The tight box of voxels that differ between `before` (box `b` of the old mask) and the mask
/// now, or an empty box.
pub fn changed_box(mask: &Mask, b: &VoxelBox, before: &[u8]) -> VoxelBox {
    let mut lo = [u32::MAX; 3];
    let mut hi = [0u32; 3];
    let mut any = false;
    let [nx, ny, _] = mask.dims.map(|d| d as usize);
    let mut o = 0;
    for z in b.offset[2]..b.offset[2] + b.size[2] {
        for y in b.offset[1]..b.offset[1] + b.size[1] {
            let s = (z as usize * ny + y as usize) * nx + b.offset[0] as usize;
            let row = &mask.data[s..s + b.size[0] as usize];
            let old = &before[o..o + b.size[0] as usize];
            o += b.size[0] as usize;
            let first = row.iter().zip(old).position(|(a, c)| a != c);
            if let Some(f) = first {
                let l = row.iter().zip(old).rposition(|(a, c)| a != c).unwrap_or(f);
                any = true;
                let (x0, x1) = (b.offset[0] + f as u32, b.offset[0] + l as u32);
                lo = [lo[0].min(x0), lo[1].min(y), lo[2].min(z)];
                hi = [hi[0].max(x1), hi[1].max(y), hi[2].max(z)];
            }
        }
    }
    if !any {
        return VoxelBox::default();
    }
    VoxelBox::new(lo, [0, 1, 2].map(|a| hi[a] - lo[a] + 1))
}

/// The voxels of `inner` (inside `outer`) picked out of `outer`'s copy.
pub fn sub_box(src: &[u8], outer: &VoxelBox, inner: &VoxelBox) -> Vec<u8> {
    let mut out = Vec::with_capacity(inner.voxel_count());
    let (ox, oy) = (outer.size[0] as usize, outer.size[1] as usize);
    for z in inner.offset[2]..inner.offset[2] + inner.size[2] {
        for y in inner.offset[1]..inner.offset[1] + inner.size[1] {
            let s = ((z - outer.offset[2]) as usize * oy + (y - outer.offset[1]) as usize) * ox
                + (inner.offset[0] - outer.offset[0]) as usize;
            out.extend_from_slice(&src[s..s + inner.size[0] as usize]);
        }
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn undo_redo_restore_exactly_and_are_bounded() {
        let mut m = Mask::empty([8, 8, 8]);
        let mut h = History {
            max_steps: 3,
            ..Default::default()
        };
        let mut states = vec![m.clone()];
        for step in 0..5u8 {
            let b = VoxelBox::new([step as u32, 1, 2], [2, 3, 1]);
            let before = read_box(&m, &b);
            let src = vec![10 + step; b.voxel_count()];
            write_box(&mut m, &b, &src);
            let cb = changed_box(&m, &b, &before);
            assert_eq!(cb, b);
            h.record(&m, cb, sub_box(&before, &b, &cb));
            states.push(m.clone());
        }
        assert_eq!(h.undo_len(), 3);
        for back in 1..=3 {
            h.undo(&mut m).unwrap();
            assert_eq!(m, states[5 - back]);
        }
        assert!(h.undo(&mut m).is_none());
        h.redo(&mut m).unwrap();
        assert_eq!(m, states[3]);
        assert!(h.bytes() < 8 * 8 * 8);
    }
}
