//! NRRD reading and writing (own parser): attached and detached (`.nhdr`) data; raw, gzip,
//! bzip2 and ASCII encodings; `byte skip` (−1 = the data end the file or the decompressed
//! stream; other negatives are refused), `line skip`; both endiannesses; `spacings` or
//! `space directions`; every scalar type.
//!
//! Axes: 1-D to 3-D arrays are x[, y[, z]]. A 4-D array has one non-spatial axis — the one
//! whose `space directions` entry is `none` or whose `kinds` entry is not `domain`/`space`,
//! else the last — holding channels.
//!
//! Sample types (FluoRender keeps u8/u16 and converts the rest; we keep values):
//!
//! | NRRD type | loaded as | mapping |
//! |---|---|---|
//! | uint8 | u8 | as is |
//! | int8 | u8 | `v + 128` (FluoRender: char → uchar) |
//! | uint16 | u16 | as is |
//! | int16 | u16 | `v + 32768` (FluoRender: signed short → ushort +32768) |
//! | int32, uint32, int64, uint64 | f32 | value as float (exact below 2²⁴) |
//! | float | f32 | as is |
//! | double | f32 | rounded to float |

use super::{ChannelReader, Fault, Limits, Progress};
use crate::volume::{SampleType, Voxels};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};

/// Most header bytes read before giving up.
const MAX_HEADER: usize = 1 << 20;

/// A stored scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scalar {
    /// int8.
    I8,
    /// uint8.
    U8,
    /// int16.
    I16,
    /// uint16.
    U16,
    /// int32.
    I32,
    /// uint32.
    U32,
    /// int64.
    I64,
    /// uint64.
    U64,
    /// float.
    F32,
    /// double.
    F64,
}

impl Scalar {
    /// Parses a NRRD `type:` value.
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s.trim() {
            "signed char" | "int8" | "int8_t" => Scalar::I8,
            "uchar" | "unsigned char" | "uint8" | "uint8_t" => Scalar::U8,
            "short" | "short int" | "signed short" | "signed short int" | "int16" | "int16_t" => {
                Scalar::I16
            }
            "ushort" | "unsigned short" | "unsigned short int" | "uint16" | "uint16_t" => {
                Scalar::U16
            }
            "int" | "signed int" | "int32" | "int32_t" => Scalar::I32,
            "uint" | "unsigned int" | "uint32" | "uint32_t" => Scalar::U32,
            "longlong"
            | "long long"
            | "long long int"
            | "signed long long"
            | "signed long long int"
            | "int64"
            | "int64_t" => Scalar::I64,
            "ulonglong"
            | "unsigned long long"
            | "unsigned long long int"
            | "uint64"
            | "uint64_t" => Scalar::U64,
            "float" => Scalar::F32,
            "double" => Scalar::F64,
            _ => return None,
        })
    }

    /// Bytes per value.
    pub fn bytes(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }

    /// The sample type it loads as (see the module table).
    pub fn sample_type(self) -> SampleType {
        match self {
            Scalar::I8 | Scalar::U8 => SampleType::U8,
            Scalar::I16 | Scalar::U16 => SampleType::U16,
            _ => SampleType::F32,
        }
    }

    /// The NRRD name written.
    pub fn name(self) -> &'static str {
        match self {
            Scalar::I8 => "int8",
            Scalar::U8 => "uint8",
            Scalar::I16 => "int16",
            Scalar::U16 => "uint16",
            Scalar::I32 => "int32",
            Scalar::U32 => "uint32",
            Scalar::I64 => "int64",
            Scalar::U64 => "uint64",
            Scalar::F32 => "float",
            Scalar::F64 => "double",
        }
    }

    /// One value from its bytes.
    fn value(self, b: &[u8], le: bool) -> f64 {
        let mut a = [0u8; 8];
        let n = self.bytes();
        a[..n].copy_from_slice(&b[..n]);
        if le != cfg!(target_endian = "little") {
            a[..n].reverse();
        }
        match self {
            Scalar::I8 => a[0] as i8 as f64,
            Scalar::U8 => a[0] as f64,
            Scalar::I16 => i16::from_ne_bytes([a[0], a[1]]) as f64,
            Scalar::U16 => u16::from_ne_bytes([a[0], a[1]]) as f64,
            Scalar::I32 => i32::from_ne_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Scalar::U32 => u32::from_ne_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Scalar::F32 => f32::from_ne_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Scalar::I64 => i64::from_ne_bytes(a) as f64,
            Scalar::U64 => u64::from_ne_bytes(a) as f64,
            Scalar::F64 => f64::from_ne_bytes(a),
        }
    }
}

