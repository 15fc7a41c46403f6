//! The 2-D paint buffer a stroke is stamped into (§4.2, `RenderView::GenerateBrushStrokes`):
//! 1.0 in the seed disc (radius r1), 0.5 in the grow disc (radius r2), MAX blending.

use super::{SegmentError, SelectMode};

/// Units of brush radii.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BrushUnits {
    /// Screen pixels of the view (the stroke script's default).
    #[default]
    Screen,
    /// Data (world) units: the brush scales with zoom (FluoRender's `size_data=1`).
    Data,
}

/// One point of a stroke: pixel position of the view (origin top-left, y down) and pressure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrokePoint {
    /// Column in pixels.
    pub x: f64,
    /// Row in pixels.
    pub y: f64,
    /// Pen pressure in [0, 1] (1 for a mouse).
    pub pressure: f64,
}

/// One brush stroke: its mode, radii, points and how many diffusion iterations follow.
#[derive(Clone, Debug, PartialEq)]
pub struct Stroke {
    /// What the stroke does.
    pub mode: SelectMode,
    /// Seed radius r1 ("Seed Size").
    pub r1: f64,
    /// Grow radius r2 ("Grow Size").
    pub r2: f64,
    /// Units of r1 and r2.
    pub units: BrushUnits,
    /// The path, in view pixels.
    pub points: Vec<StrokePoint>,
    /// Iterations ("Grow Rate") before the `(r2−r1)/200` factor.
    pub iterations: u32,
}

/// A float buffer of the view's size (FluoRender's `gstRBPaintBrush`, red channel).
#[derive(Clone, Debug, PartialEq)]
pub struct PaintBuffer {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Values, row 0 at the top.
    pub data: Vec<f32>,
}

/// The radii a mode actually stamps (§4.2): Erase r1 := r2, Diffuse r1 := 0, Solid r2 := r1;
/// without "use size 2" r2 = r1.
pub fn mode_radii(mode: SelectMode, r1: f64, r2: f64, use_size2: bool) -> (f64, f64) {
    let r2 = if use_size2 { r2 } else { r1 };
    match mode {
        SelectMode::Erase => (r2, r2),
        SelectMode::Diffuse => (0.0, r2),
        SelectMode::Solid => (r1, r1),
        _ => (r1, r2),
    }
}

/// Pressure factor `1 + (p − 0.5)·0.4` when pressure is used and positive, else 1.
pub fn pressure_factor(use_pressure: bool, p: f64) -> f64 {
    if use_pressure && p > 0.0 {
        1.0 + (p - 0.5) * 0.4
    } else {
        1.0
    }
}

