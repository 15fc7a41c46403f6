//! What a TIFF's descriptions say about its planes: ImageJ hyperstacks, OME-XML and
//! tifffile's shaped JSON, turned into channels × slices × frames and a plane → page map.

use crate::io::Fault;
use std::collections::HashMap;

/// Key=value lines of an ImageJ description (`ImageJ=…\nimages=…\nchannels=…`).
pub fn imagej(desc: &str) -> Option<HashMap<String, String>> {
    if !desc.starts_with("ImageJ=")
        && !desc.contains("\nhyperstack=true")
        && !desc.contains("\nframes=")
    {
        return None;
    }
    let mut m = HashMap::new();
    for line in desc.lines() {
        if let Some((k, v)) = line.split_once('=') {
            m.insert(k.trim().to_string(), v.trim().to_string());
        }
    }
    Some(m)
}

/// Decodes ImageJ's `\uXXXX` escapes (ImageJ writes `unit=\u00B5m`).
pub fn unescape(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find("\\u") {
        out.push_str(&rest[..i]);
        let hex = rest.get(i + 2..i + 6);
        match hex
            .and_then(|h| u32::from_str_radix(h, 16).ok())
            .and_then(char::from_u32)
        {
            Some(c) => {
                out.push(c);
                rest = &rest[i + 6..];
            }
            None => {
                out.push_str("\\u");
                rest = &rest[i + 2..];
            }
        }
    }
    out.push_str(rest);
    out
}

/// The parts of an OME-XML document a volume reader needs (the first image only).
#[derive(Clone, Debug, Default)]
pub struct Ome {
    /// DimensionOrder, e.g. `XYZCT`.
    pub order: String,
    /// SizeX, SizeY, SizeZ, SizeC, SizeT.
    pub size: [usize; 5],
    /// PhysicalSizeX/Y/Z.
    pub physical: [Option<f64>; 3],
    /// PhysicalSizeXUnit (OME's default is µm).
    pub unit: String,
    /// Channel names.
    pub channel_names: Vec<Option<String>>,
    /// (IFD, FirstZ, FirstC, FirstT, PlaneCount) of each TiffData.
    pub tiff_data: Vec<[Option<usize>; 5]>,
    /// The `UUID/@FileName` of each TiffData (multi-file sets name other files).
    pub tiff_files: Vec<Option<String>>,
}

/// Parses OME-XML (returns None when `desc` is not OME).
pub fn ome(desc: &str) -> Result<Option<Ome>, Fault> {
    let t = desc.trim_start();
    if !(t.starts_with("<?xml") || t.starts_with("<OME")) || !desc.contains("<OME") {
        return Ok(None);
    }
    let doc = roxmltree::Document::parse(desc)
        .map_err(|e| Fault::Invalid(format!("OME-XML description: {e}")))?;
    let Some(pixels) = doc
        .descendants()
        .find(|n| n.tag_name().name() == "Image")
        .and_then(|img| img.children().find(|n| n.tag_name().name() == "Pixels"))
    else {
        return Err(Fault::Invalid("OME-XML has no Image/Pixels".into()));
    };
    let num = |k: &str| {
        pixels
            .attribute(k)
            .and_then(|v| v.trim().parse::<f64>().ok())
    };
    let size = |k: &str| -> Result<usize, Fault> {
        num(k)
            .filter(|v| *v >= 1.0 && *v < 1e9)
            .map(|v| v as usize)
            .ok_or_else(|| Fault::Invalid(format!("OME-XML Pixels has no valid {k}")))
    };
    let mut o = Ome {
        order: pixels
            .attribute("DimensionOrder")
            .unwrap_or("XYZCT")
            .to_string(),
        size: [
            size("SizeX")?,
            size("SizeY")?,
            size("SizeZ")?,
            size("SizeC")?,
            size("SizeT")?,
        ],
        physical: [
            num("PhysicalSizeX"),
            num("PhysicalSizeY"),
            num("PhysicalSizeZ"),
        ],
        unit: pixels
            .attribute("PhysicalSizeXUnit")
            .unwrap_or("µm")
            .to_string(),
        ..Default::default()
    };
    if o.order.len() != 5
        || !o.order.starts_with("XY")
        || !["Z", "C", "T"].iter().all(|c| o.order.contains(c))
    {
        return Err(Fault::Invalid(format!("OME DimensionOrder {:?}", o.order)));
    }
    for n in pixels.children() {
        match n.tag_name().name() {
            "Channel" => o
                .channel_names
                .push(n.attribute("Name").map(str::to_string)),
            "TiffData" => {
                let a = |k: &str| n.attribute(k).and_then(|v| v.trim().parse::<usize>().ok());
                o.tiff_data.push([
                    a("IFD"),
                    a("FirstZ"),
                    a("FirstC"),
                    a("FirstT"),
                    a("PlaneCount"),
                ]);
                let file = n
                    .children()
                    .find(|u| u.tag_name().name() == "UUID")
                    .and_then(|u| u.attribute("FileName"))
                    .map(str::to_string);
                o.tiff_files.push(file);
            }
            _ => {}
        }
    }
    Ok(Some(o))
}

impl Ome {
    /// Linear plane index of (z, c, t) in DimensionOrder (first of the three varies fastest).
    pub fn plane_index(&self, z: usize, c: usize, t: usize, sizes: [usize; 3]) -> usize {
        let mut idx = 0;
        let mut stride = 1;
        for ch in self.order[2..].chars() {
            let (v, n) = match ch {
                'Z' => (z, sizes[0]),
                'C' => (c, sizes[1]),
                _ => (t, sizes[2]),
            };
            idx += v * stride;
            stride *= n;
        }
        idx
    }

