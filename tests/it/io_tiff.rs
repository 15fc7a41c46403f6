//! TIFF variants made with tifffile (`tests/tiff/make.py`): every sample type, compression,
//! predictor, byte order, strips, tiles, BigTIFF, RGB chunky and planar, ImageJ hyperstacks
//! with time, OME-TIFF in two dimension orders, and tifffile shaped files. Expected CRC-32s of
//! the little-endian samples per channel and time point come from tifffile (after the
//! documented type mapping: int8 +128, int16 +32768, 32-bit integers and double → f32).

use crate::io_real::{check_rows, Row};
use fluorender::io;
use fluorender::volume::SampleType;
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/tiff"))
}

const EXPECTED: &[Row] = &[
    // One IFD, five planes back to back (ImageJ's > 4 GB layout).
    (
        "imagej_contiguous.tif",
        [21, 19, 5],
        1,
        1,
        SampleType::U8,
        &[&[3111612818]],
    ),
    (
        "f32_lzw_be.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::F32,
        &[&[1501629709]],
    ),
    (
        "f32_none.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::F32,
        &[&[1501629709]],
    ),
    (
        "f32_zip_floatpred.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::F32,
        &[&[1501629709]],
    ),
    (
        "f64_none.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::F32,
        &[&[1501629709]],
    ),
    (
        "i16_none.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::U16,
        &[&[670350282]],
    ),
    (
        "i32_none.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::F32,
        &[&[3307831776]],
    ),
    (
        "i8_none.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::U8,
        &[&[1186140515]],
    ),
    (
        "imagej_tzc.tif",
        [21, 19, 3],
        2,
        2,
        SampleType::U16,
        &[&[1527789872, 1004119846], &[1522478821, 747318581]],
    ),
    (
        "ome_tczyx.ome.tif",
        [21, 19, 4],
        3,
        2,
        SampleType::U8,
        &[
            &[1186140515, 2824413034],
            &[159997780, 2171711035],
            &[1496587998, 2590602359],
        ],
    ),
    (
        "ome_xyczt.ome.tif",
        [21, 19, 3],
        2,
        2,
        SampleType::U16,
        &[&[1527789872, 1004119846], &[1522478821, 747318581]],
    ),
    (
        "rgb_chunky.tif",
        [21, 19, 1],
        3,
        1,
        SampleType::U8,
        &[&[523937168], &[3139444228], &[2697715757]],
    ),
    (
        "rgb_planar_u16.tif",
        [21, 19, 1],
        3,
        1,
        SampleType::U16,
        &[&[2119164168], &[99235597], &[908629377]],
    ),
    (
        "shaped_czyx.tif",
        [21, 19, 4],
        2,
        1,
        SampleType::U8,
        &[&[1186140515], &[159997780]],
    ),
    (
        "u16_bigtiff.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::U16,
        &[&[670350282]],
    ),
    (
        "u16_lzw_pred.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::U16,
        &[&[670350282]],
    ),
    (
        "u16_none.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::U16,
        &[&[670350282]],
    ),
    (
        "u16_strips.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::U16,
        &[&[670350282]],
    ),
    (
        "u16_tiles_zip.tif",
        [37, 40, 4],
        1,
        1,
        SampleType::U16,
        &[&[186308824]],
    ),
    (
        "u16_zip_pred_be.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::U16,
        &[&[670350282]],
    ),
    (
        "u32_none.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::F32,
        &[&[240833319]],
    ),
    (
        "u8_bigtiff_lzw_be.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::U8,
        &[&[1186140515]],
    ),
    (
        "u8_lzw.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::U8,
        &[&[1186140515]],
    ),
    (
        "u8_none.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::U8,
        &[&[1186140515]],
    ),
    (
        "u8_packbits.tif",
        [21, 19, 4],
        1,
        1,
        SampleType::U8,
        &[&[1186140515]],
    ),
    (
        "u8_tiles.tif",
        [37, 40, 4],
        1,
        1,
        SampleType::U8,
        &[&[395526850]],
    ),
];

