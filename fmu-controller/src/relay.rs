//! Mode 2, relay with sampling (NAVWEPS Report 8354 Fig. 6, eqs 35-36):
//! the comparator's pulses set the flip-flop (`flip_flop`, eq 36) whose
//! ±F output feeds the integrator K1/s of the sampling loop's forward path
//! (`sampling_loop`, shared with mode 1).

use serde::{Deserialize, Serialize};

use crate::flip_flop::FlipFlop;
use crate::phase_comparator::Segment;
use crate::sampling_loop::{ComparatorDrive, SamplingLoop};

/// The flip-flop and its output amplitude F.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Relay {
    pub flip_flop: FlipFlop,
    /// F [V].
    pub output: f64,
}

impl Relay {
    pub fn new(output: f64) -> Self {
        Relay {
            flip_flop: FlipFlop::new(),
            output,
        }
    }
}

impl ComparatorDrive for Relay {
    fn pieces<'a>(
        &mut self,
        pulses: &'a [Segment],
        scratch: &'a mut Vec<Segment>,
    ) -> &'a [Segment] {
        self.flip_flop.apply(pulses, scratch);
        scratch
    }
    fn amplitude(&self) -> f64 {
        self.output
    }
    /// The flip-flop set to the sign of `e0`: ±F from now on.
    fn closing_input(&mut self, e0: f64) -> f64 {
        self.flip_flop.state = if e0 >= 0.0 { 1 } else { -1 };
        self.output * f64::from(self.flip_flop.state)
    }
    fn reset(&mut self) {
        self.flip_flop.reset();
    }
}

/// Mode 2.
pub type RelayLoop = SamplingLoop<Relay>;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::DriveCommand;
    use crate::front_end::steady_drive;
    use crate::sampling_loop::{live_params, SamplingParams};
    use std::f64::consts::PI;

    /// Mode 2 on the live stand, without the tachometer loop or preload.
    fn relay_loop() -> RelayLoop {
        let p = SamplingParams {
            k4: 0.0,
            preload_on_enable: false,
            ..live_params()
        };
        SamplingLoop::new(p, Relay::new(9.0))
    }

    /// `n` steps of `h` from step `k0` at the drive `w`, displacement lag φ.
    fn run(
        l: &mut RelayLoop,
        w: f64,
        phi: f64,
        k0: usize,
        n: usize,
        enabled: bool,
    ) -> DriveCommand {
        let h = 1e-3;
        let mut cmd = None;
        for k in k0..k0 + n {
            let fe = steady_drive(w, phi, k as f64 * h, h);
            cmd = Some(l.step(&fe, w, enabled, h));
        }
        cmd.expect("n > 0")
    }

    #[test]
    fn relay_integrates_plus_or_minus_f_whatever_the_error_size() {
        // Below resonance by 5° or by 60°: the flip-flop holds +F between
        // samples, so the integrator ramps at K1·F either way (mode 1's
        // pulses would give K1·E·e/π, 12× apart). Over 1 s the lead's
        // output is the ramp's, A1·K1·F·(1 + 1.889)/550 at t = 1 s.
        let w = 2.0 * PI * 10.55;
        let mut rises = Vec::new();
        for phi in [85f64.to_radians(), 30f64.to_radians()] {
            let mut l = relay_loop();
            let start = l.initialize(w).current;
            let cmd = run(&mut l, w, phi, 0, 1000, true);
            rises.push(cmd.current - start);
        }
        let expected = 3e-3 * 80.0 * 9.0 * (1.0 + 2.0 - 1.0 / 11.0 - 1.0 / 50.0) / 550.0;
        println!(
            "relay: rise over 1 s {:.3} / {:.3} mA (ramp from rest {:.3} mA)",
            1e3 * rises[0],
            1e3 * rises[1],
            1e3 * expected
        );
        // 2 %: the flip-flop is set only at the first sample, up to half a
        // cycle (47 ms) of zero input, which delays the ramp: at most
        // 0.047/2.889 = 1.6 % of the rise.
        for r in &rises {
            assert!((r / expected - 1.0).abs() < 0.02, "{r} vs {expected}");
        }
        assert!((rises[0] / rises[1] - 1.0).abs() < 0.02);
    }

    #[test]
    fn open_loop_resets_the_flip_flop() {
        let w = 2.0 * PI * 10.55;
        let mut l = relay_loop();
        l.initialize(w);
        run(&mut l, w, 0.5, 0, 500, true);
        assert_ne!(l.drive().flip_flop.state, 0);
        let cmd = run(&mut l, w, 0.5, 500, 10, false);
        // K4 = 0: no tachometer current; the forward path at rest.
        assert_eq!(cmd.current, l.bias());
        assert_eq!(l.drive().flip_flop.state, 0);
    }
}
