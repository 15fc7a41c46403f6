//! TIFF and BigTIFF structure: the header and the chain of image file directories (IFDs),
//! keeping only the tags a volume reader needs. Every count and offset is checked against
//! the file length before anything is allocated.

use crate::io::source::{fits, Source};
use crate::io::Fault;
use std::collections::HashSet;

/// Most pages accepted in one file (a loop or a corrupt chain is refused beyond it).
pub const MAX_PAGES: usize = 4_000_000;

/// The TIFF header.
#[derive(Clone, Copy, Debug)]
pub struct Header {
    /// BigTIFF (8-byte offsets).
    pub big: bool,
    /// Little-endian (`II`).
    pub le: bool,
    /// Offset of the first IFD.
    pub first_ifd: u64,
}

/// One page (IFD), the tags a volume reader uses.
#[derive(Clone, Debug, Default)]
pub struct Ifd {
    /// ImageWidth.
    pub width: u32,
    /// ImageLength.
    pub height: u32,
    /// BitsPerSample (first sample; all must match).
    pub bits: u16,
    /// SampleFormat: 1 uint, 2 int, 3 float.
    pub sample_format: u16,
    /// SamplesPerPixel.
    pub spp: u16,
    /// PlanarConfiguration: 1 chunky, 2 planar.
    pub planar: u16,
    /// Compression.
    pub compression: u16,
    /// Predictor: 1 none, 2 horizontal, 3 floating point.
    pub predictor: u16,
    /// Photometric interpretation.
    pub photometric: u16,
    /// RowsPerStrip (height when absent).
    pub rows_per_strip: u32,
    /// TileWidth and TileLength when tiled.
    pub tile: Option<[u32; 2]>,
    /// Strip or tile offsets.
    pub offsets: Vec<u64>,
    /// Strip or tile byte counts.
    pub counts: Vec<u64>,
    /// ImageDescription.
    pub description: Option<String>,
    /// XResolution (pixels per unit).
    pub xres: Option<f64>,
    /// YResolution.
    pub yres: Option<f64>,
    /// ResolutionUnit: 1 none, 2 inch, 3 cm.
    pub res_unit: u16,
    /// NewSubfileType (bit 0: reduced-resolution copy).
    pub subfile_type: u32,
}

impl Ifd {
    /// Bytes of one sample.
    pub fn sample_bytes(&self) -> usize {
        (self.bits as usize).div_ceil(8)
    }

    /// Samples per chunk row pixel (1 for planar data, spp for chunky).
    pub fn chunk_spp(&self) -> usize {
        if self.planar == 2 {
            1
        } else {
            self.spp as usize
        }
    }

    /// Whether two pages have the same layout (size, samples, type).
    pub fn same_shape(&self, o: &Ifd) -> bool {
        self.width == o.width
            && self.height == o.height
            && self.bits == o.bits
            && self.spp == o.spp
            && self.sample_format == o.sample_format
    }
}

fn u16_at(b: &[u8], le: bool) -> u16 {
    let a = [b[0], b[1]];
    if le {
        u16::from_le_bytes(a)
    } else {
        u16::from_be_bytes(a)
    }
}

fn u32_at(b: &[u8], le: bool) -> u32 {
    let a = [b[0], b[1], b[2], b[3]];
    if le {
        u32::from_le_bytes(a)
    } else {
        u32::from_be_bytes(a)
    }
}

fn u64_at(b: &[u8], le: bool) -> u64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[..8]);
    if le {
        u64::from_le_bytes(a)
    } else {
        u64::from_be_bytes(a)
    }
}

/// Reads the header (8 bytes, or 16 for BigTIFF).
pub fn read_header(src: &Source) -> Result<Header, Fault> {
    if src.len() < 8 {
        return Err(Fault::Invalid(format!(
            "{} bytes is too short for a TIFF header",
            src.len()
        )));
    }
    let mut h = [0u8; 16];
    let n = src.len().min(16) as usize;
    src.read_exact_at(&mut h[..n], 0, "header")?;
    let le = match &h[..2] {
        b"II" => true,
        b"MM" => false,
        _ => {
            return Err(Fault::Invalid(
                "not a TIFF file (no II/MM byte-order mark)".into(),
            ))
        }
    };
    match u16_at(&h[2..], le) {
        42 => Ok(Header {
            big: false,
            le,
            first_ifd: u32_at(&h[4..], le) as u64,
        }),
        43 => {
            if n < 16 {
                return Err(Fault::Truncated("BigTIFF header".into()));
            }
            if u16_at(&h[4..], le) != 8 {
                return Err(Fault::Invalid("BigTIFF offset size is not 8".into()));
            }
            Ok(Header {
                big: true,
                le,
                first_ifd: u64_at(&h[8..], le),
            })
        }
        v => Err(Fault::Invalid(format!(
            "not a TIFF file (version {v}, expected 42 or 43)"
        ))),
    }
}

