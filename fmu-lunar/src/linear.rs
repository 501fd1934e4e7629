//! The LunarSimulator's small-signal linear model, for eigenvalue and
//! loop-gain analysis: x' = A x + B u, y = C x about rest (θ = 0, jets
//! off, relief valve closed), from central differences of
//! [`Plant::rhs`](crate::simulator::Plant::rhs) and
//! [`Plant::outputs`](crate::simulator::Plant::outputs). The model is
//! linear there but for eq (11)'s sin θ (cos θ0 = 1 at rest), so the
//! matrices are those of eqs (1)-(8), (B4)-(B6) and eq (7) / Appendix A
//! as the simulator integrates them. Only the states the configuration
//! uses are kept ([`active_states`]).
//!
//! [`close_loop`] closes the loop with a pilot given as a linear system
//! with inputs [x, x', θ] and output δ; [`transfer`] evaluates C (sI −
//! A)⁻¹ B.

use nalgebra::{Complex, DMatrix, DVector};

use crate::params::{Servo, Simulator, Vehicle};
use crate::simulator::{self as sim, Inputs, Plant};

/// Input columns of [`Linear::b`].
pub const IN_DELTA: usize = 0;
pub const IN_DISTURBANCE: usize = 1;
pub const IN_BRIDGE_ACCELERATION: usize = 2;
/// Output rows of [`Linear::c`].
pub const OUT_X: usize = 0;
pub const OUT_VELOCITY: usize = 1;
pub const OUT_THETA: usize = 2;
pub const OUT_CABLE_ANGLE: usize = 3;
pub const OUT_CABLE_MODE_1: usize = 4;
pub const OUT_STROKER: usize = 5;
pub const OUT_X_BRIDGE: usize = 6;
const OUTPUTS: usize = 7;

/// The linear model on the active states, each in [`state_unit`].
#[derive(Clone, Debug, PartialEq)]
pub struct Linear {
    /// Indices of the simulator states kept (`simulator::N` numbering).
    pub states: Vec<usize>,
    pub a: DMatrix<f64>,
    /// Columns: δ, disturbance force, bridge acceleration command.
    pub b: DMatrix<f64>,
    /// Rows: x, velocity, θ, cable angle, cable mode 1, stroker, x_bridge.
    pub c: DMatrix<f64>,
}

/// The states the configuration of `plant` integrates.
pub fn active_states(plant: &Plant) -> Vec<usize> {
    let p = &plant.params;
    let mut s = vec![sim::THETA, sim::THETA_RATE];
    if p.vehicle == Vehicle::SingleAxis {
        match p.servo {
            Servo::None => {}
            Servo::FirstOrder => s.push(sim::SERVO),
            Servo::SecondOrder => s.extend([sim::SERVO, sim::SERVO_RATE]),
        }
    }
    match p.simulator {
        Simulator::FreeFlight => s.extend([sim::X_FREE, sim::V_FREE]),
        simulator => {
            let n = 2 + p.cable_modes.min(2);
            s.extend((0..n).map(|i| sim::Q + i));
            s.extend((0..n).map(|i| sim::Q_RATE + i));
            s.extend([sim::STROKER_INTEGRAL, sim::PRESSURE]);
            if simulator == Simulator::NonlinearDrive {
                s.extend([sim::MOTOR_POSITION, sim::MOTOR_VELOCITY, sim::STROKER]);
            }
        }
    }
    s
}

fn outputs_vector(plant: &Plant, x: &[f64; sim::N], u: &Inputs) -> [f64; OUTPUTS] {
    let o = plant.outputs(0.0, x, u);
    [
        o.x,
        o.velocity,
        o.theta,
        o.cable_angle,
        o.cable_mode_1,
        o.stroker,
        o.x_bridge,
    ]
}

/// The unit of state `j` in the linear model: the motor pressure in MPa
/// (its rows and columns in Pa would differ from the others by 1e10 and
/// cost the eigenvalues' accuracy), every other state in SI.
pub fn state_unit(j: usize) -> f64 {
    if j == sim::PRESSURE {
        1e6
    } else {
        1.0
    }
}

