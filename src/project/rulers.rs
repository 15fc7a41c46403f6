//! Rulers in a project (`[views/0/rulers]`), as FluoRender writes and reads them
//! (`Project::SaveRulerList` / `ReadRulerList` in HEAD's `Project/Project.cpp`;
//! `RulerHandler::Save` / `Read` in earlier versions' `Distance/RulerHandler.cpp`):
//!
//! ```text
//! [views/0/rulers]                  num = rulers
//! [views/0/rulers/I]                name group type display transient time info_names
//!                                   info_values use_color color interp num (= branches)
//! [views/0/rulers/I/branches]       num
//! [views/0/rulers/I/branchesJ]      num (= points of branch J), time_point = 1
//! [views/0/rulers/I/branchesJ/pointK]  num (= time points) locked id
//!                                   tpT_time = time, tpT_pos = [x;y;z]
//! ```
//!
//! (HEAD joins `branches` and `J` without a `/`, in both its writer and its reader.) Older files
//! are read too: `[…/I/branches/J]` with `pointK = x y z locked [id]` (no time points) or, with
//! `time_point = 1`, `[…/branches/J/pointK]` with `tpT = t x y z`; and the oldest
//! `[…/I/points/K] point = x y z`. Points are world (physical) coordinates.
//!
//! `type` is HEAD's `RulerMode` (`Distance/Ruler.h`): 0 none, 1 line, 2 polyline, 3 locator,
//! 4 probe, 5 protractor, 6 ellipse. Writers before `RulerMode` stored `GetRulerType()`, the same
//! list without "none" (0 line … 5 ellipse); a ruler whose points are not in HEAD's layout
//! (`branchesJ`) is taken to use those ids; one without points goes by the file's version
//! (2.34 and later: HEAD ids). Keys of a ruler's sections
//! that are not mapped are kept with the ruler (and follow it when others are deleted).

use super::model::Reader;
use super::tree::{fmt_vec3, normalize_path, parse_vec3, Tree};

/// HEAD `RulerMode` ids.
pub mod mode {
    /// Two points.
    pub const LINE: i64 = 1;
    /// Two or more points.
    pub const POLYLINE: i64 = 2;
    /// One point.
    pub const LOCATOR: i64 = 3;
    /// Two points (an intensity probe).
    pub const PROBE: i64 = 4;
    /// Three points, the angle at the middle one.
    pub const PROTRACTOR: i64 = 5;
    /// Four points.
    pub const ELLIPSE: i64 = 6;
}

/// One ruler point: where it is at each time point it was placed or moved at.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RulerPoint {
    /// `(time, [x, y, z])`, world (physical) coordinates; at least one.
    pub times: Vec<(u64, [f64; 3])>,
    /// Locked against editing (`locked`).
    pub locked: bool,
    /// FluoRender's point id (`id`; not read back by FluoRender), when the file had one.
    pub id: Option<String>,
}

impl RulerPoint {
    /// A point at time 0.
    pub fn at(p: [f64; 3]) -> Self {
        Self {
            times: vec![(0, p)],
            locked: false,
            id: None,
        }
    }

    /// Its position at its first time point.
    pub fn position(&self) -> [f64; 3] {
        self.times.first().map_or([0.0; 3], |t| t.1)
    }
}

/// A ruler of a project view.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ProjectRuler {
    /// Name (`name`).
    pub name: String,
    /// Group id (`group`, default 0).
    pub group: i64,
    /// HEAD `RulerMode` id (`type`, see [`mode`]; older ids are converted when read).
    pub mode: i64,
    /// Shown (`display`, default true).
    pub display: bool,
    /// Only shown at `time` (`transient`, default false).
    pub transient: bool,
    /// Time point of a transient ruler (`time`).
    pub time: i64,
    /// `info_names` (tab-separated column names of attached measurements).
    pub info_names: String,
    /// `info_values`.
    pub info_values: String,
    /// Its own colour is used (`use_color`).
    pub use_color: bool,
    /// Colour (`color`, read when `use_color`).
    pub color: [f64; 3],
    /// Time interpolation mode (`interp`, default 0).
    pub interp: i64,
    /// Branches (the first is the ruler; a later one starts at a point of an earlier one).
    pub branches: Vec<Vec<RulerPoint>>,
    /// Keys of its sections not mapped above: (section below the ruler's, key, value).
    pub unknown: Vec<(String, String, String)>,
}

