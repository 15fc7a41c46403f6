//! Small SVG charts (plotters) for benchmark and measurement results.
//!
//! Every chart in the crate is drawn here: a [`Figure`] is a grid of [`Panel`]s, each with two
//! [`Axis`]es (linear or log, fixed or fitted range, optional category names on x) and
//! [`Layer`]s of points drawn as lines, points or bars. [`line_chart`] is the one-panel
//! shorthand used by the benchmarks.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

pub use plotters::style::{RGBColor, BLACK, BLUE, CYAN, GREEN, MAGENTA, RED};

/// One named series of (x, y) points.
pub struct Series {
    /// Legend label (empty: no legend entry).
    pub name: String,
    /// Points, in drawing order.
    pub points: Vec<(f64, f64)>,
}

/// Axis scaling.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// Linear axis.
    Linear,
    /// Base-10 logarithmic axis (values must be > 0).
    Log,
}

/// The colours given to layers in order where a chart does not pick its own.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Colour `k` of plotters' 99-colour palette.
pub fn palette99(k: usize) -> RGBColor {
    let (r, g, b) = Palette99::pick(k).rgb();
    RGBColor(r, g, b)
}

/// How a layer's points are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mark {
    /// A polyline of this stroke width.
    Line(u32),
    /// A polyline of this stroke width with a filled dot of this radius at every point.
    LinePoints(u32, i32),
    /// Filled dots of this radius.
    Points(i32),
    /// A filled bar per point, from x to x + `width` and from `base` up to y.
    Bars {
        /// Bar width in x units.
        width: f64,
        /// Where bars start on y.
        base: f64,
    },
}

/// A series with how it is drawn.
pub struct Layer {
    /// The points and their legend label.
    pub series: Series,
    /// Line, points or bars.
    pub mark: Mark,
    /// Stroke and fill colour.
    pub color: RGBColor,
}

impl Layer {
    /// A layer named `name` (empty: not in the legend).
    pub fn new(
        name: impl Into<String>,
        points: Vec<(f64, f64)>,
        mark: Mark,
        color: RGBColor,
    ) -> Self {
        Layer {
            series: Series {
                name: name.into(),
                points,
            },
            mark,
            color,
        }
    }
}

/// One axis of a panel.
pub struct Axis {
    /// Axis description (empty: none).
    pub label: String,
    /// Linear or log.
    pub scale: Scale,
    /// Fixed range; `None` fits the data with a little padding.
    pub range: Option<(f64, f64)>,
    /// Names for the integer positions 0, 1, … (x only): labels those ticks and no others.
    pub categories: Vec<String>,
}

impl Axis {
    /// An axis fitted to the data.
    pub fn new(label: impl Into<String>, scale: Scale) -> Self {
        Axis {
            label: label.into(),
            scale,
            range: None,
            categories: Vec::new(),
        }
    }

    /// The same axis over `lo..hi`.
    pub fn range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }

    /// The same axis labelled with `names` at 0, 1, ….
    pub fn categories(mut self, names: Vec<String>) -> Self {
        self.categories = names;
        self
    }
}

/// Where a panel's legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Legend {
    /// No legend.
    Hidden,
    /// plotters' default place (the middle).
    Default,
    /// Top right corner.
    UpperRight,
}

/// One chart: caption, axes, layers and legend.
pub struct Panel {
    /// Caption above the plot.
    pub caption: String,
    /// Caption font size.
    pub caption_size: u32,
    /// Margin around the panel, pixels.
    pub margin: u32,
    /// Room for the x and y tick labels, pixels.
    pub label_areas: (u32, u32),
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// What is drawn, in order.
    pub layers: Vec<Layer>,
    /// The legend (drawn only where a layer has a name).
    pub legend: Legend,
}

impl Panel {
    /// A panel with the usual sizes (caption 20, margin 12, label areas 40 × 60, legend).
    pub fn new(caption: impl Into<String>, x: Axis, y: Axis, layers: Vec<Layer>) -> Self {
        Panel {
            caption: caption.into(),
            caption_size: 20,
            margin: 12,
            label_areas: (40, 60),
            x,
            y,
            layers,
            legend: Legend::Default,
        }
    }
}

