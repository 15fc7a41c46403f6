//! Brush segmentation: occlusion, diffusion, modes, undo, extraction, auto-threshold, the
//! OpenCL kernels against the Rust reference (identical masks), failure cases, the command.

use crate::support::{disk_assets, run, scratch, skip_or_fail, text};
use fluorender::compute::{self, ComputeContext};
use fluorender::scene::{ChannelSettings, Scene, SceneChannel};
use fluorender::segment::bench::{dice, leaked, one_stroke, tube, two_spheres, Synthetic};
use fluorender::segment::paint::{BrushUnits, Stroke, StrokePoint};
use fluorender::segment::threshold::{self, AutoThreshold};
use fluorender::segment::{extract, BrushParams, SelectMode, Selector};
use fluorender::volume::brick::bricks;
use fluorender::volume::{Mask, Volume, VoxelBox, Voxels};
use std::sync::Arc;

/// PoCL 3.1 crashes in `clGetDeviceInfo` when several threads enumerate devices at once
/// (seen as SIGSEGV in `compute::open` with parallel tests), so opens are serialized here.
static OPEN: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn cl() -> Option<ComputeContext> {
    let _g = OPEN.lock().unwrap_or_else(|e| e.into_inner());
    compute::open(None, &disk_assets()).unwrap()
}

fn params(t: f64) -> BrushParams {
    BrushParams {
        threshold: t,
        ..BrushParams::default()
    }
}

fn spheres() -> Synthetic {
    two_spheres([48, 48, 40], 7.0, 128)
}

fn selector(s: &Synthetic) -> Selector {
    let mut sel = Selector::new(Arc::new(s.volume.clone()), ChannelSettings::default());
    sel.params = params(0.3);
    sel
}

#[test]
fn front_sphere_selected_back_sphere_not() {
    let s = spheres();
    let (m, _, r) = one_stroke(&s, params(0.3), 10, None).unwrap();
    let d = dice(&m, &s.truth);
    assert!(d > 0.8, "Dice {d}");
    assert_eq!(
        leaked(&m, &s.other),
        0,
        "the back sphere must stay unselected"
    );
    assert!(!r.dirty_box.is_empty() && r.dirty_box.fits_in(s.volume.dims));
    // Without the occlusion test the seeds go through both spheres.
    let no_hr = BrushParams {
        hidden_removal: false,
        ..params(0.3)
    };
    let (m2, _, _) = one_stroke(&s, no_hr, 10, None).unwrap();
    assert!(
        leaked(&m2, &s.other) > 0,
        "no occlusion test: back sphere seeded"
    );
    // Perspective: the same holds.
    let mut p = spheres();
    p.view.camera.perspective = true;
    let (m3, _, _) = one_stroke(&p, params(0.3), 10, None).unwrap();
    assert!(m3.selected() > 0);
    assert_eq!(leaked(&m3, &p.other), 0);
}

#[test]
fn diffusion_grows_with_iterations_and_fractional_values_appear() {
    let s = spheres();
    let (m0, _, _) = one_stroke(&s, params(0.3), 0, None).unwrap();
    let (m10, _, _) = one_stroke(&s, params(0.3), 10, None).unwrap();
    assert!(m10.selected() > m0.selected());
    assert!(dice(&m10, &s.truth) > dice(&m0, &s.truth));
    // The soft edge gives fractional mask values (scl_falloff 0.008).
    assert!(m10.data.iter().any(|&v| v > 0 && v < 255));
}

fn all_mode_scripts(s: &Synthetic) -> Vec<(Stroke, BrushParams)> {
    let base = s.stroke.clone();
    let mk = |mode: SelectMode| Stroke {
        mode,
        iterations: mode.default_iterations().min(10),
        ..base.clone()
    };
    let edge = BrushParams {
        edge_detect: true,
        gm_falloff: 0.2,
        ..params(0.3)
    };
    vec![
        (mk(SelectMode::Select), params(0.3)),
        (mk(SelectMode::Diffuse), params(0.2)),
        (mk(SelectMode::Erase), params(0.3)),
        (mk(SelectMode::Isolate), params(0.25)),
        (mk(SelectMode::Solid), params(0.3)),
        (mk(SelectMode::Select), edge),
        (mk(SelectMode::Invert), params(0.3)),
        (mk(SelectMode::Grow), params(0.3)),
        (mk(SelectMode::Flood), params(0.5)),
        (mk(SelectMode::All), params(0.3)),
        (mk(SelectMode::Clear), params(0.3)),
        (mk(SelectMode::Select), params(0.1)),
    ]
}

fn compare_backends(s: &Synthetic, settings: ChannelSettings, cl: &dyn Fn() -> ComputeContext) {
    let vol = Arc::new(s.volume.clone());
    let mut rs = Selector::new(vol.clone(), settings.clone());
    let mut cs = Selector::new(vol, settings);
    cs.use_opencl(cl()).unwrap();
    for (n, (stroke, p)) in all_mode_scripts(s).into_iter().enumerate() {
        rs.params = p;
        cs.params = p;
        let a = rs.apply(&s.view, &stroke).unwrap();
        let b = cs.apply(&s.view, &stroke).unwrap();
        let diff = rs
            .mask
            .data
            .iter()
            .zip(&cs.mask.data)
            .filter(|(x, y)| x != y)
            .count();
        assert_eq!(
            diff, 0,
            "{}: step {n} ({:?}): {diff} voxels differ between Rust and OpenCL",
            s.name, stroke.mode
        );
        assert_eq!(a.dirty_box, b.dirty_box, "step {n}");
    }
}