    /// (z, c, t) of a linear plane index.
    pub fn plane_zct(&self, mut p: usize, sizes: [usize; 3]) -> [usize; 3] {
        let mut zct = [0; 3];
        for ch in self.order[2..].chars() {
            let (slot, n) = match ch {
                'Z' => (0, sizes[0]),
                'C' => (1, sizes[1]),
                _ => (2, sizes[2]),
            };
            zct[slot] = p % n;
            p /= n;
        }
        zct
    }

    /// Page of every plane, indexed `(t · C + c) · Z + z`, for `sizes` = (Z, C planes, T).
    /// TiffData naming another file of a multi-file set are skipped (a set that names a single
    /// file is taken to be this file, even renamed).
    pub fn page_table(
        &self,
        sizes: [usize; 3],
        pages: usize,
        this_file: &str,
    ) -> Vec<Option<usize>> {
        let total = sizes.iter().product::<usize>();
        let mut table = vec![None; total];
        let put = |table: &mut Vec<Option<usize>>, plane: usize, page: usize| {
            if plane < total && page < pages {
                let [z, c, t] = self.plane_zct(plane, sizes);
                table[(t * sizes[1] + c) * sizes[0] + z] = Some(page);
            }
        };
        if self.tiff_data.is_empty() {
            for p in 0..total.min(pages) {
                put(&mut table, p, p);
            }
            return table;
        }
        let mut names: Vec<&str> = self
            .tiff_files
            .iter()
            .flatten()
            .map(String::as_str)
            .collect();
        names.sort_unstable();
        names.dedup();
        let multi_file = names.len() > 1;
        for (k, td) in self.tiff_data.iter().enumerate() {
            if multi_file {
                if let Some(Some(f)) = self.tiff_files.get(k) {
                    if f != this_file {
                        continue;
                    }
                }
            }
            let [ifd, fz, fc, ft, count] = *td;
            let start = self.plane_index(fz.unwrap_or(0), fc.unwrap_or(0), ft.unwrap_or(0), sizes);
            let all = ifd.is_none() && fz.is_none() && fc.is_none() && ft.is_none();
            let count = count.unwrap_or(if all { total } else { 1 });
            let ifd = ifd.unwrap_or(0);
            for k in 0..count.min(total) {
                put(&mut table, start + k, ifd + k);
            }
        }
        table
    }
}

/// tifffile's shaped description: `{"shape": [..], "axes": ".."}`.
pub fn shaped(desc: &str) -> Option<(Vec<usize>, Option<String>)> {
    let t = desc.trim();
    if !t.starts_with('{') || !t.contains("\"shape\"") {
        return None;
    }
    let v: serde_json::Value = serde_json::from_str(t).ok()?;
    let shape = v
        .get("shape")?
        .as_array()?
        .iter()
        .map(|x| x.as_u64().map(|u| u as usize))
        .collect::<Option<Vec<_>>>()?;
    let axes = v.get("axes").and_then(|a| a.as_str()).map(str::to_string);
    Some((shape, axes))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn imagej_keys_and_unit() {
        let m = imagej("ImageJ=1.53t\nimages=90\nchannels=2\nslices=45\nunit=\\u00B5m\n").unwrap();
        assert_eq!(m["channels"], "2");
        assert_eq!(unescape(&m["unit"]), "µm");
        assert!(imagej("hello").is_none());
    }

    #[test]
    fn ome_order_and_table() {
        let xml = r#"<?xml version="1.0"?><OME xmlns="http://www.openmicroscopy.org/Schemas/OME/2016-06">
        <Image ID="Image:0"><Pixels DimensionOrder="XYCZT" SizeX="4" SizeY="3" SizeZ="2" SizeC="3" SizeT="1"
         PhysicalSizeX="0.5" Type="uint8"><Channel Name="dapi"/><Channel/><Channel Name="gfp"/>
         <TiffData IFD="0" PlaneCount="6"/></Pixels></Image></OME>"#;
        let o = ome(xml).unwrap().unwrap();
        assert_eq!(o.size, [4, 3, 2, 3, 1]);
        assert_eq!(o.channel_names[0].as_deref(), Some("dapi"));
        let t = o.page_table([2, 3, 1], 6, "x.ome.tif");
        // C fastest: page 1 is (z 0, c 1), page 3 is (z 1, c 0).
        assert_eq!(t[2], Some(1)); // c1 z0
        assert_eq!(t[1], Some(3)); // c0 z1
        assert!(ome("<x/>").unwrap().is_none());
    }

    #[test]
    fn multi_file_ome_keeps_only_this_file() {
        let xml = r#"<OME><Image><Pixels DimensionOrder="XYZCT" SizeX="2" SizeY="2" SizeZ="1" SizeC="2" SizeT="1">
         <TiffData FirstC="0" IFD="0" PlaneCount="1"><UUID FileName="a.ome.tif">u1</UUID></TiffData>
         <TiffData FirstC="1" IFD="0" PlaneCount="1"><UUID FileName="b.ome.tif">u2</UUID></TiffData>
         </Pixels></Image></OME>"#;
        let o = ome(&format!("<?xml version=\"1.0\"?>{xml}"))
            .unwrap()
            .unwrap();
        assert_eq!(o.page_table([1, 2, 1], 1, "a.ome.tif"), vec![Some(0), None]);
        assert_eq!(o.page_table([1, 2, 1], 1, "b.ome.tif"), vec![None, Some(0)]);
    }

    #[test]
    fn shaped_json() {
        let (s, a) = shaped("{\"shape\": [64, 64, 64]}").unwrap();
        assert_eq!(s, vec![64, 64, 64]);
        assert!(a.is_none());
    }
}
