//! Writers: every sample type through TIFF and NRRD and back, masks and labels through
//! `.msk`/`.lbl`/`.nrrd`/`.tif`, multi-channel hyperstacks, spacing and unit kept.

use crate::support::scratch;
use fluorender::io;
use fluorender::volume::{LabelVolume, Mask, Volume, Voxels};

fn volumes() -> Vec<Volume> {
    let dims = [7, 5, 3];
    let n = 7 * 5 * 3;
    let mut out = vec![
        Volume::new(
            "u8",
            dims,
            Voxels::U8((0..n).map(|i| (i * 7 % 256) as u8).collect()),
        )
        .unwrap(),
        Volume::new(
            "u16",
            dims,
            Voxels::U16((0..n).map(|i| (i * 977 % 65536) as u16).collect()),
        )
        .unwrap(),
        Volume::new(
            "f32",
            dims,
            Voxels::F32((0..n).map(|i| i as f32 * 0.25 - 3.0).collect()),
        )
        .unwrap(),
    ];
    for v in &mut out {
        v.spacing = [0.5, 0.25, 2.0];
        v.unit = "µm".into();
    }
    out
}

#[test]
fn volumes_round_trip_through_tiff_and_nrrd() {
    let d = scratch("io_roundtrip_volumes");
    for v in volumes() {
        for ext in ["tif", "nrrd", "nhdr"] {
            let p = d.join(format!("{}.{ext}", v.name));
            io::write_volume(&p, &v).unwrap();
            let back = io::read_volume(&p, None, None).unwrap();
            assert_eq!(back.voxels, v.voxels, "{}", p.display());
            assert_eq!(back.dims, v.dims);
            for a in 0..3 {
                assert!(
                    (back.spacing[a] - v.spacing[a]).abs() < 1e-6 * v.spacing[a],
                    "{} spacing {:?}",
                    p.display(),
                    back.spacing
                );
            }
            assert_eq!(back.unit, "µm", "{}", p.display());
            assert_eq!(back.max_value, v.max_value, "{}", p.display());
        }
    }
}

#[test]
fn channels_round_trip_as_hyperstack_and_4d_nrrd() {
    let d = scratch("io_roundtrip_channels");
    let vols: Vec<Volume> = (0..3)
        .map(|c| {
            Volume::new(
                format!("c{c}"),
                [4, 3, 2],
                Voxels::U16((0..24).map(|i| (i + 100 * c) as u16).collect()),
            )
            .unwrap()
        })
        .collect();
    let refs: Vec<&Volume> = vols.iter().collect();
    for (name, gzip) in [("h.tif", false), ("h.nrrd", false), ("hz.nrrd", true)] {
        let p = d.join(name);
        io::write_channels(
            &p,
            &refs,
            io::WriteOptions {
                gzip,
                ..Default::default()
            },
        )
        .unwrap();
        let ds = io::open(&p).unwrap();
        assert_eq!(ds.info.channels.len(), 3, "{name}");
        for (c, v) in vols.iter().enumerate() {
            let back = ds.read(c, 0).unwrap();
            assert_eq!(back.voxels, v.voxels, "{name} channel {c}");
            assert_eq!(back.name, format!("{name}_Ch{}", c + 1));
        }
    }
}

#[test]
fn masks_and_labels_round_trip() {
    let d = scratch("io_roundtrip_masks");
    let dims = [6, 4, 3];
    let mask = Mask {
        dims,
        data: (0..72)
            .map(|i| if i % 3 == 0 { 255 } else { (i % 7) as u8 })
            .collect(),
    };
    for name in ["a.msk", "a.nrrd", "a.tif"] {
        let p = d.join(name);
        io::write_mask(&p, &mask, [1.0, 1.0, 3.0]).unwrap();
        assert_eq!(io::read_mask(&p).unwrap(), mask, "{name}");
    }
    let labels = LabelVolume {
        dims,
        spacing: [1.0, 2.0, 3.0],
        labels: (0..72u32).map(|i| i.wrapping_mul(2_654_435_761)).collect(),
    };
    for name in ["a.lbl", "b.nrrd", "a32.tif"] {
        let p = d.join(name);
        io::write_labels(&p, &labels).unwrap();
        let back = io::read_labels(&p).unwrap();
        assert_eq!(back.labels, labels.labels, "{name}");
        assert_eq!(back.dims, dims);
        assert_eq!(back.spacing, labels.spacing, "{name}");
    }
    // A mask must be uint8: a label file is refused.
    let e = io::read_mask(&d.join("a.lbl")).unwrap_err().to_string();
    assert!(e.contains("a.lbl") && e.contains("uint8"), "{e}");
}

#[test]
fn compressed_tiff_round_trips() {
    use fluorender::io::tiff::write::Compression;
    let d = scratch("io_roundtrip_compressed");
    // Tall enough for several strips per page.
    let dims = [300, 500, 2];
    let n = 300 * 500 * 2;
    let vols = [
        Volume::new(
            "c8",
            dims,
            Voxels::U8((0..n).map(|i| ((i / 7) % 251) as u8).collect()),
        )
        .unwrap(),
        Volume::new(
            "c16",
            dims,
            Voxels::U16((0..n).map(|i| ((i * 3) % 4096) as u16).collect()),
        )
        .unwrap(),
        Volume::new(
            "cf",
            dims,
            Voxels::F32((0..n).map(|i| (i % 1000) as f32 / 7.0).collect()),
        )
        .unwrap(),
    ];
    for v in &vols {
        for (tag, c) in [("lzw", Compression::Lzw), ("zip", Compression::Deflate)] {
            let p = d.join(format!("{}_{tag}.tif", v.name));
            io::write_channels(
                &p,
                &[v],
                io::WriteOptions {
                    tiff_compression: c,
                    ..Default::default()
                },
            )
            .unwrap();
            let size = std::fs::metadata(&p).unwrap().len();
            assert!(
                size < (n * v.voxels.sample_type().bytes()) as u64,
                "{} not compressed",
                p.display()
            );
            let back = io::read_volume(&p, None, None).unwrap();
            assert_eq!(back.voxels, v.voxels, "{}", p.display());
        }
    }
}

#[test]
fn bigtiff_written_round_trips() {
    use fluorender::io::tiff::write::Compression;
    let d = scratch("io_roundtrip_bigtiff");
    let vols = volumes();
    let refs: Vec<&Volume> = vols[1..2].iter().collect();
    for (name, c) in [
        ("big.tif", Compression::None),
        ("big_lzw.tif", Compression::Lzw),
    ] {
        let p = d.join(name);
        io::write_channels(
            &p,
            &[refs[0], refs[0]],
            io::WriteOptions {
                tiff_compression: c,
                bigtiff: Some(true),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(
            &std::fs::read(&p).unwrap()[..4],
            b"II\x2b\x00",
            "{name} is BigTIFF"
        );
        let ds = io::open(&p).unwrap();
        assert_eq!(ds.info.channels.len(), 2);
        assert_eq!(ds.read(1, 0).unwrap().voxels, refs[0].voxels, "{name}");
    }
}

#[test]
#[ignore = "profiling helper: FLUORENDER_PROFILE_FILE=... cargo test --release -- --ignored profile_load"]
fn profile_load() {
    let Ok(p) = std::env::var("FLUORENDER_PROFILE_FILE") else {
        return;
    };
    for _ in 0..20 {
        let t = std::time::Instant::now();
        let v = io::read_volume(std::path::Path::new(&p), None, None).unwrap();
        eprintln!("{} ms {}", t.elapsed().as_secs_f64() * 1e3, v.voxel_count());
    }
}
