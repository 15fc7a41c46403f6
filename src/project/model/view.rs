//! `/settings` (v2.24 `[memory settings]`) and the first view: its layer list (volumes and
//! groups), camera, mix, background, tone, fog and overlays; rulers are in
//! [`crate::project::rulers`].

use super::{euler_from_orientation, mix_from_id, orientation_from_euler, parse_quat};
use super::{Layer, ProjectGroup, ProjectSettings, ProjectView, ProjectVolume, Reader};
use super::{ScaleBar, Version, ViewOverlays, MAX_ITEMS};
use crate::project::tree::{fmt_f64, fmt_vec3, Tree};
use crate::scene::{MixMode, ToneMap};

fn b(v: bool) -> String {
    (v as u8).to_string()
}

pub(super) fn read_settings(r: &mut Reader, legacy: bool) -> ProjectSettings {
    let d = ProjectSettings::default();
    // HEAD reads /settings; v2.24 wrote [memory settings] (same key names). Prefer /settings.
    let sec = if r.tree.has_section("settings") || !legacy {
        "settings"
    } else {
        "memory settings"
    };
    let mut s = ProjectSettings {
        // 2.34 names it `stream rendering`; earlier versions `mem swap`.
        mem_swap: {
            let stream = r.bool(sec, "stream rendering");
            let swap = r.bool(sec, "mem swap");
            stream.or(swap).unwrap_or(d.mem_swap)
        },
        graphics_mem: r.f64(sec, "graphics mem").unwrap_or(d.graphics_mem),
        large_data_size: r.f64(sec, "large data size").unwrap_or(d.large_data_size),
        force_brick_size: r
            .i64(sec, "force brick size")
            .map_or(d.force_brick_size, |v| v.clamp(1, 1 << 16) as u32),
        up_time: r
            .i64(sec, "up time")
            .map_or(d.up_time, |v| v.clamp(0, 1 << 20) as u32),
        update_order: r
            .i64(sec, "update order")
            .map_or(d.update_order, |v| v.clamp(0, 16) as u32),
        inf_loop: r.bool(sec, "inf loop").unwrap_or(d.inf_loop),
        peeling_layers: r
            .i64(sec, "peeling layers")
            .map_or(d.peeling_layers, |v| v.clamp(1, 1024) as u32),
        mouse_int: r.bool(sec, "mouse int").unwrap_or(d.mouse_int),
    };
    if legacy {
        if let Some(p) = r.i64("views/0/properties", "peellayers") {
            s.peeling_layers = p.clamp(1, 1024) as u32;
        }
    }
    s
}

pub(super) fn write_settings(t: &mut Tree, s: &ProjectSettings) {
    let sec = "settings";
    t.set(sec, "mouse int", (s.mouse_int as u8).to_string());
    t.set(sec, "stream rendering", (s.mem_swap as u8).to_string());
    t.set(sec, "mem swap", (s.mem_swap as u8).to_string());
    t.set(sec, "graphics mem", fmt_f64(s.graphics_mem));
    t.set(sec, "large data size", fmt_f64(s.large_data_size));
    t.set(sec, "force brick size", s.force_brick_size.to_string());
    t.set(sec, "up time", s.up_time.to_string());
    t.set(sec, "update order", s.update_order.to_string());
    t.set(sec, "inf loop", (s.inf_loop as u8).to_string());
    t.set(sec, "peeling layers", s.peeling_layers.to_string());
}

