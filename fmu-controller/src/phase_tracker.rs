//! Continuous phase tracking (mode 3): the "continuous comparison of the
//! phases of two sinusoidal waveforms, one of which exhibits a variable
//! amplitude" recommended for the operational system (NAVWEPS Report 8354,
//! pp. 41-42), holding the displacement 90° behind the force (eq 14) so
//! that M = K/ωn² (eq 3).
//!
//! **Phase detector.** Synchronous (quadrature) demodulation of the
//! displacement z against the force reference, integrated over the force
//! phase θ rather than time:
//!
//! ```text
//! I = ∫ z sin θ dθ,  Q = ∫ z cos θ dθ   over the last half cycle [θ−π, θ]
//! z = a sin(θ − φ) + d  ⇒  I = (π/2) a cos φ − 2d cos θ,  Q = −(π/2) a sin φ + 2d sin θ
//! e = atan2(I, −Q) = 90° − φ            (positive below resonance)
//! ```
//!
//! A half cycle cancels the 2θ ripple of the products exactly; the offset d
//! (static sag of the stand, drifting as the mass burns) is estimated as a
//! straight line in θ from the means of z over the last two full cycles
//! and its contribution is removed analytically. The ratio makes e independent
//! of the amplitude a. The window delays e by a quarter period (15-23 ms at
//! 17-11 Hz) and does not depend on the communication step.
//!
//! **Loop filter.** Near resonance the phase error obeys
//! `e' = −ζωn e + (ωn − ω)` (eq 12 linearized; time constant 1/(ζωn) ≈
//! 1-2.5 s), i.e. a lag `1/(s + ζωn)`, close to an integrator above ζωn.
//! The filter `C(s) = kp (s + 1/ti)(s + 1/tii)/s²` makes the open loop
//! `kp (s+1/ti)(s+1/tii)/(s²(s+ζωn))`: it follows a ramp of ωn (the burn)
//! with zero steady error (type 2 in the integrators, plus the resonator's
//! near-integrator), with a crossover near kp.
//! The model sets kp ∝ ω_start and ti, tii ∝ 1/ω_start (parameters
//! `kp_rel`, `ti_cycles`, `tii_cycles`): the detector's delay is a fixed
//! phase of the drive, so the loop is one function of s/ω on any stand.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::f64::consts::PI;

use crate::blocks::{Mat, StateSpace};
use crate::series::atan2_small;

/// One history point of the running integrals.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Point {
    theta: f64,
    /// sin θ, cos θ.
    sin_cos: (f64, f64),
    t: f64,
    z: f64,
    sz: f64,
    ss: f64,
    sc: f64,
}

/// The running integrals and the time at one phase (a lookup's answer).
#[derive(Clone, Copy, Debug)]
struct Sums {
    t: f64,
    sz: f64,
    ss: f64,
    sc: f64,
}

/// The history points, oldest first, as one slice: a vector and the
/// number of points dropped from its front, removed in bulk once they are
/// at least as many as those kept and [`DROPPED_MAX`]. Cloned, serialized,
/// compared and indexed as the points kept.
#[derive(Debug, Default)]
struct History {
    points: Vec<Point>,
    dropped: usize,
}

impl History {
    #[inline]
    fn live(&self) -> &[Point] {
        &self.points[self.dropped..]
    }

    #[inline]
    fn len(&self) -> usize {
        self.points.len() - self.dropped
    }

    fn push_back(&mut self, p: Point) {
        self.points.push(p);
    }

    /// Drops the oldest point.
    fn pop_front(&mut self) {
        self.dropped += 1;
        if self.dropped >= DROPPED_MAX && 2 * self.dropped >= self.points.len() {
            self.points.drain(..self.dropped);
            self.dropped = 0;
        }
    }

    fn clear(&mut self) {
        self.points.clear();
        self.dropped = 0;
    }
}

/// Points dropped from a [`History`] before they are removed (the kept
/// ones then move to the front: about 200, two cycles at 1 ms).
const DROPPED_MAX: usize = 2048;

impl Clone for History {
    fn clone(&self) -> Self {
        History {
            points: self.live().to_vec(),
            dropped: 0,
        }
    }

    fn clone_from(&mut self, source: &Self) {
        self.points.clear();
        self.points.extend_from_slice(source.live());
        self.dropped = 0;
    }
}

impl PartialEq for History {
    fn eq(&self, other: &Self) -> bool {
        self.live() == other.live()
    }
}

impl Serialize for History {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.live())
    }
}

