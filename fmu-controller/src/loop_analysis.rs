//! Linear analysis of the 1963 loop (modes 1 and 2) on the physical phase
//! plant: NAVWEPS Report 8354 Figs 7, 9, 13, eqs (35)-(43), with the
//! spring-mass "lag" (eqs 30-31) replaced by the resonator's phase
//! dynamics (REFERENCE A11): near resonance the comparator's phase error e
//! obeys e' = −ζωn e + (ωn − ω), i.e. e = (ωn − ω)/(s + ζωn).
//!
//! Blocks, from the phase error back to the phase error (negative feedback):
//!
//! ```text
//! e ─► comparator E/π [V/rad] (mode 1) or flip-flop N(A) = 4F/(πA) (mode 2)
//!   ─► K1/s ─► (s+1)²/((s+11)(s+50)) ─► A1 ─► i4
//!   ─► power train G/((τa s+1)(τm s+1)) [rad/s per A] with the tach minor loop
//!      K4 s(s+1)/(s+2)² closed around it ─► ω
//!   ─► 1/(s + ζωn) ─► e      (and the comparator's sampling delay T/4)
//! ```
//!
//! The comparator's mean output is E·e/π: a pulse of width |e| (phase) in
//! every half cycle π. Its samples come at the zero crossings of the
//! displacement, on average a quarter period late.
//!
//! The tracking high-pass (`tracking_filter`, (s_θ/(s_θ + a))ⁿ in the force
//! phase) passes a phase modulation of z at Ω (x = Ω/ωn) with the
//! narrow-band response ½[G(1 + x) + conj G(1 − x)], G(ν) = H(jν)/H(j):
//! its envelope lag, n·a/(1 + a²) rad of θ at low x.

use nalgebra::Complex;
use std::f64::consts::PI;

type C = Complex<f64>;

/// The loop's constants (SI; defaults = the controller's and the stand's).
#[derive(Clone, Debug, PartialEq)]
pub struct LoopModel {
    /// Mode-1 comparator pulse amplitude E [V].
    pub pulse_amplitude: f64,
    /// Integrator gain K1 [1/s].
    pub k1: f64,
    /// Preamp gain A1 [A/V].
    pub a1: f64,
    /// Tachometer minor-loop gain K4 [A·s/rad].
    pub k4: f64,
    /// Static power-train gain [rad/s per A] (3000 V/A / 1.68 V·s/rad).
    pub speed_gain: f64,
    /// Mag-amp and motor time constants [s].
    pub tau_magamp: f64,
    pub tau_motor: f64,
    /// Resonator phase-plant pole ζωn = C/(2M) [1/s].
    pub zeta_wn: f64,
    /// Resonance frequency ωn [rad/s] (for the sampling delay and for
    /// converting a speed amplitude into a fraction of fn).
    pub omega_n: f64,
    /// Tracking high-pass (order n, corner a); n = 0: off.
    pub tracking: (u32, f64),
}

impl LoopModel {
    /// The controller's defaults on the stand's defaults (C = 680 lbf·s/ft)
    /// for the mass `m` [kg] and spring `k` [N/m].
    pub fn stand_default(k: f64, m: f64, c: f64) -> Self {
        LoopModel {
            pulse_amplitude: 30.0,
            k1: 80.0,
            a1: 3e-3,
            k4: 10.8e-3,
            speed_gain: 3000.0 / 1.68,
            tau_magamp: 0.1,
            tau_motor: 0.1,
            zeta_wn: c / (2.0 * m),
            omega_n: (k / m).sqrt(),
            tracking: (
                crate::fmu::TRACKING_ORDER_DEFAULT as u32,
                crate::fmu::TRACKING_CORNER_DEFAULT,
            ),
        }
    }

    /// Response of the measured phase error to a phase modulation of z at
    /// `w` through the tracking high-pass (1 when it is off).
    pub fn tracking_response(&self, w: f64) -> C {
        let (n, a) = self.tracking;
        let h = |nu: f64| {
            let s = C::new(0.0, nu);
            (s / (s + a)).powu(n)
        };
        let h1 = h(1.0);
        let x = w / self.omega_n;
        (h(1.0 + x) / h1 + (h(1.0 - x) / h1).conj()) * 0.5
    }

    fn jw(w: f64) -> C {
        C::new(0.0, w)
    }

    /// K1/s · lead · A1 [A per V of integrator input].
    pub fn forward(&self, w: f64) -> C {
        let s = Self::jw(w);
        let one = C::new(1.0, 0.0);
        let lead = (s + one) * (s + one) / ((s + 11.0) * (s + 50.0));
        lead * self.k1 * self.a1 / s
    }