/// A picture of `rows × cols` panels (filled row by row), with an optional title above.
pub struct Figure {
    /// Width and height in pixels.
    pub size: (u32, u32),
    /// Title text and font size.
    pub title: Option<(String, u32)>,
    /// Rows and columns of the panel grid.
    pub grid: (usize, usize),
    /// The panels.
    pub panels: Vec<Panel>,
}

impl Figure {
    /// A picture of one panel.
    pub fn single(size: (u32, u32), panel: Panel) -> Self {
        Figure {
            size,
            title: None,
            grid: (1, 1),
            panels: vec![panel],
        }
    }
}

fn range(values: impl Iterator<Item = f64>, scale: Scale) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (scale == Scale::Linear || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    match scale {
        Scale::Linear => {
            let pad = ((hi - lo) * 0.05).max(1e-9);
            (lo - pad, hi + pad)
        }
        Scale::Log => (lo / 1.3, hi * 1.3),
    }
}

/// Writes `figure` to `path` as SVG.
pub fn write_svg(path: &Path, figure: &Figure) -> Result<(), String> {
    let root = SVGBackend::new(path, figure.size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let area = match &figure.title {
        Some((title, size)) => root
            .titled(title, ("sans-serif", *size))
            .map_err(|e| e.to_string())?,
        None => root.clone(),
    };
    if figure.grid == (1, 1) {
        if let Some(p) = figure.panels.first() {
            draw_panel(&area, p)?;
        }
    } else {
        for (cell, p) in area.split_evenly(figure.grid).iter().zip(&figure.panels) {
            draw_panel(cell, p)?;
        }
    }
    root.present().map_err(|e| e.to_string())
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), String> {
    let all = || p.layers.iter().flat_map(|l| l.series.points.iter());
    let (x0, x1) =
        p.x.range
            .unwrap_or_else(|| range(all().map(|q| q.0), p.x.scale));
    let (y0, y1) =
        p.y.range
            .unwrap_or_else(|| range(all().map(|q| q.1), p.y.scale));
    let drawable = |q: &(f64, f64)| {
        q.0.is_finite()
            && q.1.is_finite()
            && (p.x.scale == Scale::Linear || q.0 > 0.0)
            && (p.y.scale == Scale::Linear || q.1 > 0.0)
    };
    let categories = &p.x.categories;
    let category = |x: &f64| -> String {
        let i = x.round();
        if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < categories.len() {
            categories[i as usize].clone()
        } else {
            String::new()
        }
    };
    let labelled = p.layers.iter().any(|l| !l.series.name.is_empty());
    let e = |e: &dyn std::fmt::Display| e.to_string();
    macro_rules! draw {
        ($chart:expr) => {{
            let mut chart = $chart;
            let mut mesh = chart.configure_mesh();
            if !p.x.label.is_empty() {
                mesh.x_desc(p.x.label.as_str());
            }
            if !p.y.label.is_empty() {
                mesh.y_desc(p.y.label.as_str());
            }
            if !categories.is_empty() {
                mesh.x_labels(categories.len() * 2 + 1)
                    .x_label_formatter(&category);
            }
            mesh.draw().map_err(|x| e(&x))?;
            for l in &p.layers {
                let color = l.color;
                let pts: Vec<(f64, f64)> =
                    l.series.points.iter().copied().filter(drawable).collect();
                let anno = match l.mark {
                    Mark::Line(w) | Mark::LinePoints(w, _) => {
                        let anno = chart
                            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(w)))
                            .map_err(|x| e(&x))?;
                        if !l.series.name.is_empty() {
                            anno.label(l.series.name.as_str()).legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(w))
                            });
                        }
                        if let Mark::LinePoints(_, r) = l.mark {
                            chart
                                .draw_series(pts.iter().map(|q| Circle::new(*q, r, color.filled())))
                                .map_err(|x| e(&x))?;
                        }
                        None
                    }
                    Mark::Points(r) => Some((
                        chart
                            .draw_series(pts.iter().map(|q| Circle::new(*q, r, color.filled())))
                            .map_err(|x| e(&x))?,
                        r,
                    )),
                    Mark::Bars { width, base } => {
                        let anno = chart
                            .draw_series(pts.iter().map(|&(x, y)| {
                                Rectangle::new([(x, base), (x + width, y)], color.filled())
                            }))
                            .map_err(|x| e(&x))?;
                        if !l.series.name.is_empty() {
                            anno.label(l.series.name.as_str()).legend(move |(x, y)| {
                                Rectangle::new([(x, y - 5), (x + 10, y + 5)], color.filled())
                            });
                        }
                        None
                    }
                };
                if let Some((anno, r)) = anno {
                    if !l.series.name.is_empty() {
                        anno.label(l.series.name.as_str())
                            .legend(move |(x, y)| Circle::new((x + 7, y), r, color.filled()));
                    }
                }
            }
            if labelled && p.legend != Legend::Hidden {
                let mut labels = chart.configure_series_labels();
                if p.legend == Legend::UpperRight {
                    labels.position(SeriesLabelPosition::UpperRight);
                }
                labels
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()
                    .map_err(|x| e(&x))?;
            }
        }};
    }
    let mut b = ChartBuilder::on(area);
    b.caption(p.caption.as_str(), ("sans-serif", p.caption_size))
        .margin(p.margin)
        .x_label_area_size(p.label_areas.0)
        .y_label_area_size(p.label_areas.1);
    match (p.x.scale, p.y.scale) {
        (Scale::Linear, Scale::Linear) => {
            draw!(b.build_cartesian_2d(x0..x1, y0..y1).map_err(|x| e(&x))?)
        }
        (Scale::Log, Scale::Linear) => {
            draw!(b
                .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(|x| e(&x))?)
        }
        (Scale::Linear, Scale::Log) => {
            draw!(b
                .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(|x| e(&x))?)
        }
        (Scale::Log, Scale::Log) => draw!(b
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(|x| e(&x))?),
    }
    Ok(())
}