/// The first view, and whether layers were left out (so the layer list is renumbered).
pub(super) fn read_view(
    r: &mut Reader,
    ver: Version,
    volumes: &[ProjectVolume],
) -> (ProjectView, bool) {
    let d = ProjectView::default();
    // The first view is read even when `[views] num` is absent (this program always writes
    // one), so a re-read project maps the same keys.
    let nviews = r.count("views", MAX_ITEMS);
    if nviews > 1 {
        r.warnings.push(format!(
            "the project has {nviews} views; the first is shown, the others' keys are kept as they are"
        ));
    }
    let mut dropped = false;
    let mut layers = Vec::new();
    let nl = r.count("views/0/layers", MAX_ITEMS);
    for j in 0..nl {
        let sec = format!("views/0/layers/{j}");
        let ty = r.i64(&sec, "type").unwrap_or(0);
        let name = r.string(&sec, "name").unwrap_or_default();
        match ty {
            2 => layers.push(Layer::Volume(name)),
            5 => {
                let vs = format!("{sec}/volumes");
                let n = r.count(&vs, MAX_ITEMS);
                let vols = (0..n)
                    .filter_map(|k| r.string(&vs, &format!("vol_{k}")))
                    .collect();
                layers.push(Layer::Group(ProjectGroup {
                    name,
                    id: r.i64(&sec, "id").unwrap_or(0),
                    visible: r.bool(&sec, "display").unwrap_or(true),
                    volumes: vols,
                    mix: r
                        .i64(&sec, "channel_mix_mode")
                        .and_then(mix_from_id)
                        .unwrap_or(MixMode::Composite),
                    tone: r.tone(&sec, ToneMap::identity()),
                    sync_vp: r.bool(&sec, "sync_vp").unwrap_or(false),
                }));
            }
            // Meshes, annotations, mesh groups: not handled by this program.
            _ => {
                dropped = true;
                r.warnings.push(format!(
                    "[{sec}] is a layer of type {ty} ({name:?}); only volumes (2) and volume groups (5) are read, it is left out"
                ))
            }
        }
    }
    // Old files: [views/0/volumes] name0…
    if nl == 0 && r.tree.has_section("views/0/volumes") {
        let n = r.count("views/0/volumes", MAX_ITEMS);
        for k in 0..n {
            if let Some(nm) = r.string("views/0/volumes", &format!("name{k}")) {
                layers.push(Layer::Volume(nm));
            }
        }
    }
    let has_list = r.tree.get("views/0/layers", "num").is_some()
        || r.tree.get("views/0/volumes", "num").is_some();
    if !has_list {
        // No layer list at all: every volume is its own layer.
        layers = volumes
            .iter()
            .map(|v| Layer::Volume(v.name.clone()))
            .collect();
    }
    let p = "views/0/properties";
    let mut cam = d.camera.clone();
    cam.perspective = r.bool(p, "persp").unwrap_or(false);
    cam.aov = r
        .f64(p, "aov")
        .and_then(|a| r.in_range(p, "aov", a, &crate::scene::range::AOV))
        .unwrap_or(cam.aov);
    let radius = r.f64(p, "radius").filter(|x| *x > 0.0);
    cam.radius = radius.unwrap_or(cam.radius);
    cam.near_clip = r.f64(p, "nearclip").unwrap_or(cam.radius / 1000.0);
    cam.far_clip = r.f64(p, "farclip").unwrap_or(cam.radius * 100.0);
    cam.scale = r.f64(p, "scale").filter(|x| *x > 0.0).unwrap_or(cam.scale);
    let rotation = r.vec3(p, "rotation").unwrap_or([0.0; 3]);
    let zero_quat = r.typed(p, "zero_quat", "a quaternion [x,y,z,w]", parse_quat);
    cam.orientation = orientation_from_euler(rotation, zero_quat);
    r.raw(p, "translation"); // derived: q·(0,0,distance) (§7.3)
    r.raw(p, "centereyedist");
    let center = r.vec3(p, "obj_center");
    if let Some(c) = center {
        cam.obj_center = c;
    }
    cam.obj_trans = r.vec3(p, "obj_trans").unwrap_or([0.0; 3]);
    let mut rot = r.vec3(p, "obj_rot").unwrap_or([0.0; 3]);
    if ver.needs_rot_fix() {
        rot[1] += 180.0;
        rot[2] += 180.0;
    }
    cam.obj_rot = rot;
    let mix_id = if ver.is_legacy() {
        r.i64(p, "volmethod")
    } else {
        r.i64(p, "channel_mix_mode")
            .or_else(|| r.i64(p, "volmethod"))
    };
    // Whichever of the two keys was not used is consumed too (see read_volume).
    r.raw(p, "volmethod");
    r.raw(p, "channel_mix_mode");
    let od = ScaleBar::default();
    let cam_mode = r.i64(p, "cam mode");
    let free = r.i64(p, "free");
    let overlays = ViewOverlays {
        scale_bar: ScaleBar {
            visible: r.bool(p, "disp_scale_bar").unwrap_or(od.visible),
            text_visible: r.bool(p, "disp_scale_bar_text").unwrap_or(od.text_visible),
            length: r.f64(p, "sb_length").unwrap_or(od.length),
            text: r.string(p, "sb_text").unwrap_or(od.text),
            num: r.string(p, "sb_num").unwrap_or(od.num),
            unit: r.i64(p, "sb_unit").unwrap_or(od.unit),
        },
        legend: r.bool(p, "draw_legend").unwrap_or(false),
        info_flags: r.i64(p, "draw_info").unwrap_or(0),
        camera_center: r.bool(p, "draw_camctr").unwrap_or(false),
        camera_mode: cam_mode.or(free).unwrap_or(0),
        pin_rotation_center: r.bool(p, "pin_rot_center").unwrap_or(false),
    };
    let head = ver.major > 2 || (ver.major == 2 && ver.minor >= 34.0);
    let rulers = crate::project::rulers::read_rulers(r, head);
    let view = ProjectView {
        rulers,
        camera_given: radius.is_some() || center.is_some(),
        zero_quat,
        overlays,
        layers,
        camera: cam,
        rotation,
        mix: mix_id.and_then(mix_from_id).unwrap_or(MixMode::Composite),
        background: r.vec3(p, "backgroundcolor").unwrap_or([0.0; 3]),
        tone: r.tone(p, ToneMap::default()),
        fog: crate::scene::Fog {
            enabled: r.bool(p, "fog").unwrap_or(false),
            intensity: r.f64(p, "fogintensity").unwrap_or(0.5),
        },
    };
    (view, dropped)
}

