//! Reading NRRD data: the stream from its offset (raw, gzip, bzip2 or ASCII, byte and line
//! skips), samples of either endianness converted into the loaded sample type.

use super::{read_header, Encoding, NrrdHeader, Scalar};
use crate::io::{ChannelReader, Fault, Limits, Progress};
use crate::volume::{SampleType, Voxels};
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

/// An open NRRD file (headers only until `read`).
#[derive(Debug)]
pub struct NrrdReader {
    /// The header.
    pub header: NrrdHeader,
}

/// Output of a read: a volume's samples or raw 32-bit labels.
pub enum Out {
    /// Volume samples.
    Vox(Voxels),
    /// Label ids.
    U32(Vec<u32>),
}

fn open_stream(h: &NrrdHeader) -> Result<Box<dyn Read>, Fault> {
    let mut f = std::fs::File::open(&h.data_path)
        .map_err(|e| Fault::Invalid(format!("NRRD data file {}: {e}", h.data_path.display())))?;
    let len = f.metadata().map_err(Fault::Io)?.len();
    let mut start = h.data_offset;
    let need = h.values() * h.scalar.bytes() as u64;
    if h.encoding == Encoding::Raw && h.byte_skip == -1 {
        start = len
            .checked_sub(need)
            .ok_or_else(|| Fault::Truncated("NRRD data shorter than its sizes".into()))?;
    }
    std::io::Seek::seek(&mut f, std::io::SeekFrom::Start(start)).map_err(Fault::Io)?;
    let mut r: Box<dyn BufRead> = Box::new(BufReader::with_capacity(1 << 20, f));
    if !(h.encoding == Encoding::Raw && h.byte_skip == -1) {
        let mut line = Vec::new();
        for _ in 0..h.line_skip {
            line.clear();
            if r.read_until(b'\n', &mut line).map_err(Fault::Io)? == 0 {
                return Err(Fault::Truncated(
                    "NRRD line skip past the end of the file".into(),
                ));
            }
        }
    }
    let mut dec: Box<dyn Read> = match h.encoding {
        Encoding::Raw | Encoding::Ascii => Box::new(r),
        Encoding::Gzip => Box::new(flate2::bufread::MultiGzDecoder::new(r)),
        Encoding::Bzip2 => Box::new(bzip2::bufread::MultiBzDecoder::new(r)),
    };
    if h.byte_skip > 0 && h.encoding != Encoding::Ascii {
        let skip = h.byte_skip as u64;
        let got =
            std::io::copy(&mut (&mut dec).take(skip), &mut std::io::sink()).map_err(stream_err)?;
        if got < skip {
            return Err(Fault::Truncated(format!(
                "NRRD byte skip {skip} past the end of the data"
            )));
        }
    }
    if h.byte_skip == -1 && h.encoding != Encoding::Raw {
        // The data end the decompressed stream: keep its last `need` bytes.
        let mut all = Vec::new();
        let lim = need.saturating_mul(4).max(need + (1 << 20));
        dec.take(lim).read_to_end(&mut all).map_err(stream_err)?;
        if (all.len() as u64) < need {
            return Err(Fault::Truncated(format!(
                "NRRD stream holds {} bytes, the sizes need {need}",
                all.len()
            )));
        }
        let tail = all.split_off(all.len() - need as usize);
        return Ok(Box::new(std::io::Cursor::new(tail)));
    }
    Ok(dec)
}

fn stream_err(e: std::io::Error) -> Fault {
    match e.kind() {
        std::io::ErrorKind::UnexpectedEof => Fault::Truncated(format!("NRRD data: {e}")),
        std::io::ErrorKind::InvalidInput
        | std::io::ErrorKind::InvalidData
        | std::io::ErrorKind::Other => Fault::Invalid(format!("NRRD compressed data: {e}")),
        _ => Fault::Io(e),
    }
}

/// What to read the samples into.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Want {
    Vox,
    Mask,
    Labels,
}

impl NrrdReader {
    /// Parses the header (and checks raw data is all there).
    pub fn open(path: &Path) -> Result<Self, Fault> {
        Ok(Self {
            header: read_header(path)?,
        })
    }

