//! The project model: what a `.vrp` says, mapped to the scene's types (§7.2–§7.4), and back.
//!
//! Reading marks every key it consumes; whatever is left (UI panels, movie settings, keys of
//! newer versions) is kept in [`Project::unknown`] and written back on save, so a round trip
//! loses nothing. Saving writes FluoRender 2.34's XML layout with HEAD keys.

use super::tree::{fmt_f64, fmt_vec3, parse_bool, parse_f64, parse_i64, parse_vec3, Container};
use super::tree::{normalize, normalize_path, BadLine, Tree};
use crate::scene::{Camera, ChannelSettings, ColorMode, MixMode, RenderMode, ToneMap};
use glam::{DQuat, EulerRot};
use std::collections::HashSet;
use std::path::PathBuf;

/// The version that wrote a project (`ver_major`, `ver_minor`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Version {
    /// `ver_major` (1 when absent).
    pub major: i64,
    /// `ver_minor` as a number (`24`, `24.3`, `34`).
    pub minor: f64,
}

impl Version {
    /// FluoRender ≤ 2.24: the enums and keys of §7.4 need remapping.
    pub fn is_legacy(&self) -> bool {
        self.major < 2 || (self.major == 2 && self.minor < 25.0)
    }
    /// Before 2.24.3: v2.24 applied a hidden `Ry(180)·Rz(180)` (HEAD adds it to `obj_rot`).
    pub fn needs_rot_fix(&self) -> bool {
        self.major <= 2 && self.minor < 24.3
    }
}

/// Streaming and memory settings (`/settings`; v2.24 `[memory settings]`), HEAD defaults.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ProjectSettings {
    /// Streaming (bricked, budgeted) rendering on (`mem swap`, default false).
    pub mem_swap: bool,
    /// Graphics memory budget in MB (`graphics mem`, default 1000).
    pub graphics_mem: f64,
    /// Data larger than this many MB (of voxels ÷ 1.04e6, §12.10) stream (`large data size`, 1000).
    pub large_data_size: f64,
    /// Largest brick edge (`force brick size`, default 128).
    pub force_brick_size: u32,
    /// Milliseconds per streamed frame (`up time`, default 100).
    pub up_time: u32,
    /// Brick order: 0 back-to-front (`update order`, default 0).
    pub update_order: u32,
    /// Redraw forever while streaming (`inf loop`, default false).
    pub inf_loop: bool,
    /// Depth-peeling layers (`peeling layers`, default 1; v2.24 view `peellayers`).
    pub peeling_layers: u32,
    /// Lower quality while the mouse moves (`mouse int`, default true).
    pub mouse_int: bool,
}

impl Default for ProjectSettings {
    fn default() -> Self {
        Self {
            mem_swap: false,
            graphics_mem: 1000.0,
            large_data_size: 1000.0,
            force_brick_size: 128,
            up_time: 100,
            update_order: 0,
            inf_loop: false,
            peeling_layers: 1,
            mouse_int: true,
        }
    }
}

impl ProjectSettings {
    /// The brick edge the renderer should use (8..=2048).
    pub fn brick_size(&self) -> u32 {
        self.force_brick_size.clamp(8, 2048)
    }
    /// The texture budget in MiB when streaming is on; `None` = the renderer's default.
    pub fn gpu_memory_mb(&self) -> Option<f64> {
        (self.mem_swap && self.graphics_mem > 0.0).then_some(self.graphics_mem)
    }
}

/// HEAD's per-feature switches of a volume (`… enable` keys, default on). A switched-off feature
/// is neutral in the scene ([`ProjectVolume::scene_settings`]) but its values are kept.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Enables {
    /// `3dgamma enable`.
    pub gamma3d: bool,
    /// `boundary enable`.
    pub boundary: bool,
    /// `minmax enable` (low/high offset).
    pub minmax: bool,
    /// `threshold enable`.
    pub threshold: bool,
    /// `luminance enable`.
    pub luminance: bool,
}

impl Default for Enables {
    fn default() -> Self {
        Self {
            gamma3d: true,
            boundary: true,
            minmax: true,
            threshold: true,
            luminance: true,
        }
    }
}

