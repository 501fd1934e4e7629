//! `modelDescription.xml` writer (quick-xml), the GUID, and the variable
//! table for the documentation, all generated from one [`ModelInfo`].

use std::fmt::Write as _;
use std::io::Write as _;

use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use quick_xml::Writer;

use crate::export::LOG_CATEGORIES;
use crate::model::ModelInfo;
use crate::units::{self, Unit};
use crate::variables::{Causality, Initial, Start, Variability, Variable};

/// The generation tool written to the XML.
pub const GENERATION_TOOL: &str = concat!("skytop fmi2 ", env!("CARGO_PKG_VERSION"));

/// A number as FMI's xs:double text; shortest representation that reads
/// back to the same f64.
fn num(x: f64) -> String {
    format!("{x:?}")
}

fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn initial_name(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

/// The GUID of a model: a 128-bit FNV-1a hash of everything in its
/// description that an importer relies on (identifier, every variable's
/// name, value reference, type, causality, variability, start, unit and
/// range), so a changed interface always changes the GUID and the same
/// sources always give the same one.
pub fn guid(info: &ModelInfo) -> String {
    let mut canon = String::new();
    let _ = write!(canon, "{}|{}", info.model_identifier, info.description);
    for (vr, v) in info.variables.iter().enumerate() {
        let _ = write!(
            canon,
            "\n{}|{vr}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}",
            v.name,
            v.start,
            v.causality,
            v.variability,
            v.unit,
            v.display_unit,
            v.min,
            v.max,
            v.description
        );
    }
    let h1 = fnv1a(canon.as_bytes(), 0xcbf2_9ce4_8422_2325);
    let h2 = fnv1a(canon.as_bytes(), 0x8422_2325_cbf2_9ce4);
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        h1 >> 32,
        (h1 >> 16) & 0xffff,
        h1 & 0xffff,
        h2 >> 48,
        h2 & 0xffff_ffff_ffff
    )
}

fn fnv1a(bytes: &[u8], seed: u64) -> u64 {
    let mut h = seed;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The units the model's variables use, in the order of [`units::UNITS`].
/// Fails naming a variable whose unit or display unit is not declared.
pub fn used_units(info: &ModelInfo) -> Result<Vec<&'static Unit>, String> {
    for v in info.variables {
        if let Some(u) = v.unit {
            let unit = units::find(u)
                .ok_or_else(|| format!("variable '{}': unknown unit '{u}'", v.name))?;
            if let Some(d) = v.display_unit {
                if !unit.display.iter().any(|du| du.name == d) {
                    return Err(format!(
                        "variable '{}': unit '{u}' has no display unit '{d}'",
                        v.name
                    ));
                }
            }
        } else if v.display_unit.is_some() {
            return Err(format!("variable '{}': display unit without unit", v.name));
        }
    }
    Ok(units::UNITS
        .iter()
        .filter(|u| info.variables.iter().any(|v| v.unit == Some(u.name)))
        .collect())
}

/// Checks a variable table for the mistakes FMI tools reject: duplicate
/// names, start values outside the declared range, unknown units.
pub fn check_table(info: &ModelInfo) -> Result<(), String> {
    used_units(info)?;
    for (i, v) in info.variables.iter().enumerate() {
        if info.variables[..i].iter().any(|w| w.name == v.name) {
            return Err(format!("variable '{}' is declared twice", v.name));
        }
        if v.has_start() {
            let res = match v.start {
                Start::Real(x) => v.check_real(x),
                Start::Integer(x) => v.check_integer(x),
                Start::Boolean(_) => Ok(()),
            };
            res.map_err(|m| format!("start value: {m}"))?;
        }
    }
    Ok(())
}

