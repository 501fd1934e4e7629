//! Fig. 6 computed: the eigenvalues of the whole translation loop — the
//! multi-loop pilot (inner eq 9, outer pilot in each of REFERENCE B4's
//! four forms), the vehicle (eqs 8, 11), the cable pendulum (eqs 1-6,
//! with or without the (B4)-(B6) modes) and the bridge drive with its
//! stroker mechanization (eq 7 or Appendix A linearized) — in free flight
//! and with the two drives of Fig. 5, as a function of the drive gain and
//! of the values the report does not print. The pitch-command limit enters
//! as its describing function N ∈ (0, 1] on the outer loop
//! (`fmu_pilot::linear`).
//!
//! The report (Fig. 6): free flight smooth, the high-gain simulator
//! changes the response, the low-gain one is unstable. The tests print
//! what the linear model gives; they assert the model's consistency (the
//! B4 roots in free flight, the simulated closed loop) and the finding
//! the README states.

use fmi2::units::FT;
use fmu_lunar::linear::{close_loop, eigenvalues, linearize};
use fmu_lunar::params::{LunarParams, Simulator, PSI};
use fmu_lunar::simulator::{self as sim, Inputs, Lunar, Plant};
use fmu_pilot::linear::{limit_describing_function, multi_loop};

use fmu_pilot::params::PilotParams;
use fmu_pilot::pilot::{Inputs as PilotInputs, Pilot};
use nalgebra::{Complex, DMatrix, DVector};

/// REFERENCE B4's outer-pilot forms: (name, Kx rad/ft, Tx s, Tl s), each
/// fitted to the roots −0.167, −0.336, with B4's least-damped attitude ζ.
const FORMS: [(&str, f64, f64, f64, f64); 4] = [
    ("pure lead", 0.0100, 8.97, 0.0, 0.036),
    ("lead + 0.25 s lag", 0.00875, 9.25, 0.25, 0.055),
    ("lead + 0.5 s lag", 0.00749, 9.64, 0.5, 0.108),
    ("lead + 1 s lag", 0.00498, 10.98, 1.0, 0.243),
];

/// The describing-function gains the tests scan: within the limit (1) and
/// the 225-ft step's saturated start (θ_raw = 2.25 rad against 40°: N =
/// 0.39 for a swing of that amplitude) down to a deep saturation.
const DF: [f64; 5] = [1.0, 0.7, 0.39, 0.2, 0.05];

fn pilot(form: usize) -> PilotParams {
    let (_, kx, tx, tl, _) = FORMS[form];
    PilotParams {
        outer_gain: kx / FT,
        outer_lead: tx,
        outer_lag: tl,
        ..PilotParams::DEFAULT
    }
}

/// The closed-loop eigenvalues of the vehicle `lp` flown by `pp` with the
/// outer loop scaled by `n`.
fn closed_loop_eigenvalues(lp: LunarParams, pp: &PilotParams, n: f64) -> Vec<Complex<f64>> {
    let l = linearize(&Plant::new(lp));
    let p = multi_loop(pp, n);
    eigenvalues(&close_loop(&l, &p.a, &p.b, &p.c, &p.d))
}

/// The least-damped oscillatory root with ωn in `band` (rad/s), if any.
fn least_damped(roots: &[Complex<f64>], band: (f64, f64)) -> Option<Complex<f64>> {
    roots
        .iter()
        .filter(|r| r.im > 1e-6 && r.norm() >= band.0 && r.norm() < band.1)
        .min_by(|a, b| zeta(a).total_cmp(&zeta(b)))
        .copied()
}

fn zeta(r: &Complex<f64>) -> f64 {
    -r.re / r.norm()
}

fn fmt_root(r: Option<Complex<f64>>) -> String {
    match r {
        Some(r) => format!("ζ {:+.3} at {:.2} rad/s", zeta(&r), r.norm()),
        None => "none".into(),
    }
}

/// The largest real part (the growth rate; < 0 is stable), 1/s.
fn growth(roots: &[Complex<f64>]) -> f64 {
    roots.iter().map(|r| r.re).fold(f64::NEG_INFINITY, f64::max)
}

