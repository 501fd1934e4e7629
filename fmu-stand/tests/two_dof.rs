//! 2-DOF open-loop frequency sweeps (eqs 54-55, A10 coefficients) with the
//! coefficients frozen at ignition (live) and burnout (carcass), against the
//! closed-form frequency response and the report's analog results (A11).

mod common;
use common::*;
use fmu_stand::Var;

use common::Cx as C;

/// One frozen coefficient set (SI).
#[derive(Clone, Copy)]
struct Set {
    name: &'static str,
    m: f64,
    j: f64,
    k: f64,
    c: f64,
    kc: f64,
    cc: f64,
    kp: f64,
    cp: f64,
    lf: f64,
    lr: f64,
    f0: f64,
    /// Analog-computer peaks (Figs 22/23, A11), Hz.
    analog: [f64; 2],
    /// Frequency offset for the peak check, Hz.
    delta: f64,
    settle: f64,
    band: (f64, f64),
}

impl Set {
    fn from_sim(
        name: &'static str,
        live: bool,
        analog: [f64; 2],
        delta: f64,
        settle: f64,
        band: (f64, f64),
    ) -> Self {
        let sim = Sim::new(|v| setup(v, live, 1.0));
        let pick = |a: Var, b: Var| if live { sim.real(a) } else { sim.real(b) };
        Set {
            name,
            m: sim.real(Var::Mass),
            j: pick(Var::InertiaPitchLive, Var::InertiaPitchBurnout),
            k: sim.real(Var::K),
            c: pick(Var::CfPlusCrLive, Var::CfPlusCrBurnout),
            kc: pick(Var::LrKrMinusLfKfLive, Var::LrKrMinusLfKfBurnout),
            cc: pick(Var::LrCrMinusLfCfLive, Var::LrCrMinusLfCfBurnout),
            kp: sim.real(Var::KPitch),
            cp: pick(Var::Lf2CfPlusLr2CrLive, Var::Lf2CfPlusLr2CrBurnout),
            lf: sim.real(Var::LFront),
            lr: sim.real(Var::LRear),
            f0: sim.real(Var::ShakerForce),
            analog,
            delta,
            settle,
            band,
        }
    }

    /// Closed-form steady (|z_front|, |z_rear|) at ω from the 2×2 complex system.
    fn response(&self, w: f64) -> (f64, f64) {
        let s = C(0.0, w);
        let a11 = C(self.k - self.m * w * w, 0.0).add(s.scale(self.c));
        let a12 = C(self.kc, 0.0).add(s.scale(self.cc));
        let a22 = C(self.kp - self.j * w * w, 0.0).add(s.scale(self.cp));
        let det = a11.mul(a22).sub(a12.mul(a12));
        let hz = a22.scale(self.f0).div(det);
        let hp = a12.scale(-self.f0).div(det);
        (
            hz.sub(hp.scale(self.lf)).abs(),
            hz.add(hp.scale(self.lr)).abs(),
        )
    }

    /// Undamped mode frequencies, Hz.
    fn modes(&self) -> (f64, f64) {
        // det([[K − Mλ, Kc], [Kc, Kθ − Jλ]]) = 0
        let (a, b, c) = (
            self.m * self.j,
            -(self.k * self.j + self.kp * self.m),
            self.k * self.kp - self.kc * self.kc,
        );
        let r = (b * b - 4.0 * a * c).sqrt();
        let l1 = (-b - r) / (2.0 * a);
        let l2 = (-b + r) / (2.0 * a);
        (l1.sqrt() / TWO_PI, l2.sqrt() / TWO_PI)
    }

