//! TIFF reading (own IFD parser, parallel strip/tile decoding) and writing (ImageJ hyperstacks).
//!
//! Planes are found in this order of precedence:
//! 1. **OME-TIFF** (OME-XML in the first description): `DimensionOrder`, `SizeC/Z/T`,
//!    `TiffData` (IFD, FirstC/Z/T, PlaneCount), `PhysicalSize*` and channel names.
//! 2. **ImageJ** (`ImageJ=`/`hyperstack=true`/`frames=`): `channels= slices= frames=`, pages
//!    C fastest, then Z, then T; `spacing=` (z), `unit=`, `min=`/`max=` (16-bit range). Files
//!    over 4 GB that ImageJ writes with one IFD and contiguous planes (`images=` larger than
//!    the page count) are read by offset.
//! 3. **tifffile shaped** (`{"shape": [...], "axes": "..."}`): leading axes `C`, `Z`, `T`
//!    (others fold into Z).
//! 4. **Plain**: every page of the first page's shape is a z slice.
//!
//! Pixels with several samples (RGB) are split into channels. x/y spacing is `1 / X/YResolution`
//! as in FluoRender (`tif_reader.cpp:1668-1690`), z spacing from ImageJ `spacing=` or OME.

pub mod decode;
pub mod ifd;
pub mod meta;
pub mod write;

use super::{ChannelReader, Fault, Limits, Progress};
use crate::io::source::Source;
use crate::volume::{SampleType, Voxels};
use decode::PlaneOut;
use ifd::Ifd;
use rayon::prelude::*;
use std::path::Path;

/// How planes map to pages.
#[derive(Clone, Debug)]
enum PlaneMap {
    /// Page `c·sc + z·sz + t·st`, sample 0.
    Strides([usize; 3]),
    /// Channels are samples of a pixel: page `z·sz + t·st`, sample c.
    Samples([usize; 2]),
    /// An explicit table `(t·C + c)·Z + z → page` (OME TiffData); `spp` > 1 splits samples.
    Table(Vec<Option<usize>>),
}

/// What a TIFF header says.
#[derive(Debug)]
pub struct TiffHeader {
    /// Format label (`tiff`, `imagej-tiff`, `ome-tiff`, `tiff-shaped`).
    pub format: &'static str,
    /// Width, height, slices.
    pub dims: [u32; 3],
    /// Channels.
    pub channels: usize,
    /// Time points.
    pub frames: usize,
    /// Sample type once loaded.
    pub sample_type: SampleType,
    /// Spacing (x, y, z).
    pub spacing: [f64; 3],
    /// Unit.
    pub unit: String,
    /// ImageJ `max=` (used for 16-bit `max_value`).
    pub max: Option<f64>,
    /// Channel names from the file.
    pub channel_names: Vec<Option<String>>,
}

/// An open TIFF: the pages and how they form channels × z × t.
#[derive(Debug)]
pub struct TiffReader {
    src: Source,
    le: bool,
    pages: Vec<Ifd>,
    map: PlaneMap,
    /// What the header says.
    pub header: TiffHeader,
}

fn positive(v: Option<f64>) -> Option<f64> {
    v.filter(|x| x.is_finite() && *x > 0.0)
}

