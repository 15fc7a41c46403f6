//! The desktop's tools as commands: kernels and built-in filters on the current channel,
//! saving the scene as a project, rotation movies (headless and in the window under Xvfb).

use crate::support::{disk_assets, headless_gpu, read_png, run, scratch, skip_or_fail, text};
use fluorender::app::{AppCommand, AppState};
use fluorender::assets::Assets;
use fluorender::gpu::GlBackend;
use fluorender::render::volume_renderer::{RendererSettings, VolumeRenderer};
use fluorender::scene::Scene;
use fluorender::segment::selector::volume_of;
use fluorender::volume::Voxels;
use std::path::Path;
use std::sync::Arc;

/// Inverts the channel exactly: `VSCL − rint(v · VSCL)`.
const INVERT: &str = "#define DWL unsigned char
#define VSCL 255
const sampler_t samp = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_NEAREST;
__kernel void kernel_main(read_only image3d_t data, __global DWL* result,
                          unsigned int x, unsigned int y, unsigned int z)
{
    unsigned int i = get_global_id(0);
    unsigned int j = get_global_id(1);
    unsigned int k = get_global_id(2);
    float v = read_imagef(data, samp, (int4)(i, j, k, 1)).x;
    result[x*y*k + x*j + i] = (DWL)(VSCL - (int)rint(v * VSCL));
}
";

fn demo_state(channels: usize) -> (AppState, Assets) {
    let assets = disk_assets();
    let mut s = AppState::new(Scene::new(Vec::new()), [96, 96]);
    s.assets = assets.clone();
    s.apply(&AppCommand::LoadDemo { channels }, None, &assets, &mut None)
        .unwrap();
    (s, assets)
}

fn have_cl() -> bool {
    match fluorender::compute::open(None, &Assets::embedded()) {
        Ok(Some(_)) => true,
        _ => {
            skip_or_fail("no OpenCL device");
            false
        }
    }
}

fn u8s(v: &fluorender::volume::Volume) -> &[u8] {
    match &v.voxels {
        Voxels::U8(x) => x,
        _ => panic!("expected 8-bit voxels"),
    }
}

#[test]
fn a_kernel_makes_a_cl_channel_equal_to_the_reference() {
    if !have_cl() {
        return;
    }
    let (mut s, assets) = demo_state(2);
    s.apply(
        &AppCommand::SelectChannel { index: 1 },
        None,
        &assets,
        &mut None,
    )
    .unwrap();
    let o = s
        .apply(
            &AppCommand::RunKernel {
                source: INVERT.into(),
                name: "invert.cl".into(),
                channel: None,
            },
            None,
            &assets,
            &mut None,
        )
        .unwrap();
    assert_eq!(s.scene.channels.len(), 3, "{}", o.description);
    let src = volume_of(&s.scene.channels[1]);
    let out = volume_of(&s.scene.channels[2]);
    assert_eq!(s.scene.channels[2].name, "clone_01_CL");
    assert_eq!(out.dims, src.dims);
    let want: Vec<u8> = u8s(&src).iter().map(|v| 255 - v).collect();
    assert!(
        u8s(&out) == want.as_slice(),
        "the kernel's result is 255 − v"
    );
    // FluoRender's rules: the result is current, in the source's group, with its settings;
    // the source is hidden.
    assert_eq!(s.selected, 2);
    assert!(!s.scene.channels[1].settings.visible);
    let mut settings = s.scene.channels[1].settings.clone();
    settings.visible = true;
    assert_eq!(s.scene.channels[2].settings, settings);
    assert!(s
        .scene
        .groups
        .iter()
        .any(|g| g.channels.contains(&1) && g.channels.contains(&2)));
    assert!(s.modified);
    let r = s.kernel_report.as_ref().unwrap();
    assert!(r.ok && r.messages.is_empty(), "{r:?}");

    // A built-in on the `_CL` channel runs in place (FluoRender's rule), as the Rust reference.
    let before = volume_of(&s.scene.channels[2]);
    s.apply(
        &AppCommand::RunFilter {
            builtin: "max".into(),
            channel: None,
        },
        None,
        &assets,
        &mut None,
    )
    .unwrap();
    assert_eq!(s.scene.channels.len(), 3);
    let want = fluorender::compute::filter::rust::run_builtin(
        fluorender::compute::filter::BuiltinFilter::Max,
        &before,
    )
    .unwrap();
    assert!(volume_of(&s.scene.channels[2]).voxels == want);
    let bad = s.apply(
        &AppCommand::RunFilter {
            builtin: "blur".into(),
            channel: None,
        },
        None,
        &assets,
        &mut None,
    );
    assert!(format!("{:#}", bad.unwrap_err()).contains("morph-gradient"));
}

