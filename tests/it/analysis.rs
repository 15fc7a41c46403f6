//! Analysis: exact labelling against scipy/cc3d numbers (real data and stress cases), Rust vs
//! the flood-fill reference vs OpenCL, FluoRender's growth generator, statistics, rulers,
//! channel arithmetic and colocalisation.
//!
//! Expected counts and checksums were computed once with `scipy.ndimage.label` (and checked
//! equal to `cc3d.connected_components`) on the same generated arrays; the generators below
//! mirror that Python code line by line.

use crate::support::{disk_assets, scratch, skip_or_fail};
use fluorender::analysis::bench::{blob_mask, checksum};
use fluorender::analysis::calc::{self, CalcOp};
use fluorender::analysis::colocalize::{colocalize, ColocMethod, ColocOptions};
use fluorender::analysis::components::{
    components, label_opencl, label_reference, label_rust, label_rust_filtered, ComponentOptions,
    Connectivity, Labeling, Threshold,
};
use fluorender::analysis::growth::{self, GrowthParams};
use fluorender::analysis::rulers::{self, RulerSet};
use fluorender::analysis::stats::{self, StatsOptions};
use fluorender::compute::{self, Backend};
use fluorender::volume::{Mask, Volume, Voxels};
use std::path::{Path, PathBuf};

/// PoCL 3.1 crashed (SIGSEGV) when two of these tests ran the labelling kernels at once in two
/// contexts of one process (each alone, or one after the other, is fine); the CL tests of this
/// file take this lock.
static CL_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());

const CONNS: [Connectivity; 3] = [
    Connectivity::Six,
    Connectivity::Eighteen,
    Connectivity::TwentySix,
];

struct Grid {
    dims: [u32; 3],
    v: Vec<u8>,
}

impl Grid {
    fn new(nx: u32, ny: u32, nz: u32) -> Self {
        Self {
            dims: [nx, ny, nz],
            v: vec![0; (nx * ny * nz) as usize],
        }
    }
    fn set(&mut self, x: u32, y: u32, z: u32) {
        let [nx, ny, _] = self.dims;
        self.v[((z * ny + y) * nx + x) as usize] = 1;
    }
    fn fill(&mut self, x: std::ops::Range<u32>, y: std::ops::Range<u32>, z: std::ops::Range<u32>) {
        for zz in z {
            for yy in y.clone() {
                for xx in x.clone() {
                    self.set(xx, yy, zz);
                }
            }
        }
    }
    fn each(nx: u32, ny: u32, nz: u32, f: impl Fn(u32, u32, u32) -> bool) -> Self {
        let mut g = Grid::new(nx, ny, nz);
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    if f(x, y, z) {
                        g.set(x, y, z);
                    }
                }
            }
        }
        g
    }
}

fn spiral() -> Grid {
    let mut g = Grid::new(33, 33, 3);
    let (mut px, mut py) = (16i32, 16i32);
    g.set(px as u32, py as u32, 1);
    let dirs = [(1, 0), (0, 1), (-1, 0), (0, -1)];
    let (mut len, mut d) = (2, 0usize);
    'outer: loop {
        for _ in 0..2 {
            let (dx, dy) = dirs[d];
            for _ in 0..len {
                let (nx, ny) = (px + dx, py + dy);
                if !(0..33).contains(&nx) || !(0..33).contains(&ny) {
                    break 'outer;
                }
                (px, py) = (nx, ny);
                g.set(px as u32, py as u32, 1);
            }
            d = (d + 1) % 4;
        }
        len += 2;
    }
    g
}