impl PaintBuffer {
    /// A cleared buffer (`m_clear_paint`).
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            data: vec![0.0; width as usize * height as usize],
        }
    }

    /// Value of pixel (x, y); 0 outside.
    pub fn get(&self, x: i64, y: i64) -> f32 {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return 0.0;
        }
        self.data[y as usize * self.width as usize + x as usize]
    }

    /// Stamps the two discs at `(cx, cy)` with MAX blending: pixel centres closer than `r1`
    /// get 1.0, closer than `r2` get 0.5 (the stamp shader, `PAINT_SHADER_CODE`).
    pub fn stamp(&mut self, cx: f64, cy: f64, r1: f64, r2: f64) {
        let r = r1.max(r2);
        if !(cx.is_finite() && cy.is_finite() && r.is_finite()) || r <= 0.0 {
            return;
        }
        let (w, h) = (self.width as f64, self.height as f64);
        let x0 = (cx - r - 1.0).floor().clamp(0.0, w) as usize;
        let x1 = (cx + r + 1.0).ceil().clamp(0.0, w) as usize;
        let y0 = (cy - r - 1.0).floor().clamp(0.0, h) as usize;
        let y1 = (cy + r + 1.0).ceil().clamp(0.0, h) as usize;
        for y in y0..y1 {
            let row = &mut self.data[y * self.width as usize..(y + 1) * self.width as usize];
            for (x, v) in row.iter_mut().enumerate().take(x1).skip(x0) {
                let d = ((x as f64 + 0.5 - cx).powi(2) + (y as f64 + 0.5 - cy).powi(2)).sqrt();
                let s = if d < r1 {
                    1.0
                } else if d < r2 {
                    0.5
                } else {
                    0.0
                };
                *v = v.max(s);
            }
        }
    }

    /// Stamps a whole stroke: the first point, then along each segment every
    /// `step = max(r1·pressure·spacing, 0.5)` pixels (`repeat = round(dist/step)`).
    /// `px_per_unit` converts radii to pixels (1 for screen units).
    pub fn stamp_stroke(
        &mut self,
        stroke: &Stroke,
        spacing: f64,
        use_size2: bool,
        use_pressure: bool,
        px_per_unit: f64,
    ) -> Result<(), SegmentError> {
        for (name, v) in [("r1", stroke.r1), ("r2", stroke.r2), ("spacing", spacing)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SegmentError::Parameter {
                    name,
                    value: v,
                    why: "must be a finite number ≥ 0",
                });
            }
        }
        let (r1, r2) = mode_radii(stroke.mode, stroke.r1, stroke.r2, use_size2);
        let (r1, r2) = (r1 * px_per_unit, r2 * px_per_unit);
        let mut prev: Option<StrokePoint> = None;
        for p in &stroke.points {
            if !(p.x.is_finite() && p.y.is_finite()) {
                continue;
            }
            let f = pressure_factor(use_pressure, p.pressure);
            match prev {
                None => self.stamp(p.x, p.y, r1 * f, r2 * f),
                Some(q) => {
                    let dist = ((p.x - q.x).powi(2) + (p.y - q.y).powi(2)).sqrt();
                    let step = (r1 * f * spacing).max(0.5);
                    let repeat = (dist / step).round().min(1e5) as usize;
                    if repeat == 0 {
                        self.stamp(p.x, p.y, r1 * f, r2 * f);
                    }
                    for i in 1..=repeat {
                        let t = i as f64 / repeat as f64;
                        self.stamp(q.x + (p.x - q.x) * t, q.y + (p.y - q.y) * t, r1 * f, r2 * f);
                    }
                }
            }
            prev = Some(*p);
        }
        Ok(())
    }

    /// Pixel rectangle `[x0, x1) × [y0, y1)` of the values ≥ `min`, or `None` if none.
    pub fn bounds(&self, min: f32) -> Option<[u32; 4]> {
        let mut b: Option<[u32; 4]> = None;
        for y in 0..self.height {
            let row = &self.data[(y * self.width) as usize..((y + 1) * self.width) as usize];
            let first = row.iter().position(|&v| v >= min);
            let last = row.iter().rposition(|&v| v >= min);
            if let (Some(a), Some(z)) = (first, last) {
                let (a, z) = (a as u32, z as u32 + 1);
                b = Some(match b {
                    None => [a, z, y, y + 1],
                    Some([x0, x1, y0, _]) => [x0.min(a), x1.max(z), y0, y + 1],
                });
            }
        }
        b
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn stroke(mode: SelectMode, pts: &[(f64, f64)]) -> Stroke {
        Stroke {
            mode,
            r1: 3.0,
            r2: 6.0,
            units: BrushUnits::Screen,
            points: pts
                .iter()
                .map(|&(x, y)| StrokePoint {
                    x,
                    y,
                    pressure: 1.0,
                })
                .collect(),
            iterations: 10,
        }
    }

    #[test]
    fn discs_and_max() {
        let mut p = PaintBuffer::new(32, 32);
        p.stamp_stroke(
            &stroke(SelectMode::Select, &[(16.0, 16.0)]),
            0.1,
            true,
            false,
            1.0,
        )
        .unwrap();
        assert_eq!(p.get(16, 16), 1.0);
        assert_eq!(p.get(16 + 4, 16), 0.5);
        assert_eq!(p.get(16 + 7, 16), 0.0);
        // Solid: r2 := r1 → no 0.5 ring; Erase: r1 := r2 → all 1.0; Diffuse: all 0.5.
        let mut s = PaintBuffer::new(32, 32);
        s.stamp_stroke(
            &stroke(SelectMode::Solid, &[(16.0, 16.0)]),
            0.1,
            true,
            false,
            1.0,
        )
        .unwrap();
        assert_eq!(s.get(20, 16), 0.0);
        let mut e = PaintBuffer::new(32, 32);
        e.stamp_stroke(
            &stroke(SelectMode::Erase, &[(16.0, 16.0)]),
            0.1,
            true,
            false,
            1.0,
        )
        .unwrap();
        assert_eq!(e.get(20, 16), 1.0);
        let mut d = PaintBuffer::new(32, 32);
        d.stamp_stroke(
            &stroke(SelectMode::Diffuse, &[(16.0, 16.0)]),
            0.1,
            true,
            false,
            1.0,
        )
        .unwrap();
        assert_eq!(d.get(16, 16), 0.5);
    }

    #[test]
    fn segments_are_filled() {
        let mut p = PaintBuffer::new(64, 16);
        p.stamp_stroke(
            &stroke(SelectMode::Select, &[(5.0, 8.0), (55.0, 8.0)]),
            0.1,
            true,
            false,
            1.0,
        )
        .unwrap();
        assert!((5..56).all(|x| p.get(x, 8) == 1.0));
        assert_eq!(p.bounds(0.45), Some([0, 61, 2, 14]));
        // Outside the view: nothing, no panic.
        let mut q = PaintBuffer::new(8, 8);
        q.stamp_stroke(
            &stroke(SelectMode::Select, &[(-100.0, -100.0)]),
            0.1,
            true,
            false,
            1.0,
        )
        .unwrap();
        assert_eq!(q.bounds(0.45), None);
    }

    #[test]
    fn pressure_scales_radii() {
        assert_eq!(pressure_factor(false, 0.2), 1.0);
        assert!((pressure_factor(true, 1.0) - 1.2).abs() < 1e-12);
        assert_eq!(pressure_factor(true, 0.0), 1.0);
    }
}
