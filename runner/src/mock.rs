//! Pure-Rust slaves for testing the master without any FMU.
//!
//! [`Oscillator`]: a free damped oscillator, evaluated analytically,
//! z(t) = A·e^(−σt)·cos(ωd·t + φ), whose zero crossings are known exactly:
//! ωd·t + φ = π/2 + kπ. Input `u` (Real) is stored and echoed on `u_out`.
//! [`Sampler`]: copies its input `x` to its output `y` at every step and
//! keeps the (end time, x) of each step, like the comparator sampling z.

use std::f64::consts::PI;

use anyhow::{anyhow, bail, Result};

use crate::fmu::{StepOutcome, VarType};
use crate::master::{Capabilities, SavedState, Slave, Value, VarRef};

const Z: u32 = 0;
const V: u32 = 1;
const U: u32 = 2;
const U_OUT: u32 = 3;
const ENABLE: u32 = 4;

/// The DoStep checks an FMU makes: the communication point must match the
/// instance time and the step must be positive. Returns the new time.
fn advance(name: &str, now: f64, t: f64, h: f64) -> Result<f64> {
    if (t - now).abs() > 1e-12 * t.abs().max(1.0) {
        bail!("instance '{name}': communication point {t} ≠ instance time {now}");
    }
    if h <= 0.0 {
        bail!("instance '{name}': step size {h} ≤ 0");
    }
    Ok(t + h)
}

/// A damped oscillator, evaluated in closed form.
#[derive(Debug, Clone)]
pub struct Oscillator {
    pub name: String,
    pub amplitude: f64,
    /// σ = ζ·ωn [1/s].
    pub sigma: f64,
    /// ωd [rad/s].
    pub omega_d: f64,
    pub phase: f64,
    pub caps: Capabilities,
    t: f64,
    u: f64,
    enable: bool,
    /// Every do_step call (accepted or rolled back).
    pub do_step_calls: u64,
    pub restores: u64,
}

impl Oscillator {
    pub fn new(name: &str, frequency_hz: f64, zeta: f64, phase: f64) -> Self {
        let omega_n = 2.0 * PI * frequency_hz;
        Oscillator {
            name: name.to_owned(),
            amplitude: 1e-3,
            sigma: zeta * omega_n,
            omega_d: omega_n * (1.0 - zeta * zeta).sqrt(),
            phase,
            caps: Capabilities {
                can_get_set_state: true,
                can_handle_variable_step: true,
            },
            t: 0.0,
            u: 0.0,
            enable: false,
            do_step_calls: 0,
            restores: 0,
        }
    }

    /// Without Get/SetFMUstate (forces the fixed-step fallback).
    pub fn without_state(mut self) -> Self {
        self.caps.can_get_set_state = false;
        self
    }

    pub fn z_at(&self, t: f64) -> f64 {
        self.amplitude * (-self.sigma * t).exp() * (self.omega_d * t + self.phase).cos()
    }

    /// The analytic zero crossings in (t0, t1].
    pub fn crossings(&self, t0: f64, t1: f64) -> Vec<f64> {
        let k0 = ((self.omega_d * t0 + self.phase - PI / 2.0) / PI).floor() as i64;
        let mut out = Vec::new();
        let mut k = k0;
        loop {
            let t = (PI / 2.0 + k as f64 * PI - self.phase) / self.omega_d;
            if t > t1 {
                break;
            }
            if t > t0 {
                out.push(t);
            }
            k += 1;
        }
        out
    }
}