    /// Power train with the tach minor loop closed: ω / i4 [rad/s per A].
    pub fn power_train(&self, w: f64) -> C {
        let s = Self::jw(w);
        let one = C::new(1.0, 0.0);
        let p = C::new(self.speed_gain, 0.0)
            / ((s * self.tau_magamp + one) * (s * self.tau_motor + one));
        let h = s * (s + one) * self.k4 / ((s + 2.0) * (s + 2.0));
        p / (one + p * h)
    }

    /// Phase plant e/(ωn − ω) = 1/(s + ζωn), times the sampling delay
    /// e^(−sT/4) (T = 2π/ωn) and the tracking high-pass's envelope
    /// response.
    pub fn plant(&self, w: f64) -> C {
        let s = Self::jw(w);
        let delay = 0.25 * 2.0 * PI / self.omega_n;
        (s * (-delay)).exp() / (s + self.zeta_wn) * self.tracking_response(w)
    }

    /// Mode 1 open loop L(jω) (dimensionless, negative feedback).
    pub fn mode1_open_loop(&self, w: f64) -> C {
        self.forward(w) * self.power_train(w) * self.plant(w) * (self.pulse_amplitude / PI)
    }

    /// Mode 2: the linear part seen by the flip-flop, from its output [V]
    /// to the phase error [rad].
    pub fn relay_linear_part(&self, w: f64) -> C {
        self.forward(w) * self.power_train(w) * self.plant(w)
    }

    /// Mode-1 gain crossover [rad/s] and phase margin [deg]: the highest
    /// frequency in 0.01-100 rad/s where |L| = 1 (bisection on a log grid).
    pub fn mode1_margins(&self) -> Option<(f64, f64)> {
        let f = |w: f64| self.mode1_open_loop(w).norm().ln();
        let wc = highest_root(f, 0.01, 100.0)?;
        let pm = 180.0 + unwrapped_phase_deg(|w| self.mode1_open_loop(w), wc);
        Some((wc, pm))
    }

    /// Mode-1 gain margin: 1/|L| at the phase crossover (−180°).
    pub fn mode1_gain_margin(&self) -> Option<f64> {
        let w180 = self.phase_crossover()?;
        Some(1.0 / self.mode1_open_loop(w180).norm())
    }

    /// The lowest frequency [rad/s] in 0.01-200 rad/s where the phase of
    /// the linear part reaches −180° (the same for modes 1 and 2).
    pub fn phase_crossover(&self) -> Option<f64> {
        let g = |w: f64| unwrapped_phase_deg(|x| self.relay_linear_part(x), w) + 180.0;
        lowest_root(g, 0.01, 200.0)
    }

    /// Describing-function limit cycle of the ideal relay ±F (mode 2):
    /// frequency ω180 [rad/s], phase-error amplitude A = 4F|G|/π [rad] and
    /// drive-speed amplitude as a fraction of fn, A·|jω180 + ζωn|/ωn.
    pub fn relay_limit_cycle(&self, f: f64) -> Option<(f64, f64, f64)> {
        let w = self.phase_crossover()?;
        let a = 4.0 * f * self.relay_linear_part(w).norm() / PI;
        let speed = a * C::new(self.zeta_wn, w).norm() / self.omega_n;
        Some((w, a, speed))
    }
}

/// Phase [deg] of `g` at `w`, unwrapped continuously from 0.001 rad/s.
fn unwrapped_phase_deg(g: impl Fn(f64) -> C, w: f64) -> f64 {
    let n = 4000;
    let (lo, hi) = (1e-3_f64.ln(), w.ln());
    let mut prev = g(1e-3).arg();
    let mut acc = prev;
    for i in 1..=n {
        let x = (lo + (hi - lo) * i as f64 / n as f64).exp();
        let p = g(x).arg();
        let mut d = p - prev;
        while d > PI {
            d -= 2.0 * PI;
        }
        while d < -PI {
            d += 2.0 * PI;
        }
        acc += d;
        prev = p;
    }
    acc.to_degrees()
}

fn bisect(f: &impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    for _ in 0..80 {
        let m = (a * b).sqrt();
        if (f(m) > 0.0) == (fa > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    (a * b).sqrt()
}

fn grid(lo: f64, hi: f64) -> Vec<f64> {
    let n = 600;
    (0..=n)
        .map(|i| (lo.ln() + (hi / lo).ln() * i as f64 / n as f64).exp())
        .collect()
}

fn lowest_root(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> Option<f64> {
    let g = grid(lo, hi);
    g.windows(2)
        .find(|w| (f(w[0]) > 0.0) != (f(w[1]) > 0.0))
        .map(|w| bisect(&f, w[0], w[1]))
}

fn highest_root(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> Option<f64> {
    let g = grid(lo, hi);
    g.windows(2)
        .rev()
        .find(|w| (f(w[0]) > 0.0) != (f(w[1]) > 0.0))
        .map(|w| bisect(&f, w[0], w[1]))
}
