//! `rust-fmi-cosim SPEC.json OUT.csv`: a fixed-step co-simulation master
//! written on the `fmi` crate (rust-fmi), an FMI importer independent of
//! skytop's. It imports the FMU files the spec names, connects them, runs
//! at a fixed step and writes the recorded variables at every
//! communication point (t = 0 … stop) to OUT.csv.
//!
//! The spec (JSON, written by `tests/rust_fmi.rs` from a skytop scenario):
//! `instances` [{name, fmu, parameters {var: value}}], `connections`
//! [[from instance, from variable, to instance, to variable]], `actions`
//! [{at, instance, variable, value}], `step`, `stop`, `record` [[instance,
//! variable]] and `coupling` ("gauss-seidel" or "jacobi").
//!
//! The master, as the FMI 2.0 standard describes a co-simulation master:
//! * parameters are set in the instantiated state, then
//!   fmi2SetupExperiment and fmi2EnterInitializationMode; in
//!   initialization mode every instance's connected inputs are set from
//!   the others' outputs (in instance order); each instance leaves
//!   initialization mode in instance order, after its inputs are set
//!   again from the instances already initialized.
//! * a communication step from t_k to t_(k+1) = t_0 + (k+1)·step, with
//!   time counted in integer nanoseconds and converted once per point
//!   (t = ns / 10⁹), h = t_(k+1) − t_k.
//! * Gauss–Seidel: each instance's inputs are set just before it steps,
//!   from the latest outputs (the first instance sees the others at t_k,
//!   the later ones see the first at t_(k+1)). Jacobi: every input is set
//!   from the outputs at t_k, then every instance steps.
//! * an action sets its variable, after the connections, at the first
//!   communication point t_k ≥ at (the step starting there uses it); one
//!   at the start time is set with the connections in initialization
//!   mode, so the outputs at t_0 already respond to it.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::schema::ScalarVariableElement;
use fmi::traits::FmiImport;
use serde_json::Value as Json;

type Error = Box<dyn std::error::Error>;

/// Nanoseconds per second.
const NS: i64 = 1_000_000_000;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Type {
    Real,
    Integer,
    Boolean,
}

/// A variable of one instance: (instance index, value reference, type).
#[derive(Debug, Clone, Copy)]
struct Var {
    inst: usize,
    vr: u32,
    ty: Type,
}

#[derive(Debug, Clone, Copy)]
enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl Value {
    fn as_f64(self) -> f64 {
        match self {
            Value::Real(x) => x,
            Value::Integer(i) => i.into(),
            Value::Boolean(b) => u8::from(b).into(),
        }
    }

    /// `self` as a value of type `ty` (a connection or a parameter of
    /// another type: the conversions skytop's master makes).
    fn to(self, ty: Type) -> Result<Value, Error> {
        Ok(match (self, ty) {
            (Value::Real(x), Type::Real) => Value::Real(x),
            (Value::Integer(i), Type::Real) => Value::Real(i.into()),
            (Value::Boolean(b), Type::Real) => Value::Real(u8::from(b).into()),
            (Value::Integer(i), Type::Integer) => Value::Integer(i),
            (Value::Boolean(b), Type::Integer) => Value::Integer(b.into()),
            (Value::Real(x), Type::Integer) if x.fract() == 0.0 && x.abs() < 2e9 => {
                Value::Integer(x as i32)
            }
            (Value::Boolean(b), Type::Boolean) => Value::Boolean(b),
            (Value::Integer(i), Type::Boolean) => Value::Boolean(i != 0),
            (v, ty) => return Err(format!("{v:?} does not fit type {ty:?}").into()),
        })
    }

    fn from_json(v: &Json) -> Result<Value, Error> {
        match v {
            Json::Bool(b) => Ok(Value::Boolean(*b)),
            Json::Number(n) => match n.as_i64() {
                Some(i) => Ok(Value::Integer(i32::try_from(i)?)),
                None => Ok(Value::Real(n.as_f64().ok_or("not a number")?)),
            },
            other => Err(format!("unsupported value {other}").into()),
        }
    }
}

/// The instances, each with its import (the unpacked FMU) kept alive.
struct Master {
    imports: Vec<Fmi2Import>,
    instances: Vec<InstanceCS>,
    names: Vec<String>,
}