/// (name, grid, [(count, checksum) at 6, 18, 26]) — numbers from scipy.ndimage.label.
type Case = (&'static str, Grid, [(usize, u64); 3]);

fn stress_cases() -> Vec<Case> {
    let mut v = Vec::new();
    v.push((
        "checkerboard",
        Grid::each(9, 8, 7, |x, y, z| (x + y + z) % 2 == 0),
        [(252, 65934793177686), (1, 518116515712), (1, 518116515712)],
    ));
    v.push((
        "corners",
        Grid::each(9, 8, 7, |x, y, z| x % 2 == y % 2 && y % 2 == z % 2),
        [
            (128, 17175446730200),
            (128, 17175446730200),
            (1, 265228009008),
        ],
    ));
    v.push((
        "spiral",
        spiral(),
        [(1, 1237716932945), (1, 1237716932945), (1, 1237716932945)],
    ));
    let mut g = Grid::new(12, 12, 12);
    for i in 0..12 {
        g.set(i, i, i);
    }
    for i in 0..10 {
        g.set(11 - i, i, 11);
    }
    v.push((
        "diagonals",
        g,
        [(22, 485863872252), (13, 365483646519), (2, 56719320244)],
    ));
    let mut g = Grid::new(20, 12, 6);
    g.fill(1..5, 1..5, 1..5);
    g.set(5, 2, 2); // face bridge
    g.fill(6..10, 1..5, 1..5);
    g.set(10, 5, 2); // edge bridge
    g.fill(11..15, 6..10, 1..5);
    g.set(15, 10, 5); // corner bridge
    v.push((
        "bridges",
        g,
        [(4, 603644444643), (2, 443120723129), (1, 440895538018)],
    ));
    let mut g = Grid::new(10, 7, 5);
    for z in [0, 4] {
        for y in [0, 6] {
            for x in [0, 9] {
                g.set(x, y, z);
            }
        }
    }
    g.set(9, 3, 2); // linear neighbours across the x wrap, not spatial ones
    g.set(0, 4, 2);
    g.set(5, 6, 2); // across the y wrap
    g.set(5, 0, 3);
    for z in 0..5 {
        g.set(4, 3, z);
    }
    v.push((
        "border",
        g,
        [(13, 199845250246), (13, 199845250246), (13, 199845250246)],
    ));
    let mut g = Grid::new(40, 37, 23);
    for (i, x) in g.v.iter_mut().enumerate() {
        let h = (i as u64 * 2654435761) % (1u64 << 32);
        *x = u8::from(((h >> 13) & 0xff) < 80);
    }
    v.push((
        "noise",
        g,
        [
            (7551, 71619941427774793),
            (47, 281162555609129),
            (1, 22829298943834),
        ],
    ));
    v
}

fn assert_same(a: &Labeling, b: &Labeling, what: &str) {
    assert_eq!(a.sizes, b.sizes, "{what}: sizes");
    assert!(a.labels.labels == b.labels.labels, "{what}: labels differ");
}

#[test]
fn stress_cases_match_scipy_and_the_reference() {
    for (name, g, expected) in stress_cases() {
        for (conn, (count, sum)) in CONNS.iter().zip(expected) {
            let what = format!("{name} at {}", conn.neighbours());
            let fast = label_rust(&g.v, g.dims, *conn).unwrap();
            let slow = label_reference(&g.v, g.dims, *conn).unwrap();
            assert_eq!(fast.count(), count, "{what}: count");
            assert_eq!(
                checksum(&fast.labels.labels),
                sum,
                "{what}: checksum vs scipy"
            );
            assert_same(&fast, &slow, &what);
        }
    }
}

#[test]
fn slab_seams_do_not_change_the_labels() {
    // Tall volumes are cut into several slabs; the labelling must not depend on where.
    let mut mask = blob_mask([24, 20, 61], 7);
    for (i, x) in mask.iter_mut().enumerate() {
        let h = (i as u64 * 2654435761) % (1u64 << 32);
        *x |= u8::from(((h >> 13) & 0xff) < 90);
    }
    for conn in CONNS {
        let fast = label_rust(&mask, [24, 20, 61], conn).unwrap();
        let slow = label_reference(&mask, [24, 20, 61], conn).unwrap();
        assert_same(&fast, &slow, "blobs");
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| label_rust(&mask, [24, 20, 61], conn).unwrap());
        assert_same(&fast, &one, "blobs, one thread");
    }
}

#[test]
fn opencl_matches_rust() {
    let _cl = CL_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let Some(cl) = compute::open(None, &disk_assets()).unwrap() else {
        skip_or_fail("no OpenCL device");
        return;
    };
    let mut cases = stress_cases();
    let mask = blob_mask([30, 26, 20], 3);
    cases.push((
        "blobs",
        Grid {
            dims: [30, 26, 20],
            v: mask,
        },
        [(0, 0); 3],
    ));
    for (name, g, _) in cases {
        for conn in CONNS {
            let what = format!("{name} at {} on {}", conn.neighbours(), cl.device_name());
            let a = label_rust(&g.v, g.dims, conn).unwrap();
            let b = label_opencl(&cl, &g.v, g.dims, conn).unwrap();
            assert_same(&a, &b, &what);
        }
    }
}

