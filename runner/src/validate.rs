//! Structural checks of an FMU, reported as a list (not stopping at the
//! first problem where later checks still make sense).

use std::path::Path;

use crate::fmu::{self, Fmu, Limits};

/// One check and its outcome.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Check {
    pub name: String,
    /// `None`: passed; `Some(problem)`: failed.
    pub problem: Option<String>,
}

impl Check {
    fn ok(name: &str) -> Self {
        Check {
            name: name.to_owned(),
            problem: None,
        }
    }
    fn fail(name: &str, problem: impl Into<String>) -> Self {
        Check {
            name: name.to_owned(),
            problem: Some(problem.into()),
        }
    }
}

/// Runs all checks on the FMU at `path`.
pub fn validate(path: &Path) -> Vec<Check> {
    let mut out = Vec::new();
    // 1-2. Zip safety and the model description.
    let (dir, md) = match fmu::unpack(path, Limits::default()) {
        Ok(x) => {
            out.push(Check::ok("archive: safe paths, no symlinks, bounded size"));
            out.push(Check::ok(
                "modelDescription.xml: FMI 2.0, modelName, guid, CoSimulation, ModelVariables",
            ));
            x
        }
        Err(e) => {
            out.push(Check::fail(
                "archive and modelDescription.xml",
                e.to_string(),
            ));
            return out;
        }
    };
    // 3. The binary.
    let bin = fmu::binary_path(dir.path(), &md.co_simulation.model_identifier);
    if !bin.is_file() {
        out.push(Check::fail(
            "binary",
            format!(
                "{}: binaries/{}/{}{} not found",
                path.display(),
                fmu::PLATFORM,
                md.co_simulation.model_identifier,
                fmu::LIB_SUFFIX
            ),
        ));
        return out;
    }
    out.push(Check::ok("binary present"));
    // 4. All 34 co-simulation functions.
    match fmu::missing_symbols(&bin) {
        Ok(missing) if missing.is_empty() => out.push(Check::ok(&format!(
            "all {} co-simulation functions exported",
            fmu::SYMBOLS.len()
        ))),
        Ok(missing) => {
            out.push(Check::fail(
                "symbols",
                format!("{}: missing {}", path.display(), missing.join(", ")),
            ));
            return out;
        }
        Err(e) => {
            out.push(Check::fail("symbols", e.to_string()));
            return out;
        }
    }
    // 5. Smoke run.
    out.push(smoke_run(path));
    out
}

fn smoke_run(path: &Path) -> Check {
    let name = "smoke run: instantiate, initialize, one step, terminate";
    let result = (|| -> Result<(), fmu::FmuError> {
        let fmu = Fmu::load(path)?;
        let de = fmu
            .model_description()
            .default_experiment
            .clone()
            .unwrap_or_default();
        let start = de.start_time.unwrap_or(0.0);
        let h = de.step_size.unwrap_or(1e-3);
        let mut inst = fmu.instantiate("validate", false)?;
        inst.setup_experiment(de.tolerance, start, de.stop_time)?;
        inst.enter_initialization_mode()?;
        inst.exit_initialization_mode()?;
        inst.do_step(start, h)?;
        if fmu
            .model_description()
            .co_simulation
            .can_get_and_set_fmu_state
        {
            let state = inst.get_state()?;
            inst.do_step(start + h, h)?;
            inst.set_state(&state)?;
        }
        inst.terminate()?;
        Ok(())
    })();
    match result {
        Ok(()) => Check::ok(name),
        Err(e) => Check::fail(name, format!("{}: {e}", path.display())),
    }
}