#[test]
fn tiff_variants_decode_as_tifffile_does() {
    let failures = check_rows(&dir(), EXPECTED);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn imagej_and_ome_calibration_and_names() {
    let ij = io::open(&dir().join("imagej_tzc.tif")).unwrap();
    assert_eq!(ij.info.format, "imagej-tiff");
    let c = &ij.info.channels[1];
    assert_eq!(c.spacing, [0.25, 0.25, 1.5]);
    assert_eq!(c.unit, "um");
    assert_eq!(c.name, "imagej_tzc.tif_Ch2");
    // 16-bit max_value from ImageJ max= (FluoRender), not the scanned maximum.
    assert_eq!(c.max_value, Some(3000.0));
    let v = ij.read(1, 1).unwrap();
    assert_eq!(v.max_value, 3000.0);
    assert!((v.scalar_scale() - 65535.0 / 3000.0).abs() < 1e-12);

    let big = io::open(&dir().join("imagej_contiguous.tif")).unwrap();
    assert_eq!(big.info.channels[0].dims, [21, 19, 5]);
    assert_eq!(big.info.channels[0].spacing[2], 0.7);
    assert_eq!(big.info.channels[0].unit, "micron");

    let ome = io::open(&dir().join("ome_tczyx.ome.tif")).unwrap();
    assert_eq!(ome.info.format, "ome-tiff");
    let labels: Vec<_> = ome
        .info
        .channels
        .iter()
        .map(|c| c.label.clone().unwrap_or_default())
        .collect();
    assert_eq!(labels, ["dapi", "gfp", "rfp"]);
    assert_eq!(ome.info.channels[0].spacing, [0.4, 0.4, 2.0]);
    assert_eq!(ome.info.channels[0].unit, "µm");
    let o2 = io::open(&dir().join("ome_xyczt.ome.tif")).unwrap();
    assert_eq!(o2.info.channels[0].spacing, [0.1, 0.2, 0.3]);
    assert_eq!(o2.info.channels[0].unit, "nm");
    // float data: max_value is the scanned maximum.
    let f = io::read_volume(&dir().join("f32_none.tif"), None, None).unwrap();
    let m = match &f.voxels {
        fluorender::volume::Voxels::F32(v) => v.iter().copied().fold(0.0f32, f32::max),
        _ => unreachable!(),
    };
    assert_eq!(f.max_value, m as f64);
}

#[test]
fn real_calibration_is_read() {
    let Some(d) = crate::io_real::data_dir() else {
        return;
    };
    let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|i| (a[i] - b[i]).abs() < 1e-5 * b[i]);
    for (rel, spacing, unit) in [
        (
            "real/neubias/xyzc_16bit__dna_conf_wf.tif",
            [0.51188, 0.51188, 0.4994126016284111],
            "micron",
        ),
        (
            "real/bian/Bead_Image1_crop.tif",
            [0.022492, 0.022492, 0.125],
            "µm",
        ),
        ("formats/fluorender-Data/branches.tif", [1.0, 1.0, 3.0], ""),
        ("real/neubias/xyzc_8bit_spheres.tif", [1.0, 1.0, 2.0], "µm"),
        (
            "formats/pynrrd-testdata/test2d_ascii.nrrd",
            [1.0458, 2.0, 1.0],
            "",
        ),
        (
            "formats/pynrrd-testdata/test_simple4d_raw.nrrd",
            [1.5, 1.5, 1.0],
            "",
        ),
    ] {
        let ds = io::open(&d.join(rel)).unwrap();
        let c = &ds.info.channels[0];
        // MANIFEST gives px to 5 significant digits.
        let tol_ok = (0..3).all(|i| (c.spacing[i] - spacing[i]).abs() < 2e-5 * spacing[i].max(1.0))
            || close(c.spacing, spacing);
        assert!(tol_ok, "{rel}: spacing {:?}, want {spacing:?}", c.spacing);
        assert_eq!(c.unit, unit, "{rel}");
    }
}
