//! Fig. 12(a) (REFERENCE B6): the single-loop attitude task, pilot
//! 56(1 + 1.35 s)/(s + 7)² on θ/δ = 2/s², with and without a servo. The
//! closed-loop roots are identified from the simulated step response of
//! θ (Prony, `common::identify`), not from the transfer functions.

mod common;

use common::{decimate, run_single_loop, Servo, H};
use fmu_pilot::identify::{fmt_roots, identify, least_damped, Root};

/// Samples every 10 ms for the identification (the fastest root, −10.6,
/// is then 0.9 per sample: well resolved; 1 ms samples would only make the
/// least-squares problem stiffer).
const DECIMATE: usize = 10;

/// The least-damped root of the task with `servo` (closed-loop order:
/// vehicle 2 + pilot 2 + servo), from a 12 s response to a 0.1 rad step.
fn mode(servo: Servo) -> (Root, Vec<Root>) {
    let order = 4 + match servo {
        Servo::None => 0,
        Servo::First(_) => 1,
        Servo::Second(_) => 2,
    };
    let y = run_single_loop(servo, 0.1, 12.0);
    let roots = identify(&decimate(&y, DECIMATE), H * DECIMATE as f64, order);
    (least_damped(&roots).expect("an oscillatory root"), roots)
}

/// Without a servo: the report's ζ = 0.36, ωn = 3.3 rad/s. Tolerances: the
/// printed values have two digits (±0.005 and ±0.05) plus the step hold's
/// delay of 0.5 ms (ζ shifts by ≈ 0.002).
#[test]
fn no_servo_gives_the_reported_mode() {
    let (m, roots) = mode(Servo::None);
    println!(
        "no servo: roots {}; mode ζ = {:.4}, ωn = {:.4} rad/s (report 0.36, 3.3)",
        fmt_roots(&roots),
        m.zeta(),
        m.wn()
    );
    assert!((m.zeta() - 0.36).abs() < 0.01, "ζ = {}", m.zeta());
    assert!((m.wn() - 3.3).abs() < 0.06, "ωn = {}", m.wn());
}

/// First-order lag τf/(s + τf): ζ 0.34 at τf = 100, 0.26 at 20, 0.17 at 10
/// (read off Fig. 12a: ±0.02).
#[test]
fn first_order_servo_damping() {
    for (tau, want) in [(100.0, 0.34), (20.0, 0.26), (10.0, 0.17)] {
        let (m, roots) = mode(Servo::First(tau));
        println!(
            "τf = {tau:5.1}: ζ = {:.4}, ωn = {:.4} rad/s (Fig. 12a: ζ {want}); roots {}",
            m.zeta(),
            m.wn(),
            fmt_roots(&roots)
        );
        assert!((m.zeta() - want).abs() < 0.02, "τf {tau}: ζ = {}", m.zeta());
    }
}

/// The servo frequency at which the identified ζ crosses zero, by
/// bisection on [lo, hi] (ζ grows with the servo frequency).
fn onset(lo: f64, hi: f64, servo: fn(f64) -> Servo) -> f64 {
    let (mut lo, mut hi) = (lo, hi);
    assert!(mode(servo(lo)).0.zeta() < 0.0 && mode(servo(hi)).0.zeta() > 0.0);
    while hi - lo > 1e-3 {
        let mid = 0.5 * (lo + hi);
        if mode(servo(mid)).0.zeta() < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Instability onset: τf = 3.35 rad/s (first order) and ωn,f = 7.2 rad/s
/// (second order, ζf = 0.7). ±5 %: the report's values are read off a plot.
#[test]
fn instability_onsets() {
    let first = onset(2.0, 6.0, Servo::First);
    let second = onset(4.0, 12.0, Servo::Second);
    println!("instability onset: τf = {first:.3} rad/s (3.35), ωn,f = {second:.3} rad/s (7.2)");
    assert!((first / 3.35 - 1.0).abs() < 0.05, "τf onset {first}");
    assert!((second / 7.2 - 1.0).abs() < 0.05, "ωn,f onset {second}");
}
