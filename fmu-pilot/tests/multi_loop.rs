//! The multi-loop translation pilot of Fig. 2 on the free-flight vehicle
//! of eqs (8) and (11) (REFERENCE B4): the inner attitude loop, the whole
//! translation loop's roots (eq 15) and the 225-ft step with the 40° and
//! 10° pitch-command limits. Roots are identified from simulated
//! responses (Prony, `common::identify`).

mod common;

use common::{decimate, run_translation, H};
use fmu_pilot::identify::{fmt_roots, identify, least_damped};
use fmu_pilot::params::{PilotParams, PITCH_LIMIT_ITERATED};

const FT: f64 = 0.3048;

/// Inner loop alone (x not fed back, so θ_demand = Kx·x_command is a
/// step): ωn = 1.2 rad/s, ζ = 0.26 (the values eq (9)'s numerator was
/// reconstructed from; ±0.02 in ζ, ±0.05 rad/s in ωn: the printed two
/// digits).
#[test]
fn inner_loop_mode() {
    let p = PilotParams::default();
    let run = run_translation(&p, 1.0 * FT, false, 15.0);
    let theta: Vec<f64> = run.iter().map(|r| r.0).collect();
    // 20 ms samples; order: pilot 2 + attitude 2.
    let roots = identify(&decimate(&theta, 20), 20.0 * H, 4);
    let m = least_damped(&roots).expect("an oscillatory root");
    println!(
        "inner loop: roots {}; ζ = {:.4}, ωn = {:.4} rad/s (report 0.26, 1.2)",
        fmt_roots(&roots),
        m.zeta(),
        m.wn()
    );
    assert!((m.zeta() - 0.26).abs() < 0.02, "ζ = {}", m.zeta());
    assert!((m.wn() - 1.2).abs() < 0.05, "ωn = {}", m.wn());
}

/// The two real roots of the complete system at small amplitude (a 1-ft
/// command: θ_demand stays far below the limit, sin θ ≈ θ), −0.167 and
/// −0.336 (eq 15), ±5 %: two printed digits of a reconstruction fitted to
/// them.
#[test]
fn translation_loop_real_roots() {
    let p = PilotParams::default();
    let run = run_translation(&p, 1.0 * FT, true, 80.0);
    let x: Vec<f64> = run.iter().map(|r| r.1).collect();
    // 50 ms samples; order: pilot 2 + attitude 2 + translation 2.
    let roots = identify(&decimate(&x, 50), 50.0 * H, 6);
    println!("translation loop: roots {}", fmt_roots(&roots));
    let mut real: Vec<f64> = roots
        .iter()
        .filter(|r| r.im.abs() < 1e-6 && r.re > -1.0)
        .map(|r| r.re)
        .collect();
    real.sort_by(|a, b| b.total_cmp(a));
    println!("slow real roots {real:?} (report −0.167, −0.336)");
    assert_eq!(real.len(), 2, "two slow real roots");
    assert!((real[0] / -0.167 - 1.0).abs() < 0.05, "{}", real[0]);
    assert!((real[1] / -0.336 - 1.0).abs() < 0.05, "{}", real[1]);
    let m = least_damped(&roots).expect("an oscillatory root");
    println!(
        "residual attitude mode ζ = {:.4}, ωn = {:.4} rad/s (REFERENCE B4: 0.036 with the pure lead)",
        m.zeta(),
        m.wn()
    );
}

/// Time to 90 % of a 225-ft step, overshoot [%] and max |θ| [deg].
fn step_225(p: &PilotParams) -> (f64, f64, f64) {
    let target = 225.0 * FT;
    let run = run_translation(p, target, true, 80.0);
    let t90 = run
        .iter()
        .position(|r| r.1 >= 0.9 * target)
        .map(|k| k as f64 * H)
        .unwrap_or(f64::NAN);
    let xmax = run.iter().map(|r| r.1).fold(f64::MIN, f64::max);
    let thmax = run.iter().map(|r| r.0.abs()).fold(0.0, f64::max);
    (t90, (xmax / target - 1.0) * 100.0, thmax.to_degrees())
}

/// 225-ft step in free flight with the pure-lead outer pilot: 90 % at
/// 19.5 s with the 40° limit and 25.5 s with 10°, no overshoot (REFERENCE
/// B4's computed table; ±10 % as the brief sets it: the table is itself a
/// computation on a reconstructed pilot). "No overshoot" at the table's
/// resolution of 0.1 %: the residual attitude mode (ζ ≈ 0.036 with the
/// pure lead) leaves a ripple of a few hundredths of a percent. The lag forms of the B4 table
/// are printed beside it, each with its own fitted Kx and Tx.
#[test]
fn step_225_ft() {
    for (limit, want) in [
        (PilotParams::DEFAULT.pitch_limit, 19.5),
        (PITCH_LIMIT_ITERATED, 25.5),
    ] {
        let p = PilotParams {
            pitch_limit: limit,
            ..Default::default()
        };
        let (t90, over, thmax) = step_225(&p);
        println!(
            "pure lead, limit {:.0}°: t90 = {t90:.2} s (B4 {want}), overshoot {over:.3} %, max |θ| {thmax:.1}°",
            limit.to_degrees()
        );
        assert!((t90 / want - 1.0).abs() < 0.10, "t90 = {t90}");
        assert!(over < 0.1, "overshoot {over} %");
        // The B4 table's other forms (Kx [rad/ft], Tx, Tl), printed only.
        for (kx, tx, tl) in [
            (0.00875, 9.25, 0.25),
            (0.00749, 9.64, 0.5),
            (0.00498, 10.98, 1.0),
        ] {
            let q = PilotParams {
                outer_gain: kx / FT,
                outer_lead: tx,
                outer_lag: tl,
                ..p
            };
            let (t90, over, thmax) = step_225(&q);
            println!(
                "  lead + {tl} s lag ({kx}, {tx} s), limit {:.0}°: t90 = {t90:.2} s, overshoot {over:.3} %, max |θ| {thmax:.1}°",
                limit.to_degrees()
            );
        }
    }
}