impl Master {
    fn lookup(&self, instance: &str, variable: &str) -> Result<Var, Error> {
        let inst = self
            .names
            .iter()
            .position(|n| n == instance)
            .ok_or_else(|| format!("no instance '{instance}'"))?;
        let md = self.imports[inst].model_description();
        let v = md
            .model_variables
            .variables
            .iter()
            .find(|v| v.name == variable)
            .ok_or_else(|| format!("{instance}: no variable '{variable}'"))?;
        let ty = match v.elem {
            ScalarVariableElement::Real(_) => Type::Real,
            ScalarVariableElement::Integer(_) | ScalarVariableElement::Enumeration => Type::Integer,
            ScalarVariableElement::Boolean(_) => Type::Boolean,
            ScalarVariableElement::String => {
                return Err(format!("{instance}.{variable}: String is not supported").into())
            }
        };
        Ok(Var {
            inst,
            vr: v.value_reference,
            ty,
        })
    }

    fn get(&mut self, v: Var) -> Result<Value, Error> {
        let inst = &mut self.instances[v.inst];
        Ok(match v.ty {
            Type::Real => {
                let mut x = [0.0];
                inst.get_real(&[v.vr], &mut x)?;
                Value::Real(x[0])
            }
            Type::Integer => {
                let mut x = [0];
                inst.get_integer(&[v.vr], &mut x)?;
                Value::Integer(x[0])
            }
            Type::Boolean => {
                let mut x = [0];
                inst.get_boolean(&[v.vr], &mut x)?;
                Value::Boolean(x[0] != 0)
            }
        })
    }

    fn set(&mut self, v: Var, value: Value) -> Result<(), Error> {
        let inst = &mut self.instances[v.inst];
        match value.to(v.ty)? {
            Value::Real(x) => inst.set_real(&[v.vr], &[x])?,
            Value::Integer(i) => inst.set_integer(&[v.vr], &[i])?,
            Value::Boolean(b) => inst.set_boolean(&[v.vr], &[b.into()])?,
        };
        Ok(())
    }
}

struct Action {
    at: i64,
    var: Var,
    value: Value,
    fired: bool,
}

/// Sets the connected inputs of instance `i` from the current outputs,
/// then the actions on it due at `t` (ns).
fn update_inputs(
    m: &mut Master,
    connections: &[(Var, Var)],
    actions: &mut [Action],
    i: usize,
    t: i64,
) -> Result<(), Error> {
    for &(from, to) in connections.iter().filter(|(_, to)| to.inst == i) {
        let v = m.get(from)?;
        m.set(to, v)?;
    }
    for a in actions.iter_mut().filter(|a| a.var.inst == i) {
        if !a.fired && t >= a.at {
            m.set(a.var, a.value)?;
            a.fired = true;
        }
    }
    Ok(())
}

fn str_field<'a>(v: &'a Json, key: &str) -> Result<&'a str, Error> {
    v[key]
        .as_str()
        .ok_or_else(|| format!("spec: '{key}' is not a string").into())
}

fn f64_field(v: &Json, key: &str) -> Result<f64, Error> {
    v[key]
        .as_f64()
        .ok_or_else(|| format!("spec: '{key}' is not a number").into())
}

fn pair(v: &Json, a: usize, b: usize) -> Result<(&str, &str), Error> {
    match (v[a].as_str(), v[b].as_str()) {
        (Some(x), Some(y)) => Ok((x, y)),
        _ => Err(format!("spec: {v} is not a list of names").into()),
    }
}