impl TiffReader {
    /// Opens a TIFF and reads its pages' headers (no pixel data).
    pub fn open(path: &Path) -> Result<Self, Fault> {
        let src = Source::open(path).map_err(Fault::Io)?;
        let (h, mut pages) = ifd::read_pages(&src)?;
        let first = pages[0].clone();
        decode::check_codec(&first)?;
        let sample_type = decode::dest_type(&first)?;
        if first.planar != 1 && first.planar != 2 {
            return Err(Fault::Unsupported(format!(
                "planar configuration {}",
                first.planar
            )));
        }
        let desc = first.description.clone().unwrap_or_default();
        let spp = first.spp as usize;
        let mut spacing = [
            positive(first.xres).map_or(1.0, |r| 1.0 / r),
            positive(first.yres).map_or(1.0, |r| 1.0 / r),
            1.0,
        ];
        let mut unit = match first.res_unit {
            2 if first.xres.is_some() => "inch".to_string(),
            3 if first.xres.is_some() => "cm".to_string(),
            _ => String::new(),
        };
        let mut max = None;
        let mut channel_names = Vec::new();
        let format;
        let (channels, slices, frames, map);
        if let Some(o) = meta::ome(&desc)? {
            format = "ome-tiff";
            let [sx, sy, sz, sc, st] = o.size;
            if sx != first.width as usize || sy != first.height as usize {
                return Err(Fault::Invalid(format!(
                    "OME-XML says {sx}×{sy} pixels, first page is {}×{}",
                    first.width, first.height
                )));
            }
            let cplanes = if spp > 1 { sc.div_ceil(spp).max(1) } else { sc };
            let planes = sz.checked_mul(cplanes).and_then(|v| v.checked_mul(st));
            if !matches!(planes, Some(v) if v <= ifd::MAX_PAGES) {
                return Err(Fault::Invalid(format!(
                    "OME-XML says {sz} slices × {sc} channels × {st} times"
                )));
            }
            let this = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let table = o.page_table([sz, cplanes, st], pages.len(), &this);
            for (i, &p) in table.iter().enumerate() {
                if let Some(p) = p {
                    if !pages[p].same_shape(&first) {
                        return Err(Fault::Invalid(format!(
                            "OME plane {i} is on page {p}, whose size or type differs from the first page"
                        )));
                    }
                }
            }
            channels = cplanes * spp;
            slices = sz;
            frames = st;
            map = PlaneMap::Table(table);
            if let Some(x) = positive(o.physical[0]) {
                spacing[0] = x;
            }
            if let Some(y) = positive(o.physical[1]) {
                spacing[1] = y;
            }
            if let Some(z) = positive(o.physical[2]) {
                spacing[2] = z;
            }
            unit = o.unit.clone();
            channel_names = o.channel_names.clone();
        } else if let Some(m) = meta::imagej(&desc) {
            format = "imagej-tiff";
            let get = |k: &str| {
                m.get(k)
                    .and_then(|v| v.parse::<usize>().ok())
                    .filter(|&v| v > 0)
            };
            let mut c = get("channels").unwrap_or(1);
            let z = get("slices").unwrap_or(1);
            let t = get("frames").unwrap_or(1);
            let images = get("images");
            if spp > 1 {
                if c != 1 && c != spp {
                    return Err(Fault::Unsupported(format!(
                        "ImageJ channels={c} with {spp} samples per pixel"
                    )));
                }
                c = 1;
            }
            let mut need = c
                .checked_mul(z)
                .and_then(|v| v.checked_mul(t))
                .filter(|&v| v <= ifd::MAX_PAGES)
                .ok_or_else(|| {
                    Fault::Invalid(format!("ImageJ description says {c} × {z} × {t} images"))
                })?;
            if c == 1 && z == 1 && t == 1 {
                // A plain ImageJ stack: `images=` slices.
                need = images.unwrap_or(1);
            }
            expand_contiguous(&src, &mut pages, images.unwrap_or(need).max(need))?;
            let (z, need) = if c == 1 && z == 1 && t == 1 {
                (need.min(pages.len()).max(1), need.min(pages.len()).max(1))
            } else {
                (z, need)
            };
            if pages.len() < need {
                return Err(Fault::Truncated(format!(
                    "ImageJ description says {c} channels × {z} slices × {t} frames = {need} pages, the file has {}",
                    pages.len()
                )));
            }
            check_shapes(&pages[..need], &first)?;
            channels = if spp > 1 { spp } else { c };
            slices = z;
            frames = t;
            map = if spp > 1 {
                PlaneMap::Samples([1, z])
            } else {
                PlaneMap::Strides([1, c, c * z])
            };
            if let Some(s) = m.get("spacing").and_then(|v| v.parse::<f64>().ok()) {
                if s.is_finite() && s > 0.0 {
                    spacing[2] = s;
                }
            }
            // ImageJ's own unit (none means pixels), not the TIFF resolution unit.
            unit = m.get("unit").map(|u| meta::unescape(u)).unwrap_or_default();
            max = m
                .get("max")
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite());
        } else {
            let same = pages.iter().take_while(|p| p.same_shape(&first)).count();
            let (mut c, mut z, mut t) = (1, same, 1);
            let mut strides = [1, 1, same];
            let mut f = "tiff";
            if let Some((shape, axes)) = meta::shaped(&desc) {
                f = "tiff-shaped";
                let lead = shape.len().saturating_sub(if spp > 1 { 3 } else { 2 });
                let ls = &shape[..lead];
                let needed = ls
                    .iter()
                    .try_fold(1usize, |a, &v| a.checked_mul(v))
                    .unwrap_or(usize::MAX)
                    .max(1);
                if needed <= same {
                    z = needed;
                    strides = [1, 1, z];
                    let axes = axes.filter(|a| a.chars().count() == shape.len());
                    if let (Some(axes), 1) = (axes, spp) {
                        let letters: Vec<char> = axes.chars().take(lead).collect();
                        if let Some((cc, zz, tt, st)) = strides_from_axes(&letters, ls) {
                            (c, z, t, strides) = (cc, zz, tt, st);
                        }
                    }
                }
            }
            format = f;
            channels = if spp > 1 { spp } else { c };
            slices = z;
            frames = t;
            map = if spp > 1 {
                PlaneMap::Samples([1, z])
            } else {
                PlaneMap::Strides(strides)
            };
        }
        let header = TiffHeader {
            format,
            dims: [first.width, first.height, slices as u32],
            channels,
            frames,
            sample_type,
            spacing,
            unit,
            max,
            channel_names,
        };
        Ok(Self {
            src,
            le: h.le,
            pages,
            map,
            header,
        })
    }

    /// (page, sample) of plane (c, z, t).
    fn page_of(&self, c: usize, z: usize, t: usize) -> Result<(usize, usize), Fault> {
        let spp = self.pages[0].spp as usize;
        let r = match &self.map {
            PlaneMap::Strides([sc, sz, st]) => Some((c * sc + z * sz + t * st, 0)),
            PlaneMap::Samples([sz, st]) => Some((z * sz + t * st, c)),
            PlaneMap::Table(table) => {
                let cp = self.header.channels / spp.max(1);
                let (cc, s) = if spp > 1 { (c / spp, c % spp) } else { (c, 0) };
                let zs = self.header.dims[2] as usize;
                table
                    .get((t * cp + cc) * zs + z)
                    .copied()
                    .flatten()
                    .map(|p| (p, s))
            }
        };
        match r {
            Some((p, s)) if p < self.pages.len() => Ok((p, s)),
            _ => Err(Fault::Invalid(format!(
                "no page holds channel {c}, slice {z}, time {t} (the file has {} pages)",
                self.pages.len()
            ))),
        }
    }
}