/// One `[data/volume/i]` entry.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ProjectVolume {
    /// Display name (links the volume to layers and groups).
    pub name: String,
    /// `path` as written in the file.
    pub path: String,
    /// The file found for it (§7.1), once resolved.
    pub resolved: Option<PathBuf>,
    /// Where it was looked for.
    pub searched: Vec<String>,
    /// Channel inside a multi-channel file (`cur_chan`; old `tiff_chan` is 1-based).
    pub cur_chan: usize,
    /// Time point (`cur_time`).
    pub cur_time: usize,
    /// `reader_type` (2 = TIFF).
    pub reader_type: i64,
    /// `time_id` (default `_T`).
    pub time_id: String,
    /// Voxel spacing from the project (`res`), overriding the file's.
    pub spacing: Option<[f64; 3]>,
    /// HEAD clip planes in voxels (`clip_xneg, clip_xpos, clip_yneg, …`), applied once the
    /// data's size is known.
    pub clip_voxels: Option<[f64; 6]>,
    /// Size in voxels, once the data was read.
    pub dims: Option<[u32; 3]>,
    /// Mask file (`mask`).
    pub mask: Option<String>,
    /// HEAD feature switches.
    pub enables: Enables,
    /// Render settings (HEAD numbering; legacy values already converted).
    pub settings: ChannelSettings,
}

impl ProjectVolume {
    /// The settings the scene uses: switched-off features neutral, HEAD voxel clip planes
    /// normalized by `dims`.
    pub fn scene_settings(&self) -> ChannelSettings {
        let mut s = self.settings.clone();
        let e = self.enables;
        if !e.gamma3d {
            s.gamma3d = 1.0;
        }
        if !e.boundary {
            s.boundary[0] = 0.0;
        }
        if !e.minmax {
            s.offsets = [0.0, 1.0];
        }
        if !e.threshold {
            s.lo_thresh = 0.0;
            s.hi_thresh = 1.0;
        }
        if !e.luminance {
            s.luminance = 1.0;
        }
        s.clip = self.effective_clip();
        s
    }

    /// The clip box, normalized: the voxel planes when known and not equal to the normalized ones.
    pub fn effective_clip(&self) -> [f64; 6] {
        match (self.clip_voxels, self.dims) {
            (Some(v), Some(d)) => {
                let n: [f64; 6] = std::array::from_fn(|i| v[i] / d[i / 2].max(1) as f64);
                let same = n
                    .iter()
                    .zip(self.settings.clip.iter())
                    .all(|(a, b)| (a - b).abs() <= 1e-9);
                if same {
                    self.settings.clip
                } else {
                    n
                }
            }
            _ => self.settings.clip,
        }
    }
}

/// A group layer (`type = 5`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ProjectGroup {
    /// Display name.
    pub name: String,
    /// Group id counter (`id`).
    pub id: i64,
    /// Drawn (`display`).
    pub visible: bool,
    /// Names of its volumes in group order.
    pub volumes: Vec<String>,
    /// Mix mode of the group (`channel_mix_mode`; v2.24 groups have none: composite).
    pub mix: MixMode,
    /// Group 2-D adjustment.
    pub tone: ToneMap,
    /// Volume properties synchronized in the group (`sync_vp`).
    pub sync_vp: bool,
}

/// One entry of a view's layer list.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub enum Layer {
    /// A single volume (`type = 2`), by name.
    Volume(String),
    /// A volume group (`type = 5`).
    Group(ProjectGroup),
}

/// The scale bar of a view (`disp_scale_bar`, `sb_*`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ScaleBar {
    /// Drawn (`disp_scale_bar`, default false).
    pub visible: bool,
    /// Its text drawn (`disp_scale_bar_text`, default false).
    pub text_visible: bool,
    /// Length in `unit` (`sb_length`, default 50).
    pub length: f64,
    /// Text (`sb_text`, default `50 μm`).
    pub text: String,
    /// Number shown (`sb_num`, default `50`).
    pub num: String,
    /// Unit: 0 nm, 1 µm, 2 mm (`sb_unit`, default 1).
    pub unit: i64,
}

impl Default for ScaleBar {
    fn default() -> Self {
        Self {
            visible: false,
            text_visible: false,
            length: 50.0,
            text: "50 μm".into(),
            num: "50".into(),
            unit: 1,
        }
    }
}

/// What a view draws over the volumes, and its camera mode (not used by the renderer yet).
/// Defaults: all off, camera mode 0.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ViewOverlays {
    /// Scale bar.
    pub scale_bar: ScaleBar,
    /// Legend drawn (`draw_legend`, default false).
    pub legend: bool,
    /// Info text bit flags (`draw_info`, default 0).
    pub info_flags: i64,
    /// Camera centre drawn (`draw_camctr`, default false).
    pub camera_center: bool,
    /// Camera mode: 0 orbit, 1 free flight (`free` in v2.24, `cam mode` later; default 0).
    pub camera_mode: i64,
    /// Rotation centre pinned (`pin_rot_center`, default false).
    pub pin_rotation_center: bool,
}

