//! A project for any scene (volumes loaded from files, the demo atlas, extracted or filtered
//! channels), and saving a scene as a FluoRender 2.34 project: channels whose voxels came from
//! no file are written next to the project as NRRD and referenced by relative path.

use super::model::{euler_from_orientation, Enables, Version};
use super::{
    project_dir, Container, Layer, Project, ProjectError, ProjectGroup, ProjectSettings,
    ProjectView, ProjectVolume, Tree,
};
use crate::scene::Scene;
use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// Where a channel's voxels are stored: a file, the channel inside it, the time point.
#[derive(Clone, Debug, PartialEq)]
pub struct DataFile {
    /// The volume file.
    pub path: PathBuf,
    /// Channel inside a multi-channel file (`cur_chan`).
    pub channel: usize,
    /// Time point (`cur_time`).
    pub time: usize,
}

/// A saved project and which channel each of its volumes shows.
#[derive(Clone, Debug)]
pub struct SavedProject {
    /// The project as written (its `file` is where).
    pub project: Project,
    /// For each project volume, its channel in the scene (`None`: a volume of the project
    /// the scene was opened from whose data was missing; it is kept as it was).
    pub channel_of_volume: Vec<Option<usize>>,
    /// Channels written as NRRD by this save, with their new files.
    pub written: Vec<(usize, DataFile)>,
}

/// FluoRender's `reader_type` for a file (2 = TIFF, 1 = NRRD), 0 when unknown.
fn reader_type(path: &Path) -> i64 {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .as_deref()
    {
        Some("tif") | Some("tiff") => 2,
        Some("nrrd") | Some("nhdr") => 1,
        _ => 0,
    }
}

/// Channel names made unique (layers and groups refer to volumes by name).
fn unique_names(scene: &Scene) -> Vec<String> {
    let mut seen = HashSet::new();
    scene
        .channels
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let base = if c.name.trim().is_empty() {
                format!("volume {i}")
            } else {
                c.name.clone()
            };
            let mut name = base.clone();
            let mut k = 2;
            while !seen.insert(name.clone()) {
                name = format!("{base} ({k})");
                k += 1;
            }
            name
        })
        .collect()
}

impl Project {
    /// A 2.34 project showing `scene`: one volume per channel (its settings, spacing, size),
    /// `data_paths[c]` the file of channel `c` (a channel without one gets an empty path), the
    /// scene's groups as group layers and ungrouped channels as volume layers, the camera and
    /// view settings. `file` is left empty; [`Project::save`] places it.
    pub fn from_scene(scene: &Scene, data_paths: &[Option<DataFile>]) -> Project {
        let names = unique_names(scene);
        let volumes = scene
            .channels
            .iter()
            .enumerate()
            .map(|(i, ch)| {
                let d = data_paths.get(i).cloned().flatten();
                ProjectVolume {
                    name: names[i].clone(),
                    path: d
                        .as_ref()
                        .map(|d| d.path.display().to_string())
                        .unwrap_or_default(),
                    resolved: d.as_ref().map(|d| d.path.clone()),
                    searched: Vec::new(),
                    cur_chan: d.as_ref().map_or(0, |d| d.channel),
                    cur_time: d.as_ref().map_or(0, |d| d.time),
                    reader_type: d.as_ref().map_or(0, |d| reader_type(&d.path)),
                    time_id: "_T".into(),
                    spacing: Some(ch.source.spacing()),
                    clip_voxels: None,
                    dims: Some(ch.source.dims()),
                    mask: None,
                    enables: Enables::default(),
                    settings: ch.settings.clone(),
                }
            })
            .collect();
        let mut layers = Vec::new();
        let mut grouped = HashSet::new();
        for (gi, g) in scene.groups.iter().enumerate() {
            let members: Vec<String> = g
                .channels
                .iter()
                .filter_map(|&c| names.get(c).cloned())
                .collect();
            grouped.extend(g.channels.iter().copied());
            layers.push(Layer::Group(ProjectGroup {
                name: g.name.clone(),
                id: gi as i64 + 1,
                visible: g.visible,
                volumes: members,
                mix: g.mix,
                tone: g.tone,
                sync_vp: false,
            }));
        }
        for (c, n) in names.iter().enumerate() {
            if !grouped.contains(&c) {
                layers.push(Layer::Volume(n.clone()));
            }
        }
        let camera = scene.camera.clone();
        let view = ProjectView {
            layers,
            rotation: euler_from_orientation(camera.orientation, None),
            camera,
            mix: scene.mix,
            background: scene.background,
            tone: scene.tone,
            fog: scene.fog,
            overlays: Default::default(),
            zero_quat: None,
            camera_given: true,
            rulers: Vec::new(),
        };
        Project {
            file: PathBuf::new(),
            container: Container::Xml,
            version: Version {
                major: 2,
                minor: 34.0,
            },
            settings: ProjectSettings::default(),
            volumes,
            view,
            unknown: Tree::new(),
            warnings: Vec::new(),
            bad_lines: Vec::new(),
        }
    }
}