    /// Local maxima of the closed-form |z_front| and |z_rear| in the band, Hz.
    fn peaks(&self) -> (Vec<f64>, Vec<f64>) {
        let n = 20_000;
        let fs: Vec<f64> = (0..=n)
            .map(|i| self.band.0 + (self.band.1 - self.band.0) * i as f64 / n as f64)
            .collect();
        let r: Vec<(f64, f64)> = fs.iter().map(|f| self.response(TWO_PI * f)).collect();
        let mut front = Vec::new();
        let mut rear = Vec::new();
        for i in 1..n {
            if r[i].0 > r[i - 1].0 && r[i].0 > r[i + 1].0 {
                front.push(fs[i]);
            }
            if r[i].1 > r[i - 1].1 && r[i].1 > r[i + 1].1 {
                rear.push(fs[i]);
            }
        }
        (front, rear)
    }
}

/// The A10 analog stand: masses of the Appendix B plot (783.37 / 320.48
/// slug), coefficients frozen at ignition or burnout, shaker at f Hz.
fn setup(v: &mut fmi2::Values, live: bool, f: f64) {
    v.set_integer(Var::Dof_, 2);
    v.set_real(Var::MassLive, 783.37 * SLUG);
    v.set_real(Var::MassBurnout, 320.48 * SLUG);
    v.set_real(Var::InternalStep, 1e-3);
    if live {
        frozen_live(v);
    } else {
        frozen_burnout(v);
    }
    fixed_shaker(v, TWO_PI * f);
}

/// Simulated steady (|z_front|, |z_rear|) at f Hz.
fn simulate(set: &Set, live: bool, f: f64) -> (f64, f64) {
    let mut sim = Sim::new(|v| setup(v, live, f));
    sim.settle(1e-2, set.settle);
    let fit = sim.demodulate(&[Var::ZFront, Var::ZRear], 1e-3, 2000);
    (fit[0].0, fit[1].0)
}

fn sweep(set: Set, live: bool) {
    let (m1, m2) = set.modes();
    println!(
        "{}: M = {:.2} slug, J = {:.0} slug.ft2, lrKr-lfKf = {:.3e} lbf; undamped modes {m1:.3} / {m2:.3} Hz",
        set.name,
        set.m / SLUG,
        set.j / (SLUG * FT * FT),
        set.kc / LBF
    );
    println!("  f [Hz]   |z_front| sim [ft]  closed form   |z_rear| sim [ft]  closed form");
    let steps = 12;
    for i in 0..=steps {
        let f = set.band.0 + (set.band.1 - set.band.0) * i as f64 / steps as f64;
        let sim = simulate(&set, live, f);
        let cf = set.response(TWO_PI * f);
        println!(
            "  {f:6.3}   {:.4e}          {:.4e}    {:.4e}          {:.4e}",
            sim.0 / FT,
            cf.0 / FT,
            sim.1 / FT,
            cf.1 / FT
        );
        // Residual transient after `settle` (≥ 9 time constants of the
        // slowest mode: e^-9 ≈ 1e-4 of the start-up amplitude, which is of the
        // order of the peak response) plus the integration error (< 1e-6): 1 % bound.
        let peak = set.response(TWO_PI * m1).0.max(set.response(TWO_PI * m2).1);
        assert!(
            (sim.0 - cf.0).abs() < 0.01 * cf.0.max(0.05 * peak),
            "front at {f}"
        );
        assert!(
            (sim.1 - cf.1).abs() < 0.01 * cf.1.max(0.05 * peak),
            "rear at {f}"
        );
    }
    let (front, rear) = set.peaks();
    println!("  closed-form peaks: front {front:.3?} Hz, rear {rear:.3?} Hz");
    let mut all: Vec<(f64, &str)> = front
        .iter()
        .map(|f| (*f, "front"))
        .chain(rear.iter().map(|f| (*f, "rear")))
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    for &(fp, which) in &all {
        let idx = usize::from(which == "rear");
        let pick = |r: (f64, f64)| if idx == 0 { r.0 } else { r.1 };
        let lo = pick(simulate(&set, live, fp - set.delta));
        let mid = pick(simulate(&set, live, fp));
        let hi = pick(simulate(&set, live, fp + set.delta));
        println!(
            "  simulated {which} peak at {fp:.3} Hz: {:.4e} ft ({:.3e} at -{d}, {:.3e} at +{d} Hz)",
            mid / FT,
            lo / FT,
            hi / FT,
            d = set.delta
        );
        assert!(
            mid > lo && mid > hi,
            "{which} peak at {fp} not confirmed by the simulation"
        );
    }
    // A translational and a pitching peak: the peaks cluster near both modes.
    let near = |m: f64| {
        all.iter()
            .map(|p| (p.0 - m).abs())
            .fold(f64::INFINITY, f64::min)
    };
    println!(
        "  nearest peak to mode 1: {:.3} Hz off, to mode 2: {:.3} Hz off; analog figures {:?} Hz",
        near(m1),
        near(m2),
        set.analog
    );
    assert!(near(m1) < 0.3 && near(m2) < 0.3);
    // Against the analog figures (A11): the peak nearest each undamped mode.
    // The coupling coefficients are low-confidence reconstructions (A10),
    // so 2 % (see README).
    let nearest = |m: f64| {
        all.iter()
            .map(|p| p.0)
            .min_by(|a, b| (a - m).abs().total_cmp(&(b - m).abs()))
            .unwrap_or(0.0)
    };
    let (p1, p2) = (nearest(m1), nearest(m2));
    println!(
        "  peaks {p1:.3} / {p2:.3} Hz vs analog {:.2} / {:.2} Hz ({:+.2} % / {:+.2} %)",
        set.analog[0],
        set.analog[1],
        100.0 * (p1 / set.analog[0] - 1.0),
        100.0 * (p2 / set.analog[1] - 1.0)
    );
    assert!((p1 / set.analog[0] - 1.0).abs() < 0.02);
    assert!((p2 / set.analog[1] - 1.0).abs() < 0.02);
}