/// Data encodings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// Raw bytes.
    Raw,
    /// Whitespace-separated numbers.
    Ascii,
    /// gzip stream.
    Gzip,
    /// bzip2 stream.
    Bzip2,
}

/// A parsed NRRD header and where its data is.
#[derive(Clone, Debug)]
pub struct NrrdHeader {
    /// Stored type.
    pub scalar: Scalar,
    /// Axis sizes as in the file.
    pub sizes: Vec<usize>,
    /// Encoding.
    pub encoding: Encoding,
    /// Little-endian data.
    pub le: bool,
    /// Spacing of x, y, z.
    pub spacing: [f64; 3],
    /// Unit of spacing.
    pub unit: String,
    /// Which file axis holds channels (4-D only).
    pub channel_axis: Option<usize>,
    /// The data file (the header file itself when attached).
    pub data_path: PathBuf,
    /// Byte offset where data (or the compressed stream) starts.
    pub data_offset: u64,
    /// Lines to skip before the data.
    pub line_skip: usize,
    /// Bytes to skip (after decompression); −1 = data end the stream.
    pub byte_skip: i64,
    /// `content:` (a name).
    pub content: Option<String>,
}

impl NrrdHeader {
    /// Spatial dims (x, y, z).
    pub fn dims(&self) -> [u32; 3] {
        let sp: Vec<usize> = (0..self.sizes.len())
            .filter(|&a| Some(a) != self.channel_axis)
            .collect();
        std::array::from_fn(|i| sp.get(i).map_or(1, |&a| self.sizes[a] as u32))
    }

    /// Channels.
    pub fn channels(&self) -> usize {
        self.channel_axis.map_or(1, |a| self.sizes[a])
    }

    /// Values in the array.
    pub fn values(&self) -> u64 {
        self.sizes
            .iter()
            .fold(1u64, |a, &s| a.saturating_mul(s as u64))
    }
}