impl<'de> Deserialize<'de> for History {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(History {
            points: Vec::deserialize(d)?,
            dropped: 0,
        })
    }
}

/// Exact integrals of z, z sin θ and z cos θ over θ from `th0` to `tha`
/// (th0 ≤ tha ≤ th1) for z linear in θ from (th0, z0) to (th1, z1):
///
/// ```text
/// z(θ) = z0 + g (θ − th0),  g = (z1 − z0)/(th1 − th0)
/// ∫ z dθ     = (z0 + z(tha))/2 · (tha − th0)
/// ∫ z sin θ dθ = z0 cos th0 − z(tha) cos tha + g (sin tha − sin th0)
/// ∫ z cos θ dθ = z(tha) sin tha − z0 sin th0 + g (cos tha − cos th0)
/// ```
///
/// (integration by parts). Because θ and z are both taken linear in time
/// over a communication step, this is the exact integral of the
/// interpolated signal; the 2θ ripple and the offset terms cancel over the
/// half-cycle window to rounding, for any phase advance per step.
pub fn segment_integrals(th0: f64, z0: f64, th1: f64, z1: f64, tha: f64) -> (f64, f64, f64) {
    integrals_from(th0, th0.sin_cos(), z0, (th1, z1), tha, true)
}

/// [`segment_integrals`] with (sin th0, cos th0) given; without `trig`,
/// only ∫ z dθ (the others NaN).
#[inline(always)]
fn integrals_from(
    th0: f64,
    (s0, c0): (f64, f64),
    z0: f64,
    (th1, z1): (f64, f64),
    tha: f64,
    trig: bool,
) -> (f64, f64, f64) {
    let d = th1 - th0;
    if d.is_nan() || d <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let g = (z1 - z0) / d;
    let w = tha - th0;
    let za = z0 + g * w;
    let dz = 0.5 * (z0 + za) * w;
    if !trig {
        return (dz, f64::NAN, f64::NAN);
    }
    // Differences of sin/cos written with half-angle products, which keep
    // full relative precision for a small step w; those of the middle
    // th0 + w/2 by the angle sum.
    let (sh, ch) = sin_cos_small(0.5 * w);
    let (sm, cm) = (s0 * ch + c0 * sh, c0 * ch - s0 * sh);
    let dsin = 2.0 * cm * sh; // sin tha − sin th0
    let dcos = -2.0 * sm * sh; // cos tha − cos th0

    // z0 cos th0 − za cos tha = −z0 dcos − (za − z0) cos tha
    let cos_a = c0 + dcos;
    let sin_a = s0 + dsin;
    let i_sin = -z0 * dcos - (za - z0) * cos_a + g * dsin;
    let i_cos = z0 * dsin + (za - z0) * sin_a + g * dcos;
    (dz, i_sin, i_cos)
}

/// sin x, cos x: for |x| ≤ 1/8 (half a step's phase advance up to 0.25
/// rad) by their Taylor polynomials to x¹¹ and x¹² in nested form
/// (truncation below 3e-21 of the value; the library's `sin_cos` costs
/// about five times as much), else by `sin_cos`.
#[inline(always)]
pub(crate) fn sin_cos_small(x: f64) -> (f64, f64) {
    if x.abs() > 0.125 {
        return x.sin_cos();
    }
    // 1 − y/(k(k+1))·(…) nested, innermost first.
    let y = x * x;
    #[cfg(not(target_arch = "x86_64"))]
    return sin_cos_nested(x, y);
    // The two nests side by side in one SSE2 register, sin's in the low
    // lane with a first step of coefficient 0 (1 − y·0·1 = 1: it starts
    // from 1 as the fold does), each lane the fold's operations.
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of the x86_64 baseline: every x86_64 CPU has
    // it (no memory is accessed through pointers here).
    #[allow(unused_unsafe)]
    unsafe {
        use std::arch::x86_64::*;
        let c = |k: f64| 1.0 / (k * (k + 1.0));
        let (yv, one) = (_mm_set1_pd(y), _mm_set1_pd(1.0));
        let mut acc = one;
        for (ks, kc) in [
            (0.0, c(11.0)),
            (c(10.0), c(9.0)),
            (c(8.0), c(7.0)),
            (c(6.0), c(5.0)),
            (c(4.0), c(3.0)),
            (c(2.0), c(1.0)),
        ] {
            let t = _mm_mul_pd(_mm_mul_pd(yv, _mm_set_pd(kc, ks)), acc);
            acc = _mm_sub_pd(one, t);
        }
        let sin = _mm_cvtsd_f64(acc);
        let cos = _mm_cvtsd_f64(_mm_unpackhi_pd(acc, acc));
        (x * sin, cos)
    }
}

