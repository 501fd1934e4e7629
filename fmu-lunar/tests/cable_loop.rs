//! Why the first cable mode (8.72 rad/s) is unstable at the Fig. 5 drive
//! gains: the bridge drive's loop around the cable-angle sensor, computed
//! from the linear model (`fmu_lunar::linear`).
//!
//! With the feedback broken at the stroker's input (stroker = ∫ u dt),
//! G(s) = φm/u is the measured angle's response; the mechanization closes
//! u = (a s + b) φm, so the closed-loop poles solve (a s + b) G(s) = 1.
//! Near the open-loop first mode λ1, G ≈ R/(s − λ1) and the mode moves
//! to λ1 + (a λ1 + b) R: the feedback destabilizes it when the phase ψ =
//! arg((a λ1 + b) R) lies within ±90°, by Re((a λ1 + b) R) against the
//! mode's own damping ζc ω1.

use fmu_lunar::linear::{
    eigenvalues, frequency_response, linearize, transfer, Linear, IN_BRIDGE_ACCELERATION,
    OUT_CABLE_ANGLE, OUT_STROKER, OUT_X_BRIDGE,
};
use fmu_lunar::params::{DriveGains, LunarParams, Simulator};
use fmu_lunar::simulator::Plant;
use nalgebra::Complex;

/// Where the cable-angle sensor reads the cable slope.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Sensor {
    /// At the bridge, φ + Σ kᵢ hᵢ (the model's).
    Bridge,
    /// The slope term with the opposite sign, φ − Σ kᵢ hᵢ.
    Flipped,
    /// At the whiffletree end, φ + Σ kᵢ cos(kᵢ l) hᵢ.
    Whiffletree,
    /// No slope: φ alone (the modes still load the bridge and pendulum).
    None,
    /// The bridge's slope term scaled: φ + α Σ kᵢ hᵢ.
    Scaled(f64),
}

fn plant(p: LunarParams, gains: DriveGains, sensor: Sensor) -> Plant {
    let mut plant = Plant::with_gains(p, gains);
    if let Some(f) = plant.facility.as_mut() {
        for i in 0..f.modes.k.len() {
            let factor = match sensor {
                Sensor::Bridge => 1.0,
                Sensor::Flipped => -1.0,
                Sensor::Whiffletree => (f.modes.k[i] * f.length).cos(),
                Sensor::None => 0.0,
                Sensor::Scaled(alpha) => alpha,
            };
            f.slope[i] *= factor;
        }
    }
    plant
}

const OPEN: DriveGains = DriveGains { a: 0.0, b: 0.0 };

/// The oscillatory root in the first mode's band (7.5-12 rad/s) with the
/// largest real part.
fn first_mode(roots: &[Complex<f64>]) -> Option<Complex<f64>> {
    roots
        .iter()
        .filter(|r| r.im > 1e-6 && (7.5..12.0).contains(&r.norm()))
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .copied()
}

fn zeta(r: &Complex<f64>) -> f64 {
    -r.re / r.norm()
}