fn canonical(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

/// A file name part from a channel name (letters, digits, `-`, `_`, `.`).
fn file_stem(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .take(60)
        .collect();
    if s.is_empty() {
        "channel".into()
    } else {
        s
    }
}

/// Saves `scene` as a FluoRender 2.34 XML project at `file`.
///
/// `data[c]` is the file channel `c`'s voxels are in; channels without one (demo, extracted,
/// filtered channels) are first written as NRRD into `<project stem>_data/` next to the
/// project. With `base` (the project the scene was opened from, and its `channel_of_volume`),
/// what the scene does not hold is kept: unknown keys, settings, overlays, each volume's file
/// fields (unless its voxels were written anew), and volumes whose data was missing; channels
/// added since are appended. `rulers` replace the base's (points in world coordinates).
/// `progress(fraction, message)` is called per channel written.
pub fn save_scene(
    scene: &Scene,
    data: &[Option<DataFile>],
    rulers: &[super::ProjectRuler],
    base: Option<(&Project, &[Option<usize>])>,
    file: &Path,
    progress: &dyn Fn(f64, String),
) -> Result<SavedProject, ProjectError> {
    let dir = project_dir(file);
    let stem = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "project".into());
    let mut data: Vec<Option<DataFile>> = (0..scene.channels.len())
        .map(|c| data.get(c).cloned().flatten())
        .collect();
    // Which base volume shows each channel (its other fields are kept).
    let mut from_base = vec![None; scene.channels.len()];
    if let Some((_, map)) = base {
        for (i, c) in map.iter().enumerate() {
            if let Some(c) = c.filter(|c| *c < from_base.len()) {
                from_base[c] = Some(i);
            }
        }
    }
    // Files in use are never overwritten (a lazily read channel may still read one).
    let in_use: HashSet<PathBuf> = data.iter().flatten().map(|d| canonical(&d.path)).collect();
    let names = unique_names(scene);
    let missing: Vec<usize> = (0..scene.channels.len())
        .filter(|&c| data[c].is_none())
        .collect();
    let mut written = Vec::new();
    if !missing.is_empty() {
        let folder = dir.join(format!("{stem}_data"));
        std::fs::create_dir_all(&folder).map_err(|source| ProjectError::CreateDataFolder {
            path: folder.clone(),
            source,
        })?;
        for (k, &c) in missing.iter().enumerate() {
            let ch = &scene.channels[c];
            progress(
                k as f64 / missing.len() as f64,
                format!("writing {} ({}/{})", ch.name, k + 1, missing.len()),
            );
            let mut vol = ch.to_volume();
            vol.name = names[c].clone();
            let stem = format!("{c:03}_{}", file_stem(&names[c]));
            let mut path = folder.join(format!("{stem}.nrrd"));
            let mut k = 2;
            while in_use.contains(&canonical(&path)) {
                path = folder.join(format!("{stem}_{k}.nrrd"));
                k += 1;
            }
            crate::io::write_volume(&path, &vol).map_err(|source| ProjectError::WriteChannel {
                channel: c,
                path: path.clone(),
                source,
            })?;
            let d = DataFile {
                path,
                channel: 0,
                time: 0,
            };
            data[c] = Some(d.clone());
            written.push((c, d));
        }
    }
    progress(1.0, format!("writing {}", file.display()));
    let fresh = Project::from_scene(scene, &data);
    let (mut project, channel_of_volume) = match base {
        None => {
            let map = (0..scene.channels.len()).map(Some).collect();
            (fresh, map)
        }
        Some((b, map)) => merge(b, map, fresh, &from_base),
    };
    project.file = file.to_path_buf();
    project.view.rulers = rulers.to_vec();
    project.save(file).map_err(|e| ProjectError::Save {
        path: file.to_path_buf(),
        source: Box::new(e),
    })?;
    Ok(SavedProject {
        project,
        channel_of_volume,
        written,
    })
}