fn elem<'a>(name: &'a str, attrs: &[(&'a str, String)]) -> BytesStart<'a> {
    let mut e = BytesStart::new(name);
    for (k, v) in attrs {
        e.push_attribute((*k, v.as_str()));
    }
    e
}

type Xml = Writer<Vec<u8>>;

fn empty(w: &mut Xml, name: &str, attrs: &[(&str, String)]) -> std::io::Result<()> {
    w.write_event(Event::Empty(elem(name, attrs)))
}

fn open(w: &mut Xml, name: &str, attrs: &[(&str, String)]) -> std::io::Result<()> {
    w.write_event(Event::Start(elem(name, attrs)))
}

fn close(w: &mut Xml, name: &str) -> std::io::Result<()> {
    w.write_event(Event::End(BytesEnd::new(name)))
}

fn write_variable(w: &mut Xml, vr: usize, v: &Variable) -> std::io::Result<()> {
    let mut attrs = vec![
        ("name", v.name.to_string()),
        ("valueReference", vr.to_string()),
    ];
    if !v.description.is_empty() {
        attrs.push(("description", v.description.to_string()));
    }
    attrs.push(("causality", causality_name(v.causality).to_string()));
    attrs.push(("variability", variability_name(v.variability).to_string()));
    if let Some(i) = v.initial() {
        attrs.push(("initial", initial_name(i).to_string()));
    }
    open(w, "ScalarVariable", &attrs)?;
    let mut t: Vec<(&str, String)> = Vec::new();
    let type_name = match v.start {
        Start::Real(x) => {
            if v.has_start() {
                t.push(("start", num(x)));
            }
            if let Some(u) = v.unit {
                t.push(("unit", u.to_string()));
            }
            if let Some(d) = v.display_unit {
                t.push(("displayUnit", d.to_string()));
            }
            if let Some(m) = v.min {
                t.push(("min", num(m)));
            }
            if let Some(m) = v.max {
                t.push(("max", num(m)));
            }
            "Real"
        }
        Start::Integer(x) => {
            if v.has_start() {
                t.push(("start", x.to_string()));
            }
            if let Some(m) = v.min {
                t.push(("min", format!("{}", m as i64)));
            }
            if let Some(m) = v.max {
                t.push(("max", format!("{}", m as i64)));
            }
            "Integer"
        }
        Start::Boolean(x) => {
            if v.has_start() {
                t.push(("start", x.to_string()));
            }
            "Boolean"
        }
    };
    empty(w, type_name, &t)?;
    close(w, "ScalarVariable")
}

fn write_all(info: &ModelInfo) -> std::io::Result<Vec<u8>> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    open(
        &mut w,
        "fmiModelDescription",
        &[
            ("fmiVersion", "2.0".into()),
            ("modelName", info.model_identifier.into()),
            ("guid", guid(info)),
            ("description", info.description.into()),
            ("generationTool", GENERATION_TOOL.into()),
            ("variableNamingConvention", "flat".into()),
            ("numberOfEventIndicators", "0".into()),
        ],
    )?;
    empty(
        &mut w,
        "CoSimulation",
        &[
            ("modelIdentifier", info.model_identifier.into()),
            ("needsExecutionTool", "false".into()),
            ("canHandleVariableCommunicationStepSize", "true".into()),
            ("canInterpolateInputs", "false".into()),
            ("maxOutputDerivativeOrder", "0".into()),
            ("canRunAsynchronuously", "false".into()),
            ("canBeInstantiatedOnlyOncePerProcess", "false".into()),
            ("canNotUseMemoryManagementFunctions", "true".into()),
            ("canGetAndSetFMUstate", "true".into()),
            ("canSerializeFMUstate", "true".into()),
            ("providesDirectionalDerivative", "false".into()),
        ],
    )?;
    let units = used_units(info).map_err(std::io::Error::other)?;
    if !units.is_empty() {
        open(&mut w, "UnitDefinitions", &[])?;
        for u in units {
            open(&mut w, "Unit", &[("name", u.name.into())])?;
            let mut base = Vec::new();
            for (k, e) in [
                ("kg", u.base.kg),
                ("m", u.base.m),
                ("s", u.base.s),
                ("A", u.base.a),
                ("rad", u.base.rad),
            ] {
                if e != 0 {
                    base.push((k, e.to_string()));
                }
            }
            empty(&mut w, "BaseUnit", &base)?;
            for d in u.display {
                empty(
                    &mut w,
                    "DisplayUnit",
                    &[("name", d.name.into()), ("factor", num(d.factor()))],
                )?;
            }
            close(&mut w, "Unit")?;
        }
        close(&mut w, "UnitDefinitions")?;
    }
    open(&mut w, "LogCategories", &[])?;
    for (name, description) in LOG_CATEGORIES {
        empty(
            &mut w,
            "Category",
            &[
                ("name", (*name).into()),
                ("description", (*description).into()),
            ],
        )?;
    }
    close(&mut w, "LogCategories")?;
    let e = info.default_experiment;
    empty(
        &mut w,
        "DefaultExperiment",
        &[
            ("startTime", num(e.start_time)),
            ("stopTime", num(e.stop_time)),
            ("stepSize", num(e.step_size)),
        ],
    )?;
    open(&mut w, "ModelVariables", &[])?;
    for (vr, v) in info.variables.iter().enumerate() {
        w.write_event(Event::Comment(BytesText::new(&format!(
            " index {} ",
            vr + 1
        ))))?;
        write_variable(&mut w, vr, v)?;
    }
    close(&mut w, "ModelVariables")?;
    open(&mut w, "ModelStructure", &[])?;
    let outputs: Vec<usize> = (0..info.variables.len())
        .filter(|&i| info.variables[i].causality == Causality::Output)
        .collect();
    if !outputs.is_empty() {
        open(&mut w, "Outputs", &[])?;
        for i in &outputs {
            empty(&mut w, "Unknown", &[("index", (i + 1).to_string())])?;
        }
        close(&mut w, "Outputs")?;
    }
    let initial: Vec<usize> = (0..info.variables.len())
        .filter(|&i| {
            let v = &info.variables[i];
            matches!(
                v.causality,
                Causality::Output | Causality::CalculatedParameter
            ) && matches!(v.initial(), Some(Initial::Approx | Initial::Calculated))
        })
        .collect();
    if !initial.is_empty() {
        open(&mut w, "InitialUnknowns", &[])?;
        for i in &initial {
            empty(&mut w, "Unknown", &[("index", (i + 1).to_string())])?;
        }
        close(&mut w, "InitialUnknowns")?;
    }
    close(&mut w, "ModelStructure")?;
    close(&mut w, "fmiModelDescription")?;
    let mut bytes = w.into_inner();
    bytes.write_all(b"\n")?;
    Ok(bytes)
}

/// The complete `modelDescription.xml` of a model. Fails (naming the
/// variable) if the table is inconsistent, see [`check_table`].
pub fn model_description(info: &ModelInfo) -> Result<String, String> {
    check_table(info)?;
    let bytes = write_all(info).map_err(|e| format!("writing modelDescription.xml: {e}"))?;
    String::from_utf8(bytes).map_err(|e| format!("modelDescription.xml is not UTF-8: {e}"))
}

/// The variable table as Markdown (name, causality, type, start, unit,
/// range, description), for the FMU's documentation.
pub fn variable_table_markdown(info: &ModelInfo) -> String {
    let mut out = String::from(
        "| vr | name | causality | variability | type | start | unit (display) | range | description |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for (vr, v) in info.variables.iter().enumerate() {
        let start = if v.has_start() {
            match v.start {
                Start::Real(x) => num(x),
                Start::Integer(x) => x.to_string(),
                Start::Boolean(x) => x.to_string(),
            }
        } else {
            "(calculated)".to_string()
        };
        let unit = match (v.unit, v.display_unit) {
            (Some(u), Some(d)) => format!("{u} ({d})"),
            (Some(u), None) => u.to_string(),
            _ => String::new(),
        };
        let range = if v.min.is_some() || v.max.is_some() {
            v.range_text()
        } else {
            String::new()
        };
        let _ = writeln!(
            out,
            "| {vr} | `{}` | {} | {} | {:?} | {start} | {unit} | {range} | {} |",
            v.name,
            causality_name(v.causality),
            variability_name(v.variability),
            v.var_type(),
            v.description.replace('|', "\\|")
        );
    }
    out
}