/// A view (`[views/0]`): its layers and properties.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ProjectView {
    /// Layers in list order.
    pub layers: Vec<Layer>,
    /// The camera (§7.3), `obj_rot` legacy-fixed.
    pub camera: Camera,
    /// The camera's Euler angles as read (`rotation`), written back while the orientation
    /// still equals them.
    pub rotation: [f64; 3],
    /// View mix mode (`channel_mix_mode`; v2.24 `volmethod`).
    pub mix: MixMode,
    /// Background colour.
    pub background: [f64; 3],
    /// View 2-D adjustment.
    pub tone: ToneMap,
    /// Depth attenuation.
    pub fog: crate::scene::Fog,
    /// Scale bar, legend, info text, camera mode.
    pub overlays: ViewOverlays,
    /// HEAD's `zero_quat` (the camera's base orientation), when the file has one.
    pub zero_quat: Option<[f64; 4]>,
    /// Whether the file gave the scene radius or rotation centre; when neither, the scene's
    /// camera is fitted to the first volume (FluoRender's `InitView`).
    pub camera_given: bool,
    /// Rulers (`[views/0/rulers]`), points in world (physical) coordinates.
    pub rulers: Vec<super::rulers::ProjectRuler>,
}

impl Default for ProjectView {
    fn default() -> Self {
        Self {
            layers: Vec::new(),
            camera: Camera::fit([1, 1, 1], [1.0; 3]),
            rotation: [0.0; 3],
            mix: MixMode::Composite,
            background: [0.0; 3],
            tone: ToneMap::default(),
            fog: crate::scene::Fog::default(),
            overlays: ViewOverlays::default(),
            zero_quat: None,
            camera_given: false,
            rulers: Vec::new(),
        }
    }
}

/// A whole project.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Project {
    /// The file it was read from (paths resolve against its folder).
    pub file: PathBuf,
    /// Its container format.
    pub container: Container,
    /// Writer version.
    pub version: Version,
    /// Memory/streaming settings.
    pub settings: ProjectSettings,
    /// Volumes in `[data/volume]` order.
    pub volumes: Vec<ProjectVolume>,
    /// The first view (FluoRender files hold one per render view; more are kept as unknown keys).
    pub view: ProjectView,
    /// Every key not mapped above, written back on save.
    #[serde(skip)]
    pub unknown: Tree,
    /// Problems found while reading (bad values, missing data files), for the user.
    pub warnings: Vec<String>,
    /// Lines the INI parser could not read.
    pub bad_lines: Vec<BadLine>,
}

/// Key lookups that remember what was consumed.
pub(super) struct Reader<'a> {
    pub(super) tree: &'a Tree,
    pub(super) used: HashSet<(String, String)>,
    warnings: Vec<String>,
}

impl<'a> Reader<'a> {
    pub(super) fn raw(&mut self, sec: &str, key: &str) -> Option<&'a str> {
        let (p, k) = (normalize_path(sec), normalize(key));
        let v = self.tree.get_normalized(&p, &k)?;
        self.used.insert((p, k));
        Some(v)
    }
    fn typed<T>(
        &mut self,
        sec: &str,
        key: &str,
        what: &str,
        f: fn(&str) -> Option<T>,
    ) -> Option<T> {
        let v = self.raw(sec, key)?;
        let r = f(v);
        if r.is_none() {
            self.warnings.push(format!(
                "[{sec}] {key}={v:?} is not {what}; using the default"
            ));
        }
        r
    }
    pub(super) fn f64(&mut self, sec: &str, key: &str) -> Option<f64> {
        self.typed(sec, key, "a number", parse_f64)
    }
    pub(super) fn i64(&mut self, sec: &str, key: &str) -> Option<i64> {
        self.typed(sec, key, "an integer", parse_i64)
    }
    pub(super) fn bool(&mut self, sec: &str, key: &str) -> Option<bool> {
        self.typed(sec, key, "0 or 1", parse_bool)
    }
    pub(super) fn vec3(&mut self, sec: &str, key: &str) -> Option<[f64; 3]> {
        self.typed(sec, key, "three numbers", parse_vec3)
    }
    pub(super) fn string(&mut self, sec: &str, key: &str) -> Option<String> {
        self.raw(sec, key).map(str::to_string)
    }
    fn tone(&mut self, sec: &str, dflt: ToneMap) -> ToneMap {
        ToneMap {
            gamma: self.vec3(sec, "gamma").unwrap_or(dflt.gamma),
            brightness: self.vec3(sec, "brightness").unwrap_or(dflt.brightness),
            hdr: self.vec3(sec, "hdr").unwrap_or(dflt.hdr),
        }
    }
    pub(super) fn count(&mut self, sec: &str, cap: usize) -> usize {
        let n = self.i64(sec, "num").unwrap_or(0).max(0) as usize;
        if n > cap {
            self.warnings
                .push(format!("[{sec}] num={n} is more than {cap}; reading {cap}"));
        }
        n.min(cap)
    }
}