impl Slave for Oscillator {
    fn name(&self) -> &str {
        &self.name
    }
    fn capabilities(&self) -> Capabilities {
        self.caps
    }
    fn lookup(&self, name: &str) -> Result<VarRef> {
        let (vr, ty) = match name {
            "z" | "z_sensor" => (Z, VarType::Real),
            "v" => (V, VarType::Real),
            "u" => (U, VarType::Real),
            "u_out" => (U_OUT, VarType::Real),
            "enable" => (ENABLE, VarType::Boolean),
            _ => bail!("instance '{}': unknown variable '{name}'", self.name),
        };
        Ok(VarRef { vr, ty })
    }
    fn setup_experiment(&mut self, start: f64, _stop: Option<f64>) -> Result<()> {
        self.t = start;
        Ok(())
    }
    fn enter_initialization_mode(&mut self) -> Result<()> {
        Ok(())
    }
    fn exit_initialization_mode(&mut self) -> Result<()> {
        Ok(())
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome> {
        self.t = advance(&self.name, self.t, t, h)?;
        self.do_step_calls += 1;
        Ok(StepOutcome::Ok)
    }
    fn get(&mut self, var: VarRef) -> Result<Value> {
        Ok(match var.vr {
            Z => Value::Real(self.z_at(self.t)),
            V => {
                let e = self.amplitude * (-self.sigma * self.t).exp();
                let arg = self.omega_d * self.t + self.phase;
                Value::Real(-self.sigma * e * arg.cos() - self.omega_d * e * arg.sin())
            }
            U => Value::Real(self.u),
            U_OUT => Value::Real(self.u),
            ENABLE => Value::Boolean(self.enable),
            _ => bail!("instance '{}': no value reference {}", self.name, var.vr),
        })
    }
    fn set(&mut self, var: VarRef, value: Value) -> Result<()> {
        match var.vr {
            U => self.u = value.as_f64(),
            ENABLE => self.enable = value.as_f64() != 0.0,
            _ => bail!(
                "instance '{}': value reference {} is not settable",
                self.name,
                var.vr
            ),
        }
        Ok(())
    }
    fn save_state(&mut self) -> Result<SavedState> {
        if !self.caps.can_get_set_state {
            bail!("instance '{}': no state support", self.name);
        }
        Ok(SavedState(Box::new((self.t, self.u, self.enable))))
    }
    fn restore_state(&mut self, state: &SavedState) -> Result<()> {
        let &(t, u, enable) = state
            .0
            .downcast_ref::<(f64, f64, bool)>()
            .ok_or_else(|| anyhow!("instance '{}': foreign state", self.name))?;
        self.t = t;
        self.u = u;
        self.enable = enable;
        self.restores += 1;
        Ok(())
    }
    fn terminate(&mut self) -> Result<()> {
        Ok(())
    }
}

const X: u32 = 0;
const Y: u32 = 1;

/// Samples its input at every step.
#[derive(Debug, Clone)]
pub struct Sampler {
    pub name: String,
    t: f64,
    x: f64,
    y: f64,
    /// (end time of the step, input value) for every step.
    pub samples: Vec<(f64, f64)>,
}

impl Sampler {
    pub fn new(name: &str) -> Self {
        Sampler {
            name: name.to_owned(),
            t: 0.0,
            x: 0.0,
            y: 0.0,
            samples: Vec::new(),
        }
    }
}

impl Slave for Sampler {
    fn name(&self) -> &str {
        &self.name
    }
    fn capabilities(&self) -> Capabilities {
        Capabilities {
            can_get_set_state: false,
            can_handle_variable_step: true,
        }
    }
    fn lookup(&self, name: &str) -> Result<VarRef> {
        match name {
            "x" | "z_sensor" => Ok(VarRef {
                vr: X,
                ty: VarType::Real,
            }),
            "y" => Ok(VarRef {
                vr: Y,
                ty: VarType::Real,
            }),
            _ => bail!("instance '{}': unknown variable '{name}'", self.name),
        }
    }
    fn setup_experiment(&mut self, start: f64, _stop: Option<f64>) -> Result<()> {
        self.t = start;
        Ok(())
    }
    fn enter_initialization_mode(&mut self) -> Result<()> {
        Ok(())
    }
    fn exit_initialization_mode(&mut self) -> Result<()> {
        Ok(())
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome> {
        self.t = advance(&self.name, self.t, t, h)?;
        self.y = self.x;
        self.samples.push((self.t, self.x));
        Ok(StepOutcome::Ok)
    }
    fn get(&mut self, var: VarRef) -> Result<Value> {
        match var.vr {
            X => Ok(Value::Real(self.x)),
            Y => Ok(Value::Real(self.y)),
            _ => bail!("instance '{}': no value reference {}", self.name, var.vr),
        }
    }
    fn set(&mut self, var: VarRef, value: Value) -> Result<()> {
        match var.vr {
            X => {
                self.x = value.as_f64();
                Ok(())
            }
            _ => bail!(
                "instance '{}': value reference {} is not settable",
                self.name,
                var.vr
            ),
        }
    }
    fn save_state(&mut self) -> Result<SavedState> {
        bail!("instance '{}': no state support", self.name)
    }
    fn restore_state(&mut self, _state: &SavedState) -> Result<()> {
        bail!("instance '{}': no state support", self.name)
    }
    fn terminate(&mut self) -> Result<()> {
        Ok(())
    }
}
