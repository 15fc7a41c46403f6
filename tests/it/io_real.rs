//! Readers against the real third-party files in `../shared/data/`: shape, type, channel and
//! time layout and every voxel (CRC-32 of the little-endian samples) as tifffile / pynrrd read
//! them (values computed once with tifffile 2025 / pynrrd 1.1 and hard-coded here; int16 NRRD
//! data compared after the documented +32768 mapping to u16).

use fluorender::io;
use fluorender::volume::{SampleType, Voxels};
use std::path::PathBuf;

/// The shared data folder, or None (after a SKIP line) when it is absent.
pub fn data_dir() -> Option<PathBuf> {
    let d = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data"));
    if d.join("MANIFEST.tsv").exists() {
        Some(d)
    } else {
        eprintln!("SKIP: {} is absent (real test data)", d.display());
        None
    }
}

/// CRC-32 of the samples as little-endian bytes.
pub fn crc(v: &Voxels) -> u32 {
    let mut c = flate2::Crc::new();
    match v {
        Voxels::U8(d) => c.update(d),
        Voxels::U16(d) => d.chunks(4096).for_each(|k| {
            let b: Vec<u8> = k.iter().flat_map(|x| x.to_le_bytes()).collect();
            c.update(&b)
        }),
        Voxels::F32(d) => d.chunks(4096).for_each(|k| {
            let b: Vec<u8> = k.iter().flat_map(|x| x.to_le_bytes()).collect();
            c.update(&b)
        }),
    }
    c.sum()
}

/// (file, dims, channels, time points, sample type, CRC per channel per time point).
pub type Row = (
    &'static str,
    [u32; 3],
    usize,
    usize,
    SampleType,
    &'static [&'static [u32]],
);

/// Opens every row's file under `dir` and compares shape, type and every voxel's CRC; returns
/// one line per mismatch.
pub fn check_rows(dir: &std::path::Path, rows: &[Row]) -> Vec<String> {
    let mut failures = Vec::new();
    for &(rel, dims, nc, nt, st, crcs) in rows {
        let ds = match io::open(&dir.join(rel)) {
            Ok(d) => d,
            Err(e) => {
                failures.push(format!("{rel}: {e}"));
                continue;
            }
        };
        let i = &ds.info;
        if i.channels.len() != nc
            || i.time_points != nt
            || i.channels[0].dims != dims
            || i.channels[0].sample_type != st
        {
            failures.push(format!(
                "{rel}: got {} ch × {} t of {:?} {:?}, want {nc} × {nt} of {dims:?} {st:?}",
                i.channels.len(),
                i.time_points,
                i.channels[0].dims,
                i.channels[0].sample_type
            ));
            continue;
        }
        for (c, per_t) in crcs.iter().enumerate() {
            for (t, &want) in per_t.iter().enumerate() {
                match ds.read(c, t) {
                    Ok(v) => {
                        let got = crc(&v.voxels);
                        if got != want {
                            failures.push(format!(
                                "{rel}: channel {c} time {t}: crc {got}, want {want}"
                            ));
                        }
                    }
                    Err(e) => failures.push(format!("{rel}: channel {c} time {t}: {e}")),
                }
            }
        }
    }
    failures
}