    fn read_into(
        &self,
        c: usize,
        want: Want,
        limits: &Limits,
        progress: &Progress,
    ) -> Result<Out, Fault> {
        let h = &self.header;
        let dims = h.dims();
        let st = match want {
            Want::Vox => h.scalar.sample_type(),
            Want::Mask => SampleType::U8,
            Want::Labels => SampleType::F32,
        };
        let n = limits.check_voxels(dims, st)?;
        let nc = h.channels();
        if c >= nc {
            return Err(Fault::NoChannel(c, nc));
        }
        // Element stride and start for channel c.
        let (first, stride) = match h.channel_axis {
            None => (0usize, 1usize),
            Some(0) => (c, nc),
            Some(a) => {
                let inner: usize = h.sizes[..a].iter().product();
                if a == 3 {
                    (c * inner, 1)
                } else {
                    return Err(Fault::Unsupported(format!(
                        "NRRD channel axis {a} (axis 0 or 3 readable)"
                    )));
                }
            }
        };
        // Compressed and text data grow the output as values arrive, so a header claiming more
        // than the stream holds allocates only what the stream yields.
        let grow = h.encoding != Encoding::Raw;
        let mut sink = Sink::new(want, h.scalar, if grow { 0 } else { n })?;
        let es = h.scalar.bytes();
        let mut r = open_stream(h)?;
        if h.encoding == Encoding::Ascii {
            let mut text = String::new();
            let max_text = (h.values() as usize).saturating_mul(64).max(1 << 16);
            r.take(max_text as u64)
                .read_to_string(&mut text)
                .map_err(stream_err)?;
            let mut idx = 0usize;
            for (k, tok) in text
                .split(|ch: char| ch.is_whitespace() || ch == ',')
                .filter(|t| !t.is_empty())
                .enumerate()
            {
                if idx >= n {
                    break;
                }
                if k >= first && (k - first) % stride == 0 {
                    let v: f64 = tok.parse().map_err(|_| {
                        Fault::Invalid(format!("NRRD ascii data: {tok:?} is not a number"))
                    })?;
                    sink.ensure(idx + 1);
                    sink.put_value(idx, v);
                    idx += 1;
                }
            }
            if idx < n {
                return Err(Fault::Truncated(format!(
                    "NRRD ascii data holds {idx} of {n} values"
                )));
            }
            return Ok(sink.finish());
        }
        // Skip to the first element.
        let skip = (first * es) as u64;
        let got =
            std::io::copy(&mut (&mut r).take(skip), &mut std::io::sink()).map_err(stream_err)?;
        if got < skip {
            return Err(Fault::Truncated("NRRD data ends before the channel".into()));
        }
        let chunk_vals = (1usize << 20) / es.max(1);
        let mut buf = vec![0u8; chunk_vals * es * stride];
        let mut idx = 0usize;
        while idx < n {
            let vals = chunk_vals.min(n - idx);
            // The last element of a strided run needs only its own bytes.
            let bytes = ((vals - 1) * stride + 1) * es;
            r.read_exact(&mut buf[..bytes]).map_err(stream_err)?;
            sink.ensure(idx + vals);
            sink.put_bytes(idx, &buf[..bytes], stride, h.le);
            idx += vals;
            progress.inc((vals * es) as u64);
            if idx < n && stride > 1 {
                // Skip the rest of the stride after the last element read.
                let rest = ((stride - 1) * es) as u64;
                std::io::copy(&mut (&mut r).take(rest), &mut std::io::sink())
                    .map_err(stream_err)?;
            }
        }
        let last = match h.channel_axis {
            None => true,
            Some(0) => {
                // Skip the other channels' values after the last one read.
                let rest = ((nc - 1 - c) * es) as u64;
                std::io::copy(&mut (&mut r).take(rest), &mut std::io::sink())
                    .map_err(stream_err)?;
                true
            }
            Some(_) => c + 1 == nc,
        };
        if last && h.byte_skip == 0 && matches!(h.encoding, Encoding::Gzip | Encoding::Bzip2) {
            let mut one = [0u8; 1];
            if r.read(&mut one).map_err(stream_err)? > 0 {
                return Err(Fault::Invalid(
                    "the compressed data hold more bytes than the sizes say (if the data end the stream, say `byte skip: -1`)".into(),
                ));
            }
        }
        Ok(sink.finish())
    }

    /// Reads a `.msk`: 3-D uint8.
    pub fn read_mask(&self) -> Result<Vec<u8>, Fault> {
        if self.header.scalar != Scalar::U8 || self.header.sizes.len() > 3 {
            return Err(Fault::Invalid(format!(
                "a mask must be 3-D uint8 NRRD, this is {}-D {}",
                self.header.sizes.len(),
                self.header.scalar.name()
            )));
        }
        match self.read_into(0, Want::Mask, &Limits::default(), &Progress::none())? {
            Out::Vox(Voxels::U8(v)) => Ok(v),
            _ => Err(Fault::Invalid("mask data".into())),
        }
    }

