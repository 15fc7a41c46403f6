//! The project model: what a `.vrp` says, mapped to the scene's types (§7.2–§7.4), and back.
//!
//! Reading marks every key it consumes; whatever is left (UI panels, movie settings, keys of
//! newer versions) is kept in [`Project::unknown`] and written back on save, so a round trip
//! loses nothing. Saving writes FluoRender 2.34's XML layout with HEAD keys.
//!
//! | file | what |
//! |---|---|
//! | `mod.rs` | the types, the key `Reader` (what was consumed, warnings), enum ids, the camera's Euler angles, [`Project::from_tree`] / [`Project::to_tree`] |
//! | `volume.rs` | `[data/volume/N]`: one table of the properties keys that reading and writing both walk |
//! | `view.rs` | `/settings` and the first view: layers and groups, camera, overlays (rulers in [`super::rulers`]) |

mod view;
mod volume;

use super::tree::{normalize, normalize_path, BadLine, Tree};
use super::tree::{parse_bool, parse_f64, parse_i64, parse_vec3, Container};
use crate::scene::range::Range;
use crate::scene::{Camera, ChannelSettings, ColorMode, MixMode, RenderMode, ToneMap};
use glam::{DQuat, EulerRot};
use std::collections::HashSet;
use std::path::PathBuf;
use view::{read_settings, read_view, write_settings, write_view};
use volume::{read_volume, write_volume};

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
    /// `v`, the value of `key`, checked by the model's `range`: clamped where the range
    /// clamps; a refused value is a warning and `None`, so the default stays.
    fn in_range(&mut self, sec: &str, key: &str, v: f64, range: &Range) -> Option<f64> {
        match range.check(v) {
            Ok(v) => Some(v),
            Err(e) => {
                self.warnings
                    .push(format!("[{sec}] {key}={v} {}; using the default", e.rule));
                None
            }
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
pub(super) const MAX_ITEMS: usize = 10_000;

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