fn mix_from_id(id: i64) -> Option<MixMode> {
    match id {
        1 => Some(MixMode::Layered),
        2 => Some(MixMode::Depth),
        3 => Some(MixMode::Composite),
        _ => None,
    }
}

fn color_mode_from_id(id: i64) -> Option<ColorMode> {
    match id {
        0 => Some(ColorMode::Disabled),
        1 => Some(ColorMode::SingleColor),
        2 => Some(ColorMode::Colormap),
        3 => Some(ColorMode::Component),
        _ => None,
    }
}

fn color_mode_id(m: ColorMode) -> i64 {
    match m {
        ColorMode::Disabled => 0,
        ColorMode::SingleColor => 1,
        ColorMode::Colormap => 2,
        ColorMode::Component => 3,
    }
}

/// HEAD `RenderMode` ids: 1 Standard, 2 Mip.
fn render_mode_id(m: RenderMode) -> i64 {
    match m {
        RenderMode::Dvr => 1,
        RenderMode::Mip => 2,
    }
}

/// FluoRender's `Quaternion::FromEuler(rx, ry, rz)` (degrees; x pitch, y heading, z bank):
/// `q = Ry(heading) · Rx(pitch) · Rz(bank)`, then `q_cam = q · zero_quat` (§7.3).
fn fluo_quat(r: [f64; 3], zero: Option<[f64; 4]>) -> DQuat {
    let q = DQuat::from_euler(
        EulerRot::YXZ,
        r[1].to_radians(),
        r[0].to_radians(),
        r[2].to_radians(),
    );
    match zero {
        Some([x, y, z, w]) => q * DQuat::from_xyzw(x, y, z, w).normalize(),
        None => q,
    }
}

/// The scene camera's orientation for FluoRender's `rotation` (and `zero_quat`). FluoRender
/// places the eye at `(−q)·(0,0,d)·q` (`−q` is the conjugate), i.e. rotated by `q⁻¹`; the scene
/// camera rotates by its orientation, so the orientation is `q⁻¹`.
pub fn orientation_from_euler(r: [f64; 3], zero: Option<[f64; 4]>) -> [f64; 4] {
    let q = fluo_quat(r, zero).conjugate();
    [q.x, q.y, q.z, q.w]
}

/// The inverse of [`orientation_from_euler`]: FluoRender's `rotation` angles (degrees).
pub fn euler_from_orientation(o: [f64; 4], zero: Option<[f64; 4]>) -> [f64; 3] {
    let mut q = DQuat::from_xyzw(o[0], o[1], o[2], o[3])
        .normalize()
        .conjugate();
    if let Some([x, y, z, w]) = zero {
        q *= DQuat::from_xyzw(x, y, z, w).normalize().conjugate();
    }
    let (h, p, b) = q.to_euler(EulerRot::YXZ);
    [p.to_degrees(), h.to_degrees(), b.to_degrees()]
}

/// Parses a quaternion `[x,y,z,w]` (FluoRender's `operator<<`) or `x y z w`.
fn parse_quat(v: &str) -> Option<[f64; 4]> {
    let t = v.trim();
    let t = t
        .strip_prefix('[')
        .and_then(|s| s.strip_suffix(']'))
        .unwrap_or(t);
    let n: Vec<f64> = t
        .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
        .filter(|p| !p.is_empty())
        .map(str::parse::<f64>)
        .collect::<Result<_, _>>()
        .ok()?;
    match n.as_slice() {
        [x, y, z, w]
            if n.iter().all(|c| c.is_finite()) && (x * x + y * y + z * z + w * w) > 1e-12 =>
        {
            Some([*x, *y, *z, *w])
        }
        _ => None,
    }
}

/// Most volumes / layers a project may list (a guard against absurd `num` values).
const MAX_ITEMS: usize = 10_000;