fn type_size(t: u16) -> Option<u64> {
    Some(match t {
        1 | 2 | 6 | 7 => 1,
        3 | 8 => 2,
        4 | 9 | 11 | 13 => 4,
        5 | 10 | 12 | 16 | 17 | 18 => 8,
        _ => return None,
    })
}

struct Entry<'a> {
    tag: u16,
    typ: u16,
    count: u64,
    /// The inline value/offset field (4 or 8 bytes).
    field: &'a [u8],
}

struct Ctx<'a> {
    src: &'a Source,
    h: Header,
}

impl Ctx<'_> {
    /// The raw bytes of an entry's values (inline or at their offset).
    fn bytes(&self, e: &Entry) -> Result<Vec<u8>, Fault> {
        let Some(ts) = type_size(e.typ) else {
            return Err(Fault::Invalid(format!(
                "tag {} has unknown type {}",
                e.tag, e.typ
            )));
        };
        let n = e
            .count
            .checked_mul(ts)
            .ok_or_else(|| Fault::Invalid(format!("tag {} count {} overflows", e.tag, e.count)))?;
        let inline = if self.h.big { 8 } else { 4 };
        if n <= inline {
            return Ok(e.field[..n as usize].to_vec());
        }
        let off = if self.h.big {
            u64_at(e.field, self.h.le)
        } else {
            u32_at(e.field, self.h.le) as u64
        };
        if !fits(off, n, self.src.len()) {
            return Err(Fault::Truncated(format!(
                "tag {} values ({} × {ts} bytes at {off}) lie past the end of the file",
                e.tag, e.count
            )));
        }
        self.src.read_vec(off, n, "tag values")
    }

    fn uints(&self, e: &Entry) -> Result<Vec<u64>, Fault> {
        let b = self.bytes(e)?;
        let le = self.h.le;
        Ok(match e.typ {
            1 | 7 => b.iter().map(|&x| x as u64).collect(),
            3 => b.chunks_exact(2).map(|c| u16_at(c, le) as u64).collect(),
            4 | 13 => b.chunks_exact(4).map(|c| u32_at(c, le) as u64).collect(),
            16 | 18 => b.chunks_exact(8).map(|c| u64_at(c, le)).collect(),
            t => {
                return Err(Fault::Invalid(format!(
                    "tag {} has type {t}, expected an unsigned integer",
                    e.tag
                )))
            }
        })
    }

    fn uint(&self, e: &Entry) -> Result<u64, Fault> {
        self.uints(e)?
            .first()
            .copied()
            .ok_or_else(|| Fault::Invalid(format!("tag {} has no value", e.tag)))
    }

    fn rational(&self, e: &Entry) -> Result<Option<f64>, Fault> {
        let b = self.bytes(e)?;
        let le = self.h.le;
        Ok(match e.typ {
            5 if b.len() >= 8 => {
                let (n, d) = (u32_at(&b, le), u32_at(&b[4..], le));
                (d != 0).then(|| n as f64 / d as f64)
            }
            11 if b.len() >= 4 => Some(f32::from_bits(u32_at(&b, le)) as f64),
            12 if b.len() >= 8 => Some(f64::from_bits(u64_at(&b, le))),
            3 | 4 => self.uints(e)?.first().map(|&v| v as f64),
            _ => None,
        })
    }
}

