//! The 1963 loop (modes 1/2) analysed on the physical phase plant
//! (src/loop_analysis.rs), and that plant measured on the real stand,
//! `fmu_stand::ThrustStand`. Each test prints its figures.
mod common;
use common::real::*;
use common::P;
use fmu_controller::loop_analysis::LoopModel;
use fmu_controller::Var;
use fmu_stand::Var as S;
use std::f64::consts::PI;

/// (name, mass, ζωn = C/2M, ωn) of the stand's carcass and live motor.
fn cases() -> [(&'static str, f64, f64, f64); 2] {
    let k = stand_default(S::K);
    let c = stand_default(S::DampingLive);
    [S::MassBurnout, S::MassLive].map(|v| {
        let m = stand_default(v);
        let name = if v == S::MassBurnout {
            "carcass"
        } else {
            "live"
        };
        (name, m, c / (2.0 * m), (k / m).sqrt())
    })
}

/// A11: from the drive frequency to the comparator's phase error the
/// resonator is e = (ωn − ω)/(s + ζωn). Measured: shaker driving at fn
/// until the start transient has died (12 time constants), then a step of
/// +0.1 % in frequency; the sampled phase error settles at −Δω/(ζωn)
/// with time constant 1/(ζωn).
#[test]
fn phase_plant_is_a_leaky_integrator() {
    for (name, m, a, wn) in cases() {
        let t_step = 12.0 / a;
        let dw = 1e-3 * wn;
        let t_end = t_step + 8.0 / a;
        let r = run_real_open(
            &[
                SP::I(S::Actuator_, 2),
                SP::R(S::MassLive, m),
                SP::R(S::DriveSpeedStart, wn),
                SP::R(S::TIgnition, 1e5),
            ],
            &[P::I(Var::Mode, 1), P::R(Var::FStart, wn / (2.0 * PI))],
            1e-3,
            t_end,
            |t| if t >= t_step { wn + dw } else { wn },
        );
        let mean = |t0: f64, t1: f64| {
            let v: Vec<f64> = r.idx(t0, t1).map(|i| r.phase_error[i]).collect();
            v.iter().sum::<f64>() / v.len() as f64
        };
        let e0 = mean(t_step - 1.0, t_step);
        let e_ss = mean(t_end - 1.0, t_end);
        let target = e0 + (1.0 - (-1.0f64).exp()) * (e_ss - e0);
        let t63 = r
            .idx(t_step, t_end)
            .find(|&i| r.phase_error[i] <= target)
            .map(|i| r.t[i] - t_step)
            .unwrap_or(f64::NAN);
        let a_meas = 1.0 / t63;
        let gain = (e_ss - e0) / dw;
        println!(
            "phase plant, {name}: step +{dw:.4} rad/s at fn: e {:.3}° → {:.3}°, 63 % at {t63:.3} s: \
             pole {a_meas:.4} 1/s (C/2M = {a:.4}), gain {gain:.3} s (−1/(C/2M) = {:.3} s)",
            e0.to_degrees(),
            e_ss.to_degrees(),
            -1.0 / a
        );
        // 5 %: the comparator samples twice per cycle (30-48 ms steps on a
        // 1-2.3 s time constant, ≤ 3 %), and at 6° the phase is 0.4 % off
        // linear (A1: atan of the frequency error).
        assert!((a_meas / a - 1.0).abs() < 0.05, "{name}: pole {a_meas}");
        assert!((gain * a + 1.0).abs() < 0.05, "{name}: gain {gain}");
    }
}

/// Crossover, phase margin and the relay's describing-function limit
/// cycle at the controller defaults, against the report's loci (A6:
/// −180° at 1.02 cps carcass, 0.89 cps live).
#[test]
fn loop_margins_at_the_defaults() {
    let k = stand_default(S::K);
    let c = stand_default(S::DampingLive);
    let defaults = fmi2::Values::from_table(Var::VARIABLES);
    for (name, m, _, _) in cases() {
        let mut lm = LoopModel::stand_default(k, m, c);
        lm.k1 = defaults.real(Var::K1);
        let (wc, pm) = lm.mode1_margins().expect("crossover");
        let gm = lm.mode1_gain_margin().expect("gain margin");
        let f = defaults.real(Var::RelayOutput);
        let (w180, amp, dev) = lm.relay_limit_cycle(f).expect("limit cycle");
        println!(
            "loop, {name}, K1 {}: mode 1 crossover {wc:.2} rad/s, phase margin {pm:.1}°, gain margin \
             {gm:.2}; phase −180° at {w180:.1} rad/s = {:.2} cps (report 1.02/0.89 cps); relay \
             {f} V: DF limit cycle ±{:.2}° phase, ±{:.3} % of fn",
            lm.k1,
            w180 / (2.0 * PI),
            amp.to_degrees(),
            100.0 * dev
        );
        // Design criteria of the default K1: phase margin ≥ 45° and gain
        // margin ≥ 3 on both ends of the burn.
        assert!(pm >= 45.0 && gm >= 3.0);
        // The default relay output is calibrated for speed (faster than
        // mode 1, README "Gain choice"): its limit cycle (DF) leaves the
        // 1 % band, at the −180° point near 4-5 cps, not the report's ≈1 cps.
        assert!(dev > 0.01, "DF limit cycle ±{dev}");
        assert!(w180 / (2.0 * PI) > 3.0);
    }
}