fn run(spec: &Json, out: &Path) -> Result<usize, Error> {
    let mut master = Master {
        imports: Vec::new(),
        instances: Vec::new(),
        names: Vec::new(),
    };
    let specs = spec["instances"].as_array().ok_or("spec: no instances")?;
    for s in specs {
        let name = str_field(s, "name")?;
        let fmu = str_field(s, "fmu")?;
        let import: Fmi2Import =
            fmi::import::from_path(fmu).map_err(|e| format!("importing {fmu}: {e}"))?;
        let inst = import
            .instantiate_cs(name, false, false)
            .map_err(|e| format!("instantiating {name} from {fmu}: {e}"))?;
        master.imports.push(import);
        master.instances.push(inst);
        master.names.push(name.to_owned());
    }
    let empty = Vec::new();
    let mut connections = Vec::new();
    for c in spec["connections"].as_array().unwrap_or(&empty) {
        let (fi, fv) = pair(c, 0, 1)?;
        let (ti, tv) = pair(c, 2, 3)?;
        connections.push((master.lookup(fi, fv)?, master.lookup(ti, tv)?));
    }
    let mut actions = Vec::new();
    for a in spec["actions"].as_array().unwrap_or(&empty) {
        let var = master.lookup(str_field(a, "instance")?, str_field(a, "variable")?)?;
        actions.push(Action {
            at: (f64_field(a, "at")? * NS as f64).round() as i64,
            var,
            value: Value::from_json(&a["value"])?,
            fired: false,
        });
    }
    let mut record = Vec::new();
    let mut header = vec!["time".to_owned()];
    for r in spec["record"].as_array().unwrap_or(&empty) {
        let (i, v) = pair(r, 0, 1)?;
        record.push(master.lookup(i, v)?);
        header.push(format!("{i}.{v}"));
    }
    let step = (f64_field(spec, "step")? * NS as f64).round() as i64;
    let stop = (f64_field(spec, "stop")? * NS as f64).round() as i64;
    if step <= 0 || stop <= 0 {
        return Err("spec: step and stop must be positive".into());
    }
    let jacobi = match spec["coupling"].as_str().unwrap_or("gauss-seidel") {
        "gauss-seidel" => false,
        "jacobi" => true,
        other => return Err(format!("spec: unknown coupling '{other}'").into()),
    };
    let seconds = |ns: i64| ns as f64 / NS as f64;

    // Instantiated: the parameters.
    for (k, s) in specs.iter().enumerate() {
        if let Some(params) = s["parameters"].as_object() {
            for (var, value) in params {
                let v = master.lookup(&master.names[k].clone(), var)?;
                master
                    .set(v, Value::from_json(value)?)
                    .map_err(|e| format!("{}.{var}: {e}", master.names[k]))?;
            }
        }
    }
    // Initialization mode.
    let n = master.instances.len();
    for inst in &mut master.instances {
        Common::setup_experiment(inst, None, 0.0, Some(seconds(stop)))?;
        Common::enter_initialization_mode(inst)?;
    }
    for i in 0..n {
        update_inputs(&mut master, &connections, &mut actions, i, 0)?;
    }
    for i in 0..n {
        if i > 0 {
            update_inputs(&mut master, &connections, &mut actions, i, 0)?;
        }
        Common::exit_initialization_mode(&mut master.instances[i])?;
    }

    let mut csv = BufWriter::new(File::create(out)?);
    writeln!(csv, "{}", header.join(","))?;
    let mut write_row = |m: &mut Master, t: i64| -> Result<(), Error> {
        write!(csv, "{:e}", seconds(t))?;
        for &v in &record {
            write!(csv, ",{:e}", m.get(v)?.as_f64())?;
        }
        writeln!(csv)?;
        Ok(())
    };
    write_row(&mut master, 0)?;
    let steps = usize::try_from((stop + step - 1) / step)?;
    for k in 0..steps {
        let t = k as i64 * step;
        let t1 = (t + step).min(stop);
        let (ts, hs) = (seconds(t), seconds(t1) - seconds(t));
        if jacobi {
            for i in 0..n {
                update_inputs(&mut master, &connections, &mut actions, i, t)?;
            }
        }
        for i in 0..n {
            if !jacobi {
                update_inputs(&mut master, &connections, &mut actions, i, t)?;
            }
            master.instances[i]
                .do_step(ts, hs, true)
                .map_err(|e| format!("{}: step from t = {ts} s: {e}", master.names[i]))?;
        }
        write_row(&mut master, t1)?;
    }
    csv.flush()?;
    for inst in &mut master.instances {
        Common::terminate(inst)?;
    }
    Ok(steps)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 3 {
        eprintln!("usage: rust-fmi-cosim SPEC.json OUT.csv");
        std::process::exit(2);
    }
    let result = std::fs::read_to_string(&args[1])
        .map_err(Error::from)
        .and_then(|text| Ok(serde_json::from_str::<Json>(&text)?))
        .and_then(|spec| run(&spec, Path::new(&args[2])));
    match result {
        Ok(steps) => println!(
            "rust-fmi (fmi {}): {steps} steps, {}",
            fmi::built_info::PKG_VERSION,
            args[2]
        ),
        Err(e) => {
            eprintln!("rust-fmi-cosim: {e}");
            std::process::exit(1);
        }
    }
}