#[test]
fn live_sweep_shows_translation_and_pitch_peaks() {
    // Slowest live mode: ζ ≈ 0.0046 at 68 rad/s, τ ≈ 3.2 s; settle 30 s.
    sweep(
        Set::from_sim(
            "live (ignition)",
            true,
            [10.75, 11.4],
            0.03,
            30.0,
            (10.0, 12.4),
        ),
        true,
    );
}

#[test]
fn carcass_sweep_shows_translation_and_pitch_peaks() {
    // Carcass modes: ζ ≈ 0.016-0.026, τ ≤ 0.6 s; settle 8 s.
    sweep(
        Set::from_sim(
            "carcass (burnout)",
            false,
            [13.97, 17.09],
            0.1,
            8.0,
            (12.5, 18.5),
        ),
        false,
    );
}

/// `dynamics::lock_points` against REFERENCE A10's independent 90° lock-point
/// computation (the A10 masses 783.37 → 320.48 slug, the static coupling
/// ℓrKr − ℓfKf held constant): at ignition +2.1 % of mass with 7e5 lbf and
/// +6.9 % with 14e5; through the burn at 7e5, +2.1, +3.0, −3.0, −1.7, −1.0,
/// −0.6, −0.4 % at 0, 10, …, 60 s. Where the stand has three lock points
/// the reference's value must be one of them. Tolerance 0.1 % of mass: the
/// reference is printed to one decimal.
#[test]
fn lock_points_match_the_reference_computation() {
    use fmi2::units::{LBF, SLUG};
    use fmu_stand::dynamics::{coefficients, lock_points};
    use fmu_stand::params::{Burning, Dof};
    let mut p = fmu_stand::StandParams::DEFAULT;
    p.dof = Dof::Two;
    p.mass_live = 783.37 * SLUG;
    p.mass_burnout = 320.48 * SLUG;
    p.t_ignition = 0.0;
    p.t_burn = 60.0;
    let errors = |p: &fmu_stand::StandParams, t: f64| -> Vec<f64> {
        let c = coefficients(p, t);
        lock_points(&c, p.l_front, p.l_rear, TWO_PI * 9.0, TWO_PI * 19.0)
            .into_iter()
            .map(|w| 100.0 * (p.k / (w * w) / c.mass - 1.0))
            .collect()
    };
    let mut cases = vec![(14e5, 0.0, 6.9)];
    cases.extend(
        [2.1, 3.0, -3.0, -1.7, -1.0, -0.6, -0.4]
            .iter()
            .enumerate()
            .map(|(i, &e)| (7e5, 10.0 * i as f64, e)),
    );
    for (coupling, t, expected) in cases {
        p.two_dof.lrkr_minus_lfkf = Burning::new(coupling * LBF, coupling * LBF);
        let e = errors(&p, t);
        println!(
            "coupling {coupling:.1e} lbf, {t:>4} s: lock-point mass errors {e:+.2?} % (REFERENCE {expected:+.1} %)"
        );
        assert!(
            e.iter().any(|x| (x - expected).abs() <= 0.1),
            "{t} s, {coupling:e} lbf: {e:?} % has no lock point at {expected:+.1} %"
        );
    }
    // 1-DOF: the only lock point is ωn itself.
    p.dof = Dof::One;
    let c = coefficients(&p, 30.0);
    let w = lock_points(&c, p.l_front, p.l_rear, TWO_PI * 9.0, TWO_PI * 19.0);
    assert_eq!(w.len(), 1);
    assert!((w[0] / (p.k / c.mass).sqrt() - 1.0).abs() < 1e-12, "{w:?}");
}