impl Project {
    /// Maps a parsed tree. `file` is where it came from; nothing is read from disk here.
    pub fn from_tree(tree: &Tree, file: PathBuf, container: Container) -> Self {
        let mut r = Reader {
            tree,
            used: HashSet::new(),
            warnings: Vec::new(),
        };
        let version = Version {
            major: r.i64("", "ver_major").unwrap_or(1),
            minor: r.f64("", "ver_minor").unwrap_or(0.0),
        };
        r.raw("", "ticks");
        let legacy = version.is_legacy();
        let settings = read_settings(&mut r, legacy);
        let nvol = r.count("data/volume", MAX_ITEMS);
        let mut volumes = Vec::with_capacity(nvol.min(1024));
        let mut absent = Vec::new();
        for i in 0..nvol {
            let sec = format!("data/volume/{i}");
            if !tree.has_section(&sec) {
                absent.push(i);
                continue;
            }
            volumes.push(read_volume(&mut r, &sec, i, version));
        }
        if let Some(first) = absent.first() {
            r.warnings.push(format!(
                "[data/volume] lists {nvol} volumes but {} of their sections are missing (first [data/volume/{first}]); the others are read",
                absent.len()
            ));
        }
        let (view, dropped_layers) = read_view(&mut r, version, &volumes);
        let mut unknown = Tree::new();
        for s in tree.sections() {
            // Layer and volume sections are renumbered on save when one was left out: then
            // what is not mapped there is dropped (a warning said so).
            if (s.entries.is_empty() && !s.path.is_empty())
                || (dropped_layers && s.path.starts_with("views/_0/layers/"))
                // Ruler sections keep their unknown keys with the ruler (renumbered on save).
                || s.path.starts_with("views/_0/rulers/")
                || (!absent.is_empty() && s.path.starts_with("data/volume/"))
            {
                continue;
            }
            for (k, v) in &s.entries {
                if !r.used.contains(&(s.path.clone(), k.clone())) {
                    unknown.set(&s.path, k, v.clone());
                }
            }
        }
        let mut warnings = r.warnings;
        if version.major > 2 || (version.major == 2 && version.minor > 34.0) {
            warnings.push(format!(
                "written by FluoRender {}.{}, newer than 2.34: keys this version does not know are kept as they are",
                version.major, version.minor
            ));
        }
        Project {
            file,
            container,
            version,
            settings,
            volumes,
            view,
            unknown,
            warnings,
            bad_lines: Vec::new(),
        }
    }

    /// The 2.34 XML layout of this project (HEAD keys; unknown keys appended where they were).
    pub fn to_tree(&self, project_dir: &std::path::Path) -> Tree {
        let mut t = Tree::new();
        t.set("", "ver_major", "2");
        t.set("", "ver_minor", "34");
        t.set("", "ticks", (self.volumes.len().max(1)).to_string());
        write_settings(&mut t, &self.settings);
        t.ensure_section("data");
        t.set("data/volume", "num", self.volumes.len().to_string());
        for (i, v) in self.volumes.iter().enumerate() {
            write_volume(&mut t, &format!("data/volume/{i}"), v, project_dir);
        }
        write_view(&mut t, &self.view);
        for s in self.unknown.sections() {
            for (k, v) in &s.entries {
                if t.get_normalized(&s.path, k).is_none() {
                    t.set(&s.path, k, v.clone());
                }
            }
        }
        t
    }
}