/// Channels, slices, frames and page strides from tifffile axes letters of the leading
/// (page) dimensions: `C` and `T` as named, at most one other axis (Z, Q, I, …) as slices.
fn strides_from_axes(
    letters: &[char],
    sizes: &[usize],
) -> Option<(usize, usize, usize, [usize; 3])> {
    let mut found = [(1usize, 0usize); 3]; // (size, stride) of C, Z, T
    let mut other = false;
    for (i, &l) in letters.iter().enumerate() {
        let stride = sizes[i + 1..].iter().product::<usize>();
        let slot = match l {
            'C' | 'S' => 0,
            'T' => 2,
            _ => {
                if sizes[i] > 1 {
                    if other {
                        return None;
                    }
                    other = true;
                }
                1
            }
        };
        if sizes[i] > 1 || found[slot].1 == 0 {
            found[slot] = (sizes[i], stride);
        }
    }
    Some((
        found[0].0,
        found[1].0,
        found[2].0,
        [found[0].1, found[1].1, found[2].1],
    ))
}

fn check_shapes(pages: &[Ifd], first: &Ifd) -> Result<(), Fault> {
    for (i, p) in pages.iter().enumerate() {
        if !p.same_shape(first) {
            return Err(Fault::Invalid(format!(
                "page {i} is {}×{} {}-bit × {}, the first page {}×{} {}-bit × {}",
                p.width, p.height, p.bits, p.spp, first.width, first.height, first.bits, first.spp
            )));
        }
    }
    Ok(())
}

