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

/// Checks of an SSP file (SSP 1.0, as `skytop package` writes
/// `StandWithController.ssp`): the archive and `SystemStructure.ssd`, every
/// component's FMU (the FMU checks above, prefixed with the component
/// name), the connections (output to input of existing variables of equal
/// type), and the parameter bindings (parameters of the FMU, equal to its
/// start values, so that a tool that ignores bindings, as fmpy's
/// `simulate_ssp` does, runs the same system).
pub fn validate_ssp(path: &Path) -> Vec<Check> {
    let mut out = Vec::new();
    let dir = match tempfile::tempdir() {
        Ok(d) => d,
        Err(e) => {
            out.push(Check::fail("temporary directory", e.to_string()));
            return out;
        }
    };
    if let Err(e) = fmu::archive::extract(path, dir.path(), Limits::default()) {
        out.push(Check::fail("archive", e.to_string()));
        return out;
    }
    out.push(Check::ok("archive: safe paths, no symlinks, bounded size"));
    let ssd_path = dir.path().join("SystemStructure.ssd");
    let ssd = match std::fs::read_to_string(&ssd_path)
        .map_err(|e| e.to_string())
        .and_then(|t| parse_ssd(&t))
    {
        Ok(s) => s,
        Err(e) => {
            out.push(Check::fail("SystemStructure.ssd", e));
            return out;
        }
    };
    out.push(Check::ok(
        "SystemStructure.ssd: SSP 1.0, components, connections",
    ));
    let mut models = std::collections::HashMap::new();
    for c in &ssd.components {
        let fmu_path = dir.path().join(&c.source);
        if !fmu_path.is_file() {
            out.push(Check::fail(
                &format!("{}: FMU", c.name),
                format!("{} is not in the archive", c.source),
            ));
            continue;
        }
        for check in validate(&fmu_path) {
            out.push(Check {
                name: format!("{}: {}", c.name, check.name),
                problem: check.problem,
            });
        }
        match fmu::unpack(&fmu_path, Limits::default()).map(|(_, md)| md) {
            Ok(md) => {
                models.insert(c.name.clone(), md);
            }
            Err(e) => out.push(Check::fail(
                &format!("{}: model description", c.name),
                e.to_string(),
            )),
        }
    }
    let var = |comp: &str, name: &str| models.get(comp).and_then(|md| md.variable(name));
    let mut bad = Vec::new();
    for (fe, fc, te, tc) in &ssd.connections {
        match (var(fe, fc), var(te, tc)) {
            (Some(a), Some(b)) => {
                if a.causality != fmu::Causality::Output || b.causality != fmu::Causality::Input {
                    bad.push(format!("{fe}.{fc} → {te}.{tc}: not output → input"));
                } else if a.var_type != b.var_type {
                    bad.push(format!("{fe}.{fc} → {te}.{tc}: types differ"));
                }
            }
            _ => bad.push(format!("{fe}.{fc} → {te}.{tc}: no such variable")),
        }
    }
    out.push(if bad.is_empty() {
        Check::ok("connections: output → input, existing variables, equal types")
    } else {
        Check::fail("connections", bad.join("; "))
    });
    let mut bad = Vec::new();
    for (comp, name, value) in &ssd.parameters {
        match var(comp, name) {
            Some(v) if v.causality == fmu::Causality::Parameter => {
                let start = v.start.as_deref().unwrap_or("");
                let same = match (start.parse::<f64>(), value.parse::<f64>()) {
                    (Ok(a), Ok(b)) => a == b,
                    _ => start == value,
                };
                if !same {
                    bad.push(format!(
                        "{comp}.{name} = {value} differs from the FMU's start value {start} (fmpy's simulate_ssp ignores bindings)"
                    ));
                }
            }
            _ => bad.push(format!("{comp}.{name}: not a parameter of the FMU")),
        }
    }
    out.push(if bad.is_empty() {
        Check::ok("parameter bindings: parameters of the FMUs, equal to their start values")
    } else {
        Check::fail("parameter bindings", bad.join("; "))
    });
    out
}

/// What [`validate_ssp`] reads of an SSD.
struct Ssd {
    components: Vec<Component>,
    /// (startElement, startConnector, endElement, endConnector)
    connections: Vec<(String, String, String, String)>,
    /// (component, parameter, value)
    parameters: Vec<(String, String, String)>,
}

struct Component {
    name: String,
    source: String,
}

fn parse_ssd(text: &str) -> Result<Ssd, String> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let mut ssd = Ssd {
        components: Vec::new(),
        connections: Vec::new(),
        parameters: Vec::new(),
    };
    let mut version_ok = false;
    let mut component: Option<String> = None;
    let mut parameter: Option<String> = None;
    loop {
        let ev = reader.read_event().map_err(|e| e.to_string())?;
        let (e, empty) = match &ev {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(e) => {
                match e.local_name().as_ref() {
                    b"Component" => component = None,
                    b"Parameter" => parameter = None,
                    _ => {}
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let attr = |name: &str| -> Option<String> {
            e.attributes()
                .flatten()
                .find(|a| a.key.as_ref() == name.as_bytes())
                .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()))
        };
        match e.local_name().as_ref() {
            b"SystemStructureDescription" => version_ok = attr("version").as_deref() == Some("1.0"),
            b"Component" => {
                let name = attr("name").ok_or("a Component without name")?;
                let source =
                    attr("source").ok_or_else(|| format!("Component {name} without source"))?;
                ssd.components.push(Component {
                    name: name.clone(),
                    source,
                });
                if !empty {
                    component = Some(name);
                }
            }
            b"Connection" => ssd.connections.push((
                attr("startElement").ok_or("a Connection without startElement")?,
                attr("startConnector").ok_or("a Connection without startConnector")?,
                attr("endElement").ok_or("a Connection without endElement")?,
                attr("endConnector").ok_or("a Connection without endConnector")?,
            )),
            b"Parameter" => parameter = attr("name"),
            b"Real" | b"Integer" | b"Boolean" | b"String" => {
                if let (Some(c), Some(p), Some(v)) = (&component, &parameter, attr("value")) {
                    ssd.parameters.push((c.clone(), p.clone(), v));
                }
            }
            _ => {}
        }
    }
    if !version_ok {
        return Err("not an SSP 1.0 SystemStructureDescription (version=\"1.0\")".into());
    }
    if ssd.components.is_empty() {
        return Err("no Component".into());
    }
    Ok(ssd)
}
