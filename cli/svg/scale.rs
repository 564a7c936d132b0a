//! Scales: support coordinates and times to pixels, and the step between ticks on either.

/// A step among 1, 2, 5, 10, 20, 50, ... giving at most `target` steps over `span`.
pub(super) fn nice_step(span: i64, target: i64) -> i64 {
    let mut step: i64 = 1;
    loop {
        for m in [1, 2, 5] {
            if span <= (step * m).saturating_mul(target) {
                return step * m;
            }
        }
        step = step.saturating_mul(10);
    }
}

/// Maps support coordinates (y up) to pixels (y down) in one panel.
pub(super) struct Frame {
    /// Left edge of the panel, in pixels.
    pub(super) ox: f64,
    /// Top edge of the panel, in pixels.
    pub(super) oy: f64,
    /// Pixels per unit of length.
    pub(super) scale: f64,
    /// `[x1, x2, y1, y2]` of the support.
    pub(super) bounds: [i64; 4],
}

impl Frame {
    /// The pixel column of `x`.
    pub(super) fn x(&self, x: i64) -> f64 {
        self.ox + (x - self.bounds[0]) as f64 * self.scale
    }
    /// The pixel row of `y` (y up becomes y down).
    pub(super) fn y(&self, y: i64) -> f64 {
        self.oy + (self.bounds[3] - y) as f64 * self.scale
    }
    /// `(x, y, w, h)` in pixels of `[x1, x2, y1, y2]`, clipped to the support.
    pub(super) fn rect(&self, r: [i64; 4]) -> (f64, f64, f64, f64) {
        let b = self.bounds;
        let (x1, x2) = (r[0].max(b[0]), r[1].min(b[1]));
        let (y1, y2) = (r[2].max(b[2]), r[3].min(b[3]));
        let (x1, y2) = (x1.min(x2), y2.max(y1));
        (
            self.x(x1),
            self.y(y2),
            (x2 - x1) as f64 * self.scale,
            (y2 - y1) as f64 * self.scale,
        )
    }
}

/// Horizontal scale of the timeline.
pub(super) struct TimeScale {
    /// The earliest time drawn.
    pub(super) t0: i64,
    /// The latest time drawn: later ones are cut there.
    pub(super) cap: i64,
    /// Pixel column of `t0`.
    pub(super) x0: f64,
    /// Width in pixels from `t0` to `cap`.
    pub(super) w: f64,
}

impl TimeScale {
    /// The pixel column of time `t`, clamped to `t0..=cap`.
    pub(super) fn x(&self, t: i64) -> f64 {
        let t = t.clamp(self.t0, self.cap);
        self.x0 + (t - self.t0) as f64 / (self.cap - self.t0) as f64 * self.w
    }
}
