//! FluoRender projects (`.vrp`): read INI (≤ 2.24 and later) and XML (2.34) projects into a
//! [`Project`] and a [`Scene`], write them back as 2.34 XML (§7 of the reference).
//!
//! ## Pipeline
//!
//! ```text
//! bytes ─ sniff ─► tree::parse_ini / tree::parse_xml ─► Tree (sections of key=value)   tree.rs
//!                                                        │ Project::from_tree (§7.2, legacy §7.4)
//!                                                        ▼                            model/
//!        Project { settings, volumes, view, unknown } ── resolve_paths (§7.1)        paths.rs
//!                          │ load_scene ─► Scene (io::read_volume)                   mod.rs
//!                          │ to_tree: one key table per volume, the view, rulers      model/, rulers.rs
//!                          ▼
//!                 Tree::to_xml ─► 2.34 XML file
//! Scene ─► Project::from_scene / save_scene (channels from no file written as NRRD)  from_scene.rs
//! ```
//!
//! Reading and writing a volume walk one table of its properties keys
//! (`model/volume.rs`), so a key is added in one place; every key a read does not map is kept
//! in [`Project::unknown`] and written back, so a round trip loses nothing. This module knows
//! nothing of GL or CL and returns [`ProjectError`]s.
//!
//! ## Deliberate differences from FluoRender
//!
//! * Saving always writes the 2.34 XML layout with HEAD keys, whatever was read, plus the
//!   spacing as both `res` and `spacing` (HEAD reads one and writes the other).
//! * Values are checked by the model's ranges ([`crate::scene::range`]): a refused one (a
//!   gamma or sample rate that is not positive, a colormap id past 8, an angle of view outside
//!   1–120°) is a warning and the default; alpha and luminance are clamped.
//! * JSON and POLE projects, mesh and annotation layers and views after the first are not read
//!   (reported; their keys are kept).
//!
//! ## Where it fails (each case has a test in `tests/it/project.rs` or below)
//!
//! * A missing data file: the volume is left out of the scene and [`MissingData`] lists every
//!   place it was looked for; the rest loads (`missing_data_is_reported_and_the_rest_loads`).
//! * Malformed INI lines are reported with their line numbers ([`tree::BadLine`]) and skipped;
//!   malformed XML is an error naming `file:line:column`; a file over [`MAX_PROJECT_BYTES`] or
//!   with no recognisable container is refused (`bad_projects_give_clear_errors`, `tests::bad_input`).
//! * Out-of-range values (`model::volume::tests`), and a second save of a saved project gives
//!   the same bytes (`tests::second_save_is_identical`).

mod from_scene;
pub mod model;
pub mod paths;
pub mod rulers;
pub mod tree;

pub use from_scene::{save_scene, DataFile, SavedProject};
pub use model::{
    Layer, Project, ProjectGroup, ProjectSettings, ProjectView, ProjectVolume, ScaleBar,
    ViewOverlays,
};
pub use rulers::{ProjectRuler, RulerPoint};
pub use tree::{Container, Tree};

