//! Shared helpers of the LunarSimulator tests: a fixed-step run of the
//! plain model and the identification of frequencies, periods and damping
//! from simulated signals.
#![allow(dead_code)]

use fmu_lunar::params::{DriveGains, LunarParams};
use fmu_lunar::simulator::{Inputs, Lunar, Outputs, Plant};

/// One recorded sample.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    pub t: f64,
    pub o: Outputs,
}

/// Runs `plant` from rest for `duration` s in communication steps of `h`,
/// with the inputs `input(t)` held over each step; records every step.
pub fn run(plant: Plant, duration: f64, h: f64, input: impl Fn(f64) -> Inputs) -> Vec<Sample> {
    let mut lunar = Lunar::new(plant, 0.0);
    let n = (duration / h).round() as usize;
    let mut out = Vec::with_capacity(n + 1);
    let u0 = input(0.0);
    out.push(Sample {
        t: 0.0,
        o: lunar.outputs(&u0),
    });
    for i in 0..n {
        let t = i as f64 * h;
        let u = input(t);
        lunar.advance(&u, h);
        out.push(Sample {
            t: (i + 1) as f64 * h,
            o: lunar.outputs(&u),
        });
    }
    out
}

/// The plant of `p` with its design-point gains.
pub fn plant(p: LunarParams) -> Plant {
    Plant::new(p)
}

/// The plant of `p` with no cable-angle feedback (a = b = 0).
pub fn open_loop(p: LunarParams) -> Plant {
    Plant::with_gains(p, DriveGains { a: 0.0, b: 0.0 })
}

/// A force pulse of `f` N on the vehicle from 0 to `width` s.
pub fn pulse(f: f64, width: f64) -> impl Fn(f64) -> Inputs {
    move |t| Inputs {
        disturbance_force: if t < width { f } else { 0.0 },
        ..Inputs::default()
    }
}

/// |Σ w_k y_k e^{−jωt_k}| with a Hann window over the samples.
fn dft_magnitude(t: &[f64], y: &[f64], omega: f64) -> f64 {
    let n = y.len();
    let (mut re, mut im) = (0.0, 0.0);
    for k in 0..n {
        let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / (n - 1) as f64).cos();
        let (s, c) = (omega * t[k]).sin_cos();
        re += w * y[k] * c;
        im -= w * y[k] * s;
    }
    re.hypot(im)
}

/// The frequency of the largest spectral peak of `y(t)` in `[lo, hi]`
/// rad/s: a scan at a quarter of the resolution 2π/T, then golden-section
/// refinement of the windowed DFT magnitude.
pub fn spectral_peak(t: &[f64], y: &[f64], lo: f64, hi: f64) -> f64 {
    let span = t[t.len() - 1] - t[0];
    let step = 0.25 * 2.0 * std::f64::consts::PI / span;
    let mut best = (lo, 0.0);
    let mut w = lo;
    while w <= hi {
        let m = dft_magnitude(t, y, w);
        if m > best.1 {
            best = (w, m);
        }
        w += step;
    }
    let (mut a, mut b) = ((best.0 - step).max(lo), (best.0 + step).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if dft_magnitude(t, y, c) > dft_magnitude(t, y, d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

/// A damped oscillation identified from its first zero crossings and extrema.
#[derive(Clone, Copy, Debug)]
pub struct Oscillation {
    /// Damped period Td from the first three zero crossings (one cycle), s.
    pub damped_period: f64,
    /// Damping ratio from the logarithmic decrement of the first two
    /// half-cycle extrema.
    pub zeta: f64,
}

impl Oscillation {
    /// The undamped natural period 2π/ωn = Td √(1 − ζ²), s.
    pub fn natural_period(&self) -> f64 {
        self.damped_period * (1.0 - self.zeta * self.zeta).sqrt()
    }
}

/// Identifies the oscillation of `y(t)` (about zero) after `t0`: crossings
/// by linear interpolation, extrema as the largest |y| between crossings.
/// NaN if fewer than three crossings follow `t0`.
pub fn oscillation(t: &[f64], y: &[f64], t0: f64) -> Oscillation {
    let start = t.iter().position(|&x| x >= t0).unwrap_or(0);
    let mut crossings = Vec::new();
    for k in start..y.len() - 1 {
        if (y[k] <= 0.0 && y[k + 1] > 0.0) || (y[k] >= 0.0 && y[k + 1] < 0.0) {
            let f = y[k] / (y[k] - y[k + 1]);
            crossings.push((t[k] + f * (t[k + 1] - t[k]), k));
        }
        if crossings.len() == 3 {
            break;
        }
    }
    if crossings.len() < 3 {
        return Oscillation {
            damped_period: f64::NAN,
            zeta: f64::NAN,
        };
    }
    let peak = |a: usize, b: usize| y[a..=b].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let p1 = peak(crossings[0].1, crossings[1].1);
    let p2 = peak(crossings[1].1, crossings[2].1);
    // Half-cycle decrement δ = ln(p1/p2) = πζ/√(1−ζ²).
    let d = (p1 / p2).ln();
    Oscillation {
        damped_period: crossings[2].0 - crossings[0].0,
        zeta: d / (std::f64::consts::PI.powi(2) + d * d).sqrt(),
    }
}

/// RMS of `y` over the samples with t in [a, b).
pub fn rms(t: &[f64], y: &[f64], a: f64, b: f64) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (ti, yi) in t.iter().zip(y) {
        if *ti >= a && *ti < b {
            s += yi * yi;
            n += 1;
        }
    }
    (s / n.max(1) as f64).sqrt()
}

/// The column `f` of a run.
pub fn column(run: &[Sample], f: impl Fn(&Outputs) -> f64) -> (Vec<f64>, Vec<f64>) {
    (
        run.iter().map(|s| s.t).collect(),
        run.iter().map(|s| f(&s.o)).collect(),
    )
}
