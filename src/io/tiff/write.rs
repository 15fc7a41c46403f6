//! Writing uncompressed little-endian TIFF as ImageJ hyperstacks: the data of each channel
//! and time point is written as one block (so only one channel need be in memory), then the
//! IFDs, one per plane in ImageJ's page order (C fastest, then Z, then T). BigTIFF is used
//! when the file would pass 4 GiB (ImageJ itself cannot read those; tifffile and we can).

use crate::io::Fault;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;

/// What to write.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Width, height, slices.
    pub dims: [u32; 3],
    /// Bits per sample (8, 16, 32).
    pub bits: u16,
    /// SampleFormat: 1 unsigned, 3 float.
    pub sample_format: u16,
    /// Channels.
    pub channels: usize,
    /// Time points.
    pub frames: usize,
    /// Spacing (x, y, z).
    pub spacing: [f64; 3],
    /// Unit (written as ImageJ `unit=`).
    pub unit: String,
}

/// Writes samples as little-endian bytes.
pub fn put_le<T: bytemuck::Pod>(
    w: &mut dyn Write,
    v: &[T],
    swap: impl Fn(&T) -> T,
) -> std::io::Result<()> {
    if cfg!(target_endian = "little") {
        w.write_all(bytemuck::cast_slice(v))
    } else {
        for chunk in v.chunks(65536) {
            let c: Vec<T> = chunk.iter().map(&swap).collect();
            w.write_all(bytemuck::cast_slice(&c))?;
        }
        Ok(())
    }
}

fn escape(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii() && c != '\n' && c != '\r' {
                c.to_string()
            } else {
                format!("\\u{:04X}", c as u32)
            }
        })
        .collect()
}

/// Best rational n/d for `v` with 32-bit parts.
pub fn rational(v: f64) -> (u32, u32) {
    if !v.is_finite() || v <= 0.0 {
        return (1, 1);
    }
    let d = (u32::MAX as f64 / (v + 1.0)).floor().clamp(1.0, 1e9);
    let n = (v * d).round().clamp(1.0, u32::MAX as f64);
    (n as u32, d as u32)
}

