//! Timing of UI frames: what an automated run (`--script`, `--exit-after-frames`) prints as
//! its `ui-frames:` line, the figures the README's desktop timings quote.

/// Timing of UI frames, for the exit summary.
#[derive(Default)]
pub(super) struct FrameTimes {
    pub(super) ms: Vec<f64>,
    /// Time of the volume drawing in frames that drew bricks, how many, the longest one.
    pub(super) render: Vec<(f64, usize, f64)>,
    /// The frame budget, ms.
    pub(super) budget_ms: f64,
    /// UI frames while the camera was dragged, ms.
    pub(super) interactive: Vec<f64>,
}

impl FrameTimes {
    /// The `ui-frames:` line printed when an automated run ends (JSON).
    pub(super) fn summary(&self) -> serde_json::Value {
        let mut v = self.ms.clone();
        v.sort_by(f64::total_cmp);
        let at = |q: f64| -> f64 {
            if v.is_empty() {
                0.0
            } else {
                v[((v.len() - 1) as f64 * q).round() as usize]
            }
        };
        let drawing: Vec<f64> = self.render.iter().map(|r| r.0).collect();
        let max_render = drawing.iter().copied().fold(0.0, f64::max);
        let bricks: usize = self.render.iter().map(|r| r.1).sum();
        // What a drawing frame took beyond its budget and its longest brick: the fixed cost of
        // a frame (compositing the partial image), which the "budget plus one brick" bound
        // does not cover.
        let beyond = self
            .render
            .iter()
            .map(|r| (r.0 - self.budget_ms - r.2).max(0.0))
            .fold(0.0, f64::max);
        let longest_brick = self.render.iter().map(|r| r.2).fold(0.0, f64::max);
        serde_json::json!({
            "frames": v.len(),
            "median_ms": at(0.5),
            "p95_ms": at(0.95),
            "max_ms": at(1.0),
            "drawing_frames": drawing.len(),
            "max_drawing_ms": max_render,
            "bricks": bricks,
            "interactive_frames": self.interactive.len(),
            "interactive_max_ms": self.interactive.iter().copied().fold(0.0, f64::max),
            "interactive_mean_ms": if self.interactive.is_empty() { 0.0 } else { self.interactive.iter().sum::<f64>() / self.interactive.len() as f64 },
            "budget_ms": self.budget_ms,
            "longest_brick_ms": longest_brick,
            "max_beyond_budget_and_brick_ms": beyond,
            "mean_ms_per_brick": if bricks > 0 { drawing.iter().sum::<f64>() / bricks as f64 } else { 0.0 },
        })
    }
}