/// The shared real-data folder, if present.
fn shared_data() -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data"));
    p.is_dir().then_some(p)
}

/// scipy.ndimage.label on xyz_8bit_binary__spots.tif: the same 18 objects at 6, 18 and 26
/// (sizes and first voxels in raster order).
const SPOTS_SIZES: [u64; 18] = [
    288, 474, 226, 102, 39, 46, 99, 5, 10, 6, 93, 775, 66, 233, 149, 159, 53, 7,
];
const SPOTS_FIRST: [usize; 18] = [
    21252, 21782, 26552, 29011, 33889, 39007, 44066, 45023, 47594, 52246, 62720, 66392, 76692,
    77576, 81295, 82637, 89394, 99745,
];

#[test]
fn real_spots_have_18_objects_at_every_connectivity() {
    let Some(dir) = shared_data() else {
        eprintln!("SKIP: ../shared/data not present");
        return;
    };
    let path = dir.join("real/neubias/xyz_8bit_binary__spots.tif");
    if !path.exists() {
        eprintln!("SKIP: {} not present", path.display());
        return;
    }
    let vol = fluorender::io::read_volume(&path, None, None).unwrap();
    let dims = vol.dims;
    assert_eq!(dims, [95, 93, 17]);
    let _cl = CL_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let cl = compute::open(None, &disk_assets()).unwrap();
    for conn in CONNS {
        let opts = ComponentOptions {
            connectivity: conn,
            ..Default::default()
        };
        let l = components(&vol, None, &opts, Backend::Rust, None).unwrap();
        assert_eq!(l.sizes, SPOTS_SIZES, "sizes at {}", conn.neighbours());
        for (k, &first) in SPOTS_FIRST.iter().enumerate() {
            assert_eq!(l.labels.labels[first], k as u32 + 1);
            assert!(l.labels.labels[..first].iter().all(|&v| v != k as u32 + 1));
        }
        let fg: Vec<u8> = match &vol.voxels {
            Voxels::U8(v) => v.iter().map(|&x| u8::from(x > 0)).collect(),
            _ => unreachable!(),
        };
        assert_same(&l, &label_reference(&fg, dims, conn).unwrap(), "spots");
        if let Some(cl) = &cl {
            let o = components(&vol, None, &opts, Backend::Opencl, Some(cl)).unwrap();
            assert_same(&l, &o, "spots on OpenCL");
        }
        // Size filter: objects of at least 50 voxels.
        let f = components(
            &vol,
            None,
            &ComponentOptions {
                min_size: Some(50),
                ..opts
            },
            Backend::Rust,
            None,
        )
        .unwrap();
        let want: Vec<u64> = SPOTS_SIZES.iter().copied().filter(|&s| s >= 50).collect();
        assert_eq!(f.sizes, want);
    }
}

#[test]
fn threshold_mask_and_size_filter() {
    // A 16-bit ramp: x * 100 in a 10×4×3 volume, max 900.
    let dims = [10, 4, 3];
    let data: Vec<u16> = (0..120).map(|i| (i % 10) as u16 * 100).collect();
    let vol = Volume::new("ramp", dims, Voxels::U16(data)).unwrap();
    let raw = |t: f64| {
        let o = ComponentOptions {
            threshold: Threshold::Raw(t),
            ..Default::default()
        };
        components(&vol, None, &o, Backend::Rust, None).unwrap()
    };
    // Strictly above 450: x = 5..9, one slab of 5×4×3.
    assert_eq!(raw(450.0).sizes, [60]);
    assert_eq!(raw(500.0).sizes, [48]);
    // Normalized 0.5 of max 900 = 450.
    let o = ComponentOptions {
        threshold: Threshold::Normalized(0.5),
        ..Default::default()
    };
    assert_eq!(
        components(&vol, None, &o, Backend::Rust, None)
            .unwrap()
            .sizes,
        [60]
    );
    // A mask splitting the slab at x = 7 into two pieces (6-connected).
    let mut mask = Mask::empty(dims);
    for (i, m) in mask.data.iter_mut().enumerate() {
        *m = if i % 10 == 7 { 0 } else { 255 };
    }
    let o = ComponentOptions {
        threshold: Threshold::Raw(450.0),
        connectivity: Connectivity::Six,
        ..Default::default()
    };
    let l = components(&vol, Some(&mask), &o, Backend::Rust, None).unwrap();
    assert_eq!(l.sizes, [24, 24]);
    // Max size filter on a pattern with sizes 1 and 8.
    let mut g = Grid::new(6, 6, 6);
    g.set(0, 0, 0);
    g.fill(3..5, 3..5, 3..5);
    let l = label_rust_filtered(&g.v, g.dims, Connectivity::Six, None, Some(4)).unwrap();
    assert_eq!(l.sizes, [1]);
    let l = label_rust_filtered(&g.v, g.dims, Connectivity::Six, Some(2), None).unwrap();
    assert_eq!(l.sizes, [8]);
    assert_eq!(l.labels.labels.iter().filter(|&&v| v == 1).count(), 8);
    assert_eq!(l.labels.labels[0], 0);
}

