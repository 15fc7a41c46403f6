//! FluoRender projects: the 2.24 sample (`example01_colormap.vrp`) with generated stand-in
//! volumes, its mapping, a lossless load → save → load (structs and pixels), `render --project`,
//! `info`/`project-info`, and bad projects.
//!
//! The sample's volumes (`zf_ch01..03.tif`, 640×640×88, spacing 1,1,3) are not shipped; the tests
//! write 8-bit stand-ins of that size under `Data/` next to a copy of the project, so the path
//! search resolves `./DATA/zf_ch0N.tif` the way FluoRender does (tails, then a folder search).

use crate::support::{disk_assets, headless_gpu, read_png, run, scratch, text};
use fluorender::gpu::GlBackend;
use fluorender::project::{self, Project};
use fluorender::render::volume_renderer::{RendererSettings, VolumeRenderer};
use fluorender::scene::{ColorMode, MixMode, Scene};
use fluorender::volume::{Volume, Voxels};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const SAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../shared/data/formats/fluorender-Data/example01_colormap.vrp"
);

/// A cheap 640×640×88 u8 pattern per channel: a ball with a radial ramp plus a faint grid.
fn standin(k: usize) -> Volume {
    let dims = [640u32, 640, 88];
    let c = [
        [320.0, 320.0, 44.0],
        [250.0, 380.0, 40.0],
        [400.0, 260.0, 50.0],
    ][k];
    let r = [220.0, 160.0, 140.0][k];
    let mut v = vec![0u8; 640 * 640 * 88];
    let mut i = 0;
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let dx = x as f64 - c[0];
                let dy = y as f64 - c[1];
                let dz = (z as f64 - c[2]) * 3.0;
                let d2 = dx * dx + dy * dy + dz * dz;
                let mut val = if d2 < r * r {
                    255.0 * (1.0 - d2.sqrt() / r)
                } else {
                    0.0
                };
                if (x % 64 == 0 || y % 64 == 0) && z % 8 == 0 {
                    val += 60.0;
                }
                v[i] = val.min(255.0) as u8;
                i += 1;
            }
        }
    }
    let mut vol = Volume::new(format!("zf_ch0{}.tif", k + 1), dims, Voxels::U8(v)).unwrap();
    vol.spacing = [1.0, 1.0, 3.0];
    vol
}

/// The folder with the stand-ins under `Data/` (generated once per test run).
fn data_dir() -> Option<&'static Path> {
    static DIR: OnceLock<Option<PathBuf>> = OnceLock::new();
    DIR.get_or_init(|| {
        if !Path::new(SAMPLE).is_file() {
            eprintln!("SKIP: {SAMPLE} is not here (shared data absent)");
            return None;
        }
        let d = scratch("project-standins");
        std::fs::create_dir_all(d.join("Data")).unwrap();
        for k in 0..3 {
            let p = d.join("Data").join(format!("zf_ch0{}.tif", k + 1));
            fluorender::io::write_volume(&p, &standin(k)).unwrap();
        }
        Some(d)
    })
    .as_deref()
}