/// The largest real part, without the zero eigenvalues of the bridge
/// position and the attitude (nothing restores them without the pilot;
/// the eigen-solver spreads them by < 1e-4).
fn growth(roots: &[Complex<f64>]) -> f64 {
    roots
        .iter()
        .filter(|r| r.norm() > 1e-3)
        .map(|r| r.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Residue of φm/u at the pole `lambda` (symmetric difference: the
/// regular part's slope cancels).
fn residue(l: &Linear, lambda: Complex<f64>) -> Complex<f64> {
    let e = Complex::new(1e-5 * lambda.norm(), 0.0);
    let g = |s| transfer(l, IN_BRIDGE_ACCELERATION, OUT_CABLE_ANGLE, s).unwrap_or_default();
    (g(lambda + e) - g(lambda - e)) * e * 0.5
}

fn setting(w: f64, z: f64, zc: f64) -> LunarParams {
    LunarParams {
        pendulum_frequency: w,
        pendulum_damping: z,
        cable_modes: 2,
        cable_damping: zc,
        ..LunarParams::DEFAULT
    }
}

/// The largest stroker gain a (m/s per rad, b held) at which the first
/// mode still decays, scanning a from 0 in steps of `da` up to `a_end`;
/// `None` if it does not decay at a = 0, the end if it always does.
fn a_max_first_mode(p: LunarParams, b: f64, sensor: Sensor, da: f64, a_end: f64) -> Option<f64> {
    let decays = |a: f64| {
        let l = linearize(&plant(p, DriveGains { a, b }, sensor));
        first_mode(&eigenvalues(&l.a)).is_none_or(|r| r.re < 0.0)
    };
    if !decays(0.0) {
        return None;
    }
    let mut a = 0.0;
    while a < a_end {
        if !decays(a + da) {
            // Refine the crossing by bisection.
            let (mut lo, mut hi) = (a, a + da);
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if decays(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return Some(lo);
        }
        a += da;
    }
    Some(a_end)
}

#[test]
fn cable_mode_loop_at_the_fig_5_gains() {
    let fig5 = [
        ("Fig. 5 well damped 1.57/0.5", 1.57, 0.5),
        ("Fig. 5 poorly damped 2.5/0.1", 2.5, 0.1),
    ];
    // The drive alone at the first mode (massless cable, no feedback):
    // bridge speed per stroker, D = s xB/(u/s) = s² xB/u.
    for (name, p) in [
        ("eq (7)", LunarParams::DEFAULT),
        (
            "Appendix A, stroker lag 0.02 s",
            LunarParams {
                simulator: Simulator::NonlinearDrive,
                ..LunarParams::DEFAULT
            },
        ),
    ] {
        let l = linearize(&plant(p, OPEN, Sensor::Bridge));
        for w in [6.5, 8.72] {
            let d = frequency_response(&l, IN_BRIDGE_ACCELERATION, OUT_X_BRIDGE, w)
                .unwrap_or_default()
                * Complex::new(-w * w, 0.0);
            println!(
                "drive {name}: at {w} rad/s bridge speed per stroker (vehicle hanging) |D| {:.3}, phase {:.1} deg",
                d.norm(),
                d.arg().to_degrees()
            );
        }
        let s =
            frequency_response(&l, IN_BRIDGE_ACCELERATION, OUT_STROKER, 8.72).unwrap_or_default();
        println!(
            "  (stroker per u at 8.72: {:.4} at {:.1} deg, the integrator 1/s)",
            s.norm(),
            s.arg().to_degrees()
        );
    }
    for zc in [0.0, 0.02] {
        let l = linearize(&plant(setting(1.57, 0.5, zc), OPEN, Sensor::Bridge));
        let open = eigenvalues(&l.a);
        let l1 = first_mode(&open).expect("first mode");
        let r = residue(&l, l1);
        println!(
            "ζc {zc}: open-loop first mode {:.4} rad/s, ζ {:.4} (its own damping; the drive's leakage adds {:.4}); \
             residue of φm/u {:.3e} at {:.1} deg",
            l1.norm(),
            zeta(&l1),
            zeta(&l1) - zc,
            r.norm(),
            r.arg().to_degrees()
        );
        for (name, w, z) in fig5 {
            let p = setting(w, z, zc);
            let g = p.drive_gains();
            let shift = (l1 * g.a + g.b) * r;
            let closed = first_mode(&eigenvalues(&linearize(&plant(p, g, Sensor::Bridge)).a));
            println!(
                "  {name}: a {:.1} m/s/rad, b {:.1}: loop phase at the mode ψ = {:.1} deg (|ψ| < 90: destabilizing), \
                 first-order shift {:+.3}{:+.3}j 1/s against the own damping {:.3} 1/s; exact closed-loop first mode \
                 {:.3} rad/s, ζ {:+.4}",
                g.a,
                g.b,
                shift.arg().to_degrees(),
                shift.re,
                shift.im,
                -l1.re,
                closed.map_or(f64::NAN, |c| c.norm()),
                closed.map_or(f64::NAN, |c| zeta(&c))
            );
            // The finding (README): the loop's phase at the mode puts the
            // drive's push in phase with the mode's velocity, by more than
            // the mode's own damping, and the exact eigenvalue grows.
            assert!(shift.arg().abs() < std::f64::consts::FRAC_PI_2 && shift.re > -l1.re);
            assert!(closed.is_some_and(|c| c.re > 0.0), "{name}: {closed:?}");
        }
        // The first-order shift is the eigenvalue's derivative in the gain:
        // checked at a small gain (a = 1 m/s/rad, b = 0), where the
        // second-order term is 1e-3 of it.
        let p = setting(1.57, 0.5, zc);
        let small = DriveGains { a: 1.0, b: 0.0 };
        let exact =
            first_mode(&eigenvalues(&linearize(&plant(p, small, Sensor::Bridge)).a)).expect("mode");
        let predicted = l1 + l1 * r;
        println!("  a = 1: first-order {predicted:.5}, exact {exact:.5}");
        assert!(
            (exact - predicted).norm() < 0.02 * (predicted - l1).norm(),
            "{exact} vs {predicted}"
        );
    }
    // Fig. 4's highest stable Kφ' for each quoted pendulum frequency (b
    // held at its design value), against the mode's own damping.
    for zc in [0.0, 0.01, 0.02, 0.05, 0.1] {
        let mut row = Vec::new();
        for w in [0.785, 1.4, 1.57, 2.5] {
            let p = setting(w, 0.5, zc);
            let b = p.drive_gains().b;
            let a = a_max_first_mode(p, b, Sensor::Bridge, 1.0, 300.0);
            let zp = a.map(|a| a / (2.0 * w * p.cable_length));
            row.push(format!(
                "{w}: {}",
                match (a, zp) {
                    (Some(a), Some(z)) => format!(
                        "a ≤ {a:.1} (ζp {z:.3}, Kφ' = mB a = {:.3e} N·s/rad)",
                        p.bridge_mass * a
                    ),
                    _ => "unstable at a = 0".into(),
                }
            ));
        }
        println!(
            "ζc {zc}: highest stable a [m/s/rad] at pendulum frequency {}",
            row.join(", ")
        );
    }
    // The cable damping that would make the Fig. 5 settings stable, and
    // what is unstable at large damping.
    for (name, w, z) in fig5 {
        let roots = |zc: f64| {
            let p = setting(w, z, zc);
            eigenvalues(&linearize(&plant(p, p.drive_gains(), Sensor::Bridge)).a)
        };
        let mut zc = 0.0;
        while zc <= 1.0 && growth(&roots(zc)) >= 0.0 {
            zc += 0.005;
        }
        let unstable = |zc: f64| {
            roots(zc)
                .iter()
                .filter(|r| r.re > 0.0 && r.im >= 0.0 && r.norm() > 1e-3)
                .map(|r| format!("{:.2} rad/s ζ {:+.3}", r.norm(), zeta(r)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        println!(
            "{name}: {}; unstable at ζc 0.1: {}; at 0.3: {}",
            if zc <= 1.0 {
                format!("stable from cable damping ζc = {zc:.3}")
            } else {
                "unstable for every ζc ≤ 1".into()
            },
            unstable(0.1),
            unstable(0.3)
        );
    }
}

/// Fig. 4 and Fig. 5 together over the sensor reading, the drive's
/// unprinted values and the cable damping: for each, the highest Kφ' at
/// which the first mode decays (Fig. 4's threshold, at 0.785 rad/s's Kφ)
/// and whether both Fig. 5 settings are stable in every mode.
#[test]
fn cable_mode_over_the_sensor_and_the_unprinted_values() {
    let mv = LunarParams::DEFAULT.vehicle_mass;
    let mut report = Vec::new();
    let mut total = 0;
    for sensor in [
        Sensor::Bridge,
        Sensor::Flipped,
        Sensor::Whiffletree,
        Sensor::None,
    ] {
        for (drive, lag) in [
            (Simulator::LinearDrive, 0.0),
            (Simulator::NonlinearDrive, 0.02),
            (Simulator::NonlinearDrive, 0.05),
            (Simulator::NonlinearDrive, 0.1),
            (Simulator::NonlinearDrive, 0.2),
        ] {
            for zh in [0.05, 0.2, 0.5] {
                for mb in [1.0, 2.0, 4.0] {
                    for zc in [0.0, 0.02, 0.1, 0.15] {
                        let with = |w: f64, z: f64| LunarParams {
                            simulator: drive,
                            stroker_time_constant: if lag > 0.0 { lag } else { 0.02 },
                            drive_damping: zh,
                            bridge_mass: mb * mv,
                            ..setting(w, z, zc)
                        };
                        let p4 = with(0.785, 0.1);
                        let a4 = a_max_first_mode(p4, p4.drive_gains().b, sensor, 2.0, 200.0);
                        let fig5: Vec<f64> = [(1.57, 0.5), (2.5, 0.1)]
                            .iter()
                            .map(|&(w, z)| {
                                let p = with(w, z);
                                growth(&eigenvalues(
                                    &linearize(&plant(p, p.drive_gains(), sensor)).a,
                                ))
                            })
                            .collect();
                        total += 1;
                        // The report: the first mode decays at a low Kφ' and
                        // grows at a too-high one (within the scanned 200),
                        // and both Fig. 5 settings are stable.
                        let fig4 = matches!(a4, Some(a) if a > 0.0 && a < 200.0);
                        let ok5 = fig5.iter().all(|g| *g < 0.0);
                        if fig4 && ok5 {
                            report.push((sensor, zc));
                        }
                        if (zh == 0.2 && mb == 2.0 && zc <= 0.02) || (fig4 && ok5) {
                            println!(
                                "{sensor:?}, {drive:?} (stroker {lag} s), ζh {zh}, mB {mb} mV, ζc {zc}: Fig. 4 a_max {}; \
                                 Fig. 5 growth 1.57/0.5 {:+.3}, 2.5/0.1 {:+.3} 1/s{}",
                                a4.map_or("unstable at 0".into(), |a| format!("{a:.1}")),
                                fig5[0],
                                fig5[1],
                                if fig4 && ok5 { "  <- the report's statements" } else { "" }
                            );
                        }
                    }
                }
            }
        }
    }
    println!(
        "{} of {total} combinations give Fig. 4's threshold and a stable Fig. 5: {report:?}",
        report.len()
    );
    // The finding (README): only the bridge sensor (the (B1) kinematics)
    // with a cable damping of 0.15 or more, which (B6) does not have.
    assert!(report
        .iter()
        .all(|&(sensor, zc)| sensor == Sensor::Bridge && zc >= 0.15));
}

/// The share α of the bridge's cable slope in the measured angle (φ + α
/// Σ kᵢ hᵢ) up to which both Fig. 5 settings are stable with the cable
/// modes (ζc 0.02), and Fig. 4's threshold there: how much smaller the
/// report's loop gain at the first mode must have been than this model's.
#[test]
fn slope_share_that_reconciles_fig_4_and_fig_5() {
    let stable5 = |alpha: f64| {
        [(1.57, 0.5), (2.5, 0.1)].iter().all(|&(w, z)| {
            let p = setting(w, z, 0.02);
            growth(&eigenvalues(
                &linearize(&plant(p, p.drive_gains(), Sensor::Scaled(alpha))).a,
            )) < 0.0
        })
    };
    assert!(stable5(0.0), "Fig. 5 unstable with no slope term");
    let mut alpha = 0.0;
    while alpha < 1.0 && stable5(alpha + 0.005) {
        alpha += 0.005;
    }
    let p4 = setting(0.785, 0.1, 0.02);
    let a4 = a_max_first_mode(p4, p4.drive_gains().b, Sensor::Scaled(alpha), 2.0, 400.0);
    println!(
        "Fig. 5 stable with the cable modes (ζc 0.02) for a slope share α ≤ {alpha:.3}; there Fig. 4's highest stable a \
         at 0.785 rad/s is {} m/s per rad (Fig. 5's a: 95.7 and 30.5)",
        a4.map_or("none".into(), |a| format!("{a:.1}"))
    );
    // A sensor reading the whiffletree's position against the bridge (the
    // chord's angle) sees the mode as h sin(k l)/l: α = sin(k l)/(k l).
    let f = plant(p4, OPEN, Sensor::Bridge).facility.expect("facility");
    let chord = (f.modes.k[0] * f.length).sin() / (f.modes.k[0] * f.length);
    let a_chord = a_max_first_mode(p4, p4.drive_gains().b, Sensor::Scaled(chord), 2.0, 400.0);
    println!(
        "the chord reading α = sin(kl)/(kl) = {chord:.3}: Fig. 5 stable {}, Fig. 4's highest stable a {} m/s per rad",
        stable5(chord),
        a_chord.map_or("none".into(), |a| format!("{a:.1}"))
    );
    // The finding (README): a slope share well below 1 (the model's own
    // kinematics) reconciles them.
    assert!(alpha < 0.5, "{alpha}");
}