use crate::scene::{Group, MixMode, Scene, SceneChannel, ToneMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Largest project file read (FluoRender projects are a few kB; this guards against reading
/// a data file by mistake).
pub const MAX_PROJECT_BYTES: u64 = 64 << 20;

/// What can go wrong with a project file.
#[derive(Debug, thiserror::Error)]
pub enum ProjectError {
    /// The file could not be read.
    #[error("cannot read project {path}: {source}")]
    Read {
        /// The project file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is larger than [`MAX_PROJECT_BYTES`].
    #[error("{path}: {size} bytes is too large for a project file (limit {MAX_PROJECT_BYTES}); is it a data file?")]
    TooLarge {
        /// The project file.
        path: PathBuf,
        /// Its size.
        size: u64,
    },
    /// No container format was recognized.
    #[error("{path}: not a FluoRender project (no `<?xml` header and no key=value line); open a .vrp saved by FluoRender")]
    NotAProject {
        /// The project file.
        path: PathBuf,
    },
    /// A container this program does not read (JSON, POLE).
    #[error("{path}: {kind} projects are not supported; save it from FluoRender 2.34 as XML (settings: project file type) and open that")]
    Unsupported {
        /// The project file.
        path: PathBuf,
        /// `JSON` or `POLE`.
        kind: &'static str,
    },
    /// The XML is not well-formed.
    #[error("{path}:{line}:{column}: malformed XML: {message}; fix the file or save it again from FluoRender")]
    Xml {
        /// The project file.
        path: PathBuf,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The parser's message.
        message: String,
    },
    /// The project could not be written.
    #[error("cannot write project {path}: {source}")]
    Write {
        /// The project file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The folder for channels read from no file could not be made ([`save_scene`]).
    #[error("cannot create {path}")]
    CreateDataFolder {
        /// The folder.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A channel read from no file could not be written as NRRD ([`save_scene`]).
    #[error("cannot write channel {channel} to {path}")]
    WriteChannel {
        /// The channel.
        channel: usize,
        /// The NRRD file.
        path: PathBuf,
        /// Why.
        #[source]
        source: crate::io::IoError,
    },
    /// Saving a scene failed after its channels were written ([`save_scene`]).
    #[error("cannot save {path}")]
    Save {
        /// The project file.
        path: PathBuf,
        /// Why.
        #[source]
        source: Box<ProjectError>,
    },
}

/// Parses project text; `file` names it in messages and anchors relative data paths.
pub fn parse_str(text: &str, file: &Path) -> Result<Project, ProjectError> {
    let path = file.to_path_buf();
    let container =
        tree::sniff(text).ok_or_else(|| ProjectError::NotAProject { path: path.clone() })?;
    let (tree, bad) = match container {
        Container::Ini => tree::parse_ini(text),
        Container::Xml => (
            tree::parse_xml(text).map_err(|f| ProjectError::Xml {
                path: path.clone(),
                line: f.line,
                column: f.column,
                message: f.message,
            })?,
            Vec::new(),
        ),
        Container::Json => return Err(ProjectError::Unsupported { path, kind: "JSON" }),
        Container::Pole => return Err(ProjectError::Unsupported { path, kind: "POLE" }),
    };
    let mut p = Project::from_tree(&tree, path, container);
    for b in &bad {
        p.warnings.push(format!(
            "{}:{}: {} ({:?}); the line is skipped",
            file.display(),
            b.line,
            b.why,
            b.text
        ));
    }
    p.bad_lines = bad;
    Ok(p)
}

/// Whether a path names a FluoRender project (by its `.vrp` extension, in any case).
pub fn is_project_file(p: &Path) -> bool {
    p.extension()
        .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case("vrp"))
}

/// Reads a project file and resolves its data paths (no voxels are read).
pub fn open(file: &Path) -> Result<Project, ProjectError> {
    let err = |source| ProjectError::Read {
        path: file.to_path_buf(),
        source,
    };
    let size = std::fs::metadata(file).map_err(err)?.len();
    if size > MAX_PROJECT_BYTES {
        return Err(ProjectError::TooLarge {
            path: file.to_path_buf(),
            size,
        });
    }
    let bytes = std::fs::read(file).map_err(err)?;
    // v2.24 on Windows wrote the local code page (e.g. `μ` in Latin-1): keep going, lossily.
    let text = String::from_utf8_lossy(&bytes);
    let mut p = parse_str(&text, file)?;
    p.resolve_paths();
    Ok(p)
}

/// The folder a project's relative data paths start from.
pub fn project_dir(file: &Path) -> PathBuf {
    match file.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A volume whose data could not be loaded.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MissingData {
    /// The volume's name.
    pub volume: String,
    /// The path as written in the project.
    pub path: String,
    /// Every place it was looked for.
    pub searched: Vec<String>,
    /// What went wrong (not found, or the reader's error).
    pub error: String,
}

impl std::fmt::Display for MissingData {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "volume {:?}: {} (path {:?}; searched: {})",
            self.volume,
            self.error,
            self.path,
            self.searched.join(", ")
        )
    }
}

/// A project's scene with what could not be loaded.
#[derive(Debug)]
pub struct LoadedScene {
    /// The scene (volumes that could be read, their layers as groups).
    pub scene: Scene,
    /// For each project volume, its channel in the scene (`None` when it could not be loaded).
    pub channel_of_volume: Vec<Option<usize>>,
    /// Volumes left out.
    pub missing: Vec<MissingData>,
}

impl Project {
    /// Resolves every volume's path (§7.1) against the project's folder.
    pub fn resolve_paths(&mut self) {
        let dir = project_dir(&self.file);
        for v in &mut self.volumes {
            let r = paths::resolve(&v.path, &dir);
            v.resolved = r.found;
            v.searched = r.searched;
        }
    }

    /// Reads every volume's voxels (channel `cur_chan`, time `cur_time`) and builds the scene.
    /// A volume that cannot be read is left out and reported; the rest still loads. Records
    /// each volume's size (needed for HEAD's voxel clip planes).
    pub fn load_scene(&mut self) -> LoadedScene {
        let mut channels = Vec::new();
        let mut channel_of_volume = Vec::new();
        let mut missing = Vec::new();
        for v in &mut self.volumes {
            let Some(path) = v.resolved.clone() else {
                missing.push(MissingData {
                    volume: v.name.clone(),
                    path: v.path.clone(),
                    searched: v.searched.clone(),
                    error: "file not found".into(),
                });
                channel_of_volume.push(None);
                continue;
            };
            match crate::io::read_volume(&path, Some(v.cur_chan), Some(v.cur_time)) {
                Ok(mut vol) => {
                    if let Some(sp) = v.spacing {
                        if sp.iter().all(|s| s.is_finite() && *s > 0.0) {
                            vol.spacing = sp;
                        }
                    }
                    vol.name = v.name.clone();
                    v.dims = Some(vol.dims);
                    // HEAD's voxel clip planes become the normalized box now the size is known.
                    v.settings.clip = v.effective_clip();
                    v.clip_voxels = None;
                    channel_of_volume.push(Some(channels.len()));
                    channels.push(SceneChannel {
                        name: v.name.clone(),
                        source: Arc::new(vol),
                        settings: v.scene_settings(),
                    });
                }
                Err(e) => {
                    missing.push(MissingData {
                        volume: v.name.clone(),
                        path: v.path.clone(),
                        searched: vec![path.display().to_string()],
                        error: e.to_string(),
                    });
                    channel_of_volume.push(None);
                }
            }
        }
        let scene = self.scene_from(channels, &channel_of_volume);
        if !self.view.camera_given && !scene.channels.is_empty() {
            // Keep the fitted camera, so a save writes what was shown.
            self.view.camera = scene.camera.clone();
            self.view.camera_given = true;
        }
        LoadedScene {
            scene,
            channel_of_volume,
            missing,
        }
    }

    /// The scene for already-loaded channels (`channel_of_volume[i]` = channel of volume `i`).
    pub fn scene_from(
        &self,
        channels: Vec<SceneChannel>,
        channel_of_volume: &[Option<usize>],
    ) -> Scene {
        let by_name = |name: &str| -> Option<usize> {
            self.volumes
                .iter()
                .position(|v| v.name == name)
                .and_then(|i| channel_of_volume.get(i).copied().flatten())
        };
        let mut groups = Vec::new();
        for l in &self.view.layers {
            match l {
                Layer::Volume(name) => {
                    if let Some(c) = by_name(name) {
                        groups.push(Group {
                            name: name.clone(),
                            channels: vec![c],
                            mix: MixMode::Composite,
                            tone: ToneMap::identity(),
                            visible: true,
                        });
                    }
                }
                Layer::Group(g) => groups.push(Group {
                    name: g.name.clone(),
                    channels: g.volumes.iter().filter_map(|n| by_name(n)).collect(),
                    mix: g.mix,
                    tone: g.tone,
                    visible: g.visible,
                }),
            }
        }
        let mut camera = self.view.camera.clone();
        if !self.view.camera_given {
            if let Some(c) = channels.first() {
                let fit = crate::scene::Camera::fit(c.source.dims(), c.source.spacing());
                camera.radius = fit.radius;
                camera.obj_center = fit.obj_center;
                camera.near_clip = fit.near_clip;
                camera.far_clip = fit.far_clip;
            }
        }
        Scene {
            channels,
            groups,
            mix: self.view.mix,
            background: self.view.background,
            camera,
            tone: self.view.tone,
            fog: self.view.fog,
            // Masks (`mask` key) and labels are not loaded from projects yet.
            masks: Default::default(),
            labels: Default::default(),
        }
    }

    /// Copies what a user may have changed in the scene back into the project: channel
    /// settings (by `channel_of_volume`), camera, view mix/background/tone/fog, group
    /// mix/tone/visibility (groups in layer order).
    pub fn update_from_scene(&mut self, scene: &Scene, channel_of_volume: &[Option<usize>]) {
        for (v, c) in self.volumes.iter_mut().zip(channel_of_volume) {
            if let Some(ch) = c.and_then(|c| scene.channels.get(c)) {
                if ch.settings != v.scene_settings() {
                    v.settings = ch.settings.clone();
                    v.enables = model::Enables::default();
                    v.clip_voxels = None;
                }
            }
        }
        self.view.camera = scene.camera.clone();
        self.view.mix = scene.mix;
        self.view.background = scene.background;
        self.view.tone = scene.tone;
        self.view.fog = scene.fog;
        let mut gi = scene.groups.iter();
        for l in &mut self.view.layers {
            let Some(g) = gi.next() else { break };
            if let Layer::Group(pg) = l {
                pg.mix = g.mix;
                pg.tone = g.tone;
                pg.visible = g.visible;
            }
        }
    }

    /// The project as FluoRender 2.34 XML, data paths written relative to `dir` (the folder
    /// the file will be saved in) when the data lies below it.
    pub fn to_xml(&self, dir: &Path) -> String {
        self.to_tree(dir).to_xml()
    }

    /// Writes the project as FluoRender 2.34 XML to `file`.
    pub fn save(&self, file: &Path) -> Result<(), ProjectError> {
        let xml = self.to_xml(&project_dir(file));
        std::fs::write(file, xml).map_err(|source| ProjectError::Write {
            path: file.to_path_buf(),
            source,
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::scene::{ColorMode, RenderMode};

    const SAMPLE_HEAD: &str = "ver_major=2\nver_minor=24\n[memory\\ settings]\nmem\\ swap=1\ngraphics\\ mem=6000\nforce\\ brick\\ size=256\n[data/volume]\nnum=1\n[data/volume/0]\nname=a\npath=./DATA/a.tif\n[data/volume/0/properties]\ncolormap=7\ncolormap_proj=4\ncolormap_mode=1\ncontrast=4.7\nambient=1.72\nmode=3\nx2_val=0.5\n[views]\nnum=1\n[views/0/layers]\nnum=1\n[views/0/layers/0]\ntype=5\nname=G\n[views/0/layers/0/volumes]\nnum=1\nvol_0=a\n[views/0/properties]\nvolmethod=2\nobj_rot=0 0 0\nbackgroundcolor=1 1 1\n[movie_panel]\nx_rd=1\n";

    #[test]
    fn legacy_mapping() {
        let p = parse_str(SAMPLE_HEAD, Path::new("x.vrp")).unwrap();
        assert!(p.version.is_legacy());
        assert!(p.settings.mem_swap);
        assert_eq!(p.settings.force_brick_size, 256);
        assert_eq!(p.settings.gpu_memory_mb(), Some(6000.0));
        let s = &p.volumes[0].settings;
        assert_eq!(s.colormap, 8);
        assert_eq!(s.colormap_proj, 8);
        assert_eq!(s.main_mode, ColorMode::Colormap);
        assert_eq!(s.offsets, [0.0, 4.7]);
        assert!((s.shading_params[0] - 0.28).abs() < 1e-12);
        assert_eq!(s.render_mode, RenderMode::Mip);
        assert_eq!(s.color, [1.0; 3]);
        assert_eq!(s.clip[1], 0.5);
        assert_eq!(p.view.mix, MixMode::Depth);
        assert_eq!(p.view.camera.obj_rot, [0.0, 180.0, 180.0]);
        assert_eq!(p.unknown.get("movie_panel", "x_rd"), Some("1"));
        assert!(p
            .unknown
            .get("data/volume/0/properties", "contrast")
            .is_none());
    }

    #[test]
    fn xml_round_trip_is_lossless() {
        let p = parse_str(SAMPLE_HEAD, Path::new("x.vrp")).unwrap();
        let xml = p.to_xml(Path::new("."));
        let q = parse_str(&xml, Path::new("x.vrp")).unwrap();
        assert!(!q.version.is_legacy());
        assert_eq!(q.volumes, p.volumes);
        assert_eq!(q.view, p.view);
        assert_eq!(q.settings, p.settings);
        assert_eq!(q.unknown, p.unknown);
        assert!(q.warnings.is_empty(), "{:?}", q.warnings);
        // Saving the reopened project gives the same file.
        assert_eq!(q.to_xml(Path::new(".")), xml);
    }

    #[test]
    fn head_xml_keys() {
        let x = "<?xml version=\"1.0\"?>\n<FluoRender><ver_major>2</ver_major><ver_minor>34</ver_minor>\
<data><volume><num>1</num><_0><name>v</name><path>v.tif</path><properties>\
<_3dgamma>0.5</_3dgamma><_3dgamma_enable>0</_3dgamma_enable><low_offset>0.1</low_offset>\
<high_offset>0.9</high_offset><main_color_mode>2</main_color_mode><colormap>1</colormap>\
<colormap_proj>2</colormap_proj><mode>2</mode><clip_xneg>0</clip_xneg><clip_xpos>32</clip_xpos>\
<clip_yneg>0</clip_yneg><clip_ypos>64</clip_ypos><clip_zneg>8</clip_zneg><clip_zpos>16</clip_zpos>\
<channel_mix_mode>2</channel_mix_mode><color>[0.5;0.25;1]</color></properties></_0></volume></data>\
<views><num>1</num><_0><properties><channel_mix_mode>1</channel_mix_mode><obj_rot>[10;20;30]</obj_rot>\
</properties></_0></views></FluoRender>";
        let mut p = parse_str(x, Path::new("h.vrp")).unwrap();
        assert_eq!(p.container, Container::Xml);
        let v = &mut p.volumes[0];
        assert_eq!(v.settings.gamma3d, 0.5);
        assert_eq!(v.scene_settings().gamma3d, 1.0, "3dgamma switched off");
        assert_eq!(v.settings.offsets, [0.1, 0.9]);
        assert_eq!(v.settings.main_mode, ColorMode::Colormap);
        assert_eq!((v.settings.colormap, v.settings.colormap_proj), (1, 2));
        assert_eq!(v.settings.render_mode, RenderMode::Mip);
        assert_eq!(v.settings.mix_override, Some(MixMode::Depth));
        assert_eq!(v.settings.color, [0.5, 0.25, 1.0]);
        v.dims = Some([64, 64, 32]);
        assert_eq!(v.effective_clip(), [0.0, 0.5, 0.0, 1.0, 0.25, 0.5]);
        assert_eq!(p.view.mix, MixMode::Layered);
        assert_eq!(
            p.view.camera.obj_rot,
            [10.0, 20.0, 30.0],
            "no legacy fix for 2.34"
        );
    }

    #[test]
    fn scene_edits_are_saved() {
        let mut p = parse_str(SAMPLE_HEAD, Path::new("x.vrp")).unwrap();
        let mut scene = p.scene_from(Vec::new(), &[None]);
        scene.camera.scale = 3.0;
        scene.camera.orbit(30.0, 0.0);
        scene.mix = MixMode::Layered;
        scene.background = [0.2, 0.3, 0.4];
        p.update_from_scene(&scene, &[None]);
        let q = parse_str(&p.to_xml(Path::new(".")), Path::new("x.vrp")).unwrap();
        assert_eq!(q.view.camera.scale, 3.0);
        assert_eq!(q.view.mix, MixMode::Layered);
        assert_eq!(q.view.background, [0.2, 0.3, 0.4]);
        let (a, b) = (q.view.camera.orientation, scene.camera.orientation);
        let dot: f64 = (0..4).map(|i| a[i] * b[i]).sum();
        assert!((dot.abs() - 1.0).abs() < 1e-9, "orientation {a:?} vs {b:?}");
    }

    #[test]
    fn camera_rotation_follows_fluorender() {
        // FromEuler(0, 90, 0) = Ry(90); the eye sits at (−q)·(0,0,d)·q = Ry(−90)·(0,0,d) = −x.
        let o = model::orientation_from_euler([0.0, 90.0, 0.0], None);
        let mut c = crate::scene::Camera::fit([10, 10, 10], [1.0; 3]);
        c.orientation = o;
        let e = c.eye().normalize();
        assert!((e.x + 1.0).abs() < 1e-12 && e.y.abs() < 1e-12, "{e:?}");
        // Pitch then heading round-trips through the angles.
        let r = [20.0, -35.0, 10.0];
        let back = model::euler_from_orientation(model::orientation_from_euler(r, None), None);
        assert!((0..3).all(|i| (back[i] - r[i]).abs() < 1e-9), "{back:?}");
        let z = Some([0.0, 0.0, 0.5f64.sqrt(), 0.5f64.sqrt()]);
        let back = model::euler_from_orientation(model::orientation_from_euler(r, z), z);
        assert!((0..3).all(|i| (back[i] - r[i]).abs() < 1e-9), "{back:?}");
    }

    /// Saving, reading back and saving again gives the same text.
    fn assert_stable(text: &str) {
        let p = parse_str(text, Path::new("s.vrp")).unwrap();
        let xml = p.to_xml(Path::new("."));
        let q = parse_str(&xml, Path::new("s.vrp")).unwrap();
        assert_eq!(q.to_xml(Path::new(".")), xml);
    }

    #[test]
    fn second_save_is_identical() {
        // Fuzz finding: view properties without `[views] num` were left unmapped on the first
        // read but mapped on the second.
        assert_stable(
            "ver_major=2\n[views/0/properties]\nradius=452.548\nobj_center=320 320 132\n",
        );
        assert_stable(SAMPLE_HEAD);
        // HEAD keys in a legacy file.
        assert_stable("ver_major=2\nver_minor=24\n[data/volume]\nnum=1\n[data/volume/0/properties]\nchannel_mix_mode=1\nluminance=0.5\n[views/0/properties]\nchannel_mix_mode=2\n");
        // Sibling sections in file order; a radius without a centre.
        assert_stable("ver_major=2\n[data/volume]\nnum=0\n[data/volume2/0]\nk=1\n[data/mesh]\nnum=0\n[views/0/properties]\nradius=400\naov=45\n");
        // A volume known only by its properties section; an absent volume in the middle.
        assert_stable("ver_major=2\n[data/volume]\nnum=3\n[data/volume/0]\nname=a\nx=1\n[data/volume/1/properties]\nres=1 1 3\nq=2\n");
        assert_stable("ver_major=2\n[data/volume]\nnum=3\n[data/volume/0]\nname=a\nx=1\n[data/volume/2]\nname=c\ny=1\n");
        // A value of control characters only (dropped in XML).
        assert_stable("ver_major=2\n[x]\nk=\u{10}\n");
        // A layer list whose only layer is of an unread type stays empty.
        assert_stable("ver_major=2\n[data/volume]\nnum=1\n[data/volume/0]\nname=a\n[views/0/layers]\nnum=1\n[views/0/layers/0]\ntype=9\n");
        assert_stable("ver_major=2\n[x/y]\nk=1\n[x]\nj=2\nq=a\rb\n[a\\ b]\n\u{e9}=1\n\u{e8}=2\n");
    }

    #[test]
    fn bad_input() {
        assert!(matches!(
            parse_str("{\"a\": 1}", Path::new("j.vrp")),
            Err(ProjectError::Unsupported { .. })
        ));
        assert!(matches!(
            parse_str("just words", Path::new("w.vrp")),
            Err(ProjectError::NotAProject { .. })
        ));
        let e = parse_str(
            "<?xml version=\"1.0\"?>\n<FluoRender>\n<a>1</b>\n",
            Path::new("m.vrp"),
        )
        .unwrap_err();
        assert!(e.to_string().contains("m.vrp:3:"), "{e}");
        let p = parse_str(
            "ver_major=2\n[data/volume]\nnum=abc\ngarbage line\n",
            Path::new("g.vrp"),
        )
        .unwrap();
        assert_eq!(p.bad_lines[0].line, 4);
        assert!(p.warnings.iter().any(|w| w.contains("g.vrp:4:")));
        assert!(p.warnings.iter().any(|w| w.contains("num=\"abc\"")));
    }
}
