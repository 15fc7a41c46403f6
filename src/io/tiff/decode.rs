//! Decoding a page's strips or tiles: decompression (none, LZW, Deflate, PackBits), byte order,
//! predictors (horizontal, floating point), and conversion to the volume's sample type.
//! Strips (or bands of tiles) of one page decode in parallel; callers decode pages in parallel.

use super::ifd::Ifd;
use crate::io::source::Source;
use crate::io::Fault;
use crate::volume::SampleType;
use rayon::prelude::*;

/// A destination plane of `width × height` samples.
pub enum PlaneOut<'a> {
    /// 8-bit.
    U8(&'a mut [u8]),
    /// 16-bit.
    U16(&'a mut [u16]),
    /// Float.
    F32(&'a mut [f32]),
    /// 32-bit unsigned integers kept exactly (label volumes).
    U32(&'a mut [u32]),
}

/// How a page's stored samples map to a sample type (see `io` module docs).
pub fn dest_type(ifd: &Ifd) -> Result<SampleType, Fault> {
    Ok(match (ifd.sample_format, ifd.bits) {
        (1 | 4, 8) | (2, 8) => SampleType::U8,
        (1 | 4, 16) | (2, 16) => SampleType::U16,
        (1 | 4, 32) | (2, 32) | (3, 32) | (3, 64) => SampleType::F32,
        (f, b) => {
            let kind = match f {
                1 | 4 => "unsigned integer",
                2 => "signed integer",
                3 => "float",
                _ => "sample format",
            };
            return Err(Fault::Unsupported(format!(
                "{b}-bit {kind} samples (format {f}); readable: 8/16/32-bit integer, 32/64-bit float"
            )));
        }
    })
}

/// Checks compression and predictor before any data is read.
pub fn check_codec(ifd: &Ifd) -> Result<(), Fault> {
    match ifd.compression {
        1 | 5 | 8 | 32946 | 32773 => {}
        c => {
            let name = match c {
                2 => " (CCITT RLE)",
                3 | 4 => " (CCITT fax)",
                6 | 7 => " (JPEG)",
                34712 | 33003 | 33005 => " (JPEG 2000)",
                50000 => " (Zstandard)",
                34925 => " (LZMA)",
                50001 => " (WebP)",
                _ => "",
            };
            return Err(Fault::Unsupported(format!(
                "compression {c}{name}; readable: none, LZW, Deflate, PackBits"
            )));
        }
    }
    if !(1..=3).contains(&ifd.predictor) {
        return Err(Fault::Unsupported(format!("predictor {}", ifd.predictor)));
    }
    if ifd.predictor == 3 && ifd.sample_format != 3 {
        return Err(Fault::Unsupported(
            "floating-point predictor on integer samples".into(),
        ));
    }
    Ok(())
}

/// Decompresses `raw` into `out`, returning the bytes written (at most `out.len()`).
pub fn decompress(compression: u16, raw: &[u8], out: &mut [u8]) -> Result<usize, Fault> {
    match compression {
        1 => {
            let n = raw.len().min(out.len());
            out[..n].copy_from_slice(&raw[..n]);
            Ok(n)
        }
        5 => lzw(raw, out),
        8 | 32946 => inflate(raw, out),
        32773 => Ok(packbits(raw, out)),
        c => Err(Fault::Unsupported(format!("compression {c}"))),
    }
}

fn lzw(raw: &[u8], out: &mut [u8]) -> Result<usize, Fault> {
    let mut dec = weezl::decode::Decoder::with_tiff_size_switch(weezl::BitOrder::Msb, 8);
    let (mut inp, mut written) = (0usize, 0usize);
    while written < out.len() {
        let r = dec.decode_bytes(&raw[inp..], &mut out[written..]);
        inp += r.consumed_in;
        written += r.consumed_out;
        match r.status {
            Ok(weezl::LzwStatus::Done) => break,
            Ok(weezl::LzwStatus::NoProgress) => break,
            Ok(weezl::LzwStatus::Ok) => {
                if r.consumed_in == 0 && r.consumed_out == 0 {
                    break;
                }
            }
            Err(e) => {
                // A stream that ends without an end code but filled what was needed is fine.
                if written >= out.len() {
                    break;
                }
                return Err(Fault::Invalid(format!("LZW data: {e}")));
            }
        }
    }
    Ok(written)
}

fn inflate(raw: &[u8], out: &mut [u8]) -> Result<usize, Fault> {
    let zlib =
        raw.len() >= 2 && (raw[0] & 0x0f) == 8 && u16::from_be_bytes([raw[0], raw[1]]) % 31 == 0;
    let mut d = flate2::Decompress::new(zlib);
    loop {
        let before_out = d.total_out();
        let before_in = d.total_in();
        let status = d
            .decompress(
                &raw[d.total_in() as usize..],
                &mut out[d.total_out() as usize..],
                flate2::FlushDecompress::Finish,
            )
            .map_err(|e| Fault::Invalid(format!("Deflate data: {e}")))?;
        let done = matches!(status, flate2::Status::StreamEnd)
            || d.total_out() as usize >= out.len()
            || (d.total_out() == before_out && d.total_in() == before_in);
        if done {
            return Ok(d.total_out() as usize);
        }
    }
}

/// PackBits (Apple RLE) as TIFF uses it.
pub fn packbits(raw: &[u8], out: &mut [u8]) -> usize {
    let (mut i, mut o) = (0usize, 0usize);
    while i < raw.len() && o < out.len() {
        let n = raw[i] as i8;
        i += 1;
        if n >= 0 {
            let len = (n as usize + 1).min(raw.len() - i).min(out.len() - o);
            out[o..o + len].copy_from_slice(&raw[i..i + len]);
            i += n as usize + 1;
            o += len;
        } else if n != -128 {
            if i >= raw.len() {
                break;
            }
            let len = ((1 - n as isize) as usize).min(out.len() - o);
            out[o..o + len].fill(raw[i]);
            i += 1;
            o += len;
        }
    }
    o
}

/// PackBits encoding (for tests and the bad-file corpus).
pub fn packbits_encode(data: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < data.len() {
        let mut run = 1;
        while i + run < data.len() && run < 128 && data[i + run] == data[i] {
            run += 1;
        }
        if run >= 2 {
            out.push((1 - run as isize) as i8 as u8);
            out.push(data[i]);
            i += run;
        } else {
            let start = i;
            let mut len = 0;
            while i < data.len() && len < 128 && !(i + 1 < data.len() && data[i + 1] == data[i]) {
                i += 1;
                len += 1;
            }
            if len == 0 {
                i += 1;
                len = 1;
            }
            out.push((len - 1) as u8);
            out.extend_from_slice(&data[start..start + len]);
        }
    }
    out
}

/// Swaps the bytes of each `sb`-byte sample.
fn swap(buf: &mut [u8], sb: usize) {
    if sb > 1 {
        buf.chunks_exact_mut(sb).for_each(|c| c.reverse());
    }
}

/// Undoes horizontal differencing on native-endian byte rows.
fn unpredict_horizontal(buf: &mut [u8], row_bytes: usize, cspp: usize, sb: usize) {
    for row in buf.chunks_exact_mut(row_bytes) {
        match sb {
            1 if cspp == 1 => {
                let mut acc = 0u8;
                for x in row.iter_mut() {
                    acc = acc.wrapping_add(*x);
                    *x = acc;
                }
            }
            1 => {
                for i in cspp..row.len() {
                    row[i] = row[i].wrapping_add(row[i - cspp]);
                }
            }
            2 => {
                let step = 2 * cspp;
                for i in (step..row.len()).step_by(2) {
                    let a = u16::from_ne_bytes([row[i - step], row[i - step + 1]]);
                    let b = u16::from_ne_bytes([row[i], row[i + 1]]);
                    row[i..i + 2].copy_from_slice(&a.wrapping_add(b).to_ne_bytes());
                }
            }
            4 => {
                let step = 4 * cspp;
                for i in (step..row.len()).step_by(4) {
                    let a = u32::from_ne_bytes([
                        row[i - step],
                        row[i - step + 1],
                        row[i - step + 2],
                        row[i - step + 3],
                    ]);
                    let b = u32::from_ne_bytes([row[i], row[i + 1], row[i + 2], row[i + 3]]);
                    row[i..i + 4].copy_from_slice(&a.wrapping_add(b).to_ne_bytes());
                }
            }
            _ => {
                let step = 8 * cspp;
                for i in (step..row.len()).step_by(8) {
                    let mut a = [0u8; 8];
                    let mut b = [0u8; 8];
                    a.copy_from_slice(&row[i - step..i - step + 8]);
                    b.copy_from_slice(&row[i..i + 8]);
                    let v = u64::from_ne_bytes(a).wrapping_add(u64::from_ne_bytes(b));
                    row[i..i + 8].copy_from_slice(&v.to_ne_bytes());
                }
            }
        }
    }
}

/// Undoes the floating-point predictor (byte differencing + byte-plane shuffle, most
/// significant byte plane first); leaves native-endian floats.
fn unpredict_float(buf: &mut [u8], row_bytes: usize, cspp: usize, sb: usize) {
    let mut tmp = vec![0u8; row_bytes];
    let n = row_bytes / sb;
    for row in buf.chunks_exact_mut(row_bytes) {
        for i in cspp..row.len() {
            row[i] = row[i].wrapping_add(row[i - cspp]);
        }
        for j in 0..n {
            let mut be = [0u8; 8];
            for k in 0..sb {
                be[k] = row[k * n + j];
            }
            let dst = &mut tmp[j * sb..(j + 1) * sb];
            if sb == 4 {
                dst.copy_from_slice(
                    &u32::from_be_bytes([be[0], be[1], be[2], be[3]]).to_ne_bytes(),
                );
            } else {
                dst.copy_from_slice(&u64::from_be_bytes(be).to_ne_bytes());
            }
        }
        row.copy_from_slice(&tmp);
    }
}

/// Undoes horizontal differencing in place (a running sum per sample of a pixel).
fn prefix_sum_u16(row: &mut [u16], cspp: usize) {
    if cspp == 1 {
        let mut acc = 0u16;
        for x in row.iter_mut() {
            acc = acc.wrapping_add(*x);
            *x = acc;
        }
    } else {
        for i in cspp..row.len() {
            row[i] = row[i].wrapping_add(row[i - cspp]);
        }
    }
}

/// As `prefix_sum_u16` for 32-bit samples.
fn prefix_sum_u32(row: &mut [u32], cspp: usize) {
    if cspp == 1 {
        let mut acc = 0u32;
        for x in row.iter_mut() {
            acc = acc.wrapping_add(*x);
            *x = acc;
        }
    } else {
        for i in cspp..row.len() {
            row[i] = row[i].wrapping_add(row[i - cspp]);
        }
    }
}

/// Puts decoded chunk bytes (file order) into native order and undoes the predictor.
fn finish(buf: &mut [u8], ifd: &Ifd, le: bool, row_bytes: usize) {
    let sb = ifd.sample_bytes();
    let cspp = ifd.chunk_spp();
    if ifd.predictor == 3 {
        unpredict_float(buf, row_bytes, cspp, sb);
        return;
    }
    let swap_needed = le != cfg!(target_endian = "little");
    // Typed fast paths when the chunk is aligned (it is when decoding into a u16/u32 plane).
    if sb == 2 {
        if let Ok(v) = bytemuck::try_cast_slice_mut::<u8, u16>(buf) {
            if swap_needed {
                v.iter_mut().for_each(|x| *x = x.swap_bytes());
            }
            if ifd.predictor == 2 {
                for row in v.chunks_exact_mut(row_bytes / 2) {
                    prefix_sum_u16(row, cspp);
                }
            }
            return;
        }
    }
    if sb == 4 {
        if let Ok(v) = bytemuck::try_cast_slice_mut::<u8, u32>(buf) {
            if swap_needed {
                v.iter_mut().for_each(|x| *x = x.swap_bytes());
            }
            if ifd.predictor == 2 {
                for row in v.chunks_exact_mut(row_bytes / 4) {
                    prefix_sum_u32(row, cspp);
                }
            }
            return;
        }
    }
    if swap_needed {
        swap(buf, sb);
    }
    if ifd.predictor == 2 {
        unpredict_horizontal(buf, row_bytes, cspp, sb);
    }
}

/// Chunk geometry of a page.
struct Geometry {
    /// Bytes of one stored row of a chunk.
    row_bytes: usize,
    /// Chunks of one sample plane.
    per_plane: usize,
}

fn geometry(ifd: &Ifd) -> Geometry {
    let sb = ifd.sample_bytes();
    let cspp = ifd.chunk_spp();
    match ifd.tile {
        Some([tw, tl]) => Geometry {
            row_bytes: tw as usize * cspp * sb,
            per_plane: ifd.width.div_ceil(tw) as usize * ifd.height.div_ceil(tl) as usize,
        },
        None => Geometry {
            row_bytes: ifd.width as usize * cspp * sb,
            per_plane: ifd.height.div_ceil(ifd.rows_per_strip) as usize,
        },
    }
}

/// Checks, before anything is allocated, that the chunks of sample plane `s` of a page exist,
/// lie inside the file, and could hold the page (uncompressed: every byte; compressed: at most
/// the codec's largest expansion), so a lying header is refused without allocating.
pub fn check_page(file_len: u64, ifd: &Ifd, s: usize, max_bytes: u64) -> Result<(), Fault> {
    check_codec(ifd)?;
    let g = geometry(ifd);
    // Work buffers: a whole page with all its samples, and one tile.
    let all_samples =
        ifd.width as u64 * ifd.height as u64 * ifd.spp as u64 * ifd.sample_bytes() as u64;
    let tile = ifd.tile.map_or(0, |[_, tl]| g.row_bytes as u64 * tl as u64);
    for need in [all_samples, tile] {
        if need > max_bytes {
            return Err(Fault::TooLarge {
                need,
                limit: max_bytes,
            });
        }
    }
    if let Some([tw, tl]) = ifd.tile {
        // Tiles far larger than the image are refused (legal, but only a lie needs them).
        if tw as u64 > ifd.width as u64 + 4096 || tl as u64 > ifd.height as u64 + 4096 {
            return Err(Fault::Invalid(format!(
                "tiles of {tw}×{tl} for a {}×{} page",
                ifd.width, ifd.height
            )));
        }
    }
    let plane = if ifd.planar == 2 { s } else { 0 };
    let first = plane * g.per_plane;
    let need_chunks = first + g.per_plane;
    if ifd.offsets.len() < need_chunks
        || (ifd.counts.len() < need_chunks && !(ifd.compression == 1 && ifd.counts.is_empty()))
    {
        return Err(Fault::Invalid(format!(
            "page lists {} strip/tile offsets and {} byte counts, needs {need_chunks}",
            ifd.offsets.len(),
            ifd.counts.len()
        )));
    }
    let page_bytes =
        ifd.width as u64 * ifd.height as u64 * ifd.chunk_spp() as u64 * ifd.sample_bytes() as u64;
    let mut stored = 0u64;
    for i in first..need_chunks {
        let off = ifd.offsets[i];
        let count = ifd
            .counts
            .get(i)
            .copied()
            .unwrap_or(page_bytes / g.per_plane.max(1) as u64);
        if !crate::io::source::fits(off, count, file_len) {
            return Err(Fault::Truncated(format!(
                "strip/tile {i} (byte {off}, {count} bytes) lies past the end of the file ({file_len} bytes)"
            )));
        }
        stored = stored.saturating_add(count);
    }
    let ratio: u64 = match ifd.compression {
        1 => 1,
        32773 => 128,
        8 | 32946 => 1100,
        _ => 4100,
    };
    if ifd.compression != 1 && stored.saturating_mul(ratio).saturating_add(4096) < page_bytes {
        return Err(Fault::Truncated(format!(
            "a {page_bytes}-byte page stored in {stored} compressed bytes is impossible"
        )));
    }
    if ifd.compression == 1 && stored < page_bytes && ifd.tile.is_none() {
        return Err(Fault::Truncated(format!(
            "page needs {page_bytes} bytes, its strips hold {stored}"
        )));
    }
    Ok(())
}

/// Reads and decodes chunk `idx` into `out` (exactly `out.len()` bytes expected).
fn read_chunk(src: &Source, ifd: &Ifd, idx: usize, out: &mut [u8]) -> Result<(), Fault> {
    let off = *ifd.offsets.get(idx).ok_or_else(|| {
        Fault::Invalid(format!(
            "page lists {} strips/tiles, needs at least {}",
            ifd.offsets.len(),
            idx + 1
        ))
    })?;
    let count = match ifd.counts.get(idx) {
        Some(&c) => c,
        None if ifd.compression == 1 && ifd.counts.is_empty() => out.len() as u64,
        None => {
            return Err(Fault::Invalid(format!(
                "page lists {} strip/tile byte counts, needs at least {}",
                ifd.counts.len(),
                idx + 1
            )))
        }
    };
    if ifd.compression == 1 {
        if count < out.len() as u64 {
            return Err(Fault::Truncated(format!(
                "strip/tile {idx} holds {count} bytes, needs {}",
                out.len()
            )));
        }
        return src.read_exact_at(out, off, "strip/tile data");
    }
    let raw = src.read_vec(off, count, "strip/tile data")?;
    let n = decompress(ifd.compression, &raw, out)?;
    if n < out.len() {
        return Err(Fault::Truncated(format!(
            "strip/tile {idx} decompresses to {n} bytes, needs {}",
            out.len()
        )));
    }
    Ok(())
}

/// Decodes the stored bytes of sample plane `plane` (0 unless planar) of a page, native order,
/// `height` rows of `width × chunk_spp × sample_bytes` bytes.
fn decode_stored(
    src: &Source,
    ifd: &Ifd,
    le: bool,
    plane: usize,
    buf: &mut [u8],
) -> Result<(), Fault> {
    let g = geometry(ifd);
    let base = plane * g.per_plane;
    match ifd.tile {
        None => {
            let strip_bytes = g.row_bytes * ifd.rows_per_strip as usize;
            buf.par_chunks_mut(strip_bytes)
                .enumerate()
                .try_for_each(|(i, chunk)| {
                    read_chunk(src, ifd, base + i, chunk)?;
                    finish(chunk, ifd, le, g.row_bytes);
                    Ok(())
                })
        }
        Some([tw, tl]) => {
            let across = ifd.width.div_ceil(tw) as usize;
            let page_row = ifd.width as usize * g.row_bytes / tw as usize;
            let band_bytes = page_row * tl as usize;
            let tile_bytes = g.row_bytes * tl as usize;
            buf.par_chunks_mut(band_bytes)
                .enumerate()
                .try_for_each(|(ty, band)| {
                    let mut tile = vec![0u8; tile_bytes];
                    let rows = band.len() / page_row;
                    for tx in 0..across {
                        read_chunk(src, ifd, base + ty * across + tx, &mut tile)?;
                        finish(&mut tile, ifd, le, g.row_bytes);
                        let x0 = tx * g.row_bytes;
                        let w = g.row_bytes.min(page_row - x0);
                        for r in 0..rows {
                            band[r * page_row + x0..r * page_row + x0 + w]
                                .copy_from_slice(&tile[r * g.row_bytes..r * g.row_bytes + w]);
                        }
                    }
                    Ok(())
                })
        }
    }
}

/// Decodes sample `s` of a page into `out` (`width × height` samples).
pub fn decode_page(
    src: &Source,
    ifd: &Ifd,
    le: bool,
    s: usize,
    out: PlaneOut<'_>,
) -> Result<(), Fault> {
    check_codec(ifd)?;
    let sb = ifd.sample_bytes();
    let cspp = ifd.chunk_spp();
    let plane = if ifd.planar == 2 { s } else { 0 };
    let simple = ifd.tile.is_none() && cspp == 1 && ifd.predictor != 3;
    // Fast path: the stored type is the destination type, so chunks decode in place.
    match (out, ifd.sample_format, ifd.bits) {
        (PlaneOut::U8(o), 1 | 4, 8) if simple => decode_stored(src, ifd, le, plane, o),
        (PlaneOut::U16(o), 1 | 4, 16) if simple => {
            decode_stored(src, ifd, le, plane, bytemuck::cast_slice_mut(o))
        }
        (PlaneOut::F32(o), 3, 32) if simple => {
            decode_stored(src, ifd, le, plane, bytemuck::cast_slice_mut(o))
        }
        (PlaneOut::U32(o), 1 | 2 | 4, 32) if simple => {
            decode_stored(src, ifd, le, plane, bytemuck::cast_slice_mut(o))
        }
        (out, fmt, bits) => {
            let n = ifd.width as usize * ifd.height as usize;
            let mut buf = vec![0u8; n * cspp * sb];
            decode_stored(src, ifd, le, plane, &mut buf)?;
            let si = if ifd.planar == 2 { 0 } else { s };
            let at = |i: usize| &buf[(i * cspp + si) * sb..(i * cspp + si + 1) * sb];
            match (out, fmt, bits) {
                (PlaneOut::U8(o), 2, 8) => o
                    .iter_mut()
                    .enumerate()
                    .for_each(|(i, v)| *v = (at(i)[0] as i8 as i16 + 128) as u8),
                (PlaneOut::U8(o), _, 8) => {
                    o.iter_mut().enumerate().for_each(|(i, v)| *v = at(i)[0])
                }
                (PlaneOut::U16(o), 2, 16) => o.iter_mut().enumerate().for_each(|(i, v)| {
                    let b = at(i);
                    *v = (i16::from_ne_bytes([b[0], b[1]]) as i32 + 32768) as u16
                }),
                (PlaneOut::U16(o), _, 16) => o.iter_mut().enumerate().for_each(|(i, v)| {
                    let b = at(i);
                    *v = u16::from_ne_bytes([b[0], b[1]])
                }),
                (PlaneOut::F32(o), 3, 32) => o.iter_mut().enumerate().for_each(|(i, v)| {
                    let b = at(i);
                    *v = f32::from_ne_bytes([b[0], b[1], b[2], b[3]])
                }),
                (PlaneOut::F32(o), 3, 64) => o.iter_mut().enumerate().for_each(|(i, v)| {
                    let b = at(i);
                    *v = f64::from_ne_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]) as f32
                }),
                (PlaneOut::F32(o), 2, 32) => o.iter_mut().enumerate().for_each(|(i, v)| {
                    let b = at(i);
                    *v = i32::from_ne_bytes([b[0], b[1], b[2], b[3]]) as f32
                }),
                (PlaneOut::U32(o), 1 | 2 | 4, 32) => o.iter_mut().enumerate().for_each(|(i, v)| {
                    let b = at(i);
                    *v = u32::from_ne_bytes([b[0], b[1], b[2], b[3]])
                }),
                (PlaneOut::F32(o), _, 32) => o.iter_mut().enumerate().for_each(|(i, v)| {
                    let b = at(i);
                    *v = u32::from_ne_bytes([b[0], b[1], b[2], b[3]]) as f32
                }),
                _ => {
                    return Err(Fault::Unsupported(format!(
                        "{bits}-bit samples of format {fmt} into this sample type"
                    )))
                }
            }
            Ok(())
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn packbits_round_trip() {
        let data: Vec<u8> = (0..1000u32)
            .map(|i| if i % 7 < 3 { 5 } else { (i * 13) as u8 })
            .collect();
        let enc = packbits_encode(&data);
        let mut out = vec![0u8; data.len()];
        assert_eq!(packbits(&enc, &mut out), data.len());
        assert_eq!(out, data);
        // The TIFF spec example.
        let ex = [
            0xFE, 0xAA, 0x02, 0x80, 0x00, 0x2A, 0xFD, 0xAA, 0x03, 0x80, 0x00, 0x2A, 0x22, 0xF7,
            0xAA,
        ];
        let mut o = vec![0u8; 24];
        assert_eq!(packbits(&ex, &mut o), 24);
        assert_eq!(&o[..3], &[0xAA; 3]);
        assert_eq!(&o[3..6], &[0x80, 0x00, 0x2A]);
    }

    #[test]
    fn predictors() {
        let mut row = vec![1u8, 1, 1, 1];
        unpredict_horizontal(&mut row, 4, 1, 1);
        assert_eq!(row, vec![1, 2, 3, 4]);
        let vals = [1.5f32, -2.0, 3.25];
        // Encode as the float predictor does.
        let n = vals.len();
        let mut planes = vec![0u8; n * 4];
        for (j, v) in vals.iter().enumerate() {
            for (k, b) in v.to_be_bytes().iter().enumerate() {
                planes[k * n + j] = *b;
            }
        }
        for i in (1..planes.len()).rev() {
            planes[i] = planes[i].wrapping_sub(planes[i - 1]);
        }
        unpredict_float(&mut planes, n * 4, 1, 4);
        let got: Vec<f32> = planes
            .chunks_exact(4)
            .map(|c| f32::from_ne_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        assert_eq!(got, vals);
    }
}
