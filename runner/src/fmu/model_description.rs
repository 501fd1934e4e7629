//! `modelDescription.xml` (FMI 2.0), read with quick-xml.
//!
//! Lenient as tools are: unknown elements and attributes are skipped.
//! Strict about what the master needs: `fmiVersion="2.0"`, `modelName`,
//! `guid`, a `CoSimulation` element with `modelIdentifier`, and
//! `ModelVariables` whose `ScalarVariable`s have a name, a value reference and
//! one type element. Errors name the file and the line.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::fmu::FmuError;

/// The type of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
}

impl VarType {
    pub fn as_str(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        }
    }
}

pub use fmi2::Variability;

/// The `causality` of an imported variable. Not `fmi2::Causality`: that is
/// the exporter's, which never declares `independent` (the time variable),
/// while FMUs from other tools do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

/// `causality` attribute values (FMI 2.0 §2.2.7).
const CAUSALITIES: [(&str, Causality); 6] = [
    ("parameter", Causality::Parameter),
    ("calculatedParameter", Causality::CalculatedParameter),
    ("input", Causality::Input),
    ("output", Causality::Output),
    ("local", Causality::Local),
    ("independent", Causality::Independent),
];

/// `variability` attribute values (FMI 2.0 §2.2.7).
const VARIABILITIES: [(&str, Variability); 5] = [
    ("constant", Variability::Constant),
    ("fixed", Variability::Fixed),
    ("tunable", Variability::Tunable),
    ("discrete", Variability::Discrete),
    ("continuous", Variability::Continuous),
];

/// The value of `attribute` that `table` maps to `value`.
fn name_of<T: PartialEq + Copy>(table: &[(&'static str, T)], value: T) -> &'static str {
    table
        .iter()
        .find(|(_, v)| *v == value)
        .map_or("", |(name, _)| name)
}

/// The value `table` maps the attribute text `s` to; `None` if unknown.
fn parse_with<T: Copy>(table: &[(&'static str, T)], s: &str) -> Option<T> {
    table.iter().find(|(name, _)| *name == s).map(|(_, v)| *v)
}

impl Causality {
    fn parse(s: &str) -> Option<Self> {
        parse_with(&CAUSALITIES, s)
    }
    pub fn as_str(self) -> &'static str {
        name_of(&CAUSALITIES, self)
    }
}

/// The `variability` attribute text of `v`.
pub fn variability_name(v: Variability) -> &'static str {
    name_of(&VARIABILITIES, v)
}

/// One `ScalarVariable`.
#[derive(Debug, Clone)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub var_type: VarType,
    /// The `start` attribute, as written.
    pub start: Option<String>,
    pub unit: Option<String>,
    pub description: Option<String>,
    /// Line of the `ScalarVariable` element.
    pub line: usize,
}

/// The `CoSimulation` element.
#[derive(Debug, Clone, Default)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub can_handle_variable_communication_step_size: bool,
}

/// The `DefaultExperiment` element.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// The parts of `modelDescription.xml` the master uses.
#[derive(Debug, Clone)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub description: Option<String>,
    pub generation_tool: Option<String>,
    pub co_simulation: CoSimulation,
    pub default_experiment: Option<DefaultExperiment>,
    pub variables: Vec<ScalarVariable>,
    by_name: HashMap<String, usize>,
}

impl ModelDescription {
    /// Reads and parses a model description file.
    pub fn from_file(path: &Path) -> Result<Self, FmuError> {
        let text = std::fs::read_to_string(path).map_err(|e| FmuError::Xml {
            path: path.to_path_buf(),
            line: None,
            message: format!("cannot read: {e}"),
        })?;
        Self::parse(&text, path)
    }

    /// Looks a variable up by name.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.by_name.get(name).map(|&i| &self.variables[i])
    }

    /// Parses model-description text; `path` is used in error messages only.
    pub fn parse(text: &str, path: &Path) -> Result<Self, FmuError> {
        Parser::new(text, path).run()
    }
}

/// A `ScalarVariable` being read: its attributes, its line, and the type
/// element once seen (type, `start`, `unit`).
type PendingVariable = (
    HashMap<String, String>,
    usize,
    Option<(VarType, Option<String>, Option<String>)>,
);