#[test]
fn opencl_masks_equal_the_rust_reference() {
    let Some(first) = cl() else {
        skip_or_fail("no OpenCL device");
        return;
    };
    drop(first);
    let make = || cl().unwrap();
    // u16, default view, default transfer function.
    compare_backends(&spheres(), ChannelSettings::default(), &make);
    // Rotated perspective view, a transfer function with thresholds, gamma and a boundary
    // term (gradient inside the TF and along the occlusion rays).
    let mut p = spheres();
    p.view.camera.perspective = true;
    p.view.camera.obj_rot = [20.0, -30.0, 0.0];
    let tf = ChannelSettings {
        gamma3d: 1.3,
        lo_thresh: 0.05,
        boundary: [0.02, 0.3, 0.6],
        offsets: [0.0, 0.9],
        ..ChannelSettings::default()
    };
    let c = p.stroke.points[0];
    p.stroke.points = vec![c, StrokePoint { x: c.x + 9.0, ..c }];
    compare_backends(&p, tf, &make);
    // u8 and f32 tubes, anisotropic spacing.
    for kind in ["u8", "f32"] {
        let mut t = tube([64, 48, 20], 3.0, 128);
        let v = &t.volume;
        t.volume.voxels = match kind {
            "u8" => Voxels::U8(
                (0..v.voxel_count())
                    .map(|i| (v.raw(i) / 16.0) as u8)
                    .collect(),
            ),
            _ => Voxels::F32(
                (0..v.voxel_count())
                    .map(|i| v.raw(i) as f32 / 10.0)
                    .collect(),
            ),
        };
        t.volume.max_value = fluorender::volume::default_max_value(&t.volume.voxels);
        t.volume.spacing = [1.0, 1.0, 2.0];
        compare_backends(&t, ChannelSettings::default(), &make);
    }
}

#[test]
fn histogram_and_auto_threshold_match_between_backends() {
    let s = spheres();
    let mut r = selector(&s);
    let head = r.head_threshold().unwrap();
    assert!(head > 0.0 && head < 1.0, "{head}");
    let h = fluorender::segment::rust::histogram(&s.volume, 128, s.volume.scalar_scale(), None);
    assert_eq!(h.iter().sum::<u64>() as usize, s.volume.voxel_count());
    assert_eq!(threshold::head_rule(&h), head);
    let paper = r
        .auto_threshold(AutoThreshold::Paper, &s.view, &s.stroke)
        .unwrap();
    assert!(paper > 0.0, "{paper}");
    let Some(c) = cl() else {
        skip_or_fail("no OpenCL device");
        return;
    };
    let mut o = selector(&s);
    o.use_opencl(c).unwrap();
    assert_eq!(o.head_threshold().unwrap(), head);
    assert_eq!(
        o.auto_threshold(AutoThreshold::Paper, &s.view, &s.stroke)
            .unwrap(),
        paper
    );
}

#[test]
fn undo_redo_and_mask_files() {
    let s = spheres();
    let mut sel = selector(&s);
    let empty = sel.mask.clone();
    sel.apply(&s.view, &s.stroke).unwrap();
    let one = sel.mask.clone();
    let erase = Stroke {
        mode: SelectMode::Erase,
        r2: 3.0,
        iterations: 1,
        ..s.stroke.clone()
    };
    let r = sel.apply(&s.view, &erase).unwrap();
    assert!(!r.dirty_box.is_empty());
    let two = sel.mask.clone();
    assert!(two.selected() < one.selected());
    assert_eq!(sel.undo(), Some(r.dirty_box));
    assert_eq!(sel.mask, one);
    sel.undo().unwrap();
    assert_eq!(sel.mask, empty);
    assert!(sel.undo().is_none());
    sel.redo().unwrap();
    sel.redo().unwrap();
    assert_eq!(sel.mask, two);
    // Deltas, not whole masks: far less than two full copies per step.
    assert!(sel.history.bytes() < 2 * 2 * s.volume.voxel_count());
    // Twenty-five strokes: the default keeps 20.
    for _ in 0..25 {
        sel.apply(&s.view, &erase).unwrap();
        sel.apply(&s.view, &s.stroke).unwrap();
    }
    assert_eq!(sel.history.undo_len(), 20);
    // Save and load .msk and .tif.
    let d = scratch("segment-mask");
    for name in ["m.msk", "m.tif"] {
        let p = d.join(name);
        fluorender::io::write_mask(&p, &sel.mask, s.volume.spacing).unwrap();
        let back = fluorender::io::read_mask(&p).unwrap();
        assert_eq!(back, sel.mask, "{name}");
    }
    let wrong = Mask::empty([2, 2, 2]);
    assert!(sel.set_mask(wrong).is_err());
}