/// [`sin_cos_small`]'s polynomials as two folds (y = x²): the
/// operations its SSE2 lanes do, one nest at a time.
#[cfg(any(test, not(target_arch = "x86_64")))]
#[inline(always)]
fn sin_cos_nested(x: f64, y: f64) -> (f64, f64) {
    let nest = |ks: &[f64]| {
        ks.iter()
            .rev()
            .fold(1.0, |acc, k| 1.0 - y * (1.0 / (k * (k + 1.0))) * acc)
    };
    (
        x * nest(&[2.0, 4.0, 6.0, 8.0, 10.0]),
        nest(&[1.0, 3.0, 5.0, 7.0, 9.0, 11.0]),
    )
}

/// Longest history kept (points), a guard against a stalled drive.
const MAX_HISTORY: usize = 200_000;

/// Synchronous demodulator over the force phase (also provides the
/// displacement offset used by the sampling comparator).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SynchronousDemodulator {
    history: History,
    /// Where the lookups half a cycle, a cycle and two cycles back found
    /// their points the last time (history indices; each search starts
    /// there, the phases moving on by about a step's advance).
    cursors: [usize; 3],
    /// The last sample (θ, z) and sin θ, cos θ.
    prev: Option<(f64, f64)>,
    prev_sin_cos: (f64, f64),
    sums: (f64, f64, f64),
    /// Offset of z (mean over the last full cycle); 0 until one cycle is seen.
    pub offset: f64,
    /// In-phase and quadrature integrals over the last half cycle (offset removed).
    pub i: f64,
    pub q: f64,
    /// Phase error e = 90° − φ [rad], valid once a half cycle is seen.
    pub phase_error: f64,
    /// Whether a half cycle of history is available.
    pub valid: bool,
    /// Drive frequency [rad/s] from the phase advance over the last two half
    /// cycles (ripple at 2θ cancels), extrapolated to now; 0 if unknown.
    pub frequency: f64,
    /// Only the offset: no I, Q, phase error or frequency (they stay 0,
    /// `valid` false), so neither the sin/cos integrals nor the half-cycle
    /// lookup (modes 1 and 2, whose comparator takes the offset only).
    offset_only: bool,
}

impl SynchronousDemodulator {
    pub fn new() -> Self {
        Self::default()
    }

    /// A demodulator that keeps the offset only (see `offset_only`); the
    /// offset is the same as [`Self::new`]'s, to the bit.
    pub fn offset_only() -> Self {
        SynchronousDemodulator {
            offset_only: true,
            ..Self::default()
        }
    }

    /// The running integrals at phase `theta` (inside the history): the
    /// sums at the sample before it plus the exact integral over the part
    /// of the following step up to `theta`, with z linear in θ there.
    /// The history (increasing in θ) is searched from the last index found
    /// by the lookup `which` ([`Self::cursors`]): the first point at or
    /// beyond `theta`, as a binary search would find it. Without `trig`
    /// only `t` and `sz` (the others NaN).
    #[inline(always)]
    fn at(&mut self, theta: f64, which: usize, trig: bool) -> Option<Sums> {
        let h = self.history.live();
        let mut k = self.cursors[which].min(h.len());
        while k > 0 && h[k - 1].theta >= theta {
            k -= 1;
        }
        while k < h.len() && h[k].theta < theta {
            k += 1;
        }
        self.cursors[which] = k;
        if k == 0 {
            return None;
        }
        if k >= h.len() {
            let p = h[h.len() - 1];
            return Some(Sums {
                t: p.t,
                sz: p.sz,
                ss: p.ss,
                sc: p.sc,
            });
        }
        let (p0, p1) = (&h[k - 1], &h[k]);
        let u = (theta - p0.theta) / (p1.theta - p0.theta);
        let (dz, ds, dc) =
            integrals_from(p0.theta, p0.sin_cos, p0.z, (p1.theta, p1.z), theta, trig);
        Some(Sums {
            t: p0.t + u * (p1.t - p0.t),
            sz: p0.sz + dz,
            ss: p0.ss + ds,
            sc: p0.sc + dc,
        })
    }

    /// Adds a sample at time `t`: unwrapped force phase `theta` [rad],
    /// displacement `z`.
    pub fn update(&mut self, t: f64, theta: f64, z: f64) {
        self.update_at(t, theta, theta.sin_cos(), z);
    }

