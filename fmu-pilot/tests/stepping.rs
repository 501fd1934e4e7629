//! The pilot's results do not depend on the communication step: every
//! block is stepped exactly for inputs linear over a step, and the
//! pitch-command limit's crossings are located inside a step. Run through
//! the FMU's `fmi2::Model` interface with 1, 5 and 20 ms steps on inputs
//! that are linear between knots every 100 ms (a smooth input as an
//! importer's first-order hold sees it), compared every 20 ms.

use fmi2::{Model, Values};
use fmu_pilot::{PilotModel, Var};

/// Knot spacing of the piecewise-linear inputs [s]: a multiple of every step.
const KNOT: f64 = 0.1;

/// The input `f` linear between knots every `KNOT`.
fn piecewise_linear(f: impl Fn(f64) -> f64, t: f64) -> f64 {
    let k = (t / KNOT + 1e-9).floor();
    let (t0, t1) = (k * KNOT, (k + 1.0) * KNOT);
    let s = ((t - t0) / KNOT).clamp(0.0, 1.0);
    f(t0) + (f(t1) - f(t0)) * s
}

/// (delta, theta_demand) every 20 ms over 20 s with step `h`, after
/// `setup` has set the parameters.
fn run(h_ms: u32, setup: &dyn Fn(&mut Values)) -> Vec<(f64, f64)> {
    let mut v = Values::from_table(Var::VARIABLES);
    setup(&mut v);
    let x = |t: f64| 8.0 * (0.5 * t).sin() + 2.0 * (1.3 * t).cos();
    let theta = |t: f64| 0.2 * (0.9 * t).sin();
    let set_inputs = |v: &mut Values, t: f64| {
        v.set_real(Var::X, piecewise_linear(x, t));
        v.set_real(Var::Theta, piecewise_linear(theta, t));
    };
    v.set_real(Var::XCommand, 3.0);
    v.set_real(Var::ThetaCommand, 0.05);
    set_inputs(&mut v, 0.0);
    let mut m = PilotModel::new(&v);
    m.initialize(&mut v, 0.0).expect("initialize");
    let h = f64::from(h_ms) * 1e-3;
    let n = 20_000 / h_ms;
    let every = 20 / h_ms;
    let mut out = vec![(v.real(Var::Delta), v.real(Var::ThetaDemand))];
    for k in 0..n {
        let t1 = f64::from(k + 1) * h;
        set_inputs(&mut v, t1);
        m.do_step(&mut v, f64::from(k) * h, h).expect("step");
        if (k + 1) % every == 0 {
            out.push((v.real(Var::Delta), v.real(Var::ThetaDemand)));
        }
    }
    out
}

/// Largest difference of the runs at 1 and 5 ms from the 20 ms run,
/// relative to the largest |delta| (and |theta_demand|).
fn spread(setup: &dyn Fn(&mut Values)) -> (f64, f64) {
    let reference = run(20, setup);
    let scale_d = reference.iter().map(|r| r.0.abs()).fold(0.0, f64::max);
    let scale_t = reference.iter().map(|r| r.1.abs()).fold(0.0, f64::max);
    let (mut dd, mut dt) = (0.0f64, 0.0f64);
    for h in [1, 5] {
        let r = run(h, setup);
        assert_eq!(r.len(), reference.len());
        for (a, b) in r.iter().zip(&reference) {
            dd = dd.max((a.0 - b.0).abs() / scale_d);
            dt = dt.max((a.1 - b.1).abs() / scale_t);
        }
    }
    (dd, dt)
}

/// Tolerance 1e-12 of the signal's scale: exact stepping leaves only the
/// roundoff of 20,000 steps of a few-state block (≈ 1e-14 measured) and
/// of the located crossing times.
const TOL: f64 = 1e-12;

/// θ_demand of the pure lead at the step's end is Kx (e + Tx e') with e'
/// the difference quotient (e1 − e0)/h of the interpolated input: its
/// roundoff is ≈ ε·|x|/h·Kx·Tx = 2.2e-16 · 10 m / 1 ms · 0.29 s·rad/m
/// ≈ 6.5e-13 rad, 4e-12 of the 10° scale (the integrated δ does not see it).
const TOL_LEAD: f64 = 2e-11;

#[test]
fn multi_loop_pure_lead_with_limit_crossings() {
    let setup = |v: &mut Values| v.set_real(Var::PitchLimit, 10f64.to_radians());
    let (dd, dt) = spread(&setup);
    println!("pure lead, 10° limit: max relative difference delta {dd:.2e}, theta_demand {dt:.2e}");
    assert!(dd < TOL && dt < TOL_LEAD);
}

#[test]
fn multi_loop_lead_lag_with_limit_crossings() {
    let setup = |v: &mut Values| {
        v.set_real(Var::PitchLimit, 10f64.to_radians());
        v.set_real(Var::OuterLag, 0.5);
    };
    let (dd, dt) = spread(&setup);
    println!("lead + 0.5 s lag, 10° limit: max relative difference delta {dd:.2e}, theta_demand {dt:.2e}");
    assert!(dd < TOL && dt < TOL);
}

#[test]
fn multi_loop_unlimited() {
    let setup = |v: &mut Values| v.set_real(Var::PitchLimit, 100.0);
    let (dd, dt) = spread(&setup);
    println!("no limit reached: max relative difference delta {dd:.2e}, theta_demand {dt:.2e}");
    assert!(dd < TOL && dt < TOL_LEAD);
}

#[test]
fn single_loop() {
    let setup = |v: &mut Values| v.set_integer(Var::Task_, 2);
    let (dd, _) = spread(&setup);
    println!("single loop: max relative difference delta {dd:.2e}");
    assert!(dd < TOL);
}

/// The limit is crossed in the runs above (otherwise they would not test
/// the crossing location).
#[test]
fn the_limited_runs_reach_the_limit() {
    let lim = 10f64.to_radians();
    let r = run(20, &|v: &mut Values| v.set_real(Var::PitchLimit, lim));
    let at = r
        .iter()
        .filter(|x| x.1.abs() >= lim * (1.0 - 1e-12))
        .count();
    let within = r.iter().filter(|x| x.1.abs() < 0.9 * lim).count();
    println!(
        "of {} points: {at} at the limit, {within} well within it",
        r.len()
    );
    assert!(at > 10 && within > 10);
}