#[test]
fn extract_and_delete() {
    let s = spheres();
    let (m, _, _) = one_stroke(&s, params(0.3), 10, None).unwrap();
    let e = extract::extract_selection(&s.volume, &m).unwrap();
    let d = extract::delete_selection(&s.volume, &m).unwrap();
    assert_eq!(e.name, "two_spheres_EXTRACTED");
    assert_eq!(d.name, "two_spheres_DELETED");
    assert!(matches!(e.voxels, Voxels::U16(_)), "max 4095 > 255: 16-bit");
    for i in 0..s.volume.voxel_count() {
        let w = m.data[i] as f64 / 255.0;
        assert_eq!(e.raw(i), (s.volume.raw(i) * w).round());
        assert_eq!(d.raw(i), (s.volume.raw(i) * (1.0 - w)).round());
    }
    // 8-bit source stays 8-bit; 16-bit with max ≤ 255 becomes 8-bit (FluoRender's
    // `CreateVolumeResult1`); float stays float. The same as `calc mask|delete`.
    let v8 = Volume::new("b", [2, 1, 1], Voxels::U8(vec![200, 100])).unwrap();
    let mk = Mask {
        dims: [2, 1, 1],
        data: vec![255, 0],
    };
    let e8 = extract::extract_selection(&v8, &mk).unwrap();
    assert_eq!(e8.voxels, Voxels::U8(vec![200, 0]));
    let v16 = Volume::new("c", [2, 1, 1], Voxels::U16(vec![200, 100])).unwrap();
    let e16 = extract::extract_selection(&v16, &mk).unwrap();
    assert_eq!(e16.voxels, Voxels::U8(vec![200, 0]));
    assert_eq!(
        e16,
        fluorender::analysis::calc::apply_mask(&v16, &mk).unwrap()
    );
    assert_eq!(
        extract::delete_selection(&v16, &mk).unwrap(),
        fluorender::analysis::calc::apply_inverted_mask(&v16, &mk).unwrap()
    );
    let vf = Volume::new("f", [2, 1, 1], Voxels::F32(vec![0.5, 2.0])).unwrap();
    assert_eq!(
        extract::delete_selection(&vf, &mk).unwrap().voxels,
        Voxels::F32(vec![0.0, 2.0])
    );
    // Into a scene: new channel with the source's settings, source hidden, same group.
    let settings = ChannelSettings {
        gamma3d: 1.5,
        ..ChannelSettings::default()
    };
    let mut scene = Scene::new(vec![SceneChannel {
        name: "two_spheres".into(),
        source: Arc::new(s.volume.clone()),
        settings: settings.clone(),
    }]);
    let i = extract::add_to_scene(&mut scene, 0, &s.volume, &m, false).unwrap();
    assert_eq!(scene.channels[i].name, "two_spheres_EXTRACTED");
    assert_eq!(scene.channels[i].settings, settings);
    assert!(!scene.channels[0].settings.visible);
    assert!(scene.groups[0].channels.contains(&i));
    let j = extract::add_to_scene(&mut scene, 0, &s.volume, &m, true).unwrap();
    assert_eq!(scene.channels[j].name, "two_spheres_DELETED");
    let k = extract::add_to_scene(&mut scene, j, &d, &m, true).unwrap();
    assert_eq!(k, j, "deleting from a _DELETED channel works in place");
    assert_eq!(scene.channels[k].name, "two_spheres_DELETED");
}

#[test]
fn where_the_method_fails() {
    let s = spheres();
    let dims = s.volume.dims;
    // Stroke over empty space: nothing selected.
    let mut empty = s.stroke.clone();
    empty.points = vec![StrokePoint {
        x: 5.0,
        y: 5.0,
        pressure: 1.0,
    }];
    let mut sel = selector(&s);
    let r = sel.apply(&s.view, &empty).unwrap();
    assert_eq!(r.selected, 0);
    // Threshold 1: nothing above it.
    let (m1, _, _) = one_stroke(&s, params(1.0), 10, None).unwrap();
    assert_eq!(m1.selected(), 0);
    // Threshold 0: everything with intensity under the outer disc (background included):
    // the leak, bounded by the disc, and the back sphere seeds stay rejected by occlusion
    // only where the front sphere hides them.
    let (m0, _, _) = one_stroke(&s, params(0.0), 40, None).unwrap();
    assert!(
        m0.selected() > 3 * s.truth.selected(),
        "g ≈ 1 everywhere leaks"
    );
    // Strokes outside the view and the volume: no change, empty dirty box.
    let mut out = s.stroke.clone();
    out.points = vec![StrokePoint {
        x: -500.0,
        y: 1e6,
        pressure: 1.0,
    }];
    let mut sel2 = selector(&s);
    let r = sel2.apply(&s.view, &out).unwrap();
    assert_eq!(r.selected, 0);
    assert!(r.dirty_box.is_empty() && r.work_box.is_empty());
    // Non-finite points are skipped, not a crash.
    out.points.push(StrokePoint {
        x: f64::NAN,
        y: 3.0,
        pressure: 1.0,
    });
    sel2.apply(&s.view, &out).unwrap();
    // A brush larger than the view: everything visible may be selected, no panic.
    let mut huge = s.stroke.clone();
    huge.r1 = 2000.0;
    huge.r2 = 4000.0;
    let mut sel3 = selector(&s);
    let r = sel3.apply(&s.view, &huge).unwrap();
    assert_eq!(r.work_box, VoxelBox::whole(dims));
    // The front sphere is selected whole. The back sphere leaks in: where the seed disc
    // covers the silhouette edge, the occluder's rim is as dim as the hidden sphere's (noise
    // decides), a few hidden voxels pass the occlusion test, and diffusion floods the hidden
    // sphere from them. Documented in segment/mod.rs; the normal-size stroke does not leak.
    let recall = sel3
        .mask
        .data
        .iter()
        .zip(&s.truth.data)
        .filter(|(m, t)| **m > 0 && **t > 0)
        .count() as f64
        / s.truth.selected() as f64;
    assert!(recall > 0.95, "{recall}");
    assert!(leaked(&sel3.mask, &s.other) > 0);
    // Invalid radius is an error, not a panic.
    let mut bad = s.stroke.clone();
    bad.r1 = f64::NAN;
    assert!(sel3.apply(&s.view, &bad).is_err());
}

