//! NRRD variants made with pynrrd (`tests/nrrd/make.py`): every scalar type, both byte orders,
//! raw/gzip/bzip2/ascii, detached header, space directions, 4-D with the channel axis first
//! and last; the real pynrrd test files' byte skip rules; side files and time sequences.

use crate::io_real::{check_rows, data_dir, Row};
use crate::support::scratch;
use fluorender::io;
use fluorender::volume::{LabelVolume, Mask, SampleType, Volume, Voxels};
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/nrrd"))
}

const EXPECTED: &[Row] = &[
    (
        "chan_first.nrrd",
        [7, 6, 5],
        3,
        1,
        SampleType::U16,
        &[&[2701217968], &[4073822528], &[2380764106]],
    ),
    (
        "chan_last.nrrd",
        [7, 6, 5],
        2,
        1,
        SampleType::U8,
        &[&[1933753051], &[1925575219]],
    ),
    (
        "dirs.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::U8,
        &[&[1933753051]],
    ),
    (
        "float32_be_raw.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::F32,
        &[&[3079475195]],
    ),
    (
        "float32_raw.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::F32,
        &[&[3079475195]],
    ),
    (
        "float64_raw.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::F32,
        &[&[3079475195]],
    ),
    (
        "int16_bzip2.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::U16,
        &[&[3668841233]],
    ),
    (
        "int16_raw.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::U16,
        &[&[3668841233]],
    ),
    (
        "int32_raw.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::F32,
        &[&[1596109261]],
    ),
    (
        "int64_raw.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::F32,
        &[&[4293582132]],
    ),
    (
        "int8_raw.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::U8,
        &[&[1933753051]],
    ),
    (
        "uint16_be_gzip.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::U16,
        &[&[3668841233]],
    ),
    (
        "uint16_detached.nhdr",
        [7, 6, 5],
        1,
        1,
        SampleType::U16,
        &[&[3668841233]],
    ),
    (
        "uint16_raw.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::U16,
        &[&[3668841233]],
    ),
    (
        "uint32_raw.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::F32,
        &[&[135060235]],
    ),
    (
        "uint64_raw.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::F32,
        &[&[135060235]],
    ),
    (
        "uint8_ascii.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::U8,
        &[&[1933753051]],
    ),
    (
        "uint8_raw.nrrd",
        [7, 6, 5],
        1,
        1,
        SampleType::U8,
        &[&[1933753051]],
    ),
];

#[test]
fn nrrd_variants_decode_as_pynrrd_does() {
    let failures = check_rows(&dir(), EXPECTED);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn nrrd_spacing_from_spacings_and_directions() {
    let a = io::open(&dir().join("uint8_raw.nrrd")).unwrap();
    assert_eq!(a.info.channels[0].spacing, [0.5, 0.25, 2.0]);
    let b = io::open(&dir().join("dirs.nrrd")).unwrap();
    assert_eq!(b.info.channels[0].spacing, [0.3, 0.4, 1.2]);
    assert_eq!(b.info.channels[0].unit, "mm");
}

#[test]
fn pynrrd_byte_skip_rules() {
    let Some(d) = data_dir() else { return };
    let p = d.join("formats/pynrrd-testdata");
    // −5 is refused, naming the file and the field.
    let e = io::open(&p.join("BallBinary30x30x30_byteskip_minus_five.nhdr"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("byteskip_minus_five.nhdr") && e.contains("byte skip"),
        "{e}"
    );
    // A gzip stream with more data than the sizes and no byte skip is refused (as pynrrd does).
    let e = io::read_volume(&p.join("BallBinary30x30x30_nifti.nhdr"), None, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("nifti.nhdr") && e.contains("byte skip"), "{e}");
}

#[test]
fn side_files_follow_fluorender_naming_and_load_with_their_data() {
    let d = scratch("io_side_files");
    let data = d.join("zf_ch01.tif");
    assert_eq!(
        io::side_file(&data, 0, 0, 1, 1, "msk"),
        d.join("zf_ch01.msk")
    );
    assert_eq!(
        io::side_file(&data, 3, 1, 5, 2, "lbl"),
        d.join("zf_ch01_T3_C1.lbl")
    );
    assert_eq!(
        io::side_file(&data, 0, 2, 1, 3, "msk"),
        d.join("zf_ch01_C2.msk")
    );
    assert_eq!(
        io::side_file(&data, 4, 0, 5, 1, "msk"),
        d.join("zf_ch01_T4.msk")
    );
    // Two channels: masks per channel beside the data.
    let dims = [5, 4, 3];
    let vols: Vec<Volume> = (0..2)
        .map(|c| Volume::new("v", dims, Voxels::U8(vec![c as u8 * 10; 60])).unwrap())
        .collect();
    io::write_channels(&data, &[&vols[0], &vols[1]], Default::default()).unwrap();
    let ds = io::open(&data).unwrap();
    assert!(ds.load_mask(1, 0).unwrap().is_none());
    let m = Mask {
        dims,
        data: (0..60).map(|i| (i % 2 * 255) as u8).collect(),
    };
    io::write_mask(&ds.mask_path(1, 0), &m, [1.0; 3]).unwrap();
    assert_eq!(ds.mask_path(1, 0), d.join("zf_ch01_C1.msk"));
    assert_eq!(ds.load_mask(1, 0).unwrap(), Some(m));
    let l = LabelVolume {
        dims,
        spacing: [1.0; 3],
        labels: (0..60).collect(),
    };
    io::write_labels(&ds.label_path(0, 0), &l).unwrap();
    assert_eq!(ds.load_labels(0, 0).unwrap().unwrap().labels, l.labels);
    // A side file of the wrong size is refused.
    let bad = Mask::empty([2, 2, 2]);
    io::write_mask(&ds.mask_path(0, 0), &bad, [1.0; 3]).unwrap();
    assert!(ds.load_mask(0, 0).is_err());
}

#[test]
fn time_sequences_are_one_dataset() {
    let d = scratch("io_sequence");
    for t in [2, 10, 1] {
        let v = Volume::new("s", [3, 2, 2], Voxels::U16(vec![t as u16; 12])).unwrap();
        io::write_volume(&d.join(format!("emb_T{t:04}.tif")), &v).unwrap();
    }
    io::write_volume(
        &d.join("other_T0001.tif"),
        &Volume::new("o", [1, 1, 1], Voxels::U8(vec![0])).unwrap(),
    )
    .unwrap();
    let ds = io::open(&d.join("emb_T0002.tif")).unwrap();
    assert_eq!(ds.info.time_points, 3);
    assert!(ds.info.format.ends_with("-sequence"));
    let values: Vec<u16> = (0..3)
        .map(|t| match &ds.read(0, t).unwrap().voxels {
            Voxels::U16(v) => v[0],
            _ => unreachable!(),
        })
        .collect();
    assert_eq!(values, [1, 2, 10]);
    // Side files of sequence frames use the frame's own name.
    assert_eq!(ds.mask_path(0, 2), d.join("emb_T0010.msk"));
}