/// `fresh` (the scene's project) on top of `base`: base volumes in their order (those shown
/// by a channel updated from it), then the channels no base volume shows.
fn merge(
    base: &Project,
    map: &[Option<usize>],
    fresh: Project,
    from_base: &[Option<usize>],
) -> (Project, Vec<Option<usize>>) {
    let mut volumes = Vec::new();
    let mut channel_of_volume = Vec::new();
    let mut extra_layers = Vec::new();
    for (i, bv) in base.volumes.iter().enumerate() {
        match map.get(i).copied().flatten() {
            Some(c) if c < fresh.volumes.len() => {
                let fv = &fresh.volumes[c];
                let mut v = bv.clone();
                v.name = fv.name.clone();
                v.dims = fv.dims;
                if fv.resolved.as_deref().map(canonical) != bv.resolved.as_deref().map(canonical) {
                    // Its voxels changed (a filter in place) and were written anew.
                    v.path = fv.path.clone();
                    v.resolved = fv.resolved.clone();
                    v.cur_chan = fv.cur_chan;
                    v.cur_time = fv.cur_time;
                    v.reader_type = fv.reader_type;
                    v.spacing = fv.spacing;
                }
                if fv.settings != bv.scene_settings() {
                    v.settings = fv.settings.clone();
                    v.enables = Enables::default();
                    v.clip_voxels = None;
                }
                volumes.push(v);
                channel_of_volume.push(Some(c));
            }
            _ => {
                // Its data was missing when opened: keep the reference as it was.
                volumes.push(bv.clone());
                channel_of_volume.push(None);
                extra_layers.push(Layer::Volume(bv.name.clone()));
            }
        }
    }
    for (c, fv) in fresh.volumes.iter().enumerate() {
        if from_base.get(c).copied().flatten().is_none() {
            volumes.push(fv.clone());
            channel_of_volume.push(Some(c));
        }
    }
    let mut view = fresh.view;
    // Group ids and volume-property sync of groups that were there.
    for l in &mut view.layers {
        if let Layer::Group(g) = l {
            let old = base.view.layers.iter().find_map(|bl| match bl {
                Layer::Group(bg) if bg.name == g.name => Some(bg),
                _ => None,
            });
            if let Some(bg) = old {
                g.id = bg.id;
                g.sync_vp = bg.sync_vp;
            }
        }
    }
    view.layers.extend(extra_layers);
    view.overlays = base.view.overlays.clone();
    view.zero_quat = base.view.zero_quat;
    view.rotation = if super::model::orientation_from_euler(base.view.rotation, base.view.zero_quat)
        == view.camera.orientation
    {
        base.view.rotation
    } else {
        euler_from_orientation(view.camera.orientation, view.zero_quat)
    };
    let project = Project {
        file: base.file.clone(),
        container: Container::Xml,
        version: fresh.version,
        settings: base.settings.clone(),
        volumes,
        view,
        unknown: base.unknown.clone(),
        warnings: Vec::new(),
        bad_lines: Vec::new(),
    };
    (project, channel_of_volume)
}