#[test]
fn tiny_flat_and_huge_inputs_do_not_crash() {
    use fluorender::scene::Camera;
    use fluorender::segment::ViewSpec;
    for dims in [[1u32, 1, 1], [32, 32, 1], [1, 16, 9]] {
        let n = dims.iter().map(|&d| d as usize).product::<usize>();
        let vol = Volume::new(
            "t",
            dims,
            Voxels::U8((0..n).map(|i| (i * 37 % 256) as u8).collect()),
        )
        .unwrap();
        let view = ViewSpec {
            camera: Camera::fit(dims, [1.0; 3]),
            width: 40,
            height: 30,
        };
        let mut sel = Selector::new(Arc::new(vol), ChannelSettings::default());
        sel.params = params(0.1);
        for mode in [
            SelectMode::Select,
            SelectMode::Erase,
            SelectMode::Grow,
            SelectMode::Invert,
            SelectMode::Diffuse,
            SelectMode::Solid,
        ] {
            let st = Stroke {
                mode,
                r1: 3.0,
                r2: 1e9,
                units: BrushUnits::Screen,
                points: vec![
                    StrokePoint {
                        x: 20.0,
                        y: 15.0,
                        pressure: 1.0,
                    },
                    StrokePoint {
                        x: 22.0,
                        y: 16.0,
                        pressure: 0.5,
                    },
                ],
                iterations: 3,
            };
            let r = sel.apply(&view, &st).unwrap();
            assert!(r.iterations <= fluorender::segment::MAX_ITERATIONS);
            assert!(r.dirty_box.is_empty() || r.dirty_box.fits_in(dims));
        }
    }
}

#[test]
fn the_work_box_loses_nothing() {
    // PaintBoxes: restricting the passes to the voxels that can project into the painted
    // rectangle must give exactly the mask of running them on the whole volume.
    use fluorender::segment::field::{work_box, Field};
    use fluorender::segment::paint::PaintBuffer;
    for (rot, persp) in [
        ([0.0, 0.0, 0.0], false),
        ([25.0, -40.0, 10.0], false),
        ([-15.0, 60.0, 0.0], true),
    ] {
        let mut s = spheres();
        s.view.camera.obj_rot = rot;
        s.view.camera.perspective = persp;
        let c = s.stroke.points[0];
        let mut paint = PaintBuffer::new(s.view.width, s.view.height);
        let st = Stroke {
            points: vec![
                c,
                StrokePoint {
                    x: c.x + 12.0,
                    y: c.y - 7.0,
                    pressure: 1.0,
                },
            ],
            ..s.stroke.clone()
        };
        paint.stamp_stroke(&st, 0.1, true, false, 1.0).unwrap();
        let v = &s.volume;
        let m = s.view.camera.pixel_from_voxel(
            v.dims,
            v.spacing,
            [1.0; 3],
            s.view.width,
            s.view.height,
        );
        let rect = paint.bounds(0.45).unwrap();
        let wb = work_box(v.dims, &m, rect);
        assert!(wb.voxel_count() < v.voxel_count(), "{wb:?}");
        let p = params(0.3).derive(None);
        let run = |work| {
            let f = Field::new(
                v,
                &ChannelSettings::default(),
                &s.view.camera,
                &paint,
                SelectMode::Select,
                p,
                true,
                work,
            );
            let mut mask = Mask::empty(v.dims);
            fluorender::segment::rust::run(&f, &mut mask, 10, true);
            mask
        };
        let a = run(wb);
        let b = run(VoxelBox::whole(v.dims));
        assert!(a.selected() > 0);
        assert_eq!(a, b, "rot {rot:?} persp {persp}");
    }
}

#[test]
fn a_scene_channel_is_segmented_from_its_source() {
    use fluorender::segment::selector::volume_of;
    use fluorender::volume::demo::DemoAtlas;
    let atlas = DemoAtlas::with_channels(2);
    let scene = Scene::demo(&atlas);
    let v = volume_of(&scene.channels[1]);
    let full = atlas.channel(1).to_full(atlas.dims);
    assert_eq!(v.voxels, full);
    assert_eq!(v.dims, atlas.dims);
    let sel = Selector::for_channel(&scene.channels[1]);
    assert_eq!(sel.settings, scene.channels[1].settings);
    assert_eq!(sel.mask.dims, atlas.dims);
}

