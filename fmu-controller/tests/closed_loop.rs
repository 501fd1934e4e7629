//! Closed-loop runs of MassController with the test stand of tests/common
//! (Gauss–Seidel, fixed communication step), for what the real stand
//! (tests/real_stand.rs) does not cover: a static sag on the sensor, and a
//! third-party stand of other mass, spring and damping. Each test prints
//! its figures.
mod common;
use common::*;
use fmu_controller::Var;
use std::f64::consts::PI;

/// Report stand with the shaker: loop closed at 0.5 s, ignition at 2 s.
fn mode3_burn(h: f64) -> Record {
    let mut sp = StandParams::report(2);
    sp.t_ign = 2.0;
    sp.w0 = 2.0 * PI * 10.88 * 0.97;
    let mut s = TestStand::new(sp);
    run(
        &mut s,
        &[P::I(Var::Mode, 3), P::R(Var::FStart, 10.88 * 0.97)],
        h,
        62.0,
        0.5,
    )
}

#[test]
fn mode3_drifting_offset_independent_of_step() {
    // The real stand has no gravity term; this one adds the static sag
    // M g/K to the sensor (4× the live oscillation amplitude, drifting by
    // 60 % over the burn), the case where a quadrature rule in the
    // demodulator leaves an O(Δθ²) error.
    let (a, b) = (mode3_burn(1e-4), mode3_burn(2e-3));
    let (ea, eb) = (a.max_mass_error(4.0, 62.0), b.max_mass_error(4.0, 62.0));
    let locked = b.idx(4.0, 62.0).all(|i| b.locked[i]);
    println!(
        "test stand with sag, mode 3 max |mass error| 4..62 s: h = 0.1 ms {:.4} %, h = 2 ms {:.4} % \
         (locked: {locked})",
        100.0 * ea,
        100.0 * eb
    );
    // Target: both ≤ 0.1 % and the same within 0.02 % (of mass).
    assert!(ea <= 1e-3 && eb <= 1e-3);
    assert!(locked);
    assert!(
        (ea - eb).abs() <= 2e-4,
        "difference {:.4} %",
        100.0 * (ea - eb).abs()
    );
}

#[test]
fn mode3_drop_in_other_stand() {
    // 120 kg -> 60 kg on 8e6 N/m, ζ = 0.02 (live), ≈ 41-58 Hz; start 10 % low.
    let mut sp = StandParams::report(2);
    sp.k = 8e6;
    sp.m_live = 120.0;
    sp.m_burn = 60.0;
    sp.t_ign = 2.0;
    sp.t_burn = 20.0;
    sp.c = 2.0 * 0.02 * (sp.k * sp.m_live).sqrt();
    sp.shaker_f0 = 200.0;
    let fn0 = (8e6_f64 / 120.0).sqrt() / (2.0 * PI);
    let f_start = 0.9 * fn0;
    sp.w0 = 2.0 * PI * f_start;
    let mut s = TestStand::new(sp);
    // The mass halves in 20 s (ωn ramps at 5.4 rad/s², 9× the report's
    // burn, with ζωn 5-7 1/s). Only K and the frequency range (f_min,
    // f_max, f_start) are changed: mode 3's loop gains are normalized to
    // the start frequency (kp ∝ ω, ti, tii ∝ 1/ω), so at f_start ≈ 37 Hz
    // the defaults give kp 28 1/s, ti 0.143 s, tii 0.283 s.
    let params = [
        P::I(Var::Mode, 3),
        P::R(Var::K, 8e6),
        P::R(Var::FMin, 30.0),
        P::R(Var::FMax, 70.0),
        P::R(Var::FStart, f_start),
    ];
    let r = run(&mut s, &params, 1e-3, 22.0, 0.5);
    let err = r.max_mass_error(4.0, 22.0);
    let ts = r.settling_time(0.5, 2.0, 0.01);
    println!(
        "drop-in stand, controller defaults (only K, f_min, f_max, f_start set; f_start {f_start:.2} Hz): \
         locks (1 %) in {ts:.3} s from 10 % off; max |mass error| 4..22 s = {:.4} %",
        100.0 * err
    );
    // Target: within 0.1 % (of mass) from 2 s after ignition, locked throughout.
    assert!(err <= 1e-3);
    assert!(r.idx(4.0, 22.0).all(|i| r.locked[i]));
}