struct Parser<'a> {
    text: &'a str,
    path: PathBuf,
}

fn line_of(text: &str, byte: usize) -> usize {
    let end = byte.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// [`line_of`] for byte offsets read in increasing order, counting only the
/// newlines since the previous offset (linear in the text, not quadratic).
#[derive(Default)]
struct LineCounter {
    byte: usize,
    line: usize,
}

impl LineCounter {
    fn at(&mut self, text: &str, byte: usize) -> usize {
        let end = byte.min(text.len());
        if self.line == 0 || end < self.byte {
            self.line = line_of(text, end);
        } else {
            self.line += text.as_bytes()[self.byte..end]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
        }
        self.byte = end;
        self.line
    }
}

/// Deepest element nesting accepted: FMI model descriptions are a few
/// levels deep; vendor annotations nested deeper than this are refused
/// rather than walked.
const MAX_DEPTH: usize = 256;

impl<'a> Parser<'a> {
    fn new(text: &'a str, path: &Path) -> Self {
        Parser {
            text,
            path: path.to_path_buf(),
        }
    }

    fn err(&self, line: Option<usize>, message: impl Into<String>) -> FmuError {
        FmuError::Xml {
            path: self.path.clone(),
            line,
            message: message.into(),
        }
    }

    fn attrs(&self, e: &BytesStart<'_>, line: usize) -> Result<HashMap<String, String>, FmuError> {
        let mut out = HashMap::new();
        for a in e.attributes() {
            let a = a.map_err(|err| self.err(Some(line), format!("malformed attribute: {err}")))?;
            let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
            let value = a
                .unescape_value()
                .map_err(|err| {
                    self.err(
                        Some(line),
                        format!("malformed value of attribute '{key}': {err}"),
                    )
                })?
                .into_owned();
            out.insert(key, value);
        }
        Ok(out)
    }

    fn bool_attr(
        &self,
        attrs: &HashMap<String, String>,
        key: &str,
        line: usize,
    ) -> Result<bool, FmuError> {
        match attrs.get(key).map(String::as_str) {
            None => Ok(false),
            Some("true") | Some("1") => Ok(true),
            Some("false") | Some("0") => Ok(false),
            Some(other) => Err(self.err(
                Some(line),
                format!("attribute {key}=\"{other}\" is not a boolean"),
            )),
        }
    }

    fn f64_attr(
        &self,
        attrs: &HashMap<String, String>,
        key: &str,
        line: usize,
    ) -> Result<Option<f64>, FmuError> {
        match attrs.get(key) {
            None => Ok(None),
            Some(v) => v.trim().parse::<f64>().map(Some).map_err(|_| {
                self.err(
                    Some(line),
                    format!("attribute {key}=\"{v}\" is not a number"),
                )
            }),
        }
    }

    fn run(self) -> Result<ModelDescription, FmuError> {
        let mut reader = Reader::from_str(self.text);
        reader.config_mut().trim_text(true);

        let mut root_seen = false;
        let mut fmi_version = String::new();
        let mut model_name = None;
        let mut guid = None;
        let mut description = None;
        let mut generation_tool = None;
        let mut co_sim: Option<CoSimulation> = None;
        let mut default_experiment = None;
        let mut model_variables_seen = false;
        let mut variables: Vec<ScalarVariable> = Vec::new();
        // The element path, to know where we are.
        let mut stack: Vec<String> = Vec::new();
        // The ScalarVariable being read: (attributes, line, type element seen).
        let mut current: Option<PendingVariable> = None;
        let mut lines = LineCounter::default();

        loop {
            let pos = usize::try_from(reader.buffer_position()).unwrap_or(usize::MAX);
            let ev = reader.read_event().map_err(|e| {
                self.err(
                    Some(line_of(self.text, pos)),
                    format!("XML syntax error: {e}"),
                )
            })?;
            // The event starts at the first non-blank byte after `pos`.
            let start = self.text.as_bytes()[pos.min(self.text.len())..]
                .iter()
                .position(|b| !b.is_ascii_whitespace())
                .map_or(pos, |k| pos + k);
            let line = lines.at(self.text, start);
            let (e, empty) = match &ev {
                Event::Start(e) => (Some(e.clone()), false),
                Event::Empty(e) => (Some(e.clone()), true),
                Event::End(_) => {
                    let name = stack.pop();
                    if name.as_deref() == Some("ScalarVariable") {
                        if let Some(cur) = current.take() {
                            variables.push(self.finish_variable(cur)?);
                        }
                    }
                    continue;
                }
                Event::Eof => break,
                _ => (None, false),
            };
            let Some(e) = e else { continue };
            let tag = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
            let parent = stack.last().map(String::as_str);
            match (parent, tag.as_str()) {
                (None, "fmiModelDescription") => {
                    root_seen = true;
                    let a = self.attrs(&e, line)?;
                    fmi_version = a.get("fmiVersion").cloned().unwrap_or_default();
                    if fmi_version != "2.0" {
                        return Err(self.err(
                            Some(line),
                            if fmi_version.is_empty() {
                                "fmiModelDescription has no fmiVersion attribute".to_owned()
                            } else {
                                format!("fmiVersion=\"{fmi_version}\": only FMI 2.0 is supported")
                            },
                        ));
                    }
                    model_name = a.get("modelName").cloned();
                    guid = a.get("guid").cloned();
                    description = a.get("description").cloned();
                    generation_tool = a.get("generationTool").cloned();
                }
                (None, other) => {
                    return Err(self.err(
                        Some(line),
                        format!("root element is <{other}>, expected <fmiModelDescription>"),
                    ));
                }
                (Some("fmiModelDescription"), "CoSimulation") => {
                    let a = self.attrs(&e, line)?;
                    let model_identifier = a
                        .get("modelIdentifier")
                        .filter(|s| !s.is_empty())
                        .cloned()
                        .ok_or_else(|| {
                            self.err(Some(line), "CoSimulation has no modelIdentifier attribute")
                        })?;
                    co_sim = Some(CoSimulation {
                        model_identifier,
                        can_get_and_set_fmu_state: self.bool_attr(
                            &a,
                            "canGetAndSetFMUstate",
                            line,
                        )?,
                        can_serialize_fmu_state: self.bool_attr(
                            &a,
                            "canSerializeFMUstate",
                            line,
                        )?,
                        can_handle_variable_communication_step_size: self.bool_attr(
                            &a,
                            "canHandleVariableCommunicationStepSize",
                            line,
                        )?,
                    });
                }
                (Some("fmiModelDescription"), "DefaultExperiment") => {
                    let a = self.attrs(&e, line)?;
                    default_experiment = Some(DefaultExperiment {
                        start_time: self.f64_attr(&a, "startTime", line)?,
                        stop_time: self.f64_attr(&a, "stopTime", line)?,
                        tolerance: self.f64_attr(&a, "tolerance", line)?,
                        step_size: self.f64_attr(&a, "stepSize", line)?,
                    });
                }
                (Some("fmiModelDescription"), "ModelVariables") => model_variables_seen = true,
                (Some("ModelVariables"), "ScalarVariable") => {
                    let a = self.attrs(&e, line)?;
                    if empty {
                        return Err(self.err(
                            Some(line),
                            "ScalarVariable has no type element (Real, Integer, ...)",
                        ));
                    }
                    current = Some((a, line, None));
                }
                (
                    Some("ScalarVariable"),
                    t @ ("Real" | "Integer" | "Boolean" | "String" | "Enumeration"),
                ) => {
                    let a = self.attrs(&e, line)?;
                    let vt = match t {
                        "Real" => VarType::Real,
                        "Integer" | "Enumeration" => VarType::Integer,
                        "Boolean" => VarType::Boolean,
                        _ => VarType::String,
                    };
                    if let Some(cur) = current.as_mut() {
                        if cur.2.is_some() {
                            return Err(self
                                .err(Some(line), "ScalarVariable has more than one type element"));
                        }
                        cur.2 = Some((vt, a.get("start").cloned(), a.get("unit").cloned()));
                    }
                }
                _ => {} // Unknown or unused element: skipped.
            }
            if !empty {
                if stack.len() >= MAX_DEPTH {
                    return Err(self.err(
                        Some(line),
                        format!("<{tag}> is nested deeper than {MAX_DEPTH} elements"),
                    ));
                }
                stack.push(tag);
            }
        }

        if !root_seen {
            return Err(self.err(None, "no <fmiModelDescription> element"));
        }
        let model_name = model_name
            .filter(|s| !s.is_empty())
            .ok_or_else(|| self.err(None, "fmiModelDescription has no modelName attribute"))?;
        let guid = guid
            .filter(|s| !s.is_empty())
            .ok_or_else(|| self.err(None, "fmiModelDescription has no guid attribute"))?;
        let co_simulation = co_sim.ok_or_else(|| {
            self.err(
                None,
                "no <CoSimulation> element: the FMU does not support co-simulation",
            )
        })?;
        if !model_variables_seen {
            return Err(self.err(None, "no <ModelVariables> element"));
        }
        let mut by_name = HashMap::new();
        for (i, v) in variables.iter().enumerate() {
            if by_name.insert(v.name.clone(), i).is_some() {
                return Err(self.err(
                    Some(v.line),
                    format!("variable '{}' is declared twice", v.name),
                ));
            }
        }
        self.check_alias_sets(&variables)?;
        Ok(ModelDescription {
            fmi_version,
            model_name,
            guid,
            description,
            generation_tool,
            co_simulation,
            default_experiment,
            variables,
            by_name,
        })
    }

    /// Variables of one base type sharing a value reference are aliases of
    /// one value (FMI 2.0 §2.2.7). A set may hold at most one variable the
    /// importer sets (an input or a parameter), and at most one non-constant
    /// variable with a start value: otherwise two writers, or two start
    /// values, would claim the same storage.
    fn check_alias_sets(&self, variables: &[ScalarVariable]) -> Result<(), FmuError> {
        let mut sets: HashMap<(VarType, u32), Vec<&ScalarVariable>> = HashMap::new();
        for v in variables {
            sets.entry((v.var_type, v.value_reference))
                .or_default()
                .push(v);
        }
        let mut sets: Vec<Vec<&ScalarVariable>> =
            sets.into_values().filter(|s| s.len() > 1).collect();
        sets.sort_by_key(|s| s[0].line);
        for set in sets {
            let pair = |pick: &dyn Fn(&ScalarVariable) -> bool| {
                let mut it = set.iter().filter(|v| pick(v));
                it.next().zip(it.next())
            };
            let settable =
                |v: &ScalarVariable| matches!(v.causality, Causality::Input | Causality::Parameter);
            if let Some((a, b)) = pair(&settable) {
                return Err(self.err(
                    Some(b.line),
                    format!(
                        "variables '{}' and '{}' share valueReference {} (aliases) and both can be \
                         set ({} and {}): an alias set holds at most one input or parameter",
                        a.name,
                        b.name,
                        b.value_reference,
                        a.causality.as_str(),
                        b.causality.as_str()
                    ),
                ));
            }
            let started = |v: &ScalarVariable| {
                v.start.is_some() && !matches!(v.variability, Variability::Constant)
            };
            if let Some((a, b)) = pair(&started) {
                return Err(self.err(
                    Some(b.line),
                    format!(
                        "variables '{}' and '{}' share valueReference {} (aliases) and both have a \
                         start value: at most one non-constant alias may have one",
                        a.name, b.name, b.value_reference
                    ),
                ));
            }
        }
        Ok(())
    }

    fn finish_variable(&self, (a, line, ty): PendingVariable) -> Result<ScalarVariable, FmuError> {
        let name = a
            .get("name")
            .filter(|s| !s.is_empty())
            .cloned()
            .ok_or_else(|| self.err(Some(line), "ScalarVariable has no name attribute"))?;
        let vr = a.get("valueReference").ok_or_else(|| {
            self.err(
                Some(line),
                format!("variable '{name}' has no valueReference attribute"),
            )
        })?;
        let value_reference = vr.trim().parse::<u32>().map_err(|_| {
            self.err(
                Some(line),
                format!("variable '{name}': valueReference=\"{vr}\" is not an unsigned integer"),
            )
        })?;
        let causality = match a.get("causality") {
            None => Causality::Local,
            Some(c) => Causality::parse(c).ok_or_else(|| {
                self.err(
                    Some(line),
                    format!("variable '{name}': unknown causality \"{c}\""),
                )
            })?,
        };
        let variability = match a.get("variability") {
            None => Variability::Continuous,
            Some(v) => parse_with(&VARIABILITIES, v).ok_or_else(|| {
                self.err(
                    Some(line),
                    format!("variable '{name}': unknown variability \"{v}\""),
                )
            })?,
        };
        let (var_type, start, unit) = ty.ok_or_else(|| {
            self.err(
                Some(line),
                format!("variable '{name}' has no type element (Real, Integer, Boolean, String)"),
            )
        })?;
        Ok(ScalarVariable {
            name,
            value_reference,
            causality,
            variability,
            var_type,
            start,
            unit,
            description: a.get("description").cloned(),
            line,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_line_counter_agrees_with_line_of_in_any_order() {
        let text = "a\nbb\n\nccc\nd";
        let mut lines = LineCounter::default();
        for byte in [0, 1, 2, 5, 6, 7, 3, 11, 12, 100, 4, 0] {
            assert_eq!(lines.at(text, byte), line_of(text, byte), "byte {byte}");
        }
    }

    const MINIMAL: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}" vendorExtension="x">
  <CoSimulation modelIdentifier="M" canGetAndSetFMUstate="true" futureFlag="true">
    <SourceFiles><File name="a.c"/></SourceFiles>
  </CoSimulation>
  <UnitDefinitions><Unit name="m"/></UnitDefinitions>
  <VendorAnnotations><Tool name="t"><Anything/></Tool></VendorAnnotations>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="z" valueReference="1" causality="output" variability="continuous">
      <Real unit="m"/>
      <Annotations/>
    </ScalarVariable>
    <ScalarVariable name="K" valueReference="2" causality="parameter" variability="fixed">
      <Real start="3.0"/>
    </ScalarVariable>
    <ScalarVariable name="enable" valueReference="3" causality="input" variability="discrete">
      <Boolean start="false"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/></Outputs></ModelStructure>
  <FutureElement/>
</fmiModelDescription>"#;

    #[test]
    fn unknown_elements_and_attributes_accepted() {
        let md = ModelDescription::parse(MINIMAL, Path::new("md.xml")).expect("parses");
        assert_eq!(md.model_name, "M");
        assert_eq!(md.guid, "{g}");
        assert_eq!(md.co_simulation.model_identifier, "M");
        assert!(md.co_simulation.can_get_and_set_fmu_state);
        assert!(!md.co_simulation.can_serialize_fmu_state);
        assert_eq!(md.variables.len(), 3);
        let k = md.variable("K").expect("K");
        assert_eq!(k.value_reference, 2);
        assert_eq!(k.causality, Causality::Parameter);
        assert_eq!(k.start.as_deref(), Some("3.0"));
        assert_eq!(
            md.variable("enable").map(|v| v.var_type),
            Some(VarType::Boolean)
        );
        assert_eq!(
            md.default_experiment.as_ref().and_then(|d| d.stop_time),
            Some(10.0)
        );
    }

    #[test]
    fn attribute_names_round_trip() {
        for (name, c) in CAUSALITIES {
            assert_eq!(Causality::parse(name), Some(c));
            assert_eq!(c.as_str(), name);
        }
        for (name, v) in VARIABILITIES {
            assert_eq!(parse_with(&VARIABILITIES, name), Some(v));
            assert_eq!(variability_name(v), name);
        }
        assert_eq!(Causality::parse("Output"), None);
    }

    #[test]
    fn unknown_attribute_values_are_errors_naming_them() {
        let e = err_of(&MINIMAL.replace(r#"variability="fixed""#, r#"variability="sometimes""#));
        assert!(
            e.contains("unknown variability \"sometimes\"") && e.contains("'K'"),
            "{e}"
        );
        let e = err_of(&MINIMAL.replace(r#"causality="output""#, r#"causality="outlet""#));
        assert!(e.contains("unknown causality \"outlet\""), "{e}");
        let md = ModelDescription::parse(
            &MINIMAL.replace(r#"causality="output""#, r#"causality="independent""#),
            Path::new("md.xml"),
        )
        .expect("independent is FMI 2.0");
        assert_eq!(
            md.variable("z").map(|v| v.causality),
            Some(Causality::Independent)
        );
    }

    fn err_of(text: &str) -> String {
        match ModelDescription::parse(text, Path::new("bad.xml")) {
            Ok(_) => panic!("expected an error"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn alias_sets_with_two_writers_or_two_start_values_rejected() {
        // z_alias shares z's value reference and type: an alias, legal.
        let alias = r#"<ScalarVariable name="z_alias" valueReference="1" causality="local">
      <Real/>
    </ScalarVariable>
  </ModelVariables>"#;
        let md = ModelDescription::parse(
            &MINIMAL.replace("</ModelVariables>", alias),
            Path::new("a.xml"),
        )
        .expect("an output with a local alias parses");
        assert_eq!(md.variables.len(), 4);
        // An Integer at K's value reference is another type: no alias.
        let other_type = r#"<ScalarVariable name="n" valueReference="2" causality="parameter" variability="fixed">
      <Integer start="1"/>
    </ScalarVariable>
  </ModelVariables>"#;
        ModelDescription::parse(
            &MINIMAL.replace("</ModelVariables>", other_type),
            Path::new("b.xml"),
        )
        .expect("same value reference, other type");
        // A second parameter on K's value reference: two writers.
        let writer = r#"<ScalarVariable name="K2" valueReference="2" causality="parameter" variability="fixed">
      <Real/>
    </ScalarVariable>
  </ModelVariables>"#;
        let e = err_of(&MINIMAL.replace("</ModelVariables>", writer));
        assert!(
            e.contains("'K' and 'K2'")
                && e.contains("valueReference 2")
                && e.contains("at most one input or parameter"),
            "{e}"
        );
        // A local alias of K with its own start value: two start values.
        let started = r#"<ScalarVariable name="K_local" valueReference="2" causality="local">
      <Real start="4.0"/>
    </ScalarVariable>
  </ModelVariables>"#;
        let e = err_of(&MINIMAL.replace("</ModelVariables>", started));
        assert!(
            e.contains("'K' and 'K_local'") && e.contains("start value"),
            "{e}"
        );
    }

    #[test]
    fn missing_required_parts_rejected() {
        let e = err_of(&MINIMAL.replace(r#"fmiVersion="2.0""#, r#"fmiVersion="3.0""#));
        assert!(e.contains("bad.xml") && e.contains("fmiVersion"), "{e}");
        let e = err_of(&MINIMAL.replace(r#"guid="{g}""#, ""));
        assert!(e.contains("guid"), "{e}");
        let e = err_of(&MINIMAL.replace(r#"modelName="M""#, ""));
        assert!(e.contains("modelName"), "{e}");
        let e = err_of(&MINIMAL.replace(r#"modelIdentifier="M""#, ""));
        assert!(e.contains("modelIdentifier") && e.contains("line 3"), "{e}");
        let e = err_of(&MINIMAL.replace("CoSimulation", "ModelExchange"));
        assert!(e.contains("CoSimulation"), "{e}");
        let e = err_of(&MINIMAL.replace(r#"valueReference="2""#, ""));
        assert!(
            e.contains("valueReference") && e.contains("'K'") && e.contains("line 14"),
            "{e}"
        );
        let e = err_of(&MINIMAL.replace(r#"<Real start="3.0"/>"#, ""));
        assert!(e.contains("type element"), "{e}");
        let e = err_of(&MINIMAL.replace("ModelVariables", "Variables"));
        assert!(e.contains("ModelVariables"), "{e}");
        let e = err_of("<fmiModelDescription fmiVersion=\"2.0\"");
        assert!(e.contains("bad.xml"), "{e}");
    }
}
