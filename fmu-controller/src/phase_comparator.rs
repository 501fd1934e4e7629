//! Sampling phase comparator, NAVWEPS Report 8354 eqs (15)-(18), Fig. 4
//! (logic as reconstructed in the reference sheet, A2).
//!
//! Signals: A = sin θ (force), B = cos θ (the reference, leading A by 90°),
//! C = the displacement (summed sensors, offset removed). With X meaning
//! "X is positive":
//!
//! ```text
//! (15) A·B·C = 1,  (16) Ā·B̄·C̄ = 1  -> positive pulse (lag φ < 90°, drive below ωn)
//! (17) A·B̄·C̄ = 1,  (18) Ā·B·C  = 1  -> negative pulse (φ > 90°, drive above ωn)
//! ```
//!
//! The pulse is on while sign(B) = sign(C); its polarity is sign(A·B). Two
//! pulses per cycle, one at each zero crossing of C, each as wide (in phase)
//! as the phase error |φ − 90°|.
//!
//! Within a communication step the force phase θ is taken linear in time
//! (its increment is recovered from sin/cos at both ends) and C is
//! interpolated linearly, so the zero-crossing instants of A, B and C and
//! hence the pulse edges are located inside the step, independent of the
//! step size.

use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// A piece of a step on which the comparator output is constant.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// Start and end as fractions of the step, 0 ≤ start < end ≤ 1.
    pub start: f64,
    pub end: f64,
    /// −1, 0 or +1 (times the pulse amplitude).
    pub value: i8,
}

/// Eqs (15)-(18): the comparator output (−1, 0, +1) for one instant.
pub fn logic(a: f64, b: f64, c: f64) -> i8 {
    logic_of_signs(a >= 0.0, b >= 0.0, c >= 0.0)
}

/// [`logic`] of the signs (`true`: ≥ 0) of A, B and C.
fn logic_of_signs(sa: bool, sb: bool, sc: bool) -> i8 {
    if sb != sc {
        0
    } else if sa == sb {
        1
    } else {
        -1
    }
}

/// `x.floor()` and `x.ceil()` (the same values) by the truncating
/// conversion where it is exact, |x| < 2^52 (the library calls cost ten
/// times as much on the baseline x86-64 target).
fn floor(x: f64) -> f64 {
    if x.abs() < 4.5e15 {
        let t = x as i64 as f64;
        if t > x {
            t - 1.0
        } else {
            t
        }
    } else {
        x.floor()
    }
}

fn ceil(x: f64) -> f64 {
    if x.abs() < 4.5e15 {
        let t = x as i64 as f64;
        if t < x {
            t + 1.0
        } else {
            t
        }
    } else {
        x.ceil()
    }
}

/// Whether sin θ ≥ 0 and cos θ ≥ 0, from the quadrant of θ (θ away from
/// the quadrant edges, as the middle of a piece between two of them is).
fn reference_signs(theta: f64) -> (bool, bool) {
    // Two's complement: & 3 is the quadrant mod 4 for negative θ too.
    let quadrant = floor(theta / FRAC_PI_2) as i64 & 3;
    (quadrant < 2, quadrant == 0 || quadrant == 3)
}

/// The most half-turns of θ one step is cut at.
const MAX_HALF_TURNS: f64 = 4096.0;

/// The instants (fractions of the step) at which a step is cut: on the
/// stack up to [`Cuts::STACK`] of them (any step with |Δθ| ≤ 4π), else on
/// the heap.
struct Cuts {
    stack: [f64; Cuts::STACK],
    len: usize,
    heap: Vec<f64>,
}

impl Cuts {
    const STACK: usize = 16;

    fn new() -> Self {
        Cuts {
            stack: [0.0; Cuts::STACK],
            len: 0,
            heap: Vec::new(),
        }
    }

    fn push(&mut self, u: f64) {
        if self.len < Cuts::STACK {
            self.stack[self.len] = u;
            self.len += 1;
        } else {
            if self.heap.is_empty() {
                self.heap.extend_from_slice(&self.stack);
            }
            self.heap.push(u);
        }
    }

    fn as_mut_slice(&mut self) -> &mut [f64] {
        if self.heap.is_empty() {
            &mut self.stack[..self.len]
        } else {
            &mut self.heap
        }
    }
}

/// The comparator with its pulse bookkeeping across steps.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PhaseComparator {
    /// Polarity of the pulse in progress (0: none).
    pulse_sign: i8,
    /// Phase width of the pulse in progress so far [rad].
    pulse_width: f64,
    /// Signed width of the last completed pulse [rad]: the sampled phase
    /// error, positive below resonance.
    pub last_width: f64,
    /// Number of completed pulses (samples).
    pub samples: u64,
}

impl PhaseComparator {
    pub fn new() -> Self {
        Self::default()
    }

