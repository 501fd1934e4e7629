//! Mode 4's two drives on the 2-DOF live stand (the firing of
//! tests/mode4.rs, noise 0.3 %): mode 3's lock (the default) and
//! `resonance_drive`, the estimate's translational resonance √(K/M̂).
//! Printed for each: how far the drive strays from the stand's
//! fn = √(K/M)/2π over the burn (ignition to burnout), and the mass errors
//! of the targets (from 2 s after ignition to burnout).

mod common;

use common::real::{run_real, stand_default, SP};
use common::{Record, P};
use fmu_controller::Var;
use fmu_stand::Var as S;

const T_IGNITION: f64 = 5.0;
const T_BURN: f64 = 60.0;
const T_END: f64 = T_IGNITION + T_BURN + 2.0;
const NOISE: f64 = 0.003 * 1.16e-3;

/// Mean |f − fn|, seconds with |f − fn| > 0.5 Hz, max |f − fn| [Hz] over
/// the burn.
fn hunting(r: &Record) -> (f64, f64, f64) {
    let idx: Vec<usize> = r.idx(T_IGNITION, T_IGNITION + T_BURN).collect();
    let d: Vec<f64> = idx.iter().map(|&i| (r.f[i] - r.f_n[i]).abs()).collect();
    let h = r.t[1] - r.t[0];
    (
        d.iter().sum::<f64>() / d.len() as f64,
        d.iter().filter(|&&x| x > 0.5).count() as f64 * h,
        d.iter().cloned().fold(0.0, f64::max),
    )
}

/// Max |relative mass error| from 2 s after ignition to burnout, where, RMS.
fn errors(r: &Record) -> (f64, f64, f64) {
    r.mass_errors(T_IGNITION + 2.0, T_IGNITION + T_BURN)
}

fn run(resonance: bool, noise: f64, h: f64, reversed: bool) -> Record {
    let mut stand = vec![
        SP::I(S::Dof_, 2),
        SP::I(S::Actuator_, 2),
        SP::R(S::TIgnition, T_IGNITION),
        SP::R(S::TBurn, T_BURN),
        SP::R(S::NoiseStd, noise),
    ];
    if reversed {
        stand.push(SP::R(
            S::LrKrMinusLfKfLive,
            stand_default(S::LrKrMinusLfKfBurnout),
        ));
        stand.push(SP::R(
            S::LrKrMinusLfKfBurnout,
            stand_default(S::LrKrMinusLfKfLive),
        ));
    }
    run_real(
        &stand,
        &[P::I(Var::Mode, 4), P::B(Var::ResonanceDrive, resonance)],
        h,
        T_END,
        1.0,
    )
}

#[test]
fn the_two_drives() {
    let mut resonance_hunting = 0.0;
    for resonance in [false, true] {
        let name = if resonance {
            "resonance_drive"
        } else {
            "mode 3's lock"
        };
        let r = run(resonance, NOISE, 1e-3, false);
        let (mean, far, max) = hunting(&r);
        let (emax, at, rms) = errors(&r);
        println!(
            "{name}: |f - fn| over the burn mean {mean:.3} Hz, {far:.1} s beyond 0.5 Hz, max {max:.2} Hz; \
             A10 ramp max {:.4} % (at {at:.2} s), RMS {:.4} %",
            100.0 * emax,
            100.0 * rms
        );
        let (emax, at, rms) = errors(&run(resonance, NOISE, 1e-3, true));
        println!(
            "  reversed ramp: max {:.4} % (at {at:.2} s), RMS {:.4} %",
            100.0 * emax,
            100.0 * rms
        );
        for noise in [0.0, NOISE] {
            let (fine, at_f, _) = errors(&run(resonance, noise, 1e-4, false));
            let (coarse, at_c, _) = errors(&run(resonance, noise, 2e-3, false));
            println!(
                "  noise {:.1} %: max at 0.1 ms {:.4} % (at {at_f:.2} s), at 2 ms {:.4} % (at {at_c:.2} s), \
                 difference {:.4} % (target 0.02 %)",
                100.0 * noise / 1.16e-3,
                100.0 * fine,
                100.0 * coarse,
                100.0 * (fine - coarse).abs()
            );
        }
        // The stand's sensors deliver the same noise density at every
        // communication step (a sample is the noise's mean over its
        // interval): the estimate's noise does not grow with the step.
        let (_, _, rms_f) = errors(&run(resonance, NOISE, 1e-4, false));
        let (_, _, rms_c) = errors(&run(resonance, NOISE, 2e-3, false));
        println!(
            "  RMS at 0.1 ms {:.4} %, at 2 ms {:.4} %",
            100.0 * rms_f,
            100.0 * rms_c
        );
        // Noise per sample at equal density would give √20 = 4.5 between
        // them; equal density 1, and the same noise (integrated) and
        // drive path: within 1.5 either way.
        assert!(
            rms_c < 1.5 * rms_f && rms_f < 1.5 * rms_c,
            "{name}: RMS 2 ms {rms_c:.2e}, 0.1 ms {rms_f:.2e}"
        );
        if resonance {
            resonance_hunting = max;
        }
    }
    // The resonance drive follows √(K/M̂), which is within the estimate's
    // error (0.1 % in mass, 0.05 % in frequency) and the approach's lag of
    // the burn's ramp (0.1 Hz/s × 0.3 s) of fn: 0.5 Hz is the bound of the
    // hunting statistic above, a tenth of what mode 3's lock reaches.
    assert!(
        resonance_hunting < 0.5,
        "resonance drive strays {resonance_hunting:.2} Hz"
    );
}
