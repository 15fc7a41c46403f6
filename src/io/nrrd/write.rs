//! Writing NRRD: the header, then each channel's little-endian samples, raw or gzip, attached
//! or into a detached `<stem>.raw[.gz]`.

use super::{Encoding, Scalar};
use crate::io::Fault;
use std::io::Write;
use std::path::Path;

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