#[test]
fn structures_on_volume_and_brick_borders() {
    // A tube running through the whole width crosses every brick border of a 16-voxel
    // bricking; one stroke along it selects it on both sides of each border (no seams: the
    // passes run on the whole channel), and touching the volume border does not wrap.
    let mut t = tube([64, 48, 20], 3.0, 128);
    let (m, _, _) = one_stroke(&t, params(0.3), 20, None).unwrap();
    let dims = t.volume.dims;
    let col = |x: u32| -> usize {
        (0..dims[2])
            .flat_map(|z| (0..dims[1]).map(move |y| (y, z)))
            .filter(|&(y, z)| m.data[t.volume.index(x, y, z)] > 0)
            .count()
    };
    for b in bricks(dims, 16) {
        let x = b.voxels.offset[0];
        if x > 8 && x < dims[0] - 8 {
            assert!(col(x - 1) > 0 && col(x) > 0, "seam at x = {x}");
        }
    }
    assert!(dice(&m, &t.truth) > 0.7, "{}", dice(&m, &t.truth));
    // A sphere cut by the volume's +x border (and -z border).
    let s = two_spheres([40, 40, 30], 6.0, 128);
    let mut cut = s.volume.clone();
    let mut truth = Mask::empty(cut.dims);
    if let Voxels::U16(v) = &mut cut.voxels {
        for z in 0..30u32 {
            for y in 0..40u32 {
                for x in 0..40u32 {
                    let d = ((x as f64 + 0.5 - 39.0).powi(2)
                        + (y as f64 + 0.5 - 20.0).powi(2)
                        + (z as f64 + 0.5 - 29.0).powi(2))
                    .sqrt();
                    let i = ((z * 40 + y) * 40 + x) as usize;
                    v[i] = if d < 6.0 { 3000 } else { 150 };
                    truth.data[i] = if d < 6.0 { 255 } else { 0 };
                }
            }
        }
    }
    t.volume = cut;
    t.truth = truth;
    t.view = s.view.clone();
    let p = fluorender::segment::bench::pixel_of(&t.view, &t.volume, [38.0, 20.0, 29.0]);
    t.stroke = Stroke {
        mode: SelectMode::Select,
        r1: 3.0,
        r2: 20.0,
        units: BrushUnits::Screen,
        points: vec![StrokePoint {
            x: p[0],
            y: p[1],
            pressure: 1.0,
        }],
        iterations: 20,
    };
    let (m, _, _) = one_stroke(&t, params(0.3), 20, None).unwrap();
    assert!(dice(&m, &t.truth) > 0.8, "{}", dice(&m, &t.truth));
    assert_eq!(m.data[t.volume.index(0, 20, 29)], 0, "no wrap to x = 0");
}

#[test]
fn data_units_scale_with_zoom() {
    let s = spheres();
    let mut st = s.stroke.clone();
    st.units = BrushUnits::Data;
    st.r1 = 3.0;
    st.r2 = 9.0;
    let mut a = selector(&s);
    let ra = a.apply(&s.view, &st).unwrap();
    let mut zoomed = s.view.clone();
    zoomed.camera.scale = 2.0;
    let mut b = selector(&s);
    // The same data radius covers twice the pixels at zoom 2: the work box stays similar in
    // voxels (it is a data-space brush).
    let rb = b.apply(&zoomed, &st).unwrap();
    let w = |r: &fluorender::segment::StrokeReport| r.work_box.size[0] as i64;
    assert!(
        (w(&ra) - w(&rb)).abs() <= 3,
        "{:?} vs {:?}",
        ra.work_box,
        rb.work_box
    );
}

#[test]
fn segment_command_writes_mask_extract_and_summary() {
    let d = scratch("segment-cmd");
    let script = d.join("strokes.json");
    std::fs::write(
        &script,
        r#"{"strokes":[
            {"mode":"select","r1":8,"r2":30,"points":[[256,256,1.0],[270,250]],"threshold":"auto"},
            {"mode":"erase","r2":5,"points":[[256,256]]},
            {"op":"undo"}
        ]}"#,
    )
    .unwrap();
    let mask = d.join("m.msk");
    let ex = d.join("e.tif");
    for backend in ["rust", "opencl"] {
        let o = run(
            &[
                "segment",
                "--demo",
                "2",
                "--channel",
                "1",
                "--strokes",
                script.to_str().unwrap(),
                "-o",
                mask.to_str().unwrap(),
                "--extract",
                ex.to_str().unwrap(),
                "--backend",
                backend,
            ],
            &[],
        );
        if backend == "opencl" && !o.status.success() && cl().is_none() {
            skip_or_fail("no OpenCL device");
            continue;
        }
        assert!(o.status.success(), "{}", text(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["backend"], backend);
        assert_eq!(v["steps"].as_array().unwrap().len(), 3);
        assert!(v["steps"][0]["auto_threshold"]["value"].as_f64().is_some());
        assert!(v["threshold_used"].as_f64().is_some());
        assert!(v["ms"]["strokes"].as_f64().is_some());
        let m = fluorender::io::read_mask(&mask).unwrap();
        assert_eq!(m.dims, [256, 256, 128]);
        assert_eq!(m.selected() as u64, v["selected_voxels"].as_u64().unwrap());
        let e = fluorender::io::read_volume(&ex, None, None).unwrap();
        assert_eq!(e.dims, m.dims);
    }
    // A bad script is a clear error naming the file.
    std::fs::write(&script, r#"{"strokes":[{"mode":"paint"}]}"#).unwrap();
    let o = run(
        &[
            "segment",
            "--demo",
            "1",
            "--strokes",
            script.to_str().unwrap(),
            "-o",
            mask.to_str().unwrap(),
        ],
        &[],
    );
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("strokes.json"),
        "{}",
        text(&o)
    );
}

