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
    /// Compression of the strips.
    pub compression: Compression,
    /// BigTIFF: `None` when the file would pass 4 GiB.
    pub bigtiff: Option<bool>,
}

/// Strip compression written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Compression {
    /// Uncompressed, one strip per page (fastest to write and read).
    #[default]
    None,
    /// LZW with horizontal predictor, ~64 KiB strips compressed in parallel.
    Lzw,
    /// Deflate (zlib) with horizontal predictor, ~64 KiB strips compressed in parallel.
    Deflate,
}

impl Compression {
    fn tag(self) -> u16 {
        match self {
            Compression::None => 1,
            Compression::Lzw => 5,
            Compression::Deflate => 8,
        }
    }
}

/// Horizontal differencing of little-endian samples of `sb` bytes, per row (integers only).
fn predict(strip: &mut [u8], row_bytes: usize, sb: usize) {
    for row in strip.chunks_exact_mut(row_bytes) {
        match sb {
            1 => {
                for i in (1..row.len()).rev() {
                    row[i] = row[i].wrapping_sub(row[i - 1]);
                }
            }
            2 => {
                for i in (2..row.len()).step_by(2).rev() {
                    let a = u16::from_le_bytes([row[i - 2], row[i - 1]]);
                    let b = u16::from_le_bytes([row[i], row[i + 1]]);
                    row[i..i + 2].copy_from_slice(&b.wrapping_sub(a).to_le_bytes());
                }
            }
            _ => {
                for i in (4..row.len()).step_by(4).rev() {
                    let a = u32::from_le_bytes([row[i - 4], row[i - 3], row[i - 2], row[i - 1]]);
                    let b = u32::from_le_bytes([row[i], row[i + 1], row[i + 2], row[i + 3]]);
                    row[i..i + 4].copy_from_slice(&b.wrapping_sub(a).to_le_bytes());
                }
            }
        }
    }
}

fn compress(c: Compression, data: &[u8]) -> Result<Vec<u8>, Fault> {
    match c {
        Compression::None => Ok(data.to_vec()),
        Compression::Lzw => weezl::encode::Encoder::with_tiff_size_switch(weezl::BitOrder::Msb, 8)
            .encode(data)
            .map_err(|e| Fault::Invalid(format!("LZW encoding: {e}"))),
        Compression::Deflate => {
            let mut e = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::new(6));
            e.write_all(data).map_err(Fault::Io)?;
            e.finish().map_err(Fault::Io)
        }
    }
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
    let big = plan
        .bigtiff
        .unwrap_or(data + pages as u64 * 400 + 4096 + data / 8 > u32::MAX as u64);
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
    // Strips of every page: (offset, byte count).
    let mut strips: Vec<Vec<(u64, u64)>> = vec![Vec::new(); pages];
    let row_bytes = w as usize * sb as usize;
    let rps = if plan.compression == Compression::None {
        h as usize
    } else {
        (65536 / row_bytes.max(1)).clamp(1, h as usize)
    };
    let mut pos = head;
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let block_bytes = plane * z as u64;
    for ti in 0..t {
        for ci in 0..c {
            let start = pos;
            let range;
            if plan.compression == Compression::None {
                let mut counter = Counter {
                    inner: &mut out,
                    n: 0,
                };
                range = block(ci, ti, &mut counter)?;
                if counter.n != block_bytes {
                    return Err(Fault::Invalid(format!(
                        "channel {ci} time {ti}: wrote {} bytes, expected {block_bytes}",
                        counter.n
                    )));
                }
                for zi in 0..z {
                    strips[(ti * z + zi) * c + ci] = vec![(start + zi as u64 * plane, plane)];
                }
                pos += block_bytes;
            } else {
                let mut buf = Vec::with_capacity(block_bytes as usize);
                range = block(ci, ti, &mut buf)?;
                if buf.len() as u64 != block_bytes {
                    return Err(Fault::Invalid(format!(
                        "channel {ci} time {ti}: wrote {} bytes, expected {block_bytes}",
                        buf.len()
                    )));
                }
                use rayon::prelude::*;
                let per_plane = (h as usize).div_ceil(rps);
                let predict_ok = plan.sample_format != 3;
                let parts: Vec<Vec<u8>> = (0..z * per_plane)
                    .into_par_iter()
                    .map(|k| {
                        let (zi, si) = (k / per_plane, k % per_plane);
                        let r0 = si * rps;
                        let r1 = ((si + 1) * rps).min(h as usize);
                        let base = zi * plane as usize;
                        let mut strip = buf[base + r0 * row_bytes..base + r1 * row_bytes].to_vec();
                        if predict_ok {
                            predict(&mut strip, row_bytes, sb as usize);
                        }
                        compress(plan.compression, &strip)
                    })
                    .collect::<Result<_, _>>()?;
                for (k, part) in parts.iter().enumerate() {
                    out.write_all(part).map_err(Fault::Io)?;
                    let zi = k / per_plane;
                    strips[(ti * z + zi) * c + ci].push((pos, part.len() as u64));
                    pos += part.len() as u64;
                }
            }
            if let Some((a, b)) = range {
                lo = lo.min(a);
                hi = hi.max(b);
            }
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
    // Strip offset / count arrays of pages with several strips.
    let word = if big { 8u64 } else { 4 };
    let mut arrays = vec![(0u64, 0u64); pages];
    for (i, st) in strips.iter().enumerate() {
        if st.len() > 1 {
            let a = pos;
            for &(o, _) in st {
                put_word(&mut out, o, big)?;
            }
            let b = a + word * st.len() as u64;
            for &(_, n) in st {
                put_word(&mut out, n, big)?;
            }
            pos = b + word * st.len() as u64;
            arrays[i] = (a, b);
        }
    }
    // IFDs.
    let first_ifd = pos;
    let predictor = plan.compression != Compression::None && plan.sample_format != 3;
    let n_entries: u64 = if predictor { 15 } else { 14 };
    let ifd_size = if big {
        8 + n_entries * 20 + 8
    } else {
        2 + n_entries * 12 + 4
    };
    let strip_type = if big { 16 } else { 4 };
    for (i, st) in strips.iter().enumerate() {
        let next = if i + 1 < pages { pos + ifd_size } else { 0 };
        let ns = st.len() as u64;
        let (offs, cnts) = if ns == 1 {
            (st[0].0, st[0].1)
        } else {
            arrays[i]
        };
        let mut e: Vec<(u16, u16, u64, u64)> = vec![
            (254, 4, 1, 0),
            (256, 4, 1, w as u64),
            (257, 4, 1, h as u64),
            (258, 3, 1, plan.bits as u64),
            (259, 3, 1, plan.compression.tag() as u64),
            (262, 3, 1, 1),
            (
                270,
                2,
                if i == 0 { desc.len() as u64 } else { 1 },
                if i == 0 { desc_off } else { 0 },
            ),
            (273, strip_type, ns, offs),
            (277, 3, 1, 1),
            (278, 4, 1, rps as u64),
            (279, strip_type, ns, cnts),
            (282, 5, 1, res_off),
            (283, 5, 1, res_off + 8),
            (339, 3, 1, plan.sample_format as u64),
        ];
        if predictor {
            e.push((317, 3, 1, 2));
        }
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
        put_word(&mut out, next, big)?;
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

fn put_word(out: &mut impl Write, v: u64, big: bool) -> Result<(), Fault> {
    if big {
        out.write_all(&v.to_le_bytes()).map_err(Fault::Io)
    } else {
        out.write_all(&(v as u32).to_le_bytes()).map_err(Fault::Io)
    }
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