fn read_settings(r: &mut Reader, legacy: bool) -> ProjectSettings {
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

fn write_settings(t: &mut Tree, s: &ProjectSettings) {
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

fn read_volume(r: &mut Reader, sec: &str, index: usize, ver: Version) -> ProjectVolume {
    let legacy = ver.is_legacy();
    let name = r
        .string(sec, "name")
        .unwrap_or_else(|| format!("volume {index}"));
    let path = r.string(sec, "path").unwrap_or_default();
    let cur_chan = match r.i64(sec, "cur_chan") {
        Some(c) => c.max(0) as usize,
        None => r
            .i64(sec, "tiff_chan")
            .map_or(0, |c| (c - 1).max(0) as usize),
    };
    let cur_time = r.i64(sec, "cur_time").unwrap_or(0).max(0) as usize;
    let reader_type = r.i64(sec, "reader_type").unwrap_or(0);
    let time_id = r.string(sec, "time_id").unwrap_or_else(|| "_T".into());
    let p = format!("{sec}/properties");
    let d = ChannelSettings::default();
    let mut s = ChannelSettings::default();
    let mut e = Enables::default();
    if let Some(v) = r.bool(&p, "display") {
        s.visible = v;
    }
    s.gamma3d = r.f64(&p, "3dgamma").unwrap_or(d.gamma3d);
    s.lo_thresh = r.f64(&p, "left_thresh").unwrap_or(d.lo_thresh);
    s.hi_thresh = r.f64(&p, "right_thresh").unwrap_or(d.hi_thresh);
    s.soft_thresh = r.f64(&p, "soft_thresh").unwrap_or(d.soft_thresh);
    s.color = r.vec3(&p, "color").unwrap_or(d.color);
    r.raw(&p, "hsv"); // a UI cache of `color`
    let mask_color = r.vec3(&p, "mask_color");
    let mask_set = r.bool(&p, "mask_color_set").unwrap_or(false);
    s.mask_color = if mask_set { mask_color } else { None };
    s.alpha_enabled = r.bool(&p, "enable_alpha").unwrap_or(d.alpha_enabled);
    s.alpha = r.f64(&p, "alpha").unwrap_or(d.alpha);
    s.shading = r.bool(&p, "shading").unwrap_or(d.shading);
    s.sample_rate =
        r.f64(&p, "samplerate")
            .map_or(d.sample_rate, |v| if ver.major < 2 { v / 5.0 } else { v });
    let res = r.vec3(&p, "res");
    let spacing = r.vec3(&p, "spacing");
    let spacing = res.or(spacing);
    for k in ["b_res", "s_res", "base_spacing", "spacing_scale"] {
        r.raw(&p, k);
    }
    s.tone = r.tone(&p, d.tone);
    s.colormap_inv = r.f64(&p, "colormap_inv").unwrap_or(d.colormap_inv);
    if let (Some(lo), Some(hi)) = (
        r.f64(&p, "colormap_lo_value"),
        r.f64(&p, "colormap_hi_value"),
    ) {
        s.colormap_range = [lo, hi];
    }
    s.alpha_power = r.f64(&p, "alpha_power").unwrap_or(d.alpha_power);
    s.invert = r.bool(&p, "inv").unwrap_or(d.invert);
    s.noise_reduction = r.bool(&p, "noise_red").unwrap_or(d.noise_reduction);
    s.shadow = r.bool(&p, "shadow").unwrap_or(d.shadow);
    s.shadow_intensity = r.f64(&p, "shadow_darkness").unwrap_or(d.shadow_intensity);
    // The ≤ 2.24 material: drives the renderer's legacy shading model (also kept in files this
    // program writes, where HEAD ignores it).
    let material: Vec<Option<f64>> = ["ambient", "diffuse", "specular", "shininess"]
        .iter()
        .map(|k| r.f64(&p, k))
        .collect();
    if material.iter().all(Option::is_some) {
        s.legacy_shading = Some(std::array::from_fn(|i| material[i].unwrap_or(0.0)));
    }
    s.legend = r.bool(&p, "legend").unwrap_or(d.legend);
    // Normalized clip planes (v2.24 and our own files); HEAD's voxel planes below.
    let mut clip = d.clip;
    for (i, k) in ["x1_val", "x2_val", "y1_val", "y2_val", "z1_val", "z2_val"]
        .iter()
        .enumerate()
    {
        if let Some(v) = r.f64(&p, k) {
            clip[i] = v.abs();
        }
    }
    s.clip = clip;
    let keys = [
        "clip_xneg",
        "clip_xpos",
        "clip_yneg",
        "clip_ypos",
        "clip_zneg",
        "clip_zpos",
    ];
    let cv: Vec<Option<f64>> = keys.iter().map(|k| r.f64(&p, k)).collect();
    let clip_voxels = if cv.iter().all(Option::is_some) {
        Some(std::array::from_fn(|i| cv[i].unwrap_or(0.0)))
    } else {
        None
    };
    let mask = r.string(&p, "mask").filter(|m| !m.is_empty());
    // HEAD keys (also present in files this program writes).
    e.gamma3d = r.bool(&p, "3dgamma enable").unwrap_or(true);
    e.boundary = r.bool(&p, "boundary enable").unwrap_or(true);
    e.minmax = r.bool(&p, "minmax enable").unwrap_or(true);
    e.threshold = r.bool(&p, "threshold enable").unwrap_or(true);
    e.luminance = r.bool(&p, "luminance enable").unwrap_or(true);
    let scaling = r.vec3(&p, "scaling");
    let scl = r.vec3(&p, "scl");
    s.scaling = scaling.or(scl).unwrap_or(d.scaling);
    if legacy {
        // §7.4: renumbered enums and replaced keys.
        let mode = r.i64(&p, "mode").unwrap_or(0);
        s.render_mode = if mode == 1 || mode == 3 {
            RenderMode::Mip
        } else {
            RenderMode::Dvr
        };
        if mode == 2 || mode == 3 {
            s.color = [1.0; 3];
        }
        s.main_mode = match r.i64(&p, "colormap_mode").unwrap_or(0) {
            1 => ColorMode::Colormap,
            _ => ColorMode::SingleColor,
        };
        s.colormap = match r.i64(&p, "colormap").unwrap_or(0) {
            k if k <= 0 => 0,
            k => (k + 1).min(8) as u32,
        };
        s.colormap_proj = match r.i64(&p, "colormap_proj").unwrap_or(0) {
            1 => 2,
            2 => 3,
            3 => 4,
            4 => 8,
            5 => 9,
            _ => 1,
        };
        let contrast = r.f64(&p, "contrast").unwrap_or(1.0);
        s.offsets = [0.0, contrast];
        let boundary = r.f64(&p, "boundary").unwrap_or(0.0);
        s.boundary[0] = boundary;
        if let Some(ambient) = material[0] {
            s.shading_params[0] = (2.0 - ambient).clamp(0.0, 1.0);
        }
        s.luminance = 1.0;
        if r.i64(&p, "depth_ovrd") == Some(2) {
            s.mix_override = Some(MixMode::Depth);
        }
        // HEAD keys have no place in a legacy file; consumed so a re-read maps the same keys.
        for k in [
            "main color mode",
            "mask color mode",
            "boundary low",
            "boundary high",
            "boundary max",
            "low offset",
            "high offset",
            "luminance",
            "shading_strength",
            "shading_shine",
            "channel_mix_mode",
        ] {
            r.raw(&p, k);
        }
    } else {
        if let Some(m) = r.i64(&p, "mode") {
            s.render_mode = if m == 2 {
                RenderMode::Mip
            } else {
                RenderMode::Dvr
            };
        }
        let cm_mode = r.i64(&p, "colormap_mode");
        s.main_mode = match r.i64(&p, "main color mode").and_then(color_mode_from_id) {
            Some(m) => m,
            None if cm_mode == Some(1) => ColorMode::Colormap,
            None => d.main_mode,
        };
        s.mask_mode = r
            .i64(&p, "mask color mode")
            .and_then(color_mode_from_id)
            .unwrap_or(d.mask_mode);
        s.colormap = r
            .i64(&p, "colormap")
            .map_or(d.colormap, |c| c.clamp(0, 8) as u32);
        s.colormap_proj = r
            .i64(&p, "colormap_proj")
            .map_or(d.colormap_proj, |c| c.clamp(0, 11) as u32);
        s.boundary = [
            r.f64(&p, "boundary low").unwrap_or(d.boundary[0]),
            r.f64(&p, "boundary high").unwrap_or(d.boundary[1]),
            r.f64(&p, "boundary max").unwrap_or(d.boundary[2]),
        ];
        s.offsets = [
            r.f64(&p, "low offset").unwrap_or(d.offsets[0]),
            r.f64(&p, "high offset").unwrap_or(d.offsets[1]),
        ];
        s.luminance = r.f64(&p, "luminance").unwrap_or(d.luminance);
        s.shading_params = [
            r.f64(&p, "shading_strength").unwrap_or(d.shading_params[0]),
            r.f64(&p, "shading_shine").unwrap_or(d.shading_params[1]),
        ];
        s.mix_override = r.i64(&p, "channel_mix_mode").and_then(mix_from_id);
    }
    ProjectVolume {
        name,
        path,
        resolved: None,
        searched: Vec::new(),
        cur_chan,
        cur_time,
        reader_type,
        time_id,
        spacing,
        clip_voxels,
        dims: None,
        mask,
        enables: e,
        settings: s,
    }
}

fn b(v: bool) -> String {
    (v as u8).to_string()
}

fn write_volume(t: &mut Tree, sec: &str, v: &ProjectVolume, dir: &std::path::Path) {
    t.set(sec, "name", v.name.clone());
    let path = match &v.resolved {
        Some(p) => super::paths::relative_to(p, dir),
        None => v.path.clone(),
    };
    t.set(sec, "path", path);
    t.set(sec, "reader_type", v.reader_type.to_string());
    t.set(sec, "time_id", v.time_id.clone());
    t.set(sec, "cur_time", v.cur_time.to_string());
    t.set(sec, "cur_chan", v.cur_chan.to_string());
    let p = format!("{sec}/properties");
    let s = &v.settings;
    let e = v.enables;
    t.set(&p, "display", b(s.visible));
    t.set(&p, "3dgamma enable", b(e.gamma3d));
    t.set(&p, "3dgamma", fmt_f64(s.gamma3d));
    t.set(&p, "boundary enable", b(e.boundary));
    t.set(&p, "boundary low", fmt_f64(s.boundary[0]));
    t.set(&p, "boundary high", fmt_f64(s.boundary[1]));
    t.set(&p, "boundary max", fmt_f64(s.boundary[2]));
    t.set(&p, "minmax enable", b(e.minmax));
    t.set(&p, "low offset", fmt_f64(s.offsets[0]));
    t.set(&p, "high offset", fmt_f64(s.offsets[1]));
    t.set(&p, "threshold enable", b(e.threshold));
    t.set(&p, "left_thresh", fmt_f64(s.lo_thresh));
    t.set(&p, "right_thresh", fmt_f64(s.hi_thresh));
    t.set(&p, "soft_thresh", fmt_f64(s.soft_thresh));
    t.set(&p, "luminance enable", b(e.luminance));
    t.set(&p, "luminance", fmt_f64(s.luminance));
    t.set(&p, "color", fmt_vec3(s.color));
    let hsv = crate::scene::settings::hue_degrees(s.color);
    let (mx, mn) = (
        s.color.iter().cloned().fold(f64::MIN, f64::max),
        s.color.iter().cloned().fold(f64::MAX, f64::min),
    );
    let sat = if mx > 0.0 { (mx - mn) / mx } else { 0.0 };
    t.set(&p, "hsv", fmt_vec3([hsv, sat, mx]));
    t.set(&p, "mask_color", fmt_vec3(s.effective_mask_color()));
    t.set(&p, "mask_color_set", b(s.mask_color.is_some()));
    t.set(&p, "enable_alpha", b(s.alpha_enabled));
    t.set(&p, "alpha", fmt_f64(s.alpha));
    t.set(&p, "shading", b(s.shading));
    t.set(&p, "shading_strength", fmt_f64(s.shading_params[0]));
    t.set(&p, "shading_shine", fmt_f64(s.shading_params[1]));
    t.set(&p, "samplerate", fmt_f64(s.sample_rate));
    if let Some(sp) = v.spacing {
        // HEAD reads `res`, writes `spacing`: both, so either reader finds it (§12.2).
        t.set(&p, "res", fmt_vec3(sp));
        t.set(&p, "spacing", fmt_vec3(sp));
    }
    t.set(&p, "scaling", fmt_vec3(s.scaling));
    let names = ["x1_val", "x2_val", "y1_val", "y2_val", "z1_val", "z2_val"];
    let clip = v.effective_clip();
    for (i, k) in names.iter().enumerate() {
        t.set(&p, k, fmt_f64(clip[i]));
    }
    let keys = [
        "clip_xneg",
        "clip_xpos",
        "clip_yneg",
        "clip_ypos",
        "clip_zneg",
        "clip_zpos",
    ];
    let voxels = match v.dims {
        Some(d) => Some(std::array::from_fn::<f64, 6, _>(|i| {
            clip[i] * d[i / 2] as f64
        })),
        None => v.clip_voxels,
    };
    if let Some(cv) = voxels {
        for (i, k) in keys.iter().enumerate() {
            t.set(&p, k, fmt_f64(cv[i]));
        }
    }
    t.set(&p, "gamma", fmt_vec3(s.tone.gamma));
    t.set(&p, "brightness", fmt_vec3(s.tone.brightness));
    t.set(&p, "hdr", fmt_vec3(s.tone.hdr));
    t.set(
        &p,
        "main color mode",
        color_mode_id(s.main_mode).to_string(),
    );
    t.set(
        &p,
        "mask color mode",
        color_mode_id(s.mask_mode).to_string(),
    );
    t.set(&p, "colormap_mode", b(s.main_mode == ColorMode::Colormap));
    t.set(&p, "colormap_inv", fmt_f64(s.colormap_inv));
    t.set(&p, "colormap", s.colormap.to_string());
    t.set(&p, "colormap_proj", s.colormap_proj.to_string());
    t.set(&p, "colormap_lo_value", fmt_f64(s.colormap_range[0]));
    t.set(&p, "colormap_hi_value", fmt_f64(s.colormap_range[1]));
    t.set(&p, "alpha_power", fmt_f64(s.alpha_power));
    t.set(&p, "inv", b(s.invert));
    t.set(&p, "mode", render_mode_id(s.render_mode).to_string());
    t.set(&p, "noise_red", b(s.noise_reduction));
    if let Some(m) = s.mix_override {
        t.set(&p, "channel_mix_mode", m.id().to_string());
    }
    t.set(&p, "shadow", b(s.shadow));
    t.set(&p, "shadow_darkness", fmt_f64(s.shadow_intensity));
    if let Some([a, d, sp, sh]) = s.legacy_shading {
        t.set(&p, "ambient", fmt_f64(a));
        t.set(&p, "diffuse", fmt_f64(d));
        t.set(&p, "specular", fmt_f64(sp));
        t.set(&p, "shininess", fmt_f64(sh));
    }
    t.set(&p, "legend", b(s.legend));
    if let Some(m) = &v.mask {
        t.set(&p, "mask", m.clone());
    }
}

/// The first view, and whether layers were left out (so the layer list is renumbered).
fn read_view(r: &mut Reader, ver: Version, volumes: &[ProjectVolume]) -> (ProjectView, bool) {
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
        .filter(|a| *a > 0.0 && *a < 180.0)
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
    let rulers = super::rulers::read_rulers(r, head);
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

fn write_view(t: &mut Tree, v: &ProjectView) {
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
    super::rulers::write_rulers(t, &v.rulers);
}