#[test]
fn segment_command_on_a_file_with_a_starting_mask_and_delete() {
    let d = scratch("segment-file");
    let s = spheres();
    let input = d.join("spheres.tif");
    fluorender::io::write_volume(&input, &s.volume).unwrap();
    // The stroke over the front sphere, in pixels of a 128×128 view (as in `render`).
    let p = s.stroke.points[0];
    let script = d.join("s.json");
    std::fs::write(
        &script,
        format!(
            r#"[{{"mode":"select","r1":{},"r2":{},"points":[[{},{}]],"threshold":0.3}}]"#,
            s.stroke.r1, s.stroke.r2, p.x, p.y
        ),
    )
    .unwrap();
    let start = d.join("start.msk");
    let mut m0 = Mask::empty(s.volume.dims);
    m0.data[0] = 200; // a voxel the stroke does not touch survives
    fluorender::io::write_mask(&start, &m0, s.volume.spacing).unwrap();
    let out = d.join("out.nrrd");
    let del = d.join("del.tif");
    let o = run(
        &[
            "segment",
            input.to_str().unwrap(),
            "--size",
            "128x128",
            "--strokes",
            script.to_str().unwrap(),
            "--mask",
            start.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--delete",
            del.to_str().unwrap(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", text(&o));
    let m = fluorender::io::read_mask(&out).unwrap();
    let (want, _, _) = one_stroke(&s, params(0.3), 10, None).unwrap();
    assert_eq!(m.data[0], 200);
    assert_eq!(
        &m.data[1..],
        &want.data[1..],
        "same mask as the library on the same view"
    );
    let dv = fluorender::io::read_volume(&del, None, None).unwrap();
    assert_eq!(dv.dims, s.volume.dims);
    // The strokes' pixels are `render`'s pixels: its voxel → pixel matrix for this file and
    // view is the one the brush used.
    let png = d.join("view.png");
    let o = run(
        &[
            "render",
            input.to_str().unwrap(),
            "--size",
            "128x128",
            "-o",
            png.to_str().unwrap(),
            "--json",
        ],
        &[],
    );
    if o.status.success() {
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let m: Vec<f64> = v["pixel_from_voxel"][0]["matrix"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let want = s
            .view
            .camera
            .pixel_from_voxel(s.volume.dims, s.volume.spacing, [1.0; 3], 128, 128)
            .to_cols_array();
        for (a, b) in m.iter().zip(want) {
            assert!((a - b).abs() < 1e-9, "{m:?} vs {want:?}");
        }
    } else {
        skip_or_fail(&format!("render failed (no GL?): {}", text(&o)));
    }
    // Usage errors: no input, a channel that does not exist.
    let o = run(&["segment", "--strokes", "x.json", "-o", "m.msk"], &[]);
    assert!(!o.status.success());
    let o = run(
        &[
            "segment",
            "--demo",
            "1",
            "--channel",
            "5",
            "--strokes",
            script.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

#[test]
fn the_benchmark_runs_quickly_and_writes_json_and_chart() {
    let out = scratch("segment-bench");
    let v = fluorender::segment::bench::run(&out, true, &cl).unwrap();
    assert_eq!(v["suite"], "brush");
    assert_eq!(v["sweep"].as_array().unwrap().len(), 2 * 9);
    assert!(v["speed"]["results"][0]["median_ms"].as_f64().unwrap() > 0.0);
    let svg = std::fs::read_to_string(out.join("brush_accuracy.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("Dice"));
    assert!(out.join("brush.json").exists());
}

/// The accuracy-vs-speed sweep and the speed benchmark (a benchmark, not a timed test):
/// `cargo test --release brush_benchmark -- --ignored --nocapture` writes
/// `target/bench-brush/brush.json` and `brush_accuracy.svg`.
#[test]
#[ignore]
fn brush_benchmark() {
    let out = crate::support::repo().join("target").join("bench-brush");
    std::fs::create_dir_all(&out).unwrap();
    let v = fluorender::segment::bench::run(&out, false, &cl).unwrap();
    println!("{}", serde_json::to_string_pretty(&v["speed"]).unwrap());
}

/// Only the speed benchmark: `cargo test --release brush_speed -- --ignored --nocapture`.
#[test]
#[ignore]
fn brush_speed() {
    let v = fluorender::segment::bench::speed_benchmark(6, &cl).unwrap();
    for r in v["results"].as_array().unwrap() {
        println!(
            "{}: median {:.1} ms, stages {}",
            r["backend"],
            r["median_ms"].as_f64().unwrap(),
            r["stages_ms"]
        );
    }
}

#[test]
fn the_brush_sees_the_display_scaling() {
    // The spheres lie along z; turned 90° about y they sit side by side on screen. With a
    // display scaling of 2 in z the front sphere's centre lands where the scaled matrix puts it,
    // and a stroke there selects it only when the selector applies the same scaling.
    let mut s = spheres();
    s.view.camera.obj_rot = [0.0, 90.0, 0.0];
    s.view.camera.obj_center = [24.0, 24.0, 40.0];
    let scaling = [1.0, 1.0, 2.0];
    let m = s
        .view
        .camera
        .pixel_from_voxel(s.volume.dims, s.volume.spacing, scaling, 128, 128);
    let p = m * glam::DVec4::new(24.0, 24.0, 40.0 * 0.72, 1.0);
    let mut stroke = s.stroke.clone();
    stroke.points[0].x = p.x / p.w;
    stroke.points[0].y = p.y / p.w;
    let run_with = |scaling: [f64; 3]| {
        let settings = ChannelSettings {
            scaling,
            ..ChannelSettings::default()
        };
        let mut sel = Selector::new(Arc::new(s.volume.clone()), settings);
        sel.params = params(0.3);
        sel.apply(&s.view, &stroke).unwrap();
        sel.mask.clone()
    };
    let with = run_with(scaling);
    let without = run_with([1.0; 3]);
    let (dw, dn) = (dice(&with, &s.truth), dice(&without, &s.truth));
    eprintln!("Dice with scaling {dw:.3}, without {dn:.3}");
    assert!(dw > 0.7, "scaled brush missed the sphere: Dice {dw}");
    assert_eq!(leaked(&with, &s.other), 0);
    assert!(dn < 0.3, "the unscaled brush should miss: Dice {dn}");
}

/// `segment --extract/--delete` type their results as FluoRender's `CreateVolumeResult1`
/// (16-bit if the source's max > 255, else 8-bit) and give what `calc mask|delete` give on
/// the mask the command wrote.
#[test]
fn segment_extract_and_delete_are_8_or_16_bit_by_max_like_calc() {
    let d = scratch("segment-extract-type");
    let s = spheres();
    let Voxels::U16(v) = &s.volume.voxels else {
        panic!("two_spheres is 16-bit")
    };
    // The same spheres with max 4095 and scaled to max ≤ 255 (still 16-bit samples).
    let mut low = Volume::new(
        "low",
        s.volume.dims,
        Voxels::U16(v.iter().map(|&x| x / 16).collect()),
    )
    .unwrap();
    low.spacing = s.volume.spacing;
    assert!(s.volume.max_value > 255.0 && low.max_value <= 255.0);
    let p = s.stroke.points[0];
    let script = d.join("s.json");
    std::fs::write(
        &script,
        format!(
            r#"[{{"mode":"select","r1":{},"r2":{},"points":[[{},{}]],"threshold":0.3}}]"#,
            s.stroke.r1, s.stroke.r2, p.x, p.y
        ),
    )
    .unwrap();
    for (vol, want16) in [(&s.volume, true), (&low, false)] {
        let input = d.join(format!("{}.tif", vol.name));
        fluorender::io::write_volume(&input, vol).unwrap();
        let (mask, ex, del) = (d.join("m.msk"), d.join("e.tif"), d.join("x.nrrd"));
        let o = run(
            &[
                "segment",
                input.to_str().unwrap(),
                "--size",
                "128x128",
                "--strokes",
                script.to_str().unwrap(),
                "-o",
                mask.to_str().unwrap(),
                "--extract",
                ex.to_str().unwrap(),
                "--delete",
                del.to_str().unwrap(),
            ],
            &[],
        );
        assert!(o.status.success(), "{}", text(&o));
        let m = fluorender::io::read_mask(&mask).unwrap();
        assert!(m.selected() > 100, "the stroke selected {}", m.selected());
        let src = fluorender::io::read_volume(&input, None, None).unwrap();
        let e = fluorender::io::read_volume(&ex, None, None).unwrap();
        let x = fluorender::io::read_volume(&del, None, None).unwrap();
        for (r, want) in [
            (
                &e,
                fluorender::analysis::calc::apply_mask(&src, &m).unwrap(),
            ),
            (
                &x,
                fluorender::analysis::calc::apply_inverted_mask(&src, &m).unwrap(),
            ),
        ] {
            assert_eq!(matches!(r.voxels, Voxels::U16(_)), want16, "{}", vol.name);
            assert_eq!(r.voxels, want.voxels, "{}", vol.name);
        }
    }
}

#[test]
fn occluded_seeds_keep_the_old_mask_value_in_perspective_too() {
    // 2.34 discards an occluded seed's fragment in ortho and perspective alike: a mask value
    // already there stays (≤ 2.33 wrote 0 in perspective).
    for persp in [false, true] {
        let mut s = spheres();
        s.view.camera.perspective = persp;
        let mut m = Mask::empty(s.volume.dims);
        for (v, &o) in m.data.iter_mut().zip(&s.other.data) {
            if o > 0 {
                *v = 77;
            }
        }
        let mut st = s.stroke.clone();
        st.iterations = 0;
        let mut masks = Vec::new();
        for use_cl in [false, persp] {
            let mut sel = selector(&s);
            if use_cl {
                let Some(c) = cl() else { continue };
                sel.use_opencl(c).unwrap();
            }
            sel.set_mask(m.clone()).unwrap();
            sel.apply(&s.view, &st).unwrap();
            let behind = |want: u8| {
                s.other
                    .data
                    .iter()
                    .zip(&sel.mask.data)
                    .filter(|(o, v)| **o > 0 && **v == want)
                    .count()
            };
            assert_eq!(behind(0), 0, "persp {persp}: occluded seeds were zeroed");
            assert!(behind(77) > 0, "persp {persp}: the old values stay");
            assert!(sel.mask.data.contains(&255), "the front is seeded");
            masks.push(sel.mask.data);
        }
        if masks.len() == 2 {
            assert_eq!(masks[0], masks[1], "OpenCL and Rust differ in perspective");
        }
    }
}

#[test]
fn the_occlusion_ray_samples_the_nearest_voxel() {
    use fluorender::scene::Camera;
    use fluorender::segment::ViewSpec;
    // A bright slab (z 4..8) behind a one-voxel sheet (z 16) just above the seed threshold
    // in tf, seen obliquely. FluoRender binds the brick GL_NEAREST for the brush: every ray
    // from the slab meets the sheet's cell at full value, after a dark gap, so no slab voxel
    // is seeded. (Trilinear samples between voxel centres would see the sheet dimmed below
    // the threshold on most rays.)
    let n = 24u32;
    let mut v = vec![0u8; (n * n * n) as usize];
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let i = ((z * n + y) * n + x) as usize;
                v[i] = match z {
                    4..=7 => 255,
                    16 => 178, // tf = (178/255)^(1/0.7) = 0.60 > √0.3 = 0.548
                    _ => 0,
                };
            }
        }
    }
    let vol = Arc::new(Volume::new("slab", [n, n, n], Voxels::U8(v)).unwrap());
    let mut camera = Camera::fit([n, n, n], [1.0; 3]);
    camera.obj_rot = [20.0, 25.0, 0.0];
    let view = ViewSpec {
        camera,
        width: 128,
        height: 128,
    };
    let stroke = Stroke {
        mode: SelectMode::Select,
        r1: 60.0,
        r2: 60.0,
        units: BrushUnits::Screen,
        points: vec![
            StrokePoint {
                x: 64.0,
                y: 64.0,
                pressure: 1.0,
            },
            StrokePoint {
                x: 65.0,
                y: 64.0,
                pressure: 1.0,
            },
        ],
        iterations: 0,
    };
    let centre = |z: std::ops::Range<u32>, mask: &Mask| {
        let mut c = 0;
        for z in z {
            for y in 9..15 {
                for x in 9..15 {
                    c += usize::from(mask.data[((z * n + y) * n + x) as usize] > 0);
                }
            }
        }
        c
    };
    let mut masks = Vec::new();
    for use_cl in [false, true] {
        let mut sel = Selector::new(vol.clone(), ChannelSettings::default());
        sel.params = params(0.3);
        if use_cl {
            let Some(c) = cl() else { continue };
            sel.use_opencl(c).unwrap();
        }
        sel.apply(&view, &stroke).unwrap();
        assert_eq!(centre(4..8, &sel.mask), 0, "slab seeded behind the sheet");
        assert_eq!(centre(16..17, &sel.mask), 36, "the sheet is seeded");
        masks.push(sel.mask.data.clone());
        // Without the occlusion test the slab is seeded: the stroke covers it.
        sel.params.hidden_removal = false;
        sel.apply(&view, &stroke).unwrap();
        assert_eq!(centre(4..8, &sel.mask), 4 * 36);
    }
    if masks.len() == 2 {
        assert_eq!(masks[0], masks[1], "OpenCL and Rust differ");
    }
}

#[test]
fn passes_are_truncated_and_use_the_radii_in_brush_units() {
    use fluorender::segment::iterations;
    // m_iter = int(iter_num · max(1, (r2 − r1)/200)): 10 · 1.65 = 16.5 → 16.
    assert_eq!(iterations(10, 0.0, 330.0), 16);
    assert_eq!(iterations(3, 50.0, 10.0), 3);
    assert_eq!(iterations(10, 0.0, 399.9), 19);
    // Radii in data units: the count does not follow the zoom (FluoRender measures
    // m_brush_radius2 − m_brush_radius1 as set, not in pixels).
    let s = spheres();
    for zoom in [1.0, 3.0] {
        let mut view = s.view.clone();
        view.camera.scale = zoom;
        let mut sel = selector(&s);
        let st = Stroke {
            r1: 5.0,
            r2: 335.0,
            units: BrushUnits::Data,
            iterations: 10,
            ..s.stroke.clone()
        };
        let r = sel.apply(&view, &st).unwrap();
        assert_eq!(r.iterations, 16, "zoom {zoom}");
    }
}
