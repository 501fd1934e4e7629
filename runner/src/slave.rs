//! [`Slave`] for an FMU [`Instance`].

use anyhow::{anyhow, bail, Result};

use crate::fmu::{FmuError, FmuState, Instance, StepOutcome, VarType};
use crate::master::{Capabilities, SavedState, Slave, Value, VarRef};

impl Slave for Instance {
    fn name(&self) -> &str {
        Instance::name(self)
    }

    fn capabilities(&self) -> Capabilities {
        let cs = &self.model_description().co_simulation;
        Capabilities {
            can_get_set_state: cs.can_get_and_set_fmu_state,
            can_handle_variable_step: cs.can_handle_variable_communication_step_size,
        }
    }

    fn lookup(&self, name: &str) -> Result<VarRef> {
        let v = self.variable(name)?;
        Ok(VarRef {
            vr: v.value_reference,
            ty: v.var_type,
        })
    }

    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        Ok(Instance::setup_experiment(self, None, start, stop)?)
    }

    fn enter_initialization_mode(&mut self) -> Result<()> {
        Ok(Instance::enter_initialization_mode(self)?)
    }

    fn exit_initialization_mode(&mut self) -> Result<()> {
        Ok(Instance::exit_initialization_mode(self)?)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<StepOutcome> {
        Instance::do_step(self, t, h).map_err(failed)
    }

    fn get(&mut self, var: VarRef) -> Result<Value> {
        Ok(match var.ty {
            VarType::Real => Value::Real(self.get_real(var.vr)?),
            VarType::Integer => Value::Integer(self.get_integer(var.vr)?),
            VarType::Boolean => Value::Boolean(self.get_boolean(var.vr)?),
            VarType::String => bail!(
                "instance '{}': String variables are not exchanged",
                self.name()
            ),
        })
    }

    fn set(&mut self, var: VarRef, value: Value) -> Result<()> {
        let value = value.convert(var.ty).ok_or_else(|| {
            anyhow!(
                "instance '{}': cannot set {value} as {}",
                self.name(),
                var.ty.as_str()
            )
        })?;
        match value {
            Value::Real(v) => self.set_real(var.vr, v)?,
            Value::Integer(v) => self.set_integer(var.vr, v)?,
            Value::Boolean(v) => self.set_boolean(var.vr, v)?,
        }
        Ok(())
    }

    fn get_f64s(&mut self, ty: VarType, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        match ty {
            VarType::Real => self.get_reals(vrs, out).map_err(failed),
            _ => get_others(self, ty, vrs, out),
        }
    }

    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        Instance::set_reals(self, vrs, values).map_err(failed)
    }

    fn save_state(&mut self) -> Result<SavedState> {
        Ok(SavedState(Box::new(self.get_state()?)))
    }

    fn save_state_into(&mut self, state: &mut SavedState) -> Result<()> {
        match state.0.downcast_mut::<FmuState>() {
            Some(s) => Ok(self.update_state(s)?),
            None => bail!(
                "instance '{}': saved state is not an FMU state",
                self.name()
            ),
        }
    }

    fn restore_state(&mut self, state: &SavedState) -> Result<()> {
        let s = state.0.downcast_ref::<FmuState>().ok_or_else(|| {
            anyhow!(
                "instance '{}': saved state is not an FMU state",
                self.name()
            )
        })?;
        Ok(self.set_state(s)?)
    }

    fn terminate(&mut self) -> Result<()> {
        Ok(Instance::terminate(self)?)
    }
}

/// The error of a failed call, out of line: the calls that succeed (every
/// get, set and step of a run) keep their few registers.
#[cold]
#[inline(never)]
fn failed(e: FmuError) -> anyhow::Error {
    e.into()
}

/// [`Slave::get_f64s`] of other than Real variables (a function of its
/// own, so that the Real ones' call saves no registers): Boolean in one
/// call, Integer (or String) one get each.
#[inline(never)]
fn get_others(inst: &mut Instance, ty: VarType, vrs: &[u32], out: &mut [f64]) -> Result<()> {
    if ty == VarType::Boolean {
        return inst.get_booleans(vrs, out).map_err(failed);
    }
    for (&vr, o) in vrs.iter().zip(out) {
        *o = Slave::get(inst, VarRef { vr, ty })?.as_f64();
    }
    Ok(())
}
