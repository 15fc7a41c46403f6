//! The NRRD text header: fields, axes, the data file and where its data start, checked
//! against the file's length before anything is allocated.

use super::{Encoding, NrrdHeader, Scalar};
use crate::io::Fault;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

/// Most header bytes read before giving up.
const MAX_HEADER: usize = 1 << 20;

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