/// Linearizes `plant` at rest.
pub fn linearize(plant: &Plant) -> Linear {
    let states = active_states(plant);
    let n = states.len();
    let zero = Inputs::default();
    let mut a = DMatrix::zeros(n, n);
    let mut c = DMatrix::zeros(OUTPUTS, n);
    for (col, &j) in states.iter().enumerate() {
        // A perturbation of 1e-6 unit: sin θ is linear to 1e-13 there.
        let e = 1e-6 * state_unit(j);
        let (mut xp, mut xm) = ([0.0; sim::N], [0.0; sim::N]);
        xp[j] = e;
        xm[j] = -e;
        let (fp, _) = plant.rhs(0.0, &xp, &zero);
        let (fm, _) = plant.rhs(0.0, &xm, &zero);
        for (row, &i) in states.iter().enumerate() {
            a[(row, col)] = (fp[i] - fm[i]) / (2.0 * e) * state_unit(j) / state_unit(i);
        }
        let (yp, ym) = (
            outputs_vector(plant, &xp, &zero),
            outputs_vector(plant, &xm, &zero),
        );
        for r in 0..OUTPUTS {
            c[(r, col)] = (yp[r] - ym[r]) / (2.0 * e) * state_unit(j);
        }
    }
    let mut b = DMatrix::zeros(n, 3);
    let x0 = [0.0; sim::N];
    for k in 0..3 {
        let e = if k == IN_DISTURBANCE { 1.0 } else { 1e-6 };
        let input = |v: f64| match k {
            IN_DELTA => Inputs { delta: v, ..zero },
            IN_DISTURBANCE => Inputs {
                disturbance_force: v,
                ..zero
            },
            _ => Inputs {
                bridge_acceleration_command: v,
                ..zero
            },
        };
        let (fp, _) = plant.rhs(0.0, &x0, &input(e));
        let (fm, _) = plant.rhs(0.0, &x0, &input(-e));
        for (row, &i) in states.iter().enumerate() {
            b[(row, k)] = (fp[i] - fm[i]) / (2.0 * e) / state_unit(i);
        }
    }
    Linear { states, a, b, c }
}

/// The closed loop of the plant `l` with a pilot (ap, bp, cp, dp) whose
/// inputs are [x, x', θ] and output δ: states the plant's, then the
/// pilot's. The plant's x, x', θ do not depend on δ directly, so there
/// is no algebraic loop.
pub fn close_loop(
    l: &Linear,
    ap: &DMatrix<f64>,
    bp: &DMatrix<f64>,
    cp: &DMatrix<f64>,
    dp: &DMatrix<f64>,
) -> DMatrix<f64> {
    let (n, m) = (l.a.nrows(), ap.nrows());
    let mut sensed = DMatrix::zeros(3, n);
    for (r, out) in [OUT_X, OUT_VELOCITY, OUT_THETA].into_iter().enumerate() {
        sensed.set_row(r, &l.c.row(out));
    }
    let b_delta = l.b.column(IN_DELTA).into_owned();
    let mut a = DMatrix::zeros(n + m, n + m);
    a.view_mut((0, 0), (n, n))
        .copy_from(&(&l.a + &b_delta * (dp * &sensed)));
    a.view_mut((0, n), (n, m)).copy_from(&(&b_delta * cp));
    a.view_mut((n, 0), (m, n)).copy_from(&(bp * &sensed));
    a.view_mut((n, n), (m, m)).copy_from(ap);
    a
}