    /// [`SynchronousDemodulator::update`] with (sin θ, cos θ) given
    /// (`sin_cos`; the front end's unit pair of the references whose
    /// phase `theta` is).
    #[inline(always)]
    pub fn update_at(&mut self, t: f64, theta: f64, sin_cos: (f64, f64), z: f64) {
        // The same operations in AVX2's wider registers where the CPU has
        // them (the same numbers bit for bit, as in `IvFit`).
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { self.update_avx2(t, theta, sin_cos, z) };
        }
        self.update_in(t, theta, sin_cos, z)
    }

    /// [`SynchronousDemodulator::update`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn update_avx2(&mut self, t: f64, theta: f64, sin_cos: (f64, f64), z: f64) {
        self.update_in(t, theta, sin_cos, z)
    }

    /// The body of [`SynchronousDemodulator::update`], inlined into the
    /// instruction set's version.
    #[inline(always)]
    fn update_in(&mut self, t: f64, theta: f64, sin_cos: (f64, f64), z: f64) {
        let quadrature = !self.offset_only;
        let sin_cos = if quadrature { sin_cos } else { (0.0, 0.0) };
        if let Some((th0, z0)) = self.prev {
            // Exact integrals over the step for θ and z both linear in time
            // (z linear in θ): no quadrature error, whatever the phase
            // advance per step.
            let (dz, ds, dc) =
                integrals_from(th0, self.prev_sin_cos, z0, (theta, z), theta, quadrature);
            self.sums.0 += dz;
            if quadrature {
                self.sums.1 += ds;
                self.sums.2 += dc;
            }
        }
        self.prev = Some((theta, z));
        self.prev_sin_cos = sin_cos;
        let point = Point {
            theta,
            sin_cos,
            t,
            z,
            sz: self.sums.0,
            ss: self.sums.1,
            sc: self.sums.2,
        };
        match self.history.live().last() {
            Some(last) if theta <= last.theta => {
                // Phase not advancing: keep the history monotonic.
                if theta < last.theta - 2.0 * PI {
                    self.history.clear();
                    self.history.push_back(point);
                    self.cursors = [0; 3];
                }
            }
            _ => self.history.push_back(point),
        }
        // Keep one point at or before θ − 4π (two cycles for the offset trend).
        while (self.history.len() > 2 && self.history.live()[1].theta <= theta - 4.0 * PI)
            || self.history.len() > MAX_HISTORY
        {
            self.history.pop_front();
            for k in &mut self.cursors {
                *k = k.saturating_sub(1);
            }
        }
        let now = point;
        let seen = |span: f64| {
            self.history
                .live()
                .first()
                .is_some_and(|f| f.theta <= theta - span)
        };
        // The running integrals half a cycle and a cycle back (each looked
        // up once).
        let (seen_half, seen_cycle, seen_two) = (seen(PI), seen(2.0 * PI), seen(4.0 * PI));
        let half_back = if seen_half && quadrature {
            self.at(theta - PI, 0, true)
        } else {
            None
        };
        let cycle_back = if seen_cycle {
            self.at(theta - 2.0 * PI, 1, false)
        } else {
            None
        };
        // Offset d(θ') ≈ d0 + d1 (θ' − θ): the cycle means over [θ−2π, θ] and
        // [θ−4π, θ−2π] are exact values of a linear d at θ−π and θ−3π (the
        // sinusoid cancels over whole cycles).
        let (mut d0, mut d1) = (0.0, 0.0);
        if seen_cycle {
            if let Some(p1) = cycle_back {
                let m1 = (now.sz - p1.sz) / (2.0 * PI);
                d0 = m1;
                if seen_two {
                    if let Some(p2) = self.at(theta - 4.0 * PI, 2, false) {
                        let m2 = (p1.sz - p2.sz) / (2.0 * PI);
                        d1 = (m1 - m2) / (2.0 * PI);
                        d0 = m1 + d1 * PI;
                    }
                }
            }
        }
        self.offset = d0;
        self.frequency = 0.0;
        if seen_cycle {
            if let (Some(p1), Some(p2)) = (half_back, cycle_back) {
                let (d1t, d2t) = (t - p1.t, p1.t - p2.t);
                if d1t > 0.0 && d2t > 0.0 {
                    let (w1, w2) = (PI / d1t, PI / d2t);
                    let (c1, c2) = (0.5 * (t + p1.t), 0.5 * (p1.t + p2.t));
                    self.frequency = w1 + (w1 - w2) * (t - c1) / (c1 - c2);
                }
            }
        }
        if let Some(p) = half_back {
            // Offset terms over [θ−π, θ], with θc = θ − π/2 the centre
            // (cos θc = sin θ, sin θc = −cos θ):
            // ∫ d sin = −2 dc cos θ + 2 d1 cos θc, ∫ d cos = 2 dc sin θ − 2 d1 sin θc.
            let dc = d0 - d1 * PI / 2.0;
            let (sin, cos) = sin_cos;
            self.i = (now.ss - p.ss) + 2.0 * dc * cos - 2.0 * d1 * sin;
            self.q = (now.sc - p.sc) - 2.0 * dc * sin - 2.0 * d1 * cos;
            self.phase_error = atan2_small(self.i, -self.q);
            self.valid = true;
        } else {
            self.valid = false;
        }
    }

    /// Forgets the history (e.g. after a discontinuity).
    pub fn reset(&mut self) {
        *self = SynchronousDemodulator {
            offset_only: self.offset_only,
            ..Self::new()
        };
    }
}