#[test]
fn a_kernel_that_does_not_build_reports_its_line_and_changes_nothing() {
    if !have_cl() {
        return;
    }
    let (mut s, assets) = demo_state(2);
    // Line 10 uses an undeclared name.
    let bad = INVERT.replace("float v = read", "float v = undeclared_q + read");
    assert!(bad.lines().nth(9).unwrap().contains("undeclared_q"));
    let sources: Vec<_> = s.scene.channels.iter().map(|c| c.source.clone()).collect();
    let e = s
        .apply(
            &AppCommand::RunKernel {
                source: bad,
                name: "my bad.cl".into(),
                channel: None,
            },
            None,
            &assets,
            &mut None,
        )
        .unwrap_err();
    let msg = format!("{e:#}");
    assert!(msg.contains("my bad.cl:10:"), "{msg}");
    let r = s.kernel_report.clone().unwrap();
    assert!(!r.ok);
    let first = r.messages.iter().find(|m| m.is_error()).unwrap();
    assert_eq!(first.line, 10, "{r:?}");
    assert!(first.text.contains("undeclared_q"), "{r:?}");
    assert!(r.summary.contains("line 10"), "{}", r.summary);
    assert_eq!(s.scene.channels.len(), 2, "nothing was added");
    // A device that is not there: reported the same way.
    s.cl_device = Some("no such device".into());
    let e = s
        .apply(
            &AppCommand::RunKernel {
                source: INVERT.into(),
                name: "invert.cl".into(),
                channel: None,
            },
            None,
            &assets,
            &mut None,
        )
        .unwrap_err();
    let r = s.kernel_report.clone().unwrap();
    assert!(!r.ok && r.messages.is_empty());
    assert!(
        r.summary.contains("no such device"),
        "{} / {e:#}",
        r.summary
    );
    assert_eq!(s.scene.channels.len(), 2);
    for (c, src) in s.scene.channels.iter().zip(&sources) {
        assert!(Arc::ptr_eq(&c.source, src));
        assert!(c.settings.visible);
    }
    assert!(!s.modified);
}

fn render(scene: &Scene, gpu: &fluorender::gpu::GpuContext) -> Vec<f32> {
    let st = RendererSettings {
        brick_size: 256,
        ..RendererSettings::default()
    };
    let mut r = VolumeRenderer::new(gpu, &disk_assets(), 96, 96, st).unwrap();
    assert!(r.render(gpu, scene).unwrap().done);
    r.base().read_rgba_f32()
}

fn opened(path: &Path) -> Scene {
    let mut p = fluorender::project::open(path).unwrap();
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    let l = p.load_scene();
    assert!(l.missing.is_empty(), "{:?}", l.missing);
    l.scene
}