    /// Processes one step in which the force phase goes from `theta0` to
    /// `theta1` (unwrapped, rad) and the displacement from `c0` to `c1`.
    /// Writes the constant-output pieces of the step into `out` (cleared
    /// first) and returns the number of pulses completed in the step.
    pub fn step(
        &mut self,
        theta0: f64,
        theta1: f64,
        c0: f64,
        c1: f64,
        out: &mut Vec<Segment>,
    ) -> u32 {
        out.clear();
        let dtheta = theta1 - theta0;
        let mut events = Cuts::new();
        events.push(0.0);
        events.push(1.0);
        let (lo, hi) = if dtheta > 0.0 {
            (theta0, theta1)
        } else {
            (theta1, theta0)
        };
        // A step over more than MAX_HALF_TURNS half-turns, or from a
        // non-finite or float-saturated angle, is not a drive's: no crossing
        // is cut then (the loop below would not end, or would fill memory).
        let sane = dtheta.abs() < MAX_HALF_TURNS * PI && lo.abs() < 1e15 && hi.abs() < 1e15;
        if dtheta != 0.0 && sane {
            // Zero crossings of A (θ = kπ) and B (θ = π/2 + kπ).
            for offset in [0.0, FRAC_PI_2] {
                let mut k = ceil((lo - offset) / PI);
                loop {
                    let th = offset + k * PI;
                    if th >= hi {
                        break;
                    }
                    let u = (th - theta0) / dtheta;
                    if u > 0.0 && u < 1.0 {
                        events.push(u);
                    }
                    k += 1.0;
                }
            }
        }
        if (c0 < 0.0) != (c1 < 0.0) && c0 != c1 {
            let u = c0 / (c0 - c1);
            if u > 0.0 && u < 1.0 {
                events.push(u);
            }
        }
        let events = events.as_mut_slice();
        // Insertion sort: a few instants (0, 1 and a crossing or two), the
        // crossings of each kind already in order.
        for i in 1..events.len() {
            let mut j = i;
            while j > 0 && events[j - 1].total_cmp(&events[j]).is_gt() {
                events.swap(j - 1, j);
                j -= 1;
            }
        }
        let mut completed = 0;
        // Equal instants give an empty piece, skipped.
        for w in events.windows(2) {
            let (u0, u1) = (w[0], w[1]);
            if u1 <= u0 {
                continue;
            }
            let um = 0.5 * (u0 + u1);
            let th = theta0 + um * dtheta;
            let c = c0 + um * (c1 - c0);
            let (sa, sb) = reference_signs(th);
            let value = logic_of_signs(sa, sb, c >= 0.0);
            // Pulse bookkeeping.
            if value != self.pulse_sign {
                if self.pulse_sign != 0 {
                    self.last_width = f64::from(self.pulse_sign) * self.pulse_width;
                    self.samples += 1;
                    completed += 1;
                }
                self.pulse_sign = value;
                self.pulse_width = 0.0;
            }
            if value != 0 {
                self.pulse_width += (u1 - u0) * dtheta.abs();
            }
            match out.last_mut() {
                Some(last) if last.value == value => last.end = u1,
                _ => out.push(Segment {
                    start: u0,
                    end: u1,
                    value,
                }),
            }
        }
        completed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An angle no drive makes (NaN, infinite, a jump of 1e12 rad) cuts
    /// no crossing and returns: the step's segment list stays bounded.
    #[test]
    fn absurd_angles_return_without_cutting() {
        let mut pc = PhaseComparator::new();
        let mut out = Vec::new();
        for (t0, t1) in [
            (0.0, f64::NAN),
            (f64::NAN, 1.0),
            (0.0, f64::INFINITY),
            (0.0, 1e12),
            (1e300, 1e300 + 1e290),
        ] {
            pc.step(t0, t1, 1.0, 1.0, &mut out);
            assert!(out.len() <= 2, "{t0} → {t1}: {} segments", out.len());
        }
    }

    #[test]
    fn reference_signs_are_those_of_sin_and_cos() {
        // θ over ±10⁴ rad (a 70 s firing at 20 cps is 8800 rad), kept 1e-9
        // rad from the quadrant edges: there the double θ/(π/2) rounds
        // within 1e-12 rad of kπ/2, where sin and cos change sign.
        let mut checked = 0;
        for k in 0..200_000 {
            let theta = -1e4 + 0.1 * f64::from(k) + 1e-3 * (f64::from(k) * 0.37).sin();
            let edge = (theta / FRAC_PI_2).round() * FRAC_PI_2;
            if (theta - edge).abs() < 1e-9 {
                continue;
            }
            let (sa, sb) = reference_signs(theta);
            assert_eq!(
                (sa, sb),
                (theta.sin() >= 0.0, theta.cos() >= 0.0),
                "θ = {theta}"
            );
            checked += 1;
        }
        assert!(checked > 199_000);
    }

    #[test]
    fn floor_and_ceil_are_the_library_s() {
        for k in -20_000..=20_000 {
            let x = f64::from(k) * 0.37 + 1e-9 * f64::from(k % 7);
            for x in [x, -x, x.round(), 1e16 * x, f64::from(k) * 1e-300] {
                assert_eq!(floor(x), x.floor(), "{x}");
                assert_eq!(ceil(x), x.ceil(), "{x}");
            }
        }
    }
}