/// Reads one IFD at `off`; returns it and the offset of the next (0 at the end).
fn read_ifd(ctx: &Ctx, off: u64) -> Result<(Ifd, u64), Fault> {
    let (cnt_size, entry_size, next_size) = if ctx.h.big { (8, 20, 8) } else { (2, 12, 4) };
    let le = ctx.h.le;
    let mut cb = [0u8; 8];
    ctx.src
        .read_exact_at(&mut cb[..cnt_size], off, "IFD entry count")?;
    let n = if ctx.h.big {
        u64_at(&cb, le)
    } else {
        u16_at(&cb, le) as u64
    };
    if n == 0 || n > 4096 {
        return Err(Fault::Invalid(format!(
            "IFD at byte {off} claims {n} entries"
        )));
    }
    let blob = ctx.src.read_vec(
        off + cnt_size as u64,
        n * entry_size + next_size,
        "IFD entries",
    )?;
    let mut ifd = Ifd {
        bits: 1,
        sample_format: 1,
        spp: 1,
        planar: 1,
        compression: 1,
        predictor: 1,
        res_unit: 2,
        ..Default::default()
    };
    let mut rows_per_strip = None;
    let (mut tw, mut tl) = (None, None);
    let (mut soff, mut scnt, mut toff, mut tcnt) = (None, None, None, None);
    for i in 0..n as usize {
        let b = &blob[i * entry_size as usize..(i + 1) * entry_size as usize];
        let (count, field) = if ctx.h.big {
            (u64_at(&b[4..], le), &b[12..20])
        } else {
            (u32_at(&b[4..], le) as u64, &b[8..12])
        };
        let e = Entry {
            tag: u16_at(b, le),
            typ: u16_at(&b[2..], le),
            count,
            field,
        };
        match e.tag {
            254 => ifd.subfile_type = ctx.uint(&e)? as u32,
            256 => ifd.width = ctx.uint(&e)? as u32,
            257 => ifd.height = ctx.uint(&e)? as u32,
            258 => {
                let v = ctx.uints(&e)?;
                if v.windows(2).any(|w| w[0] != w[1]) {
                    return Err(Fault::Unsupported(format!(
                        "samples of different bit depths {v:?}"
                    )));
                }
                ifd.bits = v.first().copied().unwrap_or(1) as u16;
            }
            259 => ifd.compression = ctx.uint(&e)? as u16,
            262 => ifd.photometric = ctx.uint(&e)? as u16,
            270 if e.typ == 2 || e.typ == 1 || e.typ == 7 => {
                let mut s = ctx.bytes(&e)?;
                while s.last() == Some(&0) {
                    s.pop();
                }
                ifd.description = Some(String::from_utf8_lossy(&s).into_owned());
            }
            273 => soff = Some(ctx.uints(&e)?),
            277 => ifd.spp = ctx.uint(&e)? as u16,
            278 => rows_per_strip = Some(ctx.uint(&e)?.min(u32::MAX as u64) as u32),
            279 => scnt = Some(ctx.uints(&e)?),
            282 => ifd.xres = ctx.rational(&e)?,
            283 => ifd.yres = ctx.rational(&e)?,
            284 => ifd.planar = ctx.uint(&e)? as u16,
            296 => ifd.res_unit = ctx.uint(&e)? as u16,
            317 => ifd.predictor = ctx.uint(&e)? as u16,
            322 => tw = Some(ctx.uint(&e)? as u32),
            323 => tl = Some(ctx.uint(&e)? as u32),
            324 => toff = Some(ctx.uints(&e)?),
            325 => tcnt = Some(ctx.uints(&e)?),
            339 => {
                let v = ctx.uints(&e)?;
                ifd.sample_format = v.first().copied().unwrap_or(1) as u16;
            }
            _ => {}
        }
    }
    let nb = &blob[(n * entry_size) as usize..];
    let next = if ctx.h.big {
        u64_at(nb, le)
    } else {
        u32_at(nb, le) as u64
    };
    if ifd.width == 0 || ifd.height == 0 {
        return Err(Fault::Invalid(format!(
            "page at byte {off} has size {}×{}",
            ifd.width, ifd.height
        )));
    }
    if ifd.spp == 0 {
        return Err(Fault::Invalid(format!(
            "page at byte {off} has 0 samples per pixel"
        )));
    }
    match (tw, tl) {
        (Some(w), Some(l)) => {
            if w == 0 || l == 0 {
                return Err(Fault::Invalid(format!("tile size {w}×{l}")));
            }
            ifd.tile = Some([w, l]);
            ifd.offsets = toff.or(soff).unwrap_or_default();
            ifd.counts = tcnt.or(scnt).unwrap_or_default();
        }
        _ => {
            ifd.offsets = soff.unwrap_or_default();
            ifd.counts = scnt.unwrap_or_default();
        }
    }
    ifd.rows_per_strip = rows_per_strip
        .unwrap_or(ifd.height)
        .clamp(1, ifd.height.max(1));
    Ok((ifd, next))
}

/// Reads the header and every page of the main chain (reduced-resolution pages skipped).
pub fn read_pages(src: &Source) -> Result<(Header, Vec<Ifd>), Fault> {
    let h = read_header(src)?;
    let ctx = Ctx { src, h };
    let mut pages = Vec::new();
    let mut seen = HashSet::new();
    let mut off = h.first_ifd;
    while off != 0 {
        if !seen.insert(off) {
            return Err(Fault::Invalid(format!(
                "IFD chain loops back to byte {off}"
            )));
        }
        if pages.len() >= MAX_PAGES {
            return Err(Fault::Invalid(format!("more than {MAX_PAGES} pages")));
        }
        let (ifd, next) = read_ifd(&ctx, off)?;
        if ifd.subfile_type & 1 == 0 {
            pages.push(ifd);
        }
        off = next;
    }
    if pages.is_empty() {
        return Err(Fault::Invalid("no image page".into()));
    }
    Ok((h, pages))
}