/// The largest real part of the simulator alone (no pilot; Fig. 5's
/// open-loop test), without the zero eigenvalues of the bridge position
/// and the attitude that nothing restores without the pilot.
fn open_loop_growth(lp: LunarParams) -> f64 {
    eigenvalues(&linearize(&Plant::new(lp)).a)
        .iter()
        .filter(|r| r.norm() > 1e-3)
        .map(|r| r.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The largest real part among the modes below `w_max` rad/s: the pilot,
/// vehicle, pendulum and drive modes, without the cable modes.
fn growth_below(roots: &[Complex<f64>], w_max: f64) -> f64 {
    roots
        .iter()
        .filter(|r| r.norm() < w_max)
        .map(|r| r.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

fn free_flight() -> LunarParams {
    LunarParams {
        simulator: Simulator::FreeFlight,
        ..LunarParams::DEFAULT
    }
}

/// The drives of `lunar-translation`: Fig. 5's high gain (2.5 rad/s,
/// poorly damped) and low gain (1.57 rad/s, well damped).
fn drive(w: f64, z: f64) -> LunarParams {
    LunarParams {
        pendulum_frequency: w,
        pendulum_damping: z,
        cable_modes: 0,
        ..LunarParams::DEFAULT
    }
}

#[test]
fn free_flight_closed_loop_has_b4s_roots() {
    for (i, (name, _, _, _, zeta_b4)) in FORMS.iter().enumerate() {
        let roots = closed_loop_eigenvalues(free_flight(), &pilot(i), 1.0);
        let mut real: Vec<f64> = roots
            .iter()
            .filter(|r| r.im.abs() < 1e-9 && r.re > -1.0)
            .map(|r| r.re)
            .collect();
        real.sort_by(|a, b| b.total_cmp(a));
        real.truncate(2);
        let att = least_damped(&roots, (0.5, 3.0));
        println!(
            "{name}: slow real roots {real:.4?} (B4 -0.167, -0.336), attitude mode {} (B4 ζ {zeta_b4})",
            fmt_root(att)
        );
        // The B4 pairs are printed to 3 figures; the roots they give agree
        // with the stated two to that rounding (the 1 s lag's 0.00498,
        // 10.98 give −0.3398: 1.2 %). B4's ζ to its 3 decimals (0.005).
        assert!(
            real.len() == 2 && (real[0] / -0.167 - 1.0).abs() < 0.015,
            "{real:?}"
        );
        assert!((real[1] / -0.336 - 1.0).abs() < 0.015, "{real:?}");
        let att = att.expect("attitude mode");
        assert!((zeta(&att) - zeta_b4).abs() < 0.005, "{}", zeta(&att));
    }
}

/// The linear closed loop's response to a 1-m x_command step against the
/// plain models stepped as the runner does (1 ms, Gauss–Seidel, the pilot
/// after the vehicle), within the limit (θ_raw ≤ 0.033 rad).
#[test]
fn linear_closed_loop_matches_the_simulated_one() {
    let cases = [
        ("free flight", free_flight(), 0),
        ("low gain 1.57/0.5", drive(1.57, 0.5), 0),
        ("high gain 2.5/0.1, lead + 1 s lag", drive(2.5, 0.1), 3),
    ];
    for (name, lp, form) in cases {
        let pp = pilot(form);
        let plant = Plant::new(lp);
        let l = linearize(&plant);
        let p = multi_loop(&pp, 1.0);
        let a = close_loop(&l, &p.a, &p.b, &p.c, &p.d);
        // x − x_command = −1 at rest: the bridge (or the free vehicle) 1 m short.
        let mut z = DVector::zeros(a.nrows());
        let xs = if lp.simulator == Simulator::FreeFlight {
            sim::X_FREE
        } else {
            sim::Q
        };
        let k = l.states.iter().position(|&s| s == xs).expect("x state");
        z[k] = -1.0;
        let dt = 0.5;
        let phi: DMatrix<f64> = (&a * dt).exp();
        let x_lin = |z: &DVector<f64>| 1.0 + (l.c.row(0) * z.rows(0, l.a.nrows()))[(0, 0)];
        // The plain models.
        let h = 1e-3;
        let mut lunar = Lunar::new(plant.clone(), 0.0);
        let mut pi = PilotInputs {
            x_command: 1.0,
            ..PilotInputs::default()
        };
        let mut pil = Pilot::new(&pp, &PilotInputs::default());
        let mut worst: f64 = 0.0;
        let per = (dt / h).round() as usize;
        for _ in 0..120 {
            for _ in 0..per {
                coupled_step(&mut lunar, &mut pil, &mut pi, h);
            }
            z = &phi * &z;
            worst = worst.max((x_lin(&z) - pi.x).abs());
        }
        println!("{name}: max |x_linear − x_simulated| over 60 s {worst:.2e} m (1-m step)");
        // The simulated loop has the 1-ms coupling step (δ held over it,
        // the pilot's inputs interpolated): an O(h) shift of the loop's
        // phase, 1e-3 of the response; 1 % is far above it and far below
        // the differences between the forms and drives studied here.
        assert!(worst < 0.01, "{name}: {worst}");
    }
}

#[test]
fn fig_6_closed_loop_eigenvalues() {
    let systems = [
        ("free flight", free_flight()),
        ("high gain 2.5 rad/s ζp 0.1", drive(2.5, 0.1)),
        ("low gain 1.57 rad/s ζp 0.5", drive(1.57, 0.5)),
        (
            "high gain, Appendix A drive",
            LunarParams {
                simulator: Simulator::NonlinearDrive,
                ..drive(2.5, 0.1)
            },
        ),
        (
            "low gain, Appendix A drive",
            LunarParams {
                simulator: Simulator::NonlinearDrive,
                ..drive(1.57, 0.5)
            },
        ),
        (
            "high gain, 2 cable modes",
            LunarParams {
                cable_modes: 2,
                ..drive(2.5, 0.1)
            },
        ),
        (
            "low gain, 2 cable modes",
            LunarParams {
                cable_modes: 2,
                ..drive(1.57, 0.5)
            },
        ),
    ];
    println!(
        "Least-damped modes of the closed translation loop: below 4 rad/s (pilot, vehicle, pendulum), 4-7.5 (drive), \
         7.5-20 (cable); N the describing function of the pitch limit on the outer loop"
    );
    let mut low_unstable = Vec::new();
    for (f, form) in FORMS.iter().enumerate() {
        let pp = pilot(f);
        let start = pp.outer_gain * 225.0 * FT;
        println!(
            "{}: the 225-ft step asks θ_raw = {start:.2} rad against the 40° limit: N = {:.3} for a swing of that amplitude",
            form.0,
            limit_describing_function(pp.pitch_limit, start)
        );
        for (name, lp) in systems {
            for n in DF {
                let r = closed_loop_eigenvalues(lp, &pp, n);
                println!(
                    "  {:<18} {name:<28} N {n:<4}: max Re {:+.4} 1/s; pilot band {}; drive {}; cable {}",
                    form.0,
                    growth(&r),
                    fmt_root(least_damped(&r, (0.0, 4.0))),
                    fmt_root(least_damped(&r, (4.0, 7.5))),
                    fmt_root(least_damped(&r, (7.5, 20.0)))
                );
                if lp.cable_modes == 0 && name.starts_with("low gain 1.57") {
                    low_unstable.push(growth(&r) > 0.0);
                }
            }
        }
    }
    // The finding (README): with the massless cable no form, at no
    // describing-function gain, makes the low-gain loop unstable.
    assert!(low_unstable.iter().all(|u| !u), "{low_unstable:?}");
}

/// The drive gain at which the closed loop (massless cable) crosses into
/// instability, per form: the pendulum design frequency scanned at the
/// Fig. 5 damping readings, and at the well-damped setting's Kφ' held
/// (the "limit on Kφ'" reading: only Kφ lowered).
#[test]
fn fig_6_stability_boundary_in_the_drive_gain() {
    let base = drive(1.57, 0.5);
    let a_held = base.drive_gains().a;
    for (f, form) in FORMS.iter().enumerate() {
        let pp = pilot(f);
        for (family, zp) in [
            ("ζp 0.5", Some(0.5)),
            ("ζp 0.1", Some(0.1)),
            ("Kφ' held", None),
        ] {
            let mut crossings = Vec::new();
            let mut prev: Option<(f64, bool)> = None;
            let mut worst = (f64::NEG_INFINITY, 0.0);
            let mut w = 3.0;
            while w >= 0.3 - 1e-9 {
                let z = zp.unwrap_or(a_held / (2.0 * w * base.cable_length));
                let lp = drive(w, z);
                // The fastest-growing root over the describing-function gains.
                let r = DF
                    .iter()
                    .flat_map(|&n| closed_loop_eigenvalues(lp, &pp, n))
                    .max_by(|a, b| a.re.total_cmp(&b.re))
                    .unwrap_or_default();
                let g = r.re;
                if g > worst.0 {
                    worst = (g, w);
                }
                let stable = g < 0.0;
                if let Some((wp, sp)) = prev {
                    if sp != stable {
                        crossings.push(format!(
                            "{} below {:.2} rad/s{}",
                            if stable { "stable" } else { "unstable" },
                            0.5 * (w + wp),
                            if stable {
                                String::new()
                            } else {
                                format!(" (root at {:.2} rad/s)", r.norm())
                            }
                        ));
                    }
                }
                if prev.is_none() {
                    crossings.push(format!(
                        "{} at 3.0 rad/s (root at {:.2} rad/s, {:+.3} 1/s)",
                        if stable { "stable" } else { "unstable" },
                        r.norm(),
                        r.re
                    ));
                }
                prev = Some((w, stable));
                w -= 0.01;
            }
            println!(
                "{:<18} {family:<9}: pendulum 3.0 -> 0.3 rad/s: {}; largest growth {:+.4} 1/s at {:.2} rad/s",
                form.0,
                crossings.join(", "),
                worst.0,
                worst.1
            );
        }
    }
}

/// The values the report does not print, over plausible ranges: whether
/// any combination gives the report's ordering (free flight stable, high
/// gain stable, low gain unstable), per form: in the pilot's band (modes
/// below 4 rad/s) and in every mode, with the massless cable and with the
/// two cable modes damped enough (ζc 0.15, 0.3) for Fig. 5's settings to
/// be stable on their own (tests/cable_loop.rs).
#[test]
fn fig_6_ordering_over_the_unprinted_values() {
    let mv = LunarParams::DEFAULT.vehicle_mass;
    let mut total = 0;
    let mut ordering_pilot = Vec::new();
    let mut ordering_all = Vec::new();
    let mut worst_low = (f64::NEG_INFINITY, String::new());
    for mb in [0.5, 1.0, 2.0, 4.0] {
        for zh in [0.05, 0.1, 0.2, 0.4] {
            for support in [5.0 / 6.0, 1.0] {
                for (sim_kind, lag) in [
                    (Simulator::LinearDrive, 0.02),
                    (Simulator::NonlinearDrive, 0.02),
                    (Simulator::NonlinearDrive, 0.1),
                ] {
                    for (modes, zc) in [(0, 0.0), (2, 0.15), (2, 0.3)] {
                        for zw in [0.4, 0.5, 0.7] {
                            for zpoor in [0.05, 0.1, 0.15] {
                                let with = |w: f64, z: f64| LunarParams {
                                    bridge_mass: mb * mv,
                                    drive_damping: zh,
                                    cable_support: support,
                                    simulator: sim_kind,
                                    stroker_time_constant: lag,
                                    cable_modes: modes,
                                    cable_damping: zc,
                                    ..drive(w, z)
                                };
                                let (high, low) = (with(2.5, zpoor), with(1.57, zw));
                                // Fig. 5: both drives stable without the pilot.
                                let fig5 =
                                    open_loop_growth(high) < 0.0 && open_loop_growth(low) < 0.0;
                                for (f, form) in FORMS.iter().enumerate() {
                                    let pp = pilot(f);
                                    // (pilot band, all modes), worst over N.
                                    let g = |lp: LunarParams| {
                                        DF.iter().fold(
                                            (f64::NEG_INFINITY, f64::NEG_INFINITY),
                                            |m, &n| {
                                                let r = closed_loop_eigenvalues(lp, &pp, n);
                                                (
                                                    m.0.max(growth_below(&r, 4.0)),
                                                    m.1.max(growth(&r)),
                                                )
                                            },
                                        )
                                    };
                                    let (gh, gl) = (g(high), g(low));
                                    total += 1;
                                    let label = format!(
                                        "{}: mB {mb} mV, ζh {zh}, support {support:.3}, {sim_kind:?} (stroker {lag} s), \
                                         modes {modes} ζc {zc}, ζp well {zw}, poor {zpoor}: growth high {:+.4}/{:+.4}, \
                                         low {:+.4}/{:+.4} 1/s (pilot band/all)",
                                        form.0, gh.0, gh.1, gl.0, gl.1
                                    );
                                    if gl.0 > worst_low.0 {
                                        worst_low = (gl.0, label.clone());
                                    }
                                    if gh.0 < 0.0 && gl.0 > 0.0 {
                                        ordering_pilot.push(label.clone());
                                    }
                                    if fig5 && gh.1 < 0.0 && gl.1 > 0.0 {
                                        ordering_all.push(label);
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    println!(
        "{total} combinations (form x mB x ζh x support x drive x cable x ζp readings); the report's ordering \
         in the pilot band: {}, in any mode with both drives stable without the pilot (Fig. 5): {}",
        ordering_pilot.len(),
        ordering_all.len()
    );
    for o in ordering_pilot.iter().chain(&ordering_all).take(20) {
        println!("  {o}");
    }
    println!(
        "least stable low-gain loop in the pilot band: {}",
        worst_low.1
    );
    // The finding (README): none of them.
    assert!(ordering_pilot.is_empty() && ordering_all.is_empty());
}

/// One step of `h` of the simulator flown by the pilot (the pilot's
/// `delta` held over the step, then the pilot stepped on the new x, θ);
/// the simulator's outputs.
fn coupled_step(lunar: &mut Lunar, pil: &mut Pilot, pi: &mut PilotInputs, h: f64) -> sim::Outputs {
    let u = Inputs {
        delta: pil.outputs().delta,
        ..Inputs::default()
    };
    lunar.advance(&u, h);
    let o = lunar.outputs(&u);
    pi.x = o.x;
    pi.theta = o.theta;
    pil.step(pi, h);
    o
}

/// One 225-ft step of the plain models as the runner steps them (1 ms,
/// Gauss–Seidel, the pilot after the vehicle), with the pitch limit: x and
/// θ every step.
fn step_225(lp: LunarParams, pp: &PilotParams) -> (Vec<f64>, Vec<f64>) {
    let h = 1e-3;
    let mut lunar = Lunar::new(Plant::new(lp), 0.0);
    let mut pil = Pilot::new(pp, &PilotInputs::default());
    let mut pi = PilotInputs {
        x_command: 225.0 * FT,
        ..PilotInputs::default()
    };
    let (mut x, mut th) = (Vec::new(), Vec::new());
    for _ in 0..60_000 {
        let o = coupled_step(&mut lunar, &mut pil, &mut pi, h);
        x.push(o.x);
        th.push(o.theta);
    }
    (x, th)
}

/// Fig. 6 in the time domain for each B4 form, with the 40° limit acting
/// exactly (not through its describing function) and with both drive
/// models (Appendix A with its relief valve and stroker limit): the
/// largest departures from free flight of x and of θ (the report's figure
/// shows θ), against the linear closed loop's stability.
#[test]
fn fig_6_time_domain_per_form() {
    for (f, form) in FORMS.iter().enumerate() {
        let pp = pilot(f);
        let (xf, thf) = step_225(free_flight(), &pp);
        let t90 = xf
            .iter()
            .position(|v| *v >= 0.9 * 225.0 * FT)
            .map_or(f64::NAN, |k| (k + 1) as f64 * 1e-3);
        println!(
            "{}: free flight t90 {t90:.2} s, max |θ| {:.1}°",
            form.0,
            thf.iter().fold(0.0f64, |m, v| m.max(v.abs())).to_degrees()
        );
        for (name, w, z) in [("high 2.5/0.1", 2.5, 0.1), ("low 1.57/0.5", 1.57, 0.5)] {
            for simulator in [Simulator::LinearDrive, Simulator::NonlinearDrive] {
                let lp = LunarParams {
                    simulator,
                    ..drive(w, z)
                };
                let (x, th) = step_225(lp, &pp);
                let dx = x
                    .iter()
                    .zip(&xf)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                    / FT;
                let dth = th
                    .iter()
                    .zip(&thf)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                    .to_degrees();
                let end = x[x.len() - 1] / FT;
                println!("  {name:<13} {simulator:?}: max |x − x_free| {dx:.2} ft, max |θ − θ_free| {dth:.2}°, x(60 s) {end:.2} ft");
                // Bounded and at the mark, as the eigenvalues say: 1 % of
                // the step is far outside the pure lead's ripple (< 0.1 %).
                let predicted = DF
                    .iter()
                    .map(|&n| growth(&closed_loop_eigenvalues(lp, &pp, n)))
                    .fold(f64::NEG_INFINITY, f64::max);
                println!("    linear closed loop: largest growth {predicted:+.4} 1/s");
                // The run is at the mark after 60 s (1 % of the step: far
                // outside the pure lead's ripple, < 0.1 %) exactly when the
                // linear closed loop is stable; an unstable one grows until
                // the relief valve or the stroker limit holds it.
                assert_eq!(
                    (end / 225.0 - 1.0).abs() < 0.01,
                    predicted < 0.0,
                    "{}: {name} {simulator:?}: x(60 s) {end} ft, growth {predicted}",
                    form.0
                );
            }
        }
    }
}

/// Fig. 6 with Appendix A's large-signal limits, which the report's
/// analysis had but does not size: the stroker limit and the relief
/// pressure scanned in the time domain (pure lead, 40°), with a 1-ms
/// stroker lag so that the high gain is stable in the small (at 0.02 s
/// its pendulum mode is not, `fig_6_closed_loop_eigenvalues`). A run is
/// "held" if it ends within 1 % of the mark with max |θ| within 5° of free
/// flight's.
#[test]
fn fig_6_drive_limits_time_domain() {
    let pp = pilot(0);
    let (_, thf) = step_225(free_flight(), &pp);
    let th_free = thf.iter().fold(0.0f64, |m, v| m.max(v.abs())).to_degrees();
    let mut reverse = 0;
    let mut report = Vec::new();
    for limit in [10.0, 15.0, 18.0, 20.0, 25.0] {
        for relief in [800.0, 1000.0, 1500.0, 3000.0] {
            let held = |w: f64, z: f64| {
                let lp = LunarParams {
                    simulator: Simulator::NonlinearDrive,
                    stroker_time_constant: 0.001,
                    stroker_limit: limit * FT,
                    relief_pressure: relief * PSI,
                    ..drive(w, z)
                };
                let (x, th) = step_225(lp, &pp);
                let end = x[x.len() - 1] / FT;
                let th_max = th.iter().fold(0.0f64, |m, v| m.max(v.abs())).to_degrees();
                (
                    (end / 225.0 - 1.0).abs() < 0.01 && th_max < th_free + 5.0,
                    end,
                    th_max,
                )
            };
            let (h, l) = (held(2.5, 0.1), held(1.57, 0.5));
            println!(
                "stroker limit {limit} ft/s, relief {relief} psi: high x(60 s) {:.1} ft, max |θ| {:.1}° ({}); \
                 low {:.1} ft, {:.1}° ({})",
                h.1,
                h.2,
                if h.0 { "held" } else { "lost" },
                l.1,
                l.2,
                if l.0 { "held" } else { "lost" }
            );
            if h.0 && !l.0 {
                report.push((limit, relief));
            }
            if !h.0 && l.0 {
                reverse += 1;
            }
        }
    }
    println!(
        "the report's ordering (high held, low lost) at {report:?}; the reverse at {reverse} of 20"
    );
    // The finding (README): the limits lose the high gain first.
    assert!(report.is_empty());
}
