//! Shared helpers: drive ThrustStand through the fmi2::Model trait.
#![allow(dead_code)]

use fmi2::{Model, Values};
use fmu_stand::{ThrustStand, Var};

#[allow(unused_imports)]
pub use fmi2::units::{FT, LBF, SLUG};
pub const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// A model instance and its variable store.
pub struct Sim {
    pub model: ThrustStand,
    pub values: Values,
    pub time: f64,
}

impl Sim {
    /// Instantiates with the start values, applies `setup`, initializes at t = 0.
    pub fn new(setup: impl FnOnce(&mut Values)) -> Self {
        Self::try_new(setup).expect("initialize")
    }

    pub fn try_new(setup: impl FnOnce(&mut Values)) -> Result<Self, fmi2::ModelError> {
        let mut values = Values::from_table(Var::VARIABLES);
        setup(&mut values);
        let mut model = ThrustStand::new(&values);
        model.initialize(&mut values, 0.0)?;
        Ok(Sim {
            model,
            values,
            time: 0.0,
        })
    }

    pub fn real(&self, v: Var) -> f64 {
        self.values.real(v)
    }

    /// `n` communication steps of `h`; time counted as n·h from the start.
    pub fn run(&mut self, h: f64, n: usize, mut each: impl FnMut(&Sim)) {
        let t0 = self.time;
        for i in 0..n {
            let t = t0 + i as f64 * h;
            self.model.do_step(&mut self.values, t, h).expect("do_step");
            self.time = t0 + (i + 1) as f64 * h;
            each(self);
        }
    }

    /// Runs for `duration` at step `h` without recording.
    pub fn settle(&mut self, h: f64, duration: f64) {
        let n = (duration / h).round() as usize;
        self.run(h, n, |_| {});
    }

    /// Least-squares fit y ≈ a sinθ + b cosθ + c of `var` against the force
    /// phase over `n` steps of `h`; returns (amplitude, lag behind the force
    /// in rad). y = A sin(θ − φ) = A cosφ sinθ − A sinφ cosθ.
    pub fn demodulate(&mut self, vars: &[Var], h: f64, n: usize) -> Vec<(f64, f64)> {
        let mut fits: Vec<Fit> = vars.iter().map(|_| Fit::default()).collect();
        self.run(h, n, |s| {
            let (si, co) = (s.real(Var::ForceSin), s.real(Var::ForceCos));
            for (f, v) in fits.iter_mut().zip(vars) {
                f.add(si, co, s.real(*v));
            }
        });
        fits.iter().map(Fit::solve).collect()
    }
}

/// Normal equations of the 3-parameter sinusoid fit.
#[derive(Default)]
pub struct Fit {
    m: [[f64; 3]; 3],
    r: [f64; 3],
}

impl Fit {
    pub fn add(&mut self, s: f64, c: f64, y: f64) {
        let b = [s, c, 1.0];
        for i in 0..3 {
            for j in 0..3 {
                self.m[i][j] += b[i] * b[j];
            }
            self.r[i] += b[i] * y;
        }
    }

    /// (amplitude, lag) from the fit.
    pub fn solve(&self) -> (f64, f64) {
        let x = solve3(self.m, self.r);
        let (a, b) = (x[0], x[1]);
        ((a * a + b * b).sqrt(), (-b).atan2(a))
    }
}

/// Gaussian elimination with partial pivoting for a 3×3 system.
pub fn solve3(mut m: [[f64; 3]; 3], mut r: [f64; 3]) -> [f64; 3] {
    for col in 0..3 {
        let piv = (col..3)
            .max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))
            .unwrap_or(col);
        m.swap(col, piv);
        r.swap(col, piv);
        for row in col + 1..3 {
            let f = m[row][col] / m[col][col];
            let pivot = m[col];
            for (x, p) in m[row][col..].iter_mut().zip(&pivot[col..]) {
                *x -= f * p;
            }
            r[row] -= f * r[col];
        }
    }
    let mut x = [0.0; 3];
    for i in (0..3).rev() {
        let s: f64 = (i + 1..3).map(|k| m[i][k] * x[k]).sum();
        x[i] = (r[i] - s) / m[i][i];
    }
    x
}

/// Sets a shaker at a fixed frequency (command and start speed equal, so
/// the frequency is constant from t = 0).
pub fn fixed_shaker(v: &mut Values, omega: f64) {
    v.set_integer(Var::Actuator_, 2);
    v.set_real(Var::DriveFrequency, omega);
    v.set_real(Var::DriveSpeedStart, omega);
}

/// Freezes the coefficients at their ignition values (burn never starts).
pub fn frozen_live(v: &mut Values) {
    v.set_real(Var::TIgnition, 1.0e6);
}

/// Freezes the coefficients at their burnout values (burn long over).
pub fn frozen_burnout(v: &mut Values) {
    v.set_real(Var::TIgnition, -1.0e5);
}

/// Angle difference wrapped to (−π, π].
pub fn wrap(a: f64) -> f64 {
    let mut x = a % TWO_PI;
    if x > std::f64::consts::PI {
        x -= TWO_PI;
    } else if x <= -std::f64::consts::PI {
        x += TWO_PI;
    }
    x
}

/// A complex number, enough for the closed-form frequency responses.
#[derive(Clone, Copy, Debug)]
pub struct Cx(pub f64, pub f64);
impl Cx {
    pub fn add(self, o: Cx) -> Cx {
        Cx(self.0 + o.0, self.1 + o.1)
    }
    pub fn sub(self, o: Cx) -> Cx {
        Cx(self.0 - o.0, self.1 - o.1)
    }
    pub fn mul(self, o: Cx) -> Cx {
        Cx(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    pub fn div(self, o: Cx) -> Cx {
        let d = o.0 * o.0 + o.1 * o.1;
        Cx(
            (self.0 * o.0 + self.1 * o.1) / d,
            (self.1 * o.0 - self.0 * o.1) / d,
        )
    }
    pub fn abs(self) -> f64 {
        self.0.hypot(self.1)
    }
    pub fn scale(self, k: f64) -> Cx {
        Cx(self.0 * k, self.1 * k)
    }
}