/// Loop filter `C(s) = kp (s + 1/ti)(s + 1/tii)/s²` from the phase error
/// [rad] to the drive-frequency correction [rad/s], with exact
/// discretization for a phase error linear over each step and anti-windup
/// at the frequency limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoopFilter {
    ss: StateSpace,
}

impl LoopFilter {
    pub fn new(kp: f64, ti: f64, tii: f64) -> Self {
        let (z1, z2) = (1.0 / ti, 1.0 / tii);
        let mut a = Mat::zeros(2);
        a.set(0, 1, 1.0);
        // x1' = kp(z1+z2) e + x2, x2' = kp z1 z2 e, y = x1 + kp e.
        let ss = StateSpace::new(a, vec![kp * (z1 + z2), kp * z1 * z2], vec![1.0, 0.0], kp)
            .series_for_odd_steps();
        LoopFilter { ss }
    }

    /// The filter as a state-space block (for frequency-response checks).
    pub fn block(&self) -> &StateSpace {
        &self.ss
    }

    pub fn reset(&mut self) {
        self.ss.reset();
    }

    /// Holds the output at `y` for the error `e` (its double integrator's
    /// state set so that the filter resumes from `y` without a jump).
    pub fn hold(&mut self, y: f64, e: f64) {
        self.ss.x[0] = y - self.ss.d * e;
        self.ss.x[1] = 0.0;
    }

    /// One step with the error going from `e0` to `e1`; the output is the
    /// frequency offset, clamped to `[lo, hi]` (the integrators stop
    /// winding up beyond the limits).
    pub fn step(&mut self, e0: f64, e1: f64, dt: f64, lo: f64, hi: f64) -> f64 {
        let y = self.ss.step_foh(e0, e1, dt);
        let p = self.ss.d * e1;
        if y > hi {
            self.ss.x[0] = hi - p;
            self.ss.x[1] = self.ss.x[1].min(0.0);
            hi
        } else if y < lo {
            self.ss.x[0] = lo - p;
            self.ss.x[1] = self.ss.x[1].max(0.0);
            lo
        } else {
            y
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The nests side by side give the fold's numbers bit for bit.
    #[test]
    fn sin_cos_small_gives_the_folds_bits() {
        let fold = |x: f64| sin_cos_nested(x, x * x);
        for k in -100_000..=100_000 {
            let x = 0.125 * f64::from(k) / 100_000.0;
            let ((s, c), (fs, fc)) = (sin_cos_small(x), fold(x));
            assert_eq!(
                (s.to_bits(), c.to_bits()),
                (fs.to_bits(), fc.to_bits()),
                "{x}"
            );
        }
    }

    #[test]
    fn sin_cos_small_is_the_library_s() {
        let ulp = |v: f64| f64::EPSILON * v.abs().max(f64::MIN_POSITIVE);
        let mut worst = 0.0f64;
        for k in -100_000..=100_000 {
            let x = 0.13 * f64::from(k) / 100_000.0;
            let (s, c) = sin_cos_small(x);
            let (ls, lc) = x.sin_cos();
            worst = worst
                .max((s - ls).abs() / ulp(ls))
                .max((c - lc).abs() / ulp(lc));
        }
        println!("sin_cos_small vs sin_cos: largest difference {worst:.2} ulp");
        // The library is within an ulp of the truth, the nested polynomial
        // within a few roundings of its terms.
        assert!(worst <= 2.0, "{worst}");
    }
}
