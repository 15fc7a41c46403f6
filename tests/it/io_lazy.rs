//! Lazy and bounded loading: opening reads headers only, a channel is read when asked for, the
//! cache stays under its memory budget, and a converter's peak memory (VmHWM of the process) is
//! one channel, not the file.

use crate::support::{run, scratch, text};
use fluorender::io;
use fluorender::volume::{Volume, Voxels};
use std::path::Path;

fn channel(c: usize, dims: [u32; 3]) -> Volume {
    let n = dims.iter().map(|&d| d as usize).product::<usize>();
    Volume::new(
        format!("c{c}"),
        dims,
        Voxels::U8((0..n).map(|i| ((i + 31 * c) % 251) as u8).collect()),
    )
    .unwrap()
}

fn write_many(p: &Path, channels: usize, dims: [u32; 3]) {
    // Written as one hyperstack; channel volumes are made one at a time.
    let vols: Vec<Volume> = (0..channels).map(|c| channel(c, dims)).collect();
    let refs: Vec<&Volume> = vols.iter().collect();
    io::write_channels(p, &refs, Default::default()).unwrap();
}

#[test]
fn hundred_channels_open_lazily_and_stay_under_budget() {
    let d = scratch("io_lazy");
    let p = d.join("hundred.tif");
    let dims = [64, 64, 8];
    write_many(&p, 100, dims);
    let one = 64 * 64 * 8u64;
    let settings = io::IoSettings {
        memory_budget: 3 * one,
        limits: io::Limits::default(),
    };
    let t = std::time::Instant::now();
    let ds = io::open_with(&p, settings).unwrap();
    let open_ms = t.elapsed().as_secs_f64() * 1e3;
    assert_eq!(ds.info.channels.len(), 100);
    assert_eq!(ds.resident_bytes(), 0, "open read no voxels");
    eprintln!("opened 100 channels (headers only) in {open_ms:.1} ms");
    let v = ds.load(57, 0).unwrap();
    assert_eq!(v.voxels, channel(57, dims).voxels);
    assert_eq!(v.name, "hundred.tif_Ch58");
    assert_eq!(ds.resident_bytes(), one);
    // Cached: the same Arc comes back.
    assert!(std::sync::Arc::ptr_eq(&v, &ds.load(57, 0).unwrap()));
    drop(v);
    for c in 0..10 {
        ds.load(c, 0).unwrap();
        assert!(
            ds.resident_bytes() <= 3 * one,
            "cache over budget after channel {c}"
        );
    }
    assert_eq!(ds.resident(), vec![(7, 0), (8, 0), (9, 0)]);
    let h = ds.histogram(9, 0).unwrap();
    assert_eq!(h.total(), one);
    assert!(
        std::sync::Arc::ptr_eq(&h, &ds.histogram(9, 0).unwrap()),
        "histogram cached"
    );
    ds.drop_all();
    assert_eq!(ds.resident_bytes(), 0);
}

fn peak_mib(o: &std::process::Output) -> f64 {
    let err = String::from_utf8_lossy(&o.stderr);
    let line = err
        .lines()
        .find(|l| l.contains("peak memory"))
        .unwrap_or_else(|| panic!("{}", text(o)));
    let mib = line
        .split("peak memory ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap();
    mib.parse().unwrap()
}

#[test]
fn converting_one_channel_of_a_big_file_holds_one_channel() {
    let d = scratch("io_peak");
    let p = d.join("forty.tif");
    // 40 channels × 2 MiB = 80 MiB of voxels.
    let dims = [256, 256, 32];
    {
        let vols: Vec<Volume> = (0..40).map(|c| channel(c, dims)).collect();
        let refs: Vec<&Volume> = vols.iter().collect();
        io::write_channels(&p, &refs, Default::default()).unwrap();
    }
    let out = d.join("one.nrrd");
    let o = run(
        &[
            "convert",
            &p.display().to_string(),
            "-o",
            &out.display().to_string(),
            "--channel",
            "7",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let one = peak_mib(&o);
    assert_eq!(
        io::read_volume(&out, None, None).unwrap().voxels,
        channel(7, dims).voxels
    );
    // Every channel, streamed one at a time into one file.
    let all = d.join("all.nrrd");
    let o = run(
        &[
            "convert",
            &p.display().to_string(),
            "-o",
            &all.display().to_string(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let every = peak_mib(&o);
    eprintln!(
        "peak memory (VmHWM): one channel of 2 MiB {one} MiB; all 40 channels (80 MiB) {every} MiB"
    );
    assert!(
        one < 40.0,
        "converting one 2 MiB channel peaked at {one} MiB"
    );
    assert!(
        every < 48.0,
        "streaming 80 MiB of channels peaked at {every} MiB"
    );
    let back = io::open(&all).unwrap();
    assert_eq!(back.info.channels.len(), 40);
    assert_eq!(back.read(39, 0).unwrap().voxels, channel(39, dims).voxels);
}