/// A fresh folder holding a copy of the sample (with `edit` applied) and a link to the data.
fn project_copy(name: &str, edit: impl Fn(String) -> String) -> Option<PathBuf> {
    let data = data_dir()?;
    let d = scratch(name);
    let text = std::fs::read_to_string(SAMPLE).unwrap();
    let p = d.join("example01_colormap.vrp");
    std::fs::write(&p, edit(text)).unwrap();
    std::os::unix::fs::symlink(data.join("Data"), d.join("Data")).unwrap();
    Some(p)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

#[test]
fn sample_maps_to_the_scene() {
    let Some(p) = project_copy("project-map", |t| t) else {
        return;
    };
    let mut pr = project::open(&p).unwrap();
    assert!(pr.version.is_legacy());
    assert!(pr.warnings.is_empty(), "{:?}", pr.warnings);
    // Paths: ./DATA/zf_ch01.tif → Data/zf_ch01.tif by the folder search.
    for (i, v) in pr.volumes.iter().enumerate() {
        let want = p
            .parent()
            .unwrap()
            .join(format!("Data/zf_ch0{}.tif", i + 1));
        assert_eq!(
            v.resolved.as_deref(),
            Some(want.as_path()),
            "{:?}",
            v.searched
        );
    }
    // Memory settings → streaming / brick size / budget.
    assert!(pr.settings.mem_swap);
    assert_eq!(pr.settings.brick_size(), 256);
    assert_eq!(pr.settings.gpu_memory_mb(), Some(6000.0));
    assert_eq!(pr.settings.up_time, 200);
    let s: Vec<_> = pr.volumes.iter().map(|v| v.scene_settings()).collect();
    // Legacy colormaps 7/6/5 → HEAD 8/7/6; projections 0/4/0 → intensity/gradient/intensity.
    assert_eq!(s.iter().map(|s| s.colormap).collect::<Vec<_>>(), [8, 7, 6]);
    assert_eq!(
        s.iter().map(|s| s.colormap_proj).collect::<Vec<_>>(),
        [1, 8, 1]
    );
    assert!(s.iter().all(|s| s.main_mode == ColorMode::Colormap));
    assert_eq!(s[1].colormap_inv, -1.0);
    assert!(close(s[1].colormap_range[1], 0.337255));
    assert!(close(s[2].offsets[1], 4.70588) && s[2].offsets[0] == 0.0);
    assert!(close(s[0].gamma3d, 0.69) && close(s[2].gamma3d, 1.15));
    assert!(close(s[0].alpha, 0.72549) && s.iter().all(|s| s.alpha_power == 2.0));
    assert!(s[0].shading && !s[1].shading);
    assert!(close(s[0].shading_params[0], 0.28) && close(s[2].shading_params[0], 1.0));
    assert_eq!(
        s[0].legacy_shading,
        Some([1.72, 1.0, 1.0, 10.0]),
        "v2.24 material kept"
    );
    assert!(s.iter().all(|s| close(s.tone.brightness[0], 1.160156)));
    assert!(s.iter().all(|s| s.clip == [0.0, 1.0, 0.0, 1.0, 0.0, 1.0]));
    assert_eq!(s[1].color, [0.0, 0.682353, 0.0]);
    // View and camera.
    let v = &pr.view;
    assert_eq!(v.mix, MixMode::Composite);
    assert_eq!(v.background, [1.0; 3]);
    assert!(close(v.tone.brightness[0], 1.136719));
    let c = &v.camera;
    assert!(!c.perspective && c.aov == 45.0 && c.scale == 1.35);
    assert_eq!(c.obj_center, [320.0, 320.0, 132.0]);
    assert_eq!(c.obj_rot, [0.0, 180.0, 180.0], "legacy obj_rot fix");
    assert!((c.distance() - 809.294459).abs() < 1e-3);
    // UI sections survive as unknown keys.
    assert_eq!(pr.unknown.get("movie_panel", "angle_end_text"), Some("360"));
    assert_eq!(v.overlays.scale_bar.text, "50 μm");
    assert_eq!(v.overlays.info_flags, 250);
    assert_eq!(
        pr.unknown.get("views/0/properties", "brush_size_2"),
        Some("30")
    );
    // The scene: three 640×640×88 channels, spacing 1,1,3, one composite group.
    let l = pr.load_scene();
    assert!(l.missing.is_empty(), "{:?}", l.missing);
    let sc = &l.scene;
    assert_eq!(sc.channels.len(), 3);
    for ch in &sc.channels {
        assert_eq!(ch.source.dims(), [640, 640, 88]);
        assert_eq!(ch.source.spacing(), [1.0, 1.0, 3.0]);
    }
    assert_eq!(sc.groups.len(), 1);
    assert_eq!(sc.groups[0].channels, vec![0, 1, 2]);
    assert_eq!(sc.groups[0].name, "Group 1");
    assert_eq!(sc.channels[1].name, "isl1actinCy3Top3_isl1.tif");
}

/// Everything the mapping produced, minus what legitimately differs after a save (the file, its
/// container and version, the path as written and where it was searched).
fn mapped(p: &Project) -> Project {
    let mut q = p.clone();
    q.file = PathBuf::new();
    q.container = project::Container::Xml;
    q.version = project::model::Version {
        major: 0,
        minor: 0.0,
    };
    q.warnings.clear();
    q.bad_lines.clear();
    for v in &mut q.volumes {
        v.path.clear();
        v.searched.clear();
        v.resolved = v
            .resolved
            .as_ref()
            .map(|r| std::fs::canonicalize(r).unwrap());
    }
    q
}

fn render(scene: &Scene, gpu: &fluorender::gpu::GpuContext) -> Vec<f32> {
    let s = RendererSettings {
        brick_size: 256,
        ..RendererSettings::default()
    };
    let mut r = VolumeRenderer::new(gpu, &disk_assets(), 96, 96, s).unwrap();
    let st = r.render(gpu, scene).unwrap();
    assert!(st.done);
    r.base().read_rgba_f32()
}

fn fast(mut s: Scene) -> Scene {
    for c in &mut s.channels {
        c.settings.sample_rate = 0.5;
    }
    s
}

#[test]
fn load_save_load_is_lossless() {
    let Some(p) = project_copy("project-roundtrip", |t| t) else {
        return;
    };
    let mut a = project::open(&p).unwrap();
    let la = a.load_scene();
    let out = p.parent().unwrap().join("saved.vrp");
    a.save(&out).unwrap();
    let xml = std::fs::read_to_string(&out).unwrap();
    assert!(xml.starts_with("<?xml") && xml.contains("<FluoRender>"));
    assert!(
        xml.contains("<color>[0;0.682353;0]</color>"),
        "colours as [r;g;b]"
    );
    assert!(xml.contains("<path>./Data/zf_ch02.tif</path>"));
    let mut b = project::open(&out).unwrap();
    assert!(!b.version.is_legacy());
    assert!(b.warnings.is_empty(), "{:?}", b.warnings);
    let lb = b.load_scene();
    assert_eq!(mapped(&a), mapped(&b));
    // The scenes: same channel settings, groups, view, camera.
    let (sa, sb) = (&la.scene, &lb.scene);
    assert_eq!(sa.channels.len(), sb.channels.len());
    for (x, y) in sa.channels.iter().zip(&sb.channels) {
        assert_eq!(x.settings, y.settings);
        assert_eq!(x.name, y.name);
        assert_eq!(x.source.dims(), y.source.dims());
        assert_eq!(x.source.spacing(), y.source.spacing());
    }
    assert_eq!(format!("{:?}", sa.groups), format!("{:?}", sb.groups));
    assert_eq!(sa.camera, sb.camera);
    assert_eq!(
        (sa.mix, sa.background, sa.tone, sa.fog),
        (sb.mix, sb.background, sb.tone, sb.fog)
    );
    // Saving again gives the same bytes.
    let out2 = p.parent().unwrap().join("saved2.vrp");
    b.save(&out2).unwrap();
    assert_eq!(std::fs::read_to_string(&out2).unwrap(), xml);
    // Identical pixels.
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let ia = render(&fast(la.scene), &gpu);
    let ib = render(&fast(lb.scene), &gpu);
    let lit = ia
        .chunks_exact(4)
        .filter(|p| p[0] + p[1] + p[2] > 0.02)
        .count();
    assert!(lit > 500, "the sample renders something ({lit} lit pixels)");
    assert!(
        ia == ib,
        "renders of the original and the saved project differ"
    );
}

#[test]
fn render_and_info_commands() {
    let Some(p) = project_copy("project-cli", |t| t) else {
        return;
    };
    let ps = p.to_str().unwrap();
    let png = p.parent().unwrap().join("out.png");
    let o = run(
        &[
            "--gl",
            "osmesa",
            "render",
            "--project",
            ps,
            "-o",
            png.to_str().unwrap(),
            "--size",
            "96x96",
            "--sample-rate",
            "0.5",
            "--json",
        ],
        &[],
    );
    if !o.status.success() && String::from_utf8_lossy(&o.stderr).contains("OSMesa") {
        crate::support::skip_or_fail("no OSMesa for render --project");
        return;
    }
    assert!(o.status.success(), "{}", text(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["channels"], 3);
    // An explicit view flag overrides the project (zoom 1.35 → 2.7 doubles the voxel → pixel
    // scale); flags not given keep the project's values (obj_rot (0,180,180) flips y).
    let m0 = j["pixel_from_voxel"][0]["matrix"]
        .as_array()
        .unwrap()
        .clone();
    let png_z = p.parent().unwrap().join("zoom.png");
    let o = run(
        &[
            "--gl",
            "osmesa",
            "render",
            "--project",
            ps,
            "-o",
            png_z.to_str().unwrap(),
            "--size",
            "96x96",
            "--sample-rate",
            "0.1",
            "--zoom",
            "2.7",
            "--json",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let jz: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let mz = jz["pixel_from_voxel"][0]["matrix"]
        .as_array()
        .unwrap()
        .clone();
    let (a, b) = (m0[0].as_f64().unwrap(), mz[0].as_f64().unwrap());
    assert!((b / a - 2.0).abs() < 1e-9, "zoom override: {a} → {b}");
    // The display scaling (`scl` 1 1 2 on the first volume) reaches the voxel → pixel matrix:
    // its z column doubles, the x and y columns and the translation stay.
    let ps_scaled = project_copy("project-cli-scl", |t| {
        t.replacen(
            "scl=1.000000 1.000000 1.000000",
            "scl=1.000000 1.000000 2.000000",
            1,
        )
    })
    .unwrap();
    let o = run(
        &[
            "--gl",
            "osmesa",
            "render",
            "--project",
            ps_scaled.to_str().unwrap(),
            "-o",
            p.parent().unwrap().join("scl.png").to_str().unwrap(),
            "--size",
            "96x96",
            "--sample-rate",
            "0.1",
            "--json",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let js: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ms: Vec<f64> = js["pixel_from_voxel"][0]["matrix"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let m0f: Vec<f64> = m0.iter().map(|v| v.as_f64().unwrap()).collect();
    for i in 0..16 {
        let want = if (8..12).contains(&i) {
            2.0 * m0f[i]
        } else {
            m0f[i]
        };
        assert!(
            (ms[i] - want).abs() < 1e-9 * (1.0 + want.abs()),
            "scaled matrix entry {i}: {} vs {want}",
            ms[i]
        );
    }
    let m1: Vec<f64> = js["pixel_from_voxel"][1]["matrix"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(
        (m1[10] - ms[10] / 2.0).abs() < 1e-9 * (1.0 + m1[10].abs()),
        "the second volume keeps scaling 1"
    );
    assert!(
        m0[5].as_f64().unwrap() > 0.0,
        "y flipped by the legacy obj_rot fix (rows grow with y)"
    );
    let (w, h, px) = read_png(&png);
    assert_eq!((w, h), (96, 96));
    // White background (the project's) with coloured data in the middle.
    assert_eq!(&px[0..3], &[255, 255, 255]);
    let mid = ((48 * 96 + 48) * 4) as usize;
    assert_ne!(&px[mid..mid + 3], &[255, 255, 255], "data at the centre");

    for args in [
        vec!["info", ps, "--json"],
        vec!["project-info", ps, "--json"],
    ] {
        let o = run(&args, &[]);
        assert!(o.status.success(), "{}", text(&o));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let f = &j["files"][0];
        assert_eq!(f["format"], "fluorender-project");
        let vols = f["volumes"].as_array().unwrap();
        assert_eq!(vols.len(), 3);
        assert_eq!(vols[0]["found"], true);
        assert_eq!(vols[0]["dims"], serde_json::json!([640, 640, 88]));
        assert!(vols[2]["resolved"]
            .as_str()
            .unwrap()
            .ends_with("Data/zf_ch03.tif"));
        assert_eq!(vols[0]["settings"]["colormap"], 8);
    }
    // project-save writes a 2.34 XML project that renders the same.
    let saved = p.parent().unwrap().join("saved.vrp");
    let o = run(&["project-save", ps, "-o", saved.to_str().unwrap()], &[]);
    assert!(o.status.success(), "{}", text(&o));
    let png2 = p.parent().unwrap().join("out2.png");
    let o = run(
        &[
            "--gl",
            "osmesa",
            "render",
            "--project",
            saved.to_str().unwrap(),
            "-o",
            png2.to_str().unwrap(),
            "--size",
            "96x96",
            "--sample-rate",
            "0.5",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(read_png(&png2).2 == px, "saved project renders identically");
}

#[test]
fn missing_data_is_reported_and_the_rest_loads() {
    let Some(p) = project_copy("project-missing", |t| {
        t.replace("./DATA/zf_ch02.tif", "./DATA/gone.tif")
    }) else {
        return;
    };
    let mut pr = project::open(&p).unwrap();
    let l = pr.load_scene();
    assert_eq!(l.scene.channels.len(), 2);
    assert_eq!(l.channel_of_volume, vec![Some(0), None, Some(1)]);
    assert_eq!(l.scene.groups[0].channels, vec![0, 1]);
    let m = &l.missing[0];
    assert_eq!(m.volume, "isl1actinCy3Top3_isl1.tif");
    let msg = m.to_string();
    assert!(
        msg.contains("gone.tif") && msg.contains("**/gone.tif"),
        "{msg}"
    );
    assert_eq!(m.searched.len(), 4, "{:?}", m.searched);
    // The command says so and still renders the rest.
    let png = p.parent().unwrap().join("out.png");
    let o = run(
        &[
            "--gl",
            "osmesa",
            "render",
            "--project",
            p.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
            "--size",
            "48x48",
            "--sample-rate",
            "0.25",
        ],
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    if !o.status.success() && err.contains("OSMesa") {
        return;
    }
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        err.contains("gone.tif") && err.contains("searched"),
        "{err}"
    );
}

#[test]
fn bad_projects_give_clear_errors() {
    let d = scratch("project-bad");
    let garbage = d.join("garbage.vrp");
    std::fs::write(&garbage, [0u8, 159, 146, 150, 7, 7]).unwrap();
    let o = run(&["project-info", garbage.to_str().unwrap()], &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a FluoRender project"));
    let json = d.join("j.vrp");
    std::fs::write(&json, "{\"views\": []}").unwrap();
    let o = run(&["info", json.to_str().unwrap()], &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("JSON projects are not supported"));
    let xml = d.join("x.vrp");
    std::fs::write(&xml, "<?xml version=\"1.0\"?>\n<FluoRender>\n  <a>1</b>\n").unwrap();
    let o = run(&["project-info", xml.to_str().unwrap()], &[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("x.vrp:3:"),
        "{}",
        text(&o)
    );
    let ini = d.join("i.vrp");
    std::fs::write(
        &ini,
        "ver_major=2\nver_minor=24\nthis line is broken\n[data/volume]\nnum=0\n",
    )
    .unwrap();
    let o = run(&["project-info", ini.to_str().unwrap()], &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("i.vrp:3:"),
        "{}",
        text(&o)
    );
}