pub(super) fn write_view(t: &mut Tree, v: &ProjectView) {
    t.set("views", "num", "1");
    t.set("views/0/layers", "num", v.layers.len().to_string());
    for (j, l) in v.layers.iter().enumerate() {
        let sec = format!("views/0/layers/{j}");
        match l {
            Layer::Volume(name) => {
                t.set(&sec, "type", "2");
                t.set(&sec, "name", name.clone());
            }
            Layer::Group(g) => {
                t.set(&sec, "type", "5");
                t.set(&sec, "name", g.name.clone());
                t.set(&sec, "id", g.id.to_string());
                t.set(&sec, "display", b(g.visible));
                t.set(&sec, "gamma", fmt_vec3(g.tone.gamma));
                t.set(&sec, "brightness", fmt_vec3(g.tone.brightness));
                t.set(&sec, "hdr", fmt_vec3(g.tone.hdr));
                t.set(&sec, "sync_vp", b(g.sync_vp));
                t.set(&sec, "channel_mix_mode", g.mix.id().to_string());
                let vs = format!("{sec}/volumes");
                t.set(&vs, "num", g.volumes.len().to_string());
                for (k, n) in g.volumes.iter().enumerate() {
                    t.set(&vs, &format!("vol_{k}"), n.clone());
                }
            }
        }
    }
    let p = "views/0/properties";
    let c = &v.camera;
    t.set(p, "persp", b(c.perspective));
    t.set(p, "aov", fmt_f64(c.aov));
    t.set(p, "backgroundcolor", fmt_vec3(v.background));
    t.set(p, "channel_mix_mode", v.mix.id().to_string());
    t.set(p, "volmethod", v.mix.id().to_string());
    t.set(p, "fog", b(v.fog.enabled));
    t.set(p, "fogintensity", fmt_f64(v.fog.intensity));
    let eye = c.eye();
    t.set(p, "translation", fmt_vec3([eye.x, eye.y, eye.z]));
    let rotation = if orientation_from_euler(v.rotation, v.zero_quat) == c.orientation {
        v.rotation
    } else {
        euler_from_orientation(c.orientation, v.zero_quat)
    };
    t.set(p, "rotation", fmt_vec3(rotation));
    if let Some([x, y, z, w]) = v.zero_quat {
        t.set(p, "zero_quat", format!("[{x},{y},{z},{w}]"));
    }
    t.set(p, "centereyedist", fmt_f64(c.distance()));
    t.set(p, "scale", fmt_f64(c.scale));
    if v.camera_given {
        // Otherwise the scene fits them to the data when it is loaded (InitView).
        t.set(p, "radius", fmt_f64(c.radius));
        t.set(p, "obj_center", fmt_vec3(c.obj_center));
        t.set(p, "nearclip", fmt_f64(c.near_clip));
        t.set(p, "farclip", fmt_f64(c.far_clip));
    }
    t.set(p, "obj_trans", fmt_vec3(c.obj_trans));
    t.set(p, "obj_rot", fmt_vec3(c.obj_rot));
    t.set(p, "gamma", fmt_vec3(v.tone.gamma));
    t.set(p, "brightness", fmt_vec3(v.tone.brightness));
    t.set(p, "hdr", fmt_vec3(v.tone.hdr));
    let o = &v.overlays;
    t.set(p, "disp_scale_bar", b(o.scale_bar.visible));
    t.set(p, "disp_scale_bar_text", b(o.scale_bar.text_visible));
    t.set(p, "sb_length", fmt_f64(o.scale_bar.length));
    t.set(p, "sb_text", o.scale_bar.text.clone());
    t.set(p, "sb_num", o.scale_bar.num.clone());
    t.set(p, "sb_unit", o.scale_bar.unit.to_string());
    t.set(p, "draw_legend", b(o.legend));
    t.set(p, "draw_info", o.info_flags.to_string());
    t.set(p, "draw_camctr", b(o.camera_center));
    t.set(p, "cam mode", o.camera_mode.to_string());
    t.set(p, "free", o.camera_mode.to_string());
    t.set(p, "pin_rot_center", b(o.pin_rotation_center));
    crate::project::rulers::write_rulers(t, &v.rulers);
}