/// (file, dims, channels, time points, type, crc[channel][time]) from tifffile / pynrrd.
const EXPECTED: &[Row] = &[
    (
        "formats/fluorender-Data/branches.tif",
        [512, 512, 11],
        1,
        1,
        SampleType::U8,
        &[&[2504831358]],
    ),
    (
        "formats/fluorender-Data/dens_field.tif",
        [100, 100, 1],
        1,
        1,
        SampleType::U8,
        &[&[3573866001]],
    ),
    (
        "formats/fluorender-Data/dens_field_16b.tif",
        [100, 100, 1],
        1,
        1,
        SampleType::U16,
        &[&[1950014417]],
    ),
    (
        "formats/fluorender-Data/dist_field.tif",
        [100, 100, 1],
        1,
        1,
        SampleType::U8,
        &[&[1363373156]],
    ),
    (
        "formats/fluorender-Data/dist_field_16b.tif",
        [100, 100, 1],
        1,
        1,
        SampleType::U16,
        &[&[2693029554]],
    ),
    (
        "formats/fluorender-Data/gradient.tif",
        [500, 500, 1],
        1,
        1,
        SampleType::U16,
        &[&[303474196]],
    ),
    (
        "formats/fluorender-Data/grid.tif",
        [4915, 4915, 1],
        1,
        1,
        SampleType::U8,
        &[&[926184260]],
    ),
    (
        "formats/ome-spec-samples/18x24y1z5t2c8b-text.ome.tiff",
        [18, 24, 1],
        2,
        5,
        SampleType::U8,
        &[
            &[2551488484, 1237188037, 89610865, 1192403725, 1928740954],
            &[4253178541, 2292804402, 3838050012, 2248553978, 3358460611],
        ],
    ),
    (
        "formats/ome-spec-samples/single-channel.ome.tif",
        [239, 167, 1],
        1,
        1,
        SampleType::U8,
        &[&[2342517054]],
    ),
    (
        "formats/pynrrd-testdata/BallBinary30x30x30.nhdr",
        [30, 30, 30],
        1,
        1,
        SampleType::U16,
        &[&[1628657797]],
    ),
    (
        "formats/pynrrd-testdata/BallBinary30x30x30.nrrd",
        [30, 30, 30],
        1,
        1,
        SampleType::U16,
        &[&[1628657797]],
    ),
    (
        "formats/pynrrd-testdata/BallBinary30x30x30_byteskip_minus_one.nhdr",
        [30, 30, 30],
        1,
        1,
        SampleType::U16,
        &[&[1628657797]],
    ),
    (
        "formats/pynrrd-testdata/BallBinary30x30x30_byteskip_minus_one_nifti.nhdr",
        [30, 30, 30],
        1,
        1,
        SampleType::U16,
        &[&[1628657797]],
    ),
    (
        "formats/pynrrd-testdata/BallBinary30x30x30_bz2.nrrd",
        [30, 30, 30],
        1,
        1,
        SampleType::U16,
        &[&[1628657797]],
    ),
    (
        "formats/pynrrd-testdata/BallBinary30x30x30_gz.nrrd",
        [30, 30, 30],
        1,
        1,
        SampleType::U16,
        &[&[1628657797]],
    ),
    (
        "formats/pynrrd-testdata/BallBinary30x30x30_gz_byteskip_minus_one.nrrd",
        [30, 30, 30],
        1,
        1,
        SampleType::U16,
        &[&[1628657797]],
    ),
    (
        "formats/pynrrd-testdata/BallBinary30x30x30_gz_lineskip.nrrd",
        [30, 30, 30],
        1,
        1,
        SampleType::U16,
        &[&[1628657797]],
    ),
    (
        "formats/pynrrd-testdata/test1d_ascii.nrrd",
        [27, 1, 1],
        1,
        1,
        SampleType::U8,
        &[&[1291988231]],
    ),
    (
        "formats/pynrrd-testdata/test2d_ascii.nrrd",
        [3, 9, 1],
        1,
        1,
        SampleType::U16,
        &[&[1161536241]],
    ),
    (
        "formats/pynrrd-testdata/test_customFields.nrrd",
        [27, 1, 1],
        1,
        1,
        SampleType::U8,
        &[&[1291988231]],
    ),
    (
        "formats/pynrrd-testdata/test_simple4d_raw.nrrd",
        [1, 1, 1],
        1,
        1,
        SampleType::F32,
        &[&[1578863133]],
    ),
    (
        "real/bian/Bead_Image1_crop.tif",
        [150, 150, 41],
        1,
        1,
        SampleType::U8,
        &[&[151188516]],
    ),
    (
        "real/bian/IXMtest_A02_s9.tif",
        [695, 395, 1],
        3,
        1,
        SampleType::U16,
        &[&[201842868], &[3905957495], &[505507223]],
    ),
    (
        "real/flowdec/bead-25pct_data.tif",
        [64, 64, 64],
        1,
        1,
        SampleType::F32,
        &[&[2311873893]],
    ),
    (
        "real/flowdec/bead-25pct_kernel.tif",
        [64, 64, 64],
        1,
        1,
        SampleType::F32,
        &[&[2062536]],
    ),
    (
        "real/neubias/xyc_16bit__cell_dna_mts_actin.tif",
        [350, 350, 1],
        3,
        1,
        SampleType::U16,
        &[&[162378366], &[605757077], &[2329418129]],
    ),
    (
        "real/neubias/xyc_16bit__hela-cells.tif",
        [672, 512, 1],
        3,
        1,
        SampleType::U16,
        &[&[2216675278], &[1388382502], &[3900067117]],
    ),
    (
        "real/neubias/xyc_16bit__nuclei_golgi.tif",
        [204, 220, 1],
        2,
        1,
        SampleType::U16,
        &[&[1271201914], &[591495697]],
    ),
    (
        "real/neubias/xyz_16bit__spots.tif",
        [89, 88, 17],
        1,
        1,
        SampleType::U16,
        &[&[756873604]],
    ),
    (
        "real/neubias/xyz_8bit__mitotic_plate_calibrated.tif",
        [263, 263, 6],
        1,
        1,
        SampleType::U8,
        &[&[3987020519]],
    ),
    (
        "real/neubias/xyz_8bit__nuclei_autothresh.tif",
        [132, 118, 37],
        1,
        1,
        SampleType::U8,
        &[&[3795841114]],
    ),
    (
        "real/neubias/xyz_8bit__nucleus.tif",
        [207, 207, 7],
        1,
        1,
        SampleType::U8,
        &[&[1396540405]],
    ),
    (
        "real/neubias/xyz_8bit_binary__spots.tif",
        [95, 93, 17],
        1,
        1,
        SampleType::U8,
        &[&[3965136352]],
    ),
    (
        "real/neubias/xyz_nuclear_envelope_drosophila.tif",
        [305, 224, 14],
        1,
        1,
        SampleType::U8,
        &[&[2125677511]],
    ),
    (
        "real/neubias/xyzc_16bit__dna_conf_wf.tif",
        [133, 130, 45],
        2,
        1,
        SampleType::U16,
        &[&[3090563541], &[2307791511]],
    ),
    (
        "real/neubias/xyzc_16bit__spots.tif",
        [89, 88, 17],
        2,
        1,
        SampleType::U16,
        &[&[2072149582], &[756873604]],
    ),
    (
        "real/neubias/xyzc_8bit_spheres.tif",
        [50, 50, 25],
        2,
        1,
        SampleType::U8,
        &[&[29843172], &[2373309496]],
    ),
];

#[test]
fn every_real_file_decodes_as_tifffile_and_pynrrd_do() {
    let Some(dir) = data_dir() else { return };
    let failures = check_rows(&dir, EXPECTED);
    assert!(
        failures.is_empty(),
        "{} mismatches:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