#[test]
fn a_demo_scene_saved_as_a_project_opens_as_it_was() {
    let dir = scratch("tools-project");
    let (mut s, assets) = demo_state(3);
    for c in [
        AppCommand::SetProperty {
            channel: Some(1),
            property: "gamma".into(),
            value: serde_json::json!(1.7),
        },
        AppCommand::SetProperty {
            channel: Some(2),
            property: "mode".into(),
            value: serde_json::json!("mip"),
        },
        AppCommand::Orbit {
            dx: 30.0,
            dy: -20.0,
        },
        AppCommand::Zoom { factor: 1.3 },
    ] {
        s.apply(&c, None, &assets, &mut None).unwrap();
    }
    assert!(s.modified);
    let file = dir.join("demo.vrp");
    s.apply(
        &AppCommand::SaveProject { path: file.clone() },
        None,
        &assets,
        &mut None,
    )
    .unwrap();
    assert!(!s.modified, "a save clears the modified flag");
    let xml = std::fs::read_to_string(&file).unwrap();
    assert!(xml.contains("<ver_minor>34</ver_minor>"));
    assert!(
        xml.contains("<path>./demo_data/000_clone_00.nrrd</path>"),
        "demo channels are written next to the project, by relative path"
    );
    let b = opened(&file);
    let a = &s.scene;
    assert_eq!(a.channels.len(), b.channels.len());
    for (x, y) in a.channels.iter().zip(&b.channels) {
        assert_eq!(x.name, y.name);
        assert_eq!(x.settings, y.settings, "{}", x.name);
        assert_eq!(x.source.dims(), y.source.dims());
        assert!(volume_of(x).voxels == volume_of(y).voxels, "{}", x.name);
    }
    assert_eq!(format!("{:?}", a.groups), format!("{:?}", b.groups));
    let (ca, cb) = (&a.camera, &b.camera);
    assert_eq!(
        (ca.perspective, ca.scale, ca.obj_trans),
        (cb.perspective, cb.scale, cb.obj_trans)
    );
    for k in 0..4 {
        assert!(
            (ca.orientation[k] - cb.orientation[k]).abs() < 1e-9,
            "{ca:?} vs {cb:?}"
        );
    }
    assert_eq!((a.mix, a.background), (b.mix, b.background));

    // Opened through the app, a filtered channel added and saved elsewhere: the new channel
    // is written, the project's own files and unknown keys are kept.
    let with_unknown = xml.replacen(
        "</FluoRender>",
        "<movie_panel><x_rd>1</x_rd></movie_panel>\n</FluoRender>",
        1,
    );
    std::fs::write(&file, with_unknown).unwrap();
    let mut t = AppState::new(Scene::new(Vec::new()), [96, 96]);
    t.apply(
        &AppCommand::OpenProject { path: file.clone() },
        None,
        &assets,
        &mut None,
    )
    .unwrap();
    t.apply(
        &AppCommand::RunFilter {
            builtin: "binarize".into(),
            channel: Some(0),
        },
        None,
        &assets,
        &mut None,
    )
    .unwrap();
    let sub = dir.join("again");
    std::fs::create_dir_all(&sub).unwrap();
    let file2 = sub.join("again.vrp");
    t.apply(
        &AppCommand::SaveProject {
            path: file2.clone(),
        },
        None,
        &assets,
        &mut None,
    )
    .unwrap();
    let xml2 = std::fs::read_to_string(&file2).unwrap();
    assert!(xml2.contains("<x_rd>1</x_rd>"), "unknown keys are kept");
    assert!(xml2.contains("<path>./again_data/003_clone_00_CL.nrrd</path>"));
    assert!(!sub.join("again_data/000_clone_00.nrrd").exists());
    let c = opened(&file2);
    assert_eq!(c.channels.len(), 4);
    assert!(volume_of(&c.channels[3]).voxels == volume_of(&t.scene.channels[3]).voxels);
    // A filter in place on the saved `_CL` channel: the next save writes its voxels anew.
    t.apply(
        &AppCommand::RunFilter {
            builtin: "max".into(),
            channel: Some(3),
        },
        None,
        &assets,
        &mut None,
    )
    .unwrap();
    assert_eq!(t.scene.channels.len(), 4);
    t.apply(
        &AppCommand::SaveProject {
            path: file2.clone(),
        },
        None,
        &assets,
        &mut None,
    )
    .unwrap();
    let c = opened(&file2);
    assert_eq!(c.channels.len(), 4);
    assert!(volume_of(&c.channels[3]).voxels == volume_of(&t.scene.channels[3]).voxels);
    assert!(volume_of(&c.channels[0]).voxels == volume_of(&t.scene.channels[0]).voxels);

    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let ia = render(a, &gpu);
    let ib = render(&b, &gpu);
    assert!(ia.iter().any(|v| *v > 0.01), "the demo renders something");
    assert!(ia == ib, "the saved project renders as the scene did");
}

/// PNG frames differ from each other; the first is the start view.
fn check_movie(dir: &Path, start: &Path, frames: u32) {
    let shot = read_png(start);
    let imgs: Vec<_> = (0..frames)
        .map(|i| read_png(&dir.join(format!("frame_{i:04}.png"))))
        .collect();
    assert_eq!(imgs[0], shot, "frame 0 is the start orientation");
    for w in imgs.windows(2) {
        assert_eq!((w[0].0, w[0].1), (shot.0, shot.1));
        assert!(w[0].2 != w[1].2, "consecutive frames differ");
    }
    assert!(!dir.join(format!("frame_{frames:04}.png")).exists());
}