impl ProjectRuler {
    /// A new one-branch ruler at time 0.
    pub fn new(name: String, mode: i64, points: &[[f64; 3]]) -> Self {
        Self {
            name,
            group: 0,
            mode,
            display: true,
            transient: false,
            time: 0,
            info_names: String::new(),
            info_values: String::new(),
            use_color: false,
            color: [1.0; 3],
            interp: 0,
            branches: vec![points.iter().map(|p| RulerPoint::at(*p)).collect()],
            unknown: Vec::new(),
        }
    }

    /// The first branch's points at their first time point (world coordinates).
    pub fn points(&self) -> Vec<[f64; 3]> {
        self.branches
            .first()
            .map(|b| b.iter().map(RulerPoint::position).collect())
            .unwrap_or_default()
    }
}

/// Most rulers, branches and points read per level (a guard against absurd `num` values).
const MAX: usize = 100_000;

/// Whether a tree section path lies in ruler `i`'s sections (`views/_0/rulers/_i[/…]`); returns
/// the part below.
fn below<'a>(path: &'a str, ruler: &str) -> Option<&'a str> {
    let rest = path.strip_prefix(ruler)?;
    (rest.is_empty() || rest.starts_with('/')).then_some(rest)
}

/// Reads `[views/0/rulers]`. Unmapped keys of a ruler's sections go into its `unknown`; the
/// caller leaves every section below `views/_0/rulers/` out of the project's unknown keys.
/// `head_default`: the file is from 2.34 or later (used for `type` when a ruler has no points).
pub(super) fn read_rulers(r: &mut Reader, head_default: bool) -> Vec<ProjectRuler> {
    let base = "views/0/rulers";
    let n = r.count(base, MAX);
    let mut out = Vec::new();
    for i in 0..n {
        let sec = format!("{base}/{i}");
        if !r.tree.has_section(&sec) {
            continue;
        }
        let mut head_layout = false;
        let mut legacy_layout = false;
        let mut ruler = ProjectRuler {
            name: r.string(&sec, "name").unwrap_or_default(),
            group: r.i64(&sec, "group").unwrap_or(0),
            mode: 0,
            display: r.bool(&sec, "display").unwrap_or(true),
            transient: r.bool(&sec, "transient").unwrap_or(false),
            time: r.i64(&sec, "time").unwrap_or(0),
            info_names: r.string(&sec, "info_names").unwrap_or_default(),
            info_values: r.string(&sec, "info_values").unwrap_or_default(),
            use_color: r.bool(&sec, "use_color").unwrap_or(false),
            color: r.vec3(&sec, "color").unwrap_or([1.0; 3]),
            interp: r.i64(&sec, "interp").unwrap_or(0),
            branches: Vec::new(),
            unknown: Vec::new(),
        };
        let ty = r.i64(&sec, "type");
        r.count(&format!("{sec}/branches"), MAX);
        // `num` counts branches (or, in the oldest files, points).
        let num = r.count(&sec, MAX);
        for j in 0..num {
            let old_point = [format!("{sec}/points/{j}"), format!("{sec}/points{j}")]
                .into_iter()
                .find(|p| r.tree.has_section(p));
            if let Some(p) = old_point {
                legacy_layout = true;
                if let Some(v) = r.vec3(&p, "point") {
                    if ruler.branches.is_empty() {
                        ruler.branches.push(Vec::new());
                    }
                    ruler.branches[0].push(RulerPoint::at(v));
                }
                continue;
            }
            let head = format!("{sec}/branches{j}");
            let (bsec, is_head) = if r.tree.has_section(&head) {
                (head, true)
            } else {
                (format!("{sec}/branches/{j}"), false)
            };
            if !r.tree.has_section(&bsec) {
                continue;
            }
            head_layout |= is_head;
            legacy_layout |= !is_head;
            let np = r.count(&bsec, MAX);
            let time_point = r.bool(&bsec, "time_point").unwrap_or(false);
            let mut branch = Vec::new();
            for k in 0..np {
                if time_point {
                    let psec = format!("{bsec}/point{k}");
                    let nt = r.count(&psec, MAX);
                    let locked = r.bool(&psec, "locked").unwrap_or(false);
                    let id = r.string(&psec, "id");
                    let mut times = Vec::new();
                    for t in 0..nt {
                        let split = (
                            r.i64(&psec, &format!("tp{t}_time")),
                            r.vec3(&psec, &format!("tp{t}_pos")),
                        );
                        if let (Some(tt), Some(p)) = split {
                            times.push((tt.max(0) as u64, p));
                        } else if let Some(v) = r.string(&psec, &format!("tp{t}")) {
                            // Older: "t x y z".
                            let n: Vec<f64> = v
                                .split_whitespace()
                                .filter_map(|x| x.parse::<f64>().ok())
                                .filter(|x| x.is_finite())
                                .collect();
                            if let [tt, x, y, z, ..] = n[..] {
                                times.push((tt.max(0.0) as u64, [x, y, z]));
                            }
                        }
                    }
                    if !times.is_empty() {
                        branch.push(RulerPoint { times, locked, id });
                    }
                } else if let Some(v) = r.string(&bsec, &format!("point{k}")) {
                    // "x y z locked [id]".
                    let parts: Vec<&str> = v.split_whitespace().collect();
                    let xyz = parts.get(..3).and_then(|p| parse_vec3(&p.join(" ")));
                    if let Some(p) = xyz {
                        branch.push(RulerPoint {
                            times: vec![(0, p)],
                            locked: parts.get(3).is_some_and(|l| *l != "0"),
                            id: parts.get(4).map(|s| s.to_string()),
                        });
                    }
                }
            }
            ruler.branches.push(branch);
        }
        // A ruler without points in either layout: by the writer's version.
        let legacy_ids = if head_layout == legacy_layout {
            !head_default
        } else {
            legacy_layout
        };
        ruler.mode = match ty {
            Some(t) if legacy_ids && (0..=5).contains(&t) => t + 1,
            Some(t) => t,
            None => {
                let n = ruler.points().len();
                match n {
                    1 => mode::LOCATOR,
                    2 => mode::LINE,
                    _ => mode::POLYLINE,
                }
            }
        };
        out.push((i, ruler));
    }
    // Unmapped keys stay with their ruler.
    for (i, ruler) in &mut out {
        let prefix = normalize_path(&format!("{base}/{i}"));
        for s in r.tree.sections() {
            let Some(rest) = below(&s.path, &prefix) else {
                continue;
            };
            for (k, v) in &s.entries {
                if !r.used.contains(&(s.path.clone(), k.clone())) {
                    ruler.unknown.push((rest.to_string(), k.clone(), v.clone()));
                }
            }
        }
    }
    out.into_iter().map(|(_, r)| r).collect()
}