    /// Reads a `.lbl`: 3-D uint32 or int32 ids.
    pub fn read_labels(&self) -> Result<Vec<u32>, Fault> {
        if !matches!(self.header.scalar, Scalar::U32 | Scalar::I32) || self.header.sizes.len() > 3 {
            return Err(Fault::Invalid(format!(
                "a label volume must be 3-D uint32/int32 NRRD, this is {}-D {}",
                self.header.sizes.len(),
                self.header.scalar.name()
            )));
        }
        match self.read_into(0, Want::Labels, &Limits::default(), &Progress::none())? {
            Out::U32(v) => Ok(v),
            _ => Err(Fault::Invalid("label data".into())),
        }
    }
}

impl ChannelReader for NrrdReader {
    fn read(
        &self,
        c: usize,
        _t: usize,
        limits: &Limits,
        progress: &Progress,
    ) -> Result<Voxels, Fault> {
        match self.read_into(c, Want::Vox, limits, progress)? {
            Out::Vox(v) => Ok(v),
            Out::U32(_) => Err(Fault::Invalid("unexpected label data".into())),
        }
    }
}

/// Converts stored values into the output type.
enum Sink {
    U8(Vec<u8>, Scalar),
    U16(Vec<u16>, Scalar),
    F32(Vec<f32>, Scalar),
    U32(Vec<u32>, Scalar),
}

impl Sink {
    fn new(want: Want, s: Scalar, n: usize) -> Result<Self, Fault> {
        Ok(match want {
            Want::Mask => Sink::U8(vec![0; n], s),
            Want::Labels => Sink::U32(vec![0; n], s),
            Want::Vox => match s.sample_type() {
                SampleType::U8 => Sink::U8(vec![0; n], s),
                SampleType::U16 => Sink::U16(vec![0; n], s),
                SampleType::F32 => Sink::F32(vec![0.0; n], s),
            },
        })
    }

    /// Makes room for `len` values (amortized growth).
    fn ensure(&mut self, len: usize) {
        match self {
            Sink::U8(o, _) if o.len() < len => o.resize(len, 0),
            Sink::U16(o, _) if o.len() < len => o.resize(len, 0),
            Sink::F32(o, _) if o.len() < len => o.resize(len, 0.0),
            Sink::U32(o, _) if o.len() < len => o.resize(len, 0),
            _ => {}
        }
    }

    fn put_value(&mut self, i: usize, v: f64) {
        match self {
            Sink::U8(o, s) => {
                o[i] = if *s == Scalar::I8 {
                    (v + 128.0) as u8
                } else {
                    v as u8
                }
            }
            Sink::U16(o, s) => {
                o[i] = if *s == Scalar::I16 {
                    (v + 32768.0) as u16
                } else {
                    v as u16
                }
            }
            Sink::F32(o, _) => o[i] = v as f32,
            Sink::U32(o, _) => o[i] = v as i64 as u32,
        }
    }

    /// Puts values from `bytes` (every `stride`-th element) at `start`.
    fn put_bytes(&mut self, start: usize, bytes: &[u8], stride: usize, le: bool) {
        let swap = le != cfg!(target_endian = "little");
        match self {
            Sink::U8(o, s) => {
                let flip = if *s == Scalar::I8 { 0x80 } else { 0 };
                for (k, b) in bytes.iter().step_by(stride).enumerate() {
                    o[start + k] = b ^ flip;
                }
            }
            Sink::U16(o, s) => {
                let flip = if *s == Scalar::I16 { 0x8000 } else { 0 };
                for (k, b) in bytes.chunks(2).step_by(stride).enumerate() {
                    let v = u16::from_ne_bytes([b[0], b[1]]);
                    o[start + k] = if swap { v.swap_bytes() } else { v } ^ flip;
                }
            }
            Sink::F32(o, s) => {
                let es = s.bytes();
                if *s == Scalar::F32 && !swap && stride == 1 {
                    for (k, b) in bytes.chunks_exact(4).enumerate() {
                        o[start + k] = f32::from_ne_bytes([b[0], b[1], b[2], b[3]]);
                    }
                } else {
                    for (k, b) in bytes.chunks(es).step_by(stride).enumerate() {
                        o[start + k] = s.value(b, le) as f32;
                    }
                }
            }
            Sink::U32(o, s) => {
                let es = s.bytes();
                for (k, b) in bytes.chunks(es).step_by(stride).enumerate() {
                    let mut a = [b[0], b[1], b[2], b[3]];
                    if swap {
                        a.reverse();
                    }
                    o[start + k] = u32::from_ne_bytes(a);
                }
            }
        }
    }

    fn finish(self) -> Out {
        match self {
            Sink::U8(v, _) => Out::Vox(Voxels::U8(v)),
            Sink::U16(v, _) => Out::Vox(Voxels::U16(v)),
            Sink::F32(v, _) => Out::Vox(Voxels::F32(v)),
            Sink::U32(v, _) => Out::U32(v),
        }
    }
}