/// ImageJ writes stacks over 4 GB with one IFD and the planes back to back: adds pages at
/// successive offsets when `images` exceeds the IFDs and the first page is one raw block.
fn expand_contiguous(src: &Source, pages: &mut Vec<Ifd>, images: usize) -> Result<(), Fault> {
    if images <= pages.len() || pages.len() != 1 {
        return Ok(());
    }
    let p = &pages[0];
    if p.compression != 1 || p.tile.is_some() || p.offsets.is_empty() {
        return Ok(());
    }
    let bytes =
        (p.width as u64 * p.height as u64).saturating_mul(p.spp as u64 * p.sample_bytes() as u64);
    let start = p.offsets[0];
    let contiguous = p
        .offsets
        .windows(2)
        .zip(&p.counts)
        .all(|(w, &c)| w[0] + c == w[1]);
    if !contiguous {
        return Ok(());
    }
    if images > ifd::MAX_PAGES {
        return Err(Fault::Invalid(format!(
            "ImageJ description says {images} images"
        )));
    }
    let end = start.saturating_add(bytes.saturating_mul(images as u64));
    if end > src.len() {
        return Err(Fault::Truncated(format!(
            "ImageJ description says {images} images of {bytes} bytes from byte {start}, the file has {} bytes",
            src.len()
        )));
    }
    let first = p.clone();
    for i in 1..images {
        let mut q = first.clone();
        let d = bytes * i as u64;
        q.offsets.iter_mut().for_each(|o| *o += d);
        pages.push(q);
    }
    Ok(())
}

impl TiffReader {
    /// Reads channel 0 at time 0 of a 32-bit integer TIFF as exact ids (label volumes).
    pub fn read_u32(&self) -> Result<Vec<u32>, Fault> {
        let p0 = &self.pages[0];
        if p0.bits != 32 || p0.sample_format == 3 || self.header.channels != 1 {
            return Err(Fault::Invalid(format!(
                "a label TIFF must be one channel of 32-bit integers, this is {} × {}-bit (format {})",
                self.header.channels, p0.bits, p0.sample_format
            )));
        }
        let [w, h, d] = self.header.dims;
        let plane = w as usize * h as usize;
        let n = Limits::default().check_voxels(self.header.dims, SampleType::F32)?;
        let planes: Vec<(usize, usize)> = (0..d as usize)
            .map(|z| self.page_of(0, z, 0))
            .collect::<Result<_, _>>()?;
        for &(p, s) in &planes {
            decode::check_page(
                self.src.len(),
                &self.pages[p],
                s,
                Limits::default().max_bytes,
            )?;
        }
        let mut v = vec![0u32; n];
        v.par_chunks_mut(plane.max(1))
            .zip(planes.par_iter())
            .try_for_each(|(out, &(p, s))| {
                decode::decode_page(&self.src, &self.pages[p], self.le, s, PlaneOut::U32(out))
            })?;
        Ok(v)
    }
}

impl ChannelReader for TiffReader {
    fn read(
        &self,
        c: usize,
        t: usize,
        limits: &Limits,
        progress: &Progress,
    ) -> Result<Voxels, Fault> {
        let [w, h, d] = self.header.dims;
        let plane = w as usize * h as usize;
        let n = limits.check_voxels(self.header.dims, self.header.sample_type)?;
        // Resolve every plane's page first so a bad map fails before allocating.
        let planes: Vec<(usize, usize)> = (0..d as usize)
            .map(|z| self.page_of(c, z, t))
            .collect::<Result<_, _>>()?;
        for &(p, s) in &planes {
            decode::check_page(self.src.len(), &self.pages[p], s, limits.max_bytes)?;
        }
        let src = &self.src;
        let le = self.le;
        let pages = &self.pages;
        macro_rules! go {
            ($v:ident, $ty:ty, $var:ident) => {{
                let mut v: Vec<$ty> = vec![<$ty>::default(); n];
                v.par_chunks_mut(plane.max(1))
                    .zip(planes.par_iter())
                    .try_for_each(|(out, &(p, s))| {
                        decode::decode_page(src, &pages[p], le, s, PlaneOut::$var(out))?;
                        progress.inc((out.len() * std::mem::size_of::<$ty>()) as u64);
                        Ok::<(), Fault>(())
                    })?;
                Voxels::$var(v)
            }};
        }
        Ok(match self.header.sample_type {
            SampleType::U8 => go!(v, u8, U8),
            SampleType::U16 => go!(v, u16, U16),
            SampleType::F32 => go!(v, f32, F32),
        })
    }
}