/// `dynamics::lock_points` (the cubic in ω² that Re H's sign follows, one
/// bisection per monotone piece) against a plain scan of Re H on a
/// 20,000-point grid over 9-19 cps refined by bisection, through the burn
/// for three couplings: the same lock points, to a few ulps (both bisect
/// Re H to its last bit; only the brackets differ).
#[test]
fn lock_points_agree_with_a_dense_scan() {
    use fmi2::units::LBF;
    use fmu_stand::dynamics::{bisect_sign_change, coefficients, lock_points, sensor_response};
    use fmu_stand::params::{Burning, Dof};
    let scan = |c: &fmu_stand::dynamics::Coefficients, lf: f64, lr: f64, lo: f64, hi: f64| {
        const GRID: usize = 20_000;
        let re = |w: f64| sensor_response(c, lf, lr, w).re;
        let at = |i: usize| lo + (hi - lo) * i as f64 / GRID as f64;
        let mut out = Vec::new();
        for i in 0..GRID {
            let Some(w) = bisect_sign_change(re, at(i), at(i + 1)) else {
                continue;
            };
            if sensor_response(c, lf, lr, w).im < 0.0 {
                out.push(w);
            }
        }
        out
    };
    let mut p = fmu_stand::StandParams::DEFAULT;
    p.dof = Dof::Two;
    p.t_ignition = 0.0;
    let (mut worst, mut points) = (0.0f64, 0);
    for coupling in [7e5, 14e5, -10e5] {
        p.two_dof.lrkr_minus_lfkf = Burning::new(coupling * LBF, coupling * LBF);
        for k in 0..=60 {
            let c = coefficients(&p, k as f64);
            let (lo, hi) = (TWO_PI * 9.0, TWO_PI * 19.0);
            let fast = lock_points(&c, p.l_front, p.l_rear, lo, hi);
            let slow = scan(&c, p.l_front, p.l_rear, lo, hi);
            assert_eq!(
                fast.len(),
                slow.len(),
                "{coupling:e} lbf at {k} s: {fast:?} vs {slow:?}"
            );
            for (a, b) in fast.iter().zip(&slow) {
                worst = worst.max((a / b - 1.0).abs());
            }
            points += fast.len();
        }
    }
    println!("{points} lock points, largest relative difference from the dense scan {worst:.2e}");
    // Both end on the same sign change of the same function: ulps.
    assert!(worst <= 1e-14, "{worst:e}");
}