/// Writes a TIFF; `block(c, t, w)` must write channel `c` at time `t` (all slices, x fastest,
/// little-endian). `range` is the (min, max) put in the ImageJ description.
pub fn write(
    path: &Path,
    plan: &Plan,
    mut block: impl FnMut(usize, usize, &mut dyn Write) -> Result<Option<(f64, f64)>, Fault>,
) -> Result<(), Fault> {
    let [w, h, d] = plan.dims;
    let sb = (plan.bits / 8) as u64;
    let plane = w as u64 * h as u64 * sb;
    let (c, t, z) = (plan.channels.max(1), plan.frames.max(1), d.max(1) as usize);
    let pages = c * z * t;
    let data = plane * pages as u64;
    let big = data + pages as u64 * 400 + 4096 > u32::MAX as u64;
    let file = std::fs::File::create(path).map_err(Fault::Io)?;
    let mut out = BufWriter::with_capacity(1 << 20, file);
    let head = if big { 16 } else { 8 };
    // Header; the first IFD offset is patched at the end.
    if big {
        out.write_all(b"II\x2b\x00\x08\x00\x00\x00")
            .map_err(Fault::Io)?;
        out.write_all(&0u64.to_le_bytes()).map_err(Fault::Io)?;
    } else {
        out.write_all(b"II\x2a\x00").map_err(Fault::Io)?;
        out.write_all(&0u32.to_le_bytes()).map_err(Fault::Io)?;
    }
    let mut offsets = vec![0u64; pages];
    let mut pos = head;
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for ti in 0..t {
        for ci in 0..c {
            let start = pos;
            let mut counter = Counter {
                inner: &mut out,
                n: 0,
            };
            if let Some((a, b)) = block(ci, ti, &mut counter)? {
                lo = lo.min(a);
                hi = hi.max(b);
            }
            let written = counter.n;
            if written != plane * z as u64 {
                return Err(Fault::Invalid(format!(
                    "channel {ci} time {ti}: wrote {written} bytes, expected {}",
                    plane * z as u64
                )));
            }
            for zi in 0..z {
                offsets[(ti * z + zi) * c + ci] = start + zi as u64 * plane;
            }
            pos += written;
        }
    }
    // Description.
    let mut desc = format!("ImageJ=1.11a\nimages={pages}\n");
    if c > 1 {
        desc += &format!("channels={c}\n");
    }
    if z > 1 {
        desc += &format!("slices={z}\n");
    }
    if t > 1 {
        desc += &format!("frames={t}\n");
    }
    if c > 1 || t > 1 {
        desc += "hyperstack=true\nmode=grayscale\n";
    }
    if !plan.unit.is_empty() {
        desc += &format!("unit={}\n", escape(&plan.unit));
    }
    desc += &format!("spacing={}\nloop=false\n", plan.spacing[2]);
    if lo.is_finite() && hi.is_finite() {
        desc += &format!("min={lo}\nmax={hi}\n");
    }
    desc.push('\0');
    // Description and resolutions live right after the data.
    let desc_off = pos;
    out.write_all(desc.as_bytes()).map_err(Fault::Io)?;
    pos += desc.len() as u64;
    if pos % 2 == 1 {
        out.write_all(&[0]).map_err(Fault::Io)?;
        pos += 1;
    }
    let res_off = pos;
    let (xn, xd) = rational(1.0 / plan.spacing[0]);
    let (yn, yd) = rational(1.0 / plan.spacing[1]);
    for v in [xn, xd, yn, yd] {
        out.write_all(&v.to_le_bytes()).map_err(Fault::Io)?;
    }
    pos += 16;
    // IFDs.
    let first_ifd = pos;
    let n_entries: u64 = 14;
    let ifd_size = if big {
        8 + n_entries * 20 + 8
    } else {
        2 + n_entries * 12 + 4
    };
    for (i, &off) in offsets.iter().enumerate() {
        let next = if i + 1 < pages { pos + ifd_size } else { 0 };
        let mut e: Vec<(u16, u16, u64, u64)> = vec![
            (254, 4, 1, 0),
            (256, 4, 1, w as u64),
            (257, 4, 1, h as u64),
            (258, 3, 1, plan.bits as u64),
            (259, 3, 1, 1),
            (262, 3, 1, 1),
            (
                270,
                2,
                if i == 0 { desc.len() as u64 } else { 1 },
                if i == 0 { desc_off } else { 0 },
            ),
            (273, if big { 16 } else { 4 }, 1, off),
            (277, 3, 1, 1),
            (278, 4, 1, h as u64),
            (279, if big { 16 } else { 4 }, 1, plane),
            (282, 5, 1, res_off),
            (283, 5, 1, res_off + 8),
            (339, 3, 1, plan.sample_format as u64),
        ];
        e.sort_by_key(|x| x.0);
        if big {
            out.write_all(&n_entries.to_le_bytes()).map_err(Fault::Io)?;
        } else {
            out.write_all(&(n_entries as u16).to_le_bytes())
                .map_err(Fault::Io)?;
        }
        for (tag, typ, count, value) in e {
            out.write_all(&tag.to_le_bytes()).map_err(Fault::Io)?;
            out.write_all(&typ.to_le_bytes()).map_err(Fault::Io)?;
            let mut field = [0u8; 8];
            match typ {
                3 => field[..2].copy_from_slice(&(value as u16).to_le_bytes()),
                _ if big => field.copy_from_slice(&value.to_le_bytes()),
                _ => field[..4].copy_from_slice(&(value as u32).to_le_bytes()),
            }
            if big {
                out.write_all(&count.to_le_bytes()).map_err(Fault::Io)?;
                out.write_all(&field).map_err(Fault::Io)?;
            } else {
                out.write_all(&(count as u32).to_le_bytes())
                    .map_err(Fault::Io)?;
                out.write_all(&field[..4]).map_err(Fault::Io)?;
            }
        }
        if big {
            out.write_all(&next.to_le_bytes()).map_err(Fault::Io)?;
        } else {
            out.write_all(&(next as u32).to_le_bytes())
                .map_err(Fault::Io)?;
        }
        pos += ifd_size;
    }
    // Patch the first IFD offset.
    out.seek(std::io::SeekFrom::Start(if big { 8 } else { 4 }))
        .map_err(Fault::Io)?;
    if big {
        out.write_all(&first_ifd.to_le_bytes()).map_err(Fault::Io)?;
    } else {
        out.write_all(&(first_ifd as u32).to_le_bytes())
            .map_err(Fault::Io)?;
    }
    out.flush().map_err(Fault::Io)?;
    Ok(())
}

/// Counts bytes written through it.
struct Counter<'a, W: Write> {
    inner: &'a mut W,
    n: u64,
}

impl<W: Write> Write for Counter<'_, W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.n += n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rationals_are_close() {
        for v in [1.0, 1.953583, 0.001, 72.0, 12345.678] {
            let (n, d) = rational(v);
            assert!(((n as f64 / d as f64) - v).abs() / v < 1e-7, "{v}");
        }
    }
}