#[test]
fn growth_generator_finds_separated_bright_boxes() {
    let dims = [24, 20, 8];
    let mut data = vec![0u8; 24 * 20 * 8];
    let mut put = |x0: usize, y0: usize, v: u8| {
        for z in 2..6 {
            for y in y0..y0 + 6 {
                for x in x0..x0 + 6 {
                    data[(z * 20 + y) * 24 + x] = v;
                }
            }
        }
    };
    put(3, 3, 200);
    put(14, 10, 230);
    let vol = Volume::new("boxes", dims, Voxels::U8(data)).unwrap();
    let params = GrowthParams {
        min_size: Some(10),
        ..Default::default()
    };
    let l = growth::generate(&vol, None, &params).unwrap();
    assert_eq!(l.sizes, [144, 144]);
    let exact = components(
        &vol,
        None,
        &ComponentOptions::default(),
        Backend::Rust,
        None,
    )
    .unwrap();
    assert_same(&l, &exact, "growth vs exact");
    // FluoRender's kernels on the device: above the threshold the stop function is 1, so the
    // growth converges to the same partition whatever the device's visiting order.
    {
        let _cl = CL_LOCK.lock().unwrap_or_else(|e| e.into_inner());
        match compute::open(None, &disk_assets()).unwrap() {
            Some(cl) => {
                let g = growth::generate_opencl(&cl, &vol, None, &params).unwrap();
                assert_same(&l, &g, "growth on OpenCL");
            }
            None => skip_or_fail("no OpenCL device"),
        }
    }
    // Below the threshold nothing grows: every voxel keeps its own id, the filter drops all.
    let dim = GrowthParams {
        threshold: 0.95,
        ..params
    };
    assert_eq!(growth::generate(&vol, None, &dim).unwrap().count(), 0);
}

#[test]
fn statistics_columns() {
    let dims = [8, 6, 5];
    let mut data = vec![0u8; 240];
    // A 3×3×3 cube of 100 with a 200 centre at (2..5, 1..4, 1..4); a rod of 50 along x.
    for z in 1..4 {
        for y in 1..4 {
            for x in 2..5 {
                data[(z * 6 + y) * 8 + x] = 100;
            }
        }
    }
    data[(2 * 6 + 2) * 8 + 3] = 200;
    for x in 0..8 {
        data[(4 * 6 + 5) * 8 + x] = 50;
    }
    let mut vol = Volume::new("s", dims, Voxels::U8(data)).unwrap();
    vol.spacing = [0.5, 0.5, 2.0];
    let l = components(
        &vol,
        None,
        &ComponentOptions {
            connectivity: Connectivity::Six,
            ..Default::default()
        },
        Backend::Rust,
        None,
    )
    .unwrap();
    assert_eq!(l.sizes, [27, 8]);
    let opts = StatsOptions {
        probe: Some([0.0, 0.0, 0.0]),
    };
    let rows = stats::analyze(&vol, &l.labels, l.count(), &opts).unwrap();
    let c = &rows[0];
    assert_eq!(c.id, 1);
    assert_eq!(c.sum_n, 27);
    assert_eq!(c.pos, [1.5, 1.0, 4.0]);
    assert!((c.sum_i - (26.0 * 100.0 + 200.0) / 255.0).abs() < 1e-9);
    assert!((c.phys_n - 27.0 * 0.5).abs() < 1e-12);
    assert_eq!(c.surf_n, 26);
    assert!((c.surf_i - 2600.0 / 255.0).abs() < 1e-9);
    assert!((c.mean - 2800.0 / 27.0).abs() < 1e-9);
    assert!((c.min - 100.0).abs() < 1e-9 && (c.max - 200.0).abs() < 1e-9);
    assert!((c.dist - (1.5f64.powi(2) + 1.0 + 16.0).sqrt()).abs() < 1e-12);
    assert_eq!((c.bbox_min, c.bbox_max), ([2, 1, 1], [4, 3, 3]));
    let rod = &rows[1];
    assert_eq!(rod.sum_n, 8);
    assert_eq!(rod.surf_n, 8);
    assert!(rod.sigma.abs() < 1e-6);
    // √(12 λ) for 8 points 0.5 apart: √(0.25 · (64 − 1)).
    assert!(
        (rod.pca_l - (0.25f64 * 63.0).sqrt()).abs() < 1e-9,
        "{}",
        rod.pca_l
    );
    let text = stats::table_text(&rows, '\t');
    assert!(text.starts_with(
        "ID\tPosX\tPosY\tPosZ\tSumN\tSumI\tPhysN\tPhysI\tSurfN\tSurfI\tMean\tSigma\tMin\tMax\tDist\tPcaL\tMinX"
    ));
    assert_eq!(text.lines().count(), 3);
    let dir = scratch("analysis-stats");
    stats::write_table(&dir.join("t.csv"), &rows).unwrap();
    let csv = std::fs::read_to_string(dir.join("t.csv")).unwrap();
    assert!(csv.lines().nth(1).unwrap().starts_with("1,1.5,1,4,27,"));
}

