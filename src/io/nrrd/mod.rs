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

//!
//! | file | what |
//! |---|---|
//! | `mod.rs` | the scalar types, encodings and the parsed header ([`NrrdHeader`]) |
//! | `header.rs` | [`read_header`]: the text header, checked against the data file's length |
//! | `read.rs` | [`NrrdReader`]: the data stream (raw, gzip, bzip2, ASCII) into voxels, masks, labels |
//! | `write.rs` | [`write()`]: a header and little-endian data, attached or detached (`.nhdr`) |

mod header;
mod read;
mod write;

pub use header::read_header;
pub use read::{NrrdReader, Out};
pub use write::{write, NrrdPlan};

use crate::volume::SampleType;
use std::path::PathBuf;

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
    pub(super) fn value(self, b: &[u8], le: bool) -> f64 {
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