/// Writes a line-and-point chart of `series` to `path` (SVG, 720 × 440, fitted axes, the
/// [`PALETTE`] colours in order).
pub fn line_chart(
    path: &Path,
    title: &str,
    (x_label, x_scale): (&str, Scale),
    (y_label, y_scale): (&str, Scale),
    series: &[Series],
) -> anyhow::Result<()> {
    let layers = series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            Layer::new(
                s.name.clone(),
                s.points.clone(),
                Mark::LinePoints(2, 3),
                PALETTE[i % PALETTE.len()],
            )
        })
        .collect();
    let panel = Panel::new(
        title,
        Axis::new(x_label, x_scale),
        Axis::new(y_label, y_scale),
        layers,
    );
    write_svg(path, &Figure::single((720, 440), panel))
        .map_err(|e| anyhow::anyhow!("chart {}: {e}", path.display()))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn writes_an_svg() {
        let dir = std::env::temp_dir().join(format!("fr_chart_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("c.svg");
        line_chart(
            &p,
            "t",
            ("x", Scale::Log),
            ("y", Scale::Linear),
            &[Series {
                name: "a".into(),
                points: vec![(1.0, 2.0), (10.0, 3.0)],
            }],
        )
        .unwrap();
        let s = std::fs::read_to_string(&p).unwrap();
        assert!(s.starts_with("<svg") && s.contains("polyline"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn draws_a_titled_grid_of_bars_points_and_categories() {
        let dir = std::env::temp_dir().join(format!("fr_chart_grid_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("g.svg");
        let bars = |name: &str| {
            Panel::new(
                "bars",
                Axis::new("", Scale::Linear)
                    .range(-0.5, 1.5)
                    .categories(vec!["box".into(), "gauss".into()]),
                Axis::new("ms", Scale::Log).range(1.0, 100.0),
                vec![Layer::new(
                    name,
                    vec![(-0.4, 20.0), (0.6, 0.5)],
                    Mark::Bars {
                        width: 0.25,
                        base: 1.0,
                    },
                    PALETTE[0],
                )],
            )
        };
        let points = Panel::new(
            "points",
            Axis::new("x", Scale::Linear),
            Axis::new("y", Scale::Linear),
            vec![Layer::new(
                "",
                vec![(0.0, 1.0), (2.0, 3.0)],
                Mark::Points(3),
                RED,
            )],
        );
        let figure = Figure {
            size: (800, 600),
            title: Some(("the title".into(), 22)),
            grid: (1, 3),
            panels: vec![bars("rust"), bars(""), points],
        };
        write_svg(&p, &figure).unwrap();
        let s = std::fs::read_to_string(&p).unwrap();
        assert!(s.contains("the title") && s.contains("gauss") && s.contains("rust"));
        // The points panel: two dots.
        assert!(s.matches("<circle").count() >= 2, "{s}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