#[test]
fn rulers_lengths_angles_and_profiles() {
    // Intensity = 10·x in a 21×5×5 u8 volume, spacing (0.5, 0.5, 2).
    let dims = [21, 5, 5];
    let data: Vec<u8> = (0..21 * 25).map(|i| (i % 21) as u8 * 10).collect();
    let mut vol = Volume::new("ramp", dims, Voxels::U8(data)).unwrap();
    vol.spacing = [0.5, 0.5, 2.0];
    vol.unit = "µm".into();
    let json = r#"{ "units": "voxel", "rulers": [
        { "name": "x", "kind": "line", "points": [[0, 2, 2], [20, 2, 2]] },
        { "name": "up", "kind": "line", "points": [[0, 4, 0], [0, 0, 0]] },
        { "name": "poly", "kind": "polyline", "points": [[0, 0, 0], [4, 0, 0], [4, 4, 0]] },
        { "name": "right", "kind": "protractor", "points": [[4, 0, 0], [0, 0, 0], [0, 0, 1]] },
        { "name": "here", "kind": "locator", "points": [[2.5, 1, 1]] } ] }"#;
    let set = RulerSet::parse(json, Path::new("r.json")).unwrap();
    let m: Vec<_> = set
        .rulers
        .iter()
        .map(|r| rulers::measure(&vol, r, set.voxel_points(r, vol.spacing)))
        .collect();
    assert_eq!(m[0].length, 10.0);
    assert_eq!(m[0].angle_deg, Some(0.0));
    // Pointing to −y is an elevation of +90°.
    assert!((m[1].angle_deg.unwrap() - 90.0).abs() < 1e-9);
    assert_eq!(m[2].length, 4.0);
    assert_eq!(m[2].angle_deg, None);
    assert!((m[3].angle_deg.unwrap() - 90.0).abs() < 1e-9);
    assert_eq!(m[4].length, 0.0);
    assert!((m[4].point_intensity[0] - 25.0).abs() < 1e-9);
    let p = rulers::profile(&vol, &set.voxel_points(&set.rulers[0], vol.spacing));
    assert_eq!(p.len(), 21);
    for (k, s) in p.iter().enumerate() {
        assert!((s.intensity - 10.0 * k as f64).abs() < 1e-9);
        assert!((s.dist - 0.5 * k as f64).abs() < 1e-12);
    }
    // A polyline of 8.5 voxels: 0..=8 plus its end point, corner at arc 4.
    let bent = [[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [4.0, 4.5, 0.0]];
    let p = rulers::profile(&vol, &bent);
    assert_eq!(p.len(), 10);
    assert_eq!(p[4].pos, [4.0, 0.0, 0.0]);
    assert!((p[6].pos[1] - 2.0).abs() < 1e-12 && p[6].pos[0] == 4.0);
    assert_eq!(p[9].pos, [4.0, 4.5, 0.0]);
    assert!((p[9].dist - 4.25).abs() < 1e-12);
    let dir = scratch("analysis-rulers");
    let profiles = vec![("x".to_string(), p)];
    rulers::write_profile_csv(&dir.join("p.csv"), &profiles).unwrap();
    let csv = std::fs::read_to_string(dir.join("p.csv")).unwrap();
    assert!(csv.starts_with("ruler,index,dist,x,y,z,intensity\nx,0,0,0,0,0,0\n"));
    rulers::write_profile_svg(&dir.join("p.svg"), "profile", "µm", &profiles).unwrap();
    let svg = std::fs::read_to_string(dir.join("p.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("polyline"), "{svg}");
    // Bad files say what is wrong.
    let e = RulerSet::parse(
        r#"{"rulers":[{"kind":"line","points":[[0,0,0]]}]}"#,
        Path::new("bad.json"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("bad.json") && e.contains("1 points"), "{e}");
    assert!(RulerSet::parse("{", Path::new("b.json")).is_err());
}

#[test]
fn channel_arithmetic() {
    let a = Volume::new(
        "channel_number_one.tif",
        [2, 1, 1],
        Voxels::U8(vec![200, 100]),
    )
    .unwrap();
    let b = Volume::new("b", [2, 1, 1], Voxels::U8(vec![50, 150])).unwrap();
    let r = calc::calculate(CalcOp::Sub, &a, &b, None).unwrap();
    assert_eq!(r.name, "channel_number__SUB_b");
    assert_eq!(r.voxels, Voxels::U8(vec![150, 0]));
    let r = calc::calculate(CalcOp::Add, &a, &b, None).unwrap();
    assert_eq!(r.voxels, Voxels::U8(vec![250, 250]));
    let r = calc::calculate(CalcOp::And, &a, &b, None).unwrap();
    assert_eq!(r.voxels, Voxels::U8(vec![50, 100]));
    let r = calc::calculate(CalcOp::Div, &b, &a, None).unwrap();
    assert_eq!(r.voxels, Voxels::U8(vec![64, 255]));
    // 16-bit when either max > 255; dims and spacing are the larger ones.
    let mut c = Volume::new("c", [4, 2, 1], Voxels::U16(vec![1000; 8])).unwrap();
    c.max_value = 4000.0;
    c.spacing = [0.5, 2.0, 1.0];
    let r = calc::calculate(CalcOp::Add, &a, &c, None).unwrap();
    assert_eq!(r.dims, [4, 2, 1]);
    assert_eq!(r.spacing, [1.0, 2.0, 1.0]);
    assert_eq!(r.max_value, 65535.0);
    let Voxels::U16(v) = &r.voxels else {
        panic!("not 16-bit")
    };
    // a is stretched: result x 0,1 ← a x 0; x 2,3 ← a x 1; plus 0.25.
    let want = |x: f64| ((x + 0.25) * 65535.0).round() as u16;
    assert_eq!(
        v[..4],
        [
            want(200.0 / 255.0),
            want(200.0 / 255.0),
            want(100.0 / 255.0),
            want(100.0 / 255.0)
        ]
    );
    // Masks.
    let m = Mask {
        dims: [2, 1, 1],
        data: vec![255, 51],
    };
    let e = calc::apply_mask(&a, &m).unwrap();
    assert_eq!(e.name, "channel_number_one.tif_EXTRACTED");
    assert_eq!(e.voxels, Voxels::U8(vec![200, 20]));
    let d = calc::apply_inverted_mask(&a, &m).unwrap();
    assert_eq!(d.voxels, Voxels::U8(vec![0, 80]));
    let r = calc::calculate(CalcOp::And, &a, &b, Some((&m, &m))).unwrap();
    assert_eq!(r.voxels, Voxels::U8(vec![50, 20]));
    assert!(calc::apply_mask(&c, &m).is_err());
}

/// Extract/delete are typed as FluoRender's `VolumeCalculator::CreateVolumeResult1` types
/// them (16-bit if the source's max > 255, else 8-bit), not as the source is, and deleting
/// from a `_DELETED` channel (type 7) keeps its name.
#[test]
fn mask_results_are_8_or_16_bit_by_max_value_and_delete_in_place_keeps_the_name() {
    let m = Mask {
        dims: [3, 1, 1],
        data: vec![255, 51, 0],
    };
    // 16-bit data whose max is 200: an 8-bit result with the same values.
    let low = Volume::new("low", [3, 1, 1], Voxels::U16(vec![200, 100, 50])).unwrap();
    assert_eq!(low.max_value, 200.0);
    let e = calc::apply_mask(&low, &m).unwrap();
    assert_eq!(e.voxels, Voxels::U8(vec![200, 20, 0]));
    assert_eq!(e.max_value, 255.0);
    let d = calc::apply_inverted_mask(&low, &m).unwrap();
    assert_eq!(d.voxels, Voxels::U8(vec![0, 80, 50]));
    assert_eq!(d.name, "low_DELETED");
    // max 4095: 16-bit, the source's max_value.
    let high = Volume::new("high", [3, 1, 1], Voxels::U16(vec![4095, 1000, 7])).unwrap();
    let e = calc::apply_mask(&high, &m).unwrap();
    assert_eq!(e.voxels, Voxels::U16(vec![4095, 200, 0]));
    assert_eq!(e.max_value, 4095.0);
    assert_eq!(e.name, "high_EXTRACTED");
    // Type 7: a name that already contains `_DELETED` stays.
    let again = calc::apply_inverted_mask(&d, &m).unwrap();
    assert_eq!(again.name, "low_DELETED");
    assert_eq!(again.voxels, Voxels::U8(vec![0, 64, 50]));
    assert!(calc::deletes_in_place("x_DELETED_2") && !calc::deletes_in_place("x_deleted"));
}

#[test]
fn fill_holes_closes_inner_holes_and_keeps_notches() {
    // A solid 9×9×5 block of 200 with a 1-voxel and a 2×2×1 hole inside and a notch on its
    // -x face (open to the outside, so FluoRender's ray test leaves it).
    let dims = [11, 11, 7];
    let idx = |x: usize, y: usize, z: usize| (z * 11 + y) * 11 + x;
    let mut data = vec![0u8; 11 * 11 * 7];
    for z in 1..6 {
        for y in 1..10 {
            for x in 1..10 {
                data[idx(x, y, z)] = 200;
            }
        }
    }
    data[idx(5, 5, 3)] = 0;
    for (x, y) in [(3, 7), (4, 7), (3, 8), (4, 8)] {
        data[idx(x, y, 2)] = 0;
    }
    data[idx(1, 5, 3)] = 0;
    let vol = Volume::new("box", dims, Voxels::U8(data)).unwrap();
    let f = calc::fill_holes(&vol, 0.5);
    assert_eq!(f.name, "box_FILLED");
    let Voxels::U8(v) = &f.voxels else { panic!() };
    assert_eq!(v[idx(5, 5, 3)], 255);
    assert_eq!(v[idx(4, 8, 2)], 255);
    assert_eq!(v[idx(1, 5, 3)], 0);
    assert_eq!(v.iter().filter(|&&x| x == 255).count(), 9 * 9 * 5 - 1);
    assert_eq!(v[0], 0);
}

#[test]
fn colocalisation_methods() {
    let a = Volume::new("a", [4, 1, 1], Voxels::U8(vec![255, 255, 0, 51])).unwrap();
    let b = Volume::new("b", [4, 1, 1], Voxels::U8(vec![255, 0, 255, 102])).unwrap();
    let vols = [&a, &b];
    let m = |method, w| {
        colocalize(
            &vols,
            None,
            &ColocOptions {
                method,
                int_weighted: w,
                ..Default::default()
            },
        )
        .unwrap()
    };
    let dot = m(ColocMethod::DotProduct, true);
    assert!((dot[0][1] - (1.0 + 0.2 * 0.4)).abs() < 1e-12);
    assert_eq!(dot[0][1], dot[1][0]);
    assert!((dot[0][0] - (2.0 + 0.04)).abs() < 1e-12);
    assert_eq!(m(ColocMethod::DotProduct, false)[0][1], 2.0);
    let min = m(ColocMethod::MinValue, true);
    assert!((min[0][1] - 1.2).abs() < 1e-12);
    // Threshold (0.1, 1] on both: voxels 0 and 3 pass; weighted sums the row channel.
    let th = colocalize(
        &vols,
        None,
        &ColocOptions {
            method: ColocMethod::Threshold,
            int_weighted: true,
            thresholds: vec![(0.1, 1.0), (0.1, 1.0)],
            ..Default::default()
        },
    )
    .unwrap();
    assert!((th[0][1] - 1.2).abs() < 1e-12);
    assert!((th[1][0] - 1.4).abs() < 1e-12);
    let ratio = colocalize(
        &vols,
        None,
        &ColocOptions {
            method: ColocMethod::DotProduct,
            int_weighted: false,
            ratio: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert!((ratio[0][1] - 100.0 * 2.0 / 3.0).abs() < 1e-9);
    assert_eq!(ratio[0][0], 100.0);
    assert!(ColocMethod::from_id(3).is_err());
}

#[test]
fn statistics_of_16_bit_and_float_channels_are_in_channel_units() {
    // 12-bit data in 16-bit samples: max 4095, values 1000 and 3000 in one 2-voxel component.
    let mut v = Volume::new("c16", [3, 1, 1], Voxels::U16(vec![1000, 3000, 0])).unwrap();
    v.max_value = 4095.0;
    let l = components(&v, None, &ComponentOptions::default(), Backend::Rust, None).unwrap();
    let rows = stats::analyze(&v, &l.labels, l.count(), &StatsOptions::default()).unwrap();
    let r = &rows[0];
    assert!((r.mean - 2000.0).abs() < 1e-6, "{}", r.mean);
    assert!((r.min - 1000.0).abs() < 1e-6 && (r.max - 3000.0).abs() < 1e-6);
    assert!((r.sigma - 1000.0).abs() < 1e-6);
    assert!((r.sum_i - 4000.0 / 4095.0).abs() < 1e-9);
    // Float: threshold in the stored units.
    let f = Volume::new("f", [4, 1, 1], Voxels::F32(vec![0.5, 2.0, 0.1, 3.0])).unwrap();
    let o = ComponentOptions {
        threshold: Threshold::Raw(0.4),
        ..Default::default()
    };
    assert_eq!(
        components(&f, None, &o, Backend::Rust, None).unwrap().sizes,
        [2, 1]
    );
    let o = ComponentOptions {
        threshold: Threshold::Normalized(0.5), // of max 3.0 → 1.5
        ..Default::default()
    };
    assert_eq!(
        components(&f, None, &o, Backend::Rust, None).unwrap().sizes,
        [1, 1]
    );
}

#[test]
fn growth_generator_respects_the_mask() {
    let dims = [20, 12, 6];
    let mut data = vec![0u8; 20 * 12 * 6];
    for z in 1..5 {
        for y in 2..10 {
            for x in 2..18 {
                data[(z * 12 + y) * 20 + x] = 220;
            }
        }
    }
    let vol = Volume::new("bar", dims, Voxels::U8(data)).unwrap();
    // A mask cutting the bar at x = 10 grows two pieces.
    let mut m = Mask::empty(dims);
    for (i, v) in m.data.iter_mut().enumerate() {
        *v = if i % 20 == 10 { 0 } else { 255 };
    }
    let params = GrowthParams {
        min_size: Some(10),
        ..Default::default()
    };
    let l = growth::generate(&vol, Some(&m), &params).unwrap();
    assert_eq!(l.sizes, [8 * 8 * 4, 7 * 8 * 4]);
    assert!(growth::generate(&vol, Some(&Mask::empty([2, 2, 2])), &params).is_err());
}

#[test]
fn degenerate_shapes_and_fills() {
    let _cl = CL_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let cl = compute::open(None, &disk_assets()).unwrap();
    for dims in [
        [1, 1, 1],
        [1, 1, 9],
        [9, 1, 1],
        [1, 9, 1],
        [5, 4, 3],
        [70, 2, 2],
    ] {
        let n = (dims[0] * dims[1] * dims[2]) as usize;
        let patterns: Vec<Vec<u8>> = vec![
            vec![0; n],
            vec![1; n],
            (0..n).map(|i| (i % 2) as u8).collect(),
            (0..n).map(|i| u8::from(i % 3 != 1)).collect(),
        ];
        for p in &patterns {
            for conn in CONNS {
                let what = format!("{dims:?} at {}", conn.neighbours());
                let a = label_rust(p, dims, conn).unwrap();
                assert_same(&a, &label_reference(p, dims, conn).unwrap(), &what);
                if let Some(cl) = &cl {
                    assert_same(&a, &label_opencl(cl, p, dims, conn).unwrap(), &what);
                }
            }
        }
    }
    assert!(label_rust(&[1, 0], [3, 1, 1], Connectivity::Six).is_err());
    let empty = label_rust(&[], [0, 4, 4], Connectivity::Six).unwrap();
    assert_eq!(empty.count(), 0);
}