fn fields(v: &str) -> Vec<String> {
    // Space-separated, with "quoted strings" and (vectors) kept whole.
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut depth = 0;
    let mut quote = false;
    for ch in v.chars() {
        match ch {
            '"' => quote = !quote,
            '(' if !quote => {
                depth += 1;
                cur.push(ch)
            }
            ')' if !quote => {
                depth -= 1;
                cur.push(ch)
            }
            c if c.is_whitespace() && !quote && depth == 0 => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
            c => cur.push(c),
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

fn parse_num<T: std::str::FromStr>(key: &str, v: &str) -> Result<T, Fault> {
    v.trim()
        .parse()
        .map_err(|_| Fault::Invalid(format!("NRRD field {key:?}: {v:?} is not a number")))
}

/// Parses a NRRD header from the start of `path`.
pub fn read_header(path: &Path) -> Result<NrrdHeader, Fault> {
    let f = std::fs::File::open(path).map_err(Fault::Io)?;
    let file_len = f.metadata().map_err(Fault::Io)?.len();
    let mut r = BufReader::new(f.take(MAX_HEADER as u64));
    let mut line = Vec::new();
    let mut consumed = 0u64;
    let mut read_line =
        |r: &mut BufReader<_>, line: &mut Vec<u8>| -> Result<Option<String>, Fault> {
            line.clear();
            let n = r.read_until(b'\n', line).map_err(Fault::Io)?;
            if n == 0 {
                return Ok(None);
            }
            consumed += n as u64;
            Ok(Some(
                String::from_utf8_lossy(line)
                    .trim_end_matches(['\n', '\r'])
                    .to_string(),
            ))
        };
    let magic = read_line(&mut r, &mut line)?.unwrap_or_default();
    if !magic.starts_with("NRRD000") {
        return Err(Fault::Invalid(
            "not a NRRD file (no NRRD000x magic line)".into(),
        ));
    }
    let mut kv = Vec::new();
    let mut ended = false;
    while let Some(l) = read_line(&mut r, &mut line)? {
        if l.is_empty() {
            ended = true;
            break;
        }
        if l.starts_with('#') || l.contains(":=") {
            continue;
        }
        let Some((k, v)) = l.split_once(": ") else {
            return Err(Fault::Invalid(format!(
                "NRRD header line {l:?} is not \"field: value\""
            )));
        };
        kv.push((k.trim().to_ascii_lowercase(), v.trim().to_string()));
    }
    let mut data_file = None;
    let mut list_files = Vec::new();
    for (k, v) in &kv {
        if k == "data file" || k == "datafile" {
            data_file = Some(v.clone());
        }
    }
    if let Some(df) = &data_file {
        if df.starts_with("LIST") {
            while let Some(l) = read_line(&mut r, &mut line)? {
                if !l.trim().is_empty() {
                    list_files.push(l.trim().to_string());
                }
            }
        }
    }
    if !ended && data_file.is_none() {
        return Err(Fault::Truncated(
            "NRRD header has no blank line before the data".into(),
        ));
    }
    let get = |name: &str| kv.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str());
    let scalar_s = get("type").ok_or_else(|| Fault::Invalid("NRRD header has no type".into()))?;
    let scalar = if scalar_s == "block" {
        return Err(Fault::Unsupported("NRRD type block".into()));
    } else {
        Scalar::parse(scalar_s)
            .ok_or_else(|| Fault::Unsupported(format!("NRRD type {scalar_s:?}")))?
    };
    let dim: usize = parse_num(
        "dimension",
        get("dimension").ok_or_else(|| Fault::Invalid("NRRD header has no dimension".into()))?,
    )?;
    if !(1..=4).contains(&dim) {
        return Err(Fault::Unsupported(format!(
            "NRRD dimension {dim} (readable: 1 to 4)"
        )));
    }
    let sizes: Vec<usize> =
        fields(get("sizes").ok_or_else(|| Fault::Invalid("NRRD header has no sizes".into()))?)
            .iter()
            .map(|s| parse_num::<usize>("sizes", s))
            .collect::<Result<_, _>>()?;
    if sizes.len() != dim || sizes.contains(&0) || sizes.iter().any(|&s| s > u32::MAX as usize) {
        return Err(Fault::Invalid(format!(
            "NRRD sizes {sizes:?} for dimension {dim}"
        )));
    }
    let enc_s =
        get("encoding").ok_or_else(|| Fault::Invalid("NRRD header has no encoding".into()))?;
    let encoding = match enc_s.to_ascii_lowercase().as_str() {
        "raw" => Encoding::Raw,
        "txt" | "text" | "ascii" => Encoding::Ascii,
        "gz" | "gzip" => Encoding::Gzip,
        "bz2" | "bzip2" => Encoding::Bzip2,
        e => {
            return Err(Fault::Unsupported(format!(
                "NRRD encoding {e:?} (readable: raw, ascii, gzip, bzip2)"
            )))
        }
    };
    let le = match get("endian") {
        Some("big") => false,
        Some("little") | None => true,
        Some(e) => return Err(Fault::Invalid(format!("NRRD endian {e:?}"))),
    };
    if get("endian").is_none() && scalar.bytes() > 1 && encoding != Encoding::Ascii {
        return Err(Fault::Invalid(
            "NRRD header has no endian for multi-byte data".into(),
        ));
    }
    let byte_skip: i64 = get("byte skip")
        .or(get("byteskip"))
        .map_or(Ok(0), |v| parse_num("byte skip", v))?;
    if byte_skip < -1 {
        return Err(Fault::Invalid(format!(
            "NRRD byte skip {byte_skip} (only −1 or ≥ 0 are valid)"
        )));
    }
    if byte_skip == -1 && encoding == Encoding::Ascii {
        return Err(Fault::Invalid(
            "NRRD byte skip −1 with ascii encoding".into(),
        ));
    }
    let line_skip: usize = get("line skip")
        .or(get("lineskip"))
        .map_or(Ok(0), |v| parse_num("line skip", v))?;
    // Which axes are spatial.
    let dirs: Vec<String> = get("space directions").map(fields).unwrap_or_default();
    let kinds: Vec<String> = get("kinds").map(fields).unwrap_or_default();
    let non_spatial = |a: usize| {
        dirs.get(a).is_some_and(|d| d == "none")
            || kinds.get(a).is_some_and(|k| {
                !matches!(
                    k.to_ascii_lowercase().as_str(),
                    "domain" | "space" | "time" | "???" | "none"
                )
            })
    };
    let channel_axis = if dim == 4 {
        Some((0..4).find(|&a| non_spatial(a)).unwrap_or(3))
    } else {
        None
    };
    let spatial: Vec<usize> = (0..dim).filter(|&a| Some(a) != channel_axis).collect();
    let mut spacing = [1.0; 3];
    let spacings: Vec<String> = get("spacings").map(fields).unwrap_or_default();
    let mut di = 0;
    for (a, d) in dirs.iter().enumerate() {
        if d == "none" {
            continue;
        }
        let v: Vec<f64> = d
            .trim_matches(['(', ')'])
            .split(',')
            .filter_map(|x| x.trim().parse::<f64>().ok())
            .collect();
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if let Some(i) = spatial.iter().position(|&s| s == a) {
            if i < 3 && norm.is_finite() && norm > 0.0 {
                spacing[i] = norm;
            }
        }
        di += 1;
    }
    if di == 0 {
        for (i, &a) in spatial.iter().enumerate().take(3) {
            if let Some(s) = spacings.get(a).and_then(|s| s.parse::<f64>().ok()) {
                if s.is_finite() && s > 0.0 {
                    spacing[i] = s;
                }
            }
        }
    }
    let unit = get("space units")
        .or(get("units"))
        .map(fields)
        .and_then(|u| u.into_iter().find(|s| !s.is_empty() && s != "???"))
        .unwrap_or_default();
    let (data_path, data_offset) = match data_file {
        None => (path.to_path_buf(), consumed),
        Some(df) => {
            let name = if df.starts_with("LIST") {
                if list_files.len() != 1 {
                    return Err(Fault::Unsupported(format!(
                        "NRRD data file LIST of {} files (one is readable)",
                        list_files.len()
                    )));
                }
                list_files[0].clone()
            } else if fields(&df).len() > 1 {
                return Err(Fault::Unsupported(format!("NRRD data file pattern {df:?}")));
            } else {
                df.clone()
            };
            let p = PathBuf::from(&name);
            let p = if p.is_absolute() {
                p
            } else {
                path.parent().unwrap_or(Path::new(".")).join(p)
            };
            (p, 0)
        }
    };
    let h = NrrdHeader {
        scalar,
        sizes,
        encoding,
        le,
        spacing,
        unit,
        channel_axis,
        data_path,
        data_offset,
        line_skip,
        byte_skip,
        content: get("content").map(str::to_string),
    };
    // Raw data must be in the file, and gzip data could expand to the sizes (Deflate expands
    // at most ~1032×): checked now so nothing is allocated for a lie.
    if h.encoding == Encoding::Gzip && h.byte_skip == 0 {
        let len = if h.data_path == path {
            file_len.saturating_sub(h.data_offset)
        } else {
            std::fs::metadata(&h.data_path)
                .map_err(|e| {
                    Fault::Invalid(format!("NRRD data file {}: {e}", h.data_path.display()))
                })?
                .len()
        };
        let need = h.values().saturating_mul(h.scalar.bytes() as u64);
        if len.saturating_mul(1100).saturating_add(4096) < need {
            return Err(Fault::Truncated(format!(
                "NRRD sizes need {need} bytes, {len} gzip bytes cannot hold them"
            )));
        }
    }
    if h.encoding == Encoding::Raw {
        let len = if h.data_path == path {
            file_len
        } else {
            std::fs::metadata(&h.data_path)
                .map_err(|e| {
                    Fault::Invalid(format!("NRRD data file {}: {e}", h.data_path.display()))
                })?
                .len()
        };
        let need = h.values().saturating_mul(h.scalar.bytes() as u64);
        let skip = if h.byte_skip > 0 {
            h.byte_skip as u64
        } else {
            0
        };
        if h.data_offset.saturating_add(skip).saturating_add(need) > len {
            return Err(Fault::Truncated(format!(
                "NRRD needs {need} data bytes from byte {}, the data file {} has {len}",
                h.data_offset + skip,
                h.data_path.display()
            )));
        }
    }
    Ok(h)
}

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

/// What to write.
#[derive(Clone, Debug)]
pub struct NrrdPlan {
    /// Stored type.
    pub scalar: Scalar,
    /// x, y, z.
    pub dims: [u32; 3],
    /// Channels (a 4th axis when > 1).
    pub channels: usize,
    /// Spacing.
    pub spacing: [f64; 3],
    /// Unit (empty: none written).
    pub unit: String,
    /// Raw or gzip.
    pub encoding: Encoding,
}

/// Writes a NRRD (little-endian; attached data, or for `.nhdr` a detached `<stem>.raw[.gz]`); `block(c, w)` writes channel `c`'s samples as
/// little-endian bytes. Channels go on a 4th axis (`kinds: … list`).
pub fn write(
    path: &Path,
    plan: &NrrdPlan,
    mut block: impl FnMut(usize, &mut dyn Write) -> Result<(), Fault>,
) -> Result<(), Fault> {
    let file = std::fs::File::create(path).map_err(Fault::Io)?;
    let mut out = std::io::BufWriter::with_capacity(1 << 20, file);
    let [x, y, z] = plan.dims;
    let four = plan.channels > 1;
    let mut head = String::from("NRRD0004\n# written by fluorender-rs\n");
    head += &format!("type: {}\n", plan.scalar.name());
    head += &format!("dimension: {}\n", if four { 4 } else { 3 });
    head += &format!(
        "sizes: {x} {y} {z}{}\n",
        if four {
            format!(" {}", plan.channels)
        } else {
            String::new()
        }
    );
    let [sx, sy, sz] = plan.spacing;
    head += &format!(
        "spacings: {sx} {sy} {sz}{}\n",
        if four { " nan" } else { "" }
    );
    head += &format!(
        "axis mins: 0 0 0{}\naxis maxs: {} {} {}{}\n",
        if four { " nan" } else { "" },
        sx * x as f64,
        sy * y as f64,
        sz * z as f64,
        if four { " nan" } else { "" }
    );
    head += &format!(
        "kinds: domain domain domain{}\n",
        if four { " list" } else { "" }
    );
    if !plan.unit.is_empty() && !plan.unit.contains('"') {
        let u = format!("\"{}\"", plan.unit);
        head += &format!("units: {u} {u} {u}{}\n", if four { " \"\"" } else { "" });
    }
    head += "endian: little\n";
    let gzip = plan.encoding == Encoding::Gzip;
    head += &format!("encoding: {}\n", if gzip { "gzip" } else { "raw" });
    // A `.nhdr` is a detached header: the data go to `<stem>.raw[.gz]` beside it.
    let detached = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("nhdr"));
    if detached {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let name = format!("{stem}.raw{}", if gzip { ".gz" } else { "" });
        head += &format!("data file: {name}\n");
        out.write_all(head.as_bytes()).map_err(Fault::Io)?;
        out.flush().map_err(Fault::Io)?;
        let data = std::fs::File::create(path.with_file_name(&name)).map_err(Fault::Io)?;
        out = std::io::BufWriter::with_capacity(1 << 20, data);
    } else {
        head += "\n";
        out.write_all(head.as_bytes()).map_err(Fault::Io)?;
    }
    if plan.encoding == Encoding::Gzip {
        let mut gz = flate2::write::GzEncoder::new(out, flate2::Compression::new(6));
        for c in 0..plan.channels.max(1) {
            block(c, &mut gz)?;
        }
        let mut out = gz.finish().map_err(Fault::Io)?;
        out.flush().map_err(Fault::Io)?;
    } else {
        for c in 0..plan.channels.max(1) {
            block(c, &mut out)?;
        }
        out.flush().map_err(Fault::Io)?;
    }
    Ok(())
}