#[test]
fn a_headless_movie_turns_the_view_and_puts_the_camera_back() {
    let dir = scratch("tools-movie-headless");
    let movie = dir.join("frames");
    let script = serde_json::json!({
        "size": [80, 64],
        "actions": [
            { "action": "load-demo", "channels": 2 },
            { "action": "set-property", "channel": 0, "property": "sample_rate", "value": 0.5 },
            { "action": "set-property", "channel": 1, "property": "sample_rate", "value": 0.5 },
            { "action": "screenshot", "path": dir.join("start.png") },
            { "action": "export-movie", "dir": movie, "frames": 4, "degrees": 120, "axis": "x" },
            { "action": "screenshot", "path": dir.join("after.png") }
        ]
    });
    let file = dir.join("movie.json");
    std::fs::write(&file, serde_json::to_string(&script).unwrap()).unwrap();
    let o = run(&["script", file.to_str().unwrap()], &[]);
    if !o.status.success() {
        skip_or_fail(&format!("script failed: {}", text(&o)));
        return;
    }
    check_movie(&movie, &dir.join("start.png"), 4);
    assert_eq!(
        read_png(&dir.join("after.png")),
        read_png(&dir.join("start.png"))
    );

    // `render --movie`: the same rotation from the command line; frame 0 is the `-o` image.
    let movie2 = dir.join("render-frames");
    let first = dir.join("first.png");
    let o = run(
        &[
            "render",
            "--demo",
            "2",
            "--size",
            "80x64",
            "--sample-rate",
            "0.5",
            "-o",
            first.to_str().unwrap(),
            "--movie",
            movie2.to_str().unwrap(),
            "--frames",
            "3",
            "--degrees",
            "-90",
            "--axis",
            "z",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    check_movie(&movie2, &first, 3);
    let o = run(&["render", "--demo", "2", "--frames", "3"], &[]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "--frames needs --movie: {}",
        text(&o)
    );
}

#[test]
fn the_window_records_a_movie_runs_a_kernel_and_saves_the_project() {
    let Some(x) = crate::window::Xvfb::start() else {
        return;
    };
    let dir = scratch("tools-window");
    let movie = dir.join("frames");
    let project = dir.join("w.vrp");
    let script = serde_json::json!({
        "size": [96, 80],
        "actions": [
            { "action": "load-demo", "channels": 2 },
            { "action": "screenshot", "path": dir.join("start.png") },
            { "action": "export-movie", "dir": movie, "frames": 4, "degrees": 90 },
            { "action": "screenshot", "path": dir.join("after.png") },
            { "action": "show-panel", "panel": "kernel" },
            { "action": "run-kernel", "source": INVERT, "name": "invert.cl" },
            { "action": "save-project", "path": project },
            { "action": "window-screenshot", "path": dir.join("window.png") }
        ]
    });
    let file = dir.join("window.json");
    std::fs::write(&file, serde_json::to_string(&script).unwrap()).unwrap();
    let o = run(
        &[
            "--script",
            file.to_str().unwrap(),
            "--brick-size",
            "64",
            "--exit-after-frames",
            "3",
        ],
        &[("DISPLAY", x.display.as_str())],
    );
    if !o.status.success() {
        let t = text(&o);
        if t.contains("OpenCL") {
            skip_or_fail(&format!("no OpenCL device in the window run: {t}"));
        } else {
            panic!("the window script failed: {t}");
        }
        return;
    }
    check_movie(&movie, &dir.join("start.png"), 4);
    assert_eq!(
        read_png(&dir.join("after.png")),
        read_png(&dir.join("start.png")),
        "the camera is put back after the movie"
    );
    let s = opened(&project);
    assert_eq!(s.channels.len(), 3);
    assert_eq!(s.channels[2].name, "clone_00_CL");
    let src = volume_of(&s.channels[0]);
    let want: Vec<u8> = u8s(&src).iter().map(|v| 255 - v).collect();
    assert!(u8s(&volume_of(&s.channels[2])) == want.as_slice());
    assert!(dir.join("window.png").exists());
}