fn b(v: bool) -> &'static str {
    if v {
        "1"
    } else {
        "0"
    }
}

/// Writes `[views/0/rulers]` in HEAD's layout (nothing when there are no rulers, as FluoRender).
pub(super) fn write_rulers(t: &mut Tree, rulers: &[ProjectRuler]) {
    if rulers.is_empty() {
        return;
    }
    let base = "views/0/rulers";
    t.set(base, "num", rulers.len().to_string());
    for (i, r) in rulers.iter().enumerate() {
        let sec = format!("{base}/{i}");
        t.set(&sec, "name", r.name.clone());
        t.set(&sec, "group", r.group.to_string());
        t.set(&sec, "type", r.mode.to_string());
        t.set(&sec, "display", b(r.display));
        t.set(&sec, "transient", b(r.transient));
        t.set(&sec, "time", r.time.to_string());
        t.set(&sec, "info_names", r.info_names.clone());
        t.set(&sec, "info_values", r.info_values.clone());
        t.set(&sec, "use_color", b(r.use_color));
        t.set(&sec, "color", fmt_vec3(r.color));
        t.set(&sec, "interp", r.interp.to_string());
        t.set(&sec, "num", r.branches.len().to_string());
        t.set(
            &format!("{sec}/branches"),
            "num",
            r.branches.len().to_string(),
        );
        for (j, br) in r.branches.iter().enumerate() {
            let bsec = format!("{sec}/branches{j}");
            t.set(&bsec, "num", br.len().to_string());
            t.set(&bsec, "time_point", "1");
            for (k, p) in br.iter().enumerate() {
                let psec = format!("{bsec}/point{k}");
                t.set(&psec, "num", p.times.len().to_string());
                t.set(&psec, "locked", b(p.locked));
                if let Some(id) = &p.id {
                    t.set(&psec, "id", id.clone());
                }
                for (ti, (time, pos)) in p.times.iter().enumerate() {
                    t.set(&psec, &format!("tp{ti}_time"), time.to_string());
                    t.set(&psec, &format!("tp{ti}_pos"), fmt_vec3(*pos));
                }
            }
        }
        for (rest, k, v) in &r.unknown {
            let s = format!("{sec}{rest}");
            if t.get(&s, k).is_none() {
                t.set(&s, k, v.clone());
            }
        }
    }
}