/// C_out (sI − A)⁻¹ B_in of `l` at the complex frequency `s`: the
/// transfer function from input column `input` to output row `out`
/// (`None` at an eigenvalue).
pub fn transfer(l: &Linear, input: usize, out: usize, s: Complex<f64>) -> Option<Complex<f64>> {
    let n = l.a.nrows();
    let m = DMatrix::from_fn(n, n, |i, j| {
        let d = if i == j { s } else { Complex::new(0.0, 0.0) };
        d - Complex::new(l.a[(i, j)], 0.0)
    });
    let rhs = DVector::from_fn(n, |i, _| Complex::new(l.b[(i, input)], 0.0));
    let x = m.lu().solve(&rhs)?;
    Some(
        (0..n)
            .map(|j| Complex::new(l.c[(out, j)], 0.0) * x[j])
            .sum(),
    )
}

/// [`transfer`] at s = jω.
pub fn frequency_response(
    l: &Linear,
    input: usize,
    out: usize,
    omega: f64,
) -> Option<Complex<f64>> {
    transfer(l, input, out, Complex::new(0.0, omega))
}

/// The eigenvalues of a square matrix.
pub fn eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    a.complex_eigenvalues().iter().copied().collect()
}

/// The facility's own unstable modes, without a pilot (δ held at zero):
/// the eigenvalues of [`linearize`] with Re λ > 1e-3 1/s (growth faster
/// than e-fold in 1000 s; the defective zeros of xB and of a steady bridge
/// speed are spread only by ~1e-6), Im λ ≥ 0. Empty in free flight.
pub fn unstable_modes(plant: &Plant) -> Vec<Complex<f64>> {
    if plant.facility.is_none() {
        return Vec::new();
    }
    let mut modes: Vec<Complex<f64>> = eigenvalues(&linearize(plant).a)
        .into_iter()
        .filter(|l| l.re > 1e-3 && l.im >= 0.0)
        .collect();
    modes.sort_by(|a, b| b.re.total_cmp(&a.re));
    modes
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::LunarParams;

    #[test]
    fn unstable_modes_are_the_facilitys_growing_ones() {
        let plant = |cable_modes, simulator| {
            Plant::new(LunarParams {
                cable_modes,
                simulator,
                ..LunarParams::DEFAULT
            })
        };
        // The default facility (massless cable) is stable, free flight has
        // no facility; with the two cable modes the first one grows at the
        // default drive gains (tests/cable_loop.rs computes why).
        assert!(unstable_modes(&plant(0, LunarParams::DEFAULT.simulator)).is_empty());
        assert!(unstable_modes(&plant(2, Simulator::FreeFlight)).is_empty());
        let modes = unstable_modes(&plant(2, LunarParams::DEFAULT.simulator));
        println!("cable modes on: {modes:?}");
        assert_eq!(modes.len(), 1, "{modes:?}");
        // The first cable mode: 8.72 rad/s on its own, moved up ~7 % by
        // the drive loop; nearer to it than to the second mode (14.6) or
        // the drive's resonance (6.5).
        assert!((modes[0].im - 8.72).abs() < 1.0, "{modes:?}");
    }

    #[test]
    fn linear_model_has_the_plants_eigenvalues() {
        // The reduced A keeps every mode of the full Jacobian except the
        // zero eigenvalues (unused states; xB and the equilibria of a
        // steady bridge speed, a defective zero the eigen-solvers spread by
        // ~1e-6).
        for modes in [0, 2] {
            let plant = Plant::new(LunarParams {
                cable_modes: modes,
                ..LunarParams::DEFAULT
            });
            let l = linearize(&plant);
            let reduced: Vec<_> = eigenvalues(&l.a)
                .into_iter()
                .filter(|v| v.norm() > 1e-4)
                .collect();
            let full: Vec<_> = plant
                .eigenvalues()
                .into_iter()
                .filter(|v| v.norm() > 1e-4)
                .collect();
            println!("modes {modes}: reduced {reduced:?}\n full {full:?}");
            assert_eq!(reduced.len(), full.len(), "modes {modes}");
            for r in &reduced {
                let nearest = full.iter().map(|f| (r - f).norm()).fold(f64::MAX, f64::min);
                // Same matrix entries, one eigen-solver on two sizes.
                assert!(nearest < 1e-5 * (1.0 + r.norm()), "{r}: {nearest}");
            }
        }
    }
}
