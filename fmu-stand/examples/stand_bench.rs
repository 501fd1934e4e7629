//! The stand alone through `fmi2::Model`, as the live-firing scenario runs
//! it (2-DOF, power train, ignition at 5 s, 60 s burn), at 1 ms
//! communication steps with the default 1 ms internal step:
//!
//! `cargo run --release -p fmu-stand --example stand_bench [SECONDS]`
//!
//! Prints the wall time per communication step and per internal step (the
//! profile target for the stand's own cost).

use std::time::Instant;

use fmi2::{Model, Values};
use fmu_stand::params::DRIVE_CURRENT_LIVE;
use fmu_stand::{ThrustStand, Var};

fn main() {
    let seconds: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10.0);
    let h = 1e-3;
    let n = (seconds / h).round() as usize;
    let mut values = Values::from_table(Var::VARIABLES);
    values.set_integer(Var::Dof_, 2);
    values.set_integer(Var::Actuator_, 1);
    values.set_real(Var::TIgnition, 5.0);
    values.set_real(Var::TBurn, 60.0);
    let mut model = ThrustStand::new(&values);
    model.initialize(&mut values, 0.0).expect("initialize");
    let start = Instant::now();
    let mut check = 0.0;
    for i in 0..n {
        // A slowly varying control current, so the inputs change every step.
        values.set_real(
            Var::DriveCurrent,
            DRIVE_CURRENT_LIVE * (1.0 + 1e-3 * (i as f64 * h).sin()),
        );
        model
            .do_step(&mut values, i as f64 * h, h)
            .expect("do_step");
        check += values.real(Var::ZSensor).abs();
    }
    let wall = start.elapsed().as_secs_f64();
    let steps = model.stand().steps();
    println!(
        "{seconds} s simulated in {n} steps of {h} s: {wall:.4} s wall, {:.3} us per step, {:.1} ns per internal step ({steps} steps); checksum {check:.17e}",
        wall / n as f64 * 1e6,
        wall / steps as f64 * 1e9
    );
}