/// Total length of the first branch, in the coordinates' units.
pub fn length(r: &ProjectRuler) -> f64 {
    r.points()
        .windows(2)
        .map(|w| {
            let d = [0, 1, 2].map(|a| w[1][a] - w[0][a]);
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        })
        .sum()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::project::parse_str;
    use std::path::Path;

    /// A 2.34 (HEAD `Project::SaveRulerList`) rulers section: a line, a two-branch polyline
    /// with a point moved at time 3, a protractor and a locator, plus a key this program does
    /// not know.
    const HEAD: &str = "<?xml version=\"1.0\"?>\n<FluoRender><ver_major>2</ver_major><ver_minor>34</ver_minor>\
<views><num>1</num><_0><rulers><num>4</num>\
<_0><name>Ruler 1</name><group>2</group><type>1</type><display>1</display><transient>0</transient>\
<time>0</time><info_names></info_names><info_values></info_values><use_color>1</use_color>\
<color>[1;0.5;0]</color><interp>0</interp><num>1</num><future_key>x</future_key>\
<branches><num>1</num></branches>\
<branches0><num>2</num><time_point>1</time_point>\
<point0><num>1</num><locked>0</locked><id>7</id><tp0_time>0</tp0_time><tp0_pos>[0;0;0]</tp0_pos></point0>\
<point1><num>1</num><locked>1</locked><id>8</id><tp0_time>0</tp0_time><tp0_pos>[3;4;0]</tp0_pos></point1>\
</branches0></_0>\
<_1><name>Ruler 2</name><type>2</type><num>2</num><branches><num>2</num></branches>\
<branches0><num>3</num><time_point>1</time_point>\
<point0><num>1</num><tp0_time>0</tp0_time><tp0_pos>[0;0;0]</tp0_pos></point0>\
<point1><num>2</num><tp0_time>0</tp0_time><tp0_pos>[0;0;2]</tp0_pos><tp1_time>3</tp1_time><tp1_pos>[0;0;5]</tp1_pos></point1>\
<point2><num>1</num><tp0_time>0</tp0_time><tp0_pos>[0;1;2]</tp0_pos></point2></branches0>\
<branches1><num>2</num><time_point>1</time_point>\
<point0><num>1</num><tp0_time>0</tp0_time><tp0_pos>[0;0;2]</tp0_pos></point0>\
<point1><num>1</num><tp0_time>0</tp0_time><tp0_pos>[9;0;2]</tp0_pos></point1></branches1></_1>\
<_2><name>Angle</name><type>5</type><num>1</num><branches0><num>3</num><time_point>1</time_point>\
<point0><num>1</num><tp0_time>0</tp0_time><tp0_pos>[1;0;0]</tp0_pos></point0>\
<point1><num>1</num><tp0_time>0</tp0_time><tp0_pos>[0;0;0]</tp0_pos></point1>\
<point2><num>1</num><tp0_time>0</tp0_time><tp0_pos>[0;1;0]</tp0_pos></point2></branches0></_2>\
<_3><name>Spot</name><type>3</type><num>1</num><branches0><num>1</num><time_point>1</time_point>\
<point0><num>1</num><tp0_time>0</tp0_time><tp0_pos>[5;6;7]</tp0_pos></point0></branches0></_3>\
</rulers></_0></views></FluoRender>";

    #[test]
    fn reads_head_rulers_with_lengths_kinds_and_unknown_keys() {
        let p = parse_str(HEAD, Path::new("r.vrp")).unwrap();
        let r = &p.view.rulers;
        assert_eq!(r.len(), 4, "{:?}", p.warnings);
        assert_eq!(r[0].name, "Ruler 1");
        assert_eq!((r[0].mode, r[0].group), (mode::LINE, 2));
        assert!(r[0].use_color);
        assert_eq!(r[0].color, [1.0, 0.5, 0.0]);
        assert_eq!(r[0].points(), vec![[0.0; 3], [3.0, 4.0, 0.0]]);
        assert!(r[0].branches[0][1].locked);
        assert_eq!(r[0].branches[0][1].id.as_deref(), Some("8"));
        assert_eq!(length(&r[0]), 5.0);
        assert_eq!(
            r[0].unknown,
            vec![(String::new(), "future_key".into(), "x".into())]
        );
        assert_eq!(r[1].mode, mode::POLYLINE);
        assert_eq!(r[1].branches.len(), 2);
        assert_eq!(
            r[1].branches[0][1].times,
            vec![(0, [0.0, 0.0, 2.0]), (3, [0.0, 0.0, 5.0])]
        );
        // The first branch at its first time points: 2 + 1.
        assert_eq!(length(&r[1]), 3.0);
        assert_eq!(r[2].mode, mode::PROTRACTOR);
        assert_eq!(r[3].mode, mode::LOCATOR);
        assert_eq!(r[3].points(), vec![[5.0, 6.0, 7.0]]);
        // Nothing of the rulers is left in the project's unknown keys.
        assert!(p
            .unknown
            .sections()
            .iter()
            .all(|s| !s.path.contains("rulers/")));
    }

    #[test]
    fn writes_them_back_as_read() {
        let p = parse_str(HEAD, Path::new("r.vrp")).unwrap();
        let x = p.to_xml(Path::new("."));
        assert!(x.contains("<branches0>"), "{x}");
        assert!(x.contains("<future_key>x</future_key>"), "{x}");
        let q = parse_str(&x, Path::new("r.vrp")).unwrap();
        assert_eq!(q.view.rulers, p.view.rulers);
        // A ruler deleted: the others are renumbered and keep their own unknown keys.
        let mut p2 = p.clone();
        p2.view.rulers.remove(0);
        let q2 = parse_str(&p2.to_xml(Path::new(".")), Path::new("r.vrp")).unwrap();
        assert_eq!(q2.view.rulers, p2.view.rulers);
        assert!(!p2.to_xml(Path::new(".")).contains("future_key"));
    }

    #[test]
    fn reads_older_layouts_and_type_ids() {
        // RulerHandler::Save before time points (INI): `branches/J`, `pointK = x y z locked`,
        // `type` 0 = line, 4 = protractor; and the oldest `points/K point = x y z` (1 = polyline).
        let ini = "ver_major=2\nver_minor=24\n[views/0/rulers]\nnum=3\n\
[views/0/rulers/0]\nname=a\ntype=0\ndisplay=1\nnum=1\n\
[views/0/rulers/0/branches/0]\nnum=2\npoint0=1 1 1 0\npoint1=1 1 4 1\n\
[views/0/rulers/1]\nname=b\ntype=4\nnum=1\n\
[views/0/rulers/1/branches/0]\nnum=3\npoint0=1 0 0 0 3\npoint1=0 0 0 0 4\npoint2=0 2 0 0 5\n\
[views/0/rulers/2]\nname=c\ntype=1\nnum=3\n\
[views/0/rulers/2/points/0]\npoint=0 0 0\n[views/0/rulers/2/points/1]\npoint=1 0 0\n\
[views/0/rulers/2/points/2]\npoint=1 1 0\n";
        let p = parse_str(ini, Path::new("o.vrp")).unwrap();
        let r = &p.view.rulers;
        assert_eq!(r.len(), 3, "{:?}", p.warnings);
        assert_eq!((r[0].mode, length(&r[0])), (mode::LINE, 3.0));
        assert!(r[0].branches[0][1].locked);
        assert_eq!(r[1].mode, mode::PROTRACTOR);
        assert_eq!(r[1].branches[0][2].id.as_deref(), Some("5"));
        assert_eq!((r[2].mode, length(&r[2])), (mode::POLYLINE, 2.0));
        // Time-point branches with `tpT = t x y z`.
        let tp = "[views/0/rulers]\nnum=1\n[views/0/rulers/0]\ntype=0\nnum=1\n\
[views/0/rulers/0/branches/0]\nnum=2\ntime_point=1\n\
[views/0/rulers/0/branches/0/point0]\nnum=1\nlocked=0\ntp0=0 0 0 0\n\
[views/0/rulers/0/branches/0/point1]\nnum=1\nlocked=0\ntp0=0 0 6 8\n";
        let p = parse_str(tp, Path::new("t.vrp")).unwrap();
        let r = &p.view.rulers;
        assert_eq!((r[0].mode, length(&r[0])), (mode::LINE, 10.0));
        // No points: the type ids go by the version.
        for (minor, want) in [(34, mode::LINE), (24, mode::POLYLINE)] {
            let t = format!(
                "ver_major=2\nver_minor={minor}\n[views/0/rulers]\nnum=1\n[views/0/rulers/0]\ntype=1\nnum=0\n"
            );
            let p = parse_str(&t, Path::new("e.vrp")).unwrap();
            assert_eq!(p.view.rulers[0].mode, want, "2.{minor}");
            assert!(p.view.rulers[0].points().is_empty());
        }
    }
}
