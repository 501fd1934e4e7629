//! `skytop reproduce`: every figure and number of both reports (NAVWEPS
//! 8354, Part A; NASA 1969, Part B) beside the simulated value, as
//! `report.md` and a self-contained `report.html` (plots inline as SVG, no
//! scripts, no fetches). The committed copy of `report.md` is
//! `docs/reproduce.md` (the baseline of `tests/reproduce.rs`).
//!
//! * `rows.toml`: the report's values, tolerances and their reasons, the
//!   known differences with their explanation, and the plots, each naming
//!   the function in [`compute`] that produces the simulated value;
//! * [`compute`]: those functions (runs of the shipped scenarios through
//!   the packaged FMUs, cached; the linear analysis with nalgebra);
//! * [`render`]: the Markdown and HTML pages.
//!
//! A row passes when the simulated value is within its tolerance of the
//! report's; otherwise it `differs` when `rows.toml` gives the explanation
//! and `FAIL`s when it does not.

pub mod compute;
pub mod plot;
pub mod render;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use serde::Deserialize;

/// The rows and plots of both reports, written once.
pub const ROWS_TOML: &str = include_str!("rows.toml");

/// One figure or number of a report.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RowSpec {
    /// Stable identifier (the anchor in the pages and the key of the
    /// baseline).
    pub id: String,
    /// "A" (NAVWEPS 8354) or "B" (NASA 1969).
    pub part: String,
    /// A section of its part with its own heading (e.g. the lunar design
    /// chart), after the part's main table; none: the main table.
    #[serde(default)]
    pub section: Option<String>,
    /// Figure / equation / page of the report and the REFERENCE section.
    pub source: String,
    /// What is compared.
    pub what: String,
    /// The report's value: a number or a boolean (a qualitative finding).
    pub report: toml::Value,
    #[serde(default)]
    pub unit: String,
    /// The function of [`compute`] giving the simulated value.
    pub compute: String,
    /// Its arguments (a scenario, a signal, which root, ...).
    #[serde(default)]
    pub args: toml::Table,
    /// "within" (default), "at_most" (the report's value is a bound the
    /// simulation must not exceed, plus the tolerance) or "at_least".
    #[serde(default)]
    pub compare: Compare,
    /// Relative tolerance [%] (numbers).
    pub tolerance_pct: Option<f64>,
    /// Absolute tolerance, in `unit` (numbers).
    pub tolerance_abs: Option<f64>,
    /// Why the tolerance is what it is.
    #[serde(default)]
    pub reason: String,
    /// Why the simulation differs from the report, where it is known to.
    pub differs: Option<String>,
}

/// How the simulated value is compared with the report's.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Compare {
    #[default]
    Within,
    AtMost,
    AtLeast,
}

/// A plot of the pages.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    pub id: String,
    pub part: String,
    /// As [`RowSpec::section`].
    #[serde(default)]
    pub section: Option<String>,
    pub source: String,
    pub title: String,
    /// The function of [`compute`] drawing it.
    pub compute: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    #[serde(rename = "row")]
    pub rows: Vec<RowSpec>,
    #[serde(rename = "plot")]
    pub plots: Vec<PlotSpec>,
}

/// The simulated side of a row.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Number(f64),
    Bool(bool),
}

/// What a compute function returns: the value and the figures it came
/// from (printed beside it).
#[derive(Debug, Clone)]
pub struct Sim {
    pub value: Value,
    pub detail: String,
}

/// Pass, a known difference, or an unexplained failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Pass,
    Differs,
    Fail,
}

impl Status {
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Differs => "differs",
            Status::Fail => "FAIL",
        }
    }
}

/// An evaluated row.
#[derive(Debug, Clone)]
pub struct Row {
    pub spec: RowSpec,
    /// The simulated value, or the error that prevented it.
    pub sim: std::result::Result<Sim, String>,
    pub status: Status,
}

/// A drawn plot: the SVG text, or the error.
#[derive(Debug, Clone)]
pub struct Plot {
    pub spec: PlotSpec,
    pub svg: std::result::Result<String, String>,
}

#[derive(Debug, Clone)]
pub struct Report {
    pub rows: Vec<Row>,
    pub plots: Vec<Plot>,
    /// Wall time of the whole evaluation [s] (printed, not in the pages).
    pub wall_time_s: f64,
}

/// The rows and plots of `rows.toml`, checked: unique ids, known parts and
/// compute functions, a tolerance for every numeric row.
pub fn spec() -> Result<Spec> {
    let spec: Spec = toml::from_str(ROWS_TOML).context("reproduce/rows.toml")?;
    let mut ids = std::collections::HashSet::new();
    for r in &spec.rows {
        if !ids.insert(r.id.clone()) {
            bail!("rows.toml: duplicate id '{}'", r.id);
        }
        if r.part != "A" && r.part != "B" {
            bail!("rows.toml: row '{}': part must be A or B", r.id);
        }
        if !compute::ROW_FUNCTIONS.iter().any(|(n, _)| *n == r.compute) {
            bail!(
                "rows.toml: row '{}': no compute function '{}'",
                r.id,
                r.compute
            );
        }
        match &r.report {
            toml::Value::Float(_) | toml::Value::Integer(_) => {
                if r.tolerance_pct.is_none() && r.tolerance_abs.is_none() {
                    bail!("rows.toml: row '{}': a number needs a tolerance", r.id);
                }
                if r.reason.is_empty() {
                    bail!("rows.toml: row '{}': the tolerance needs its reason", r.id);
                }
            }
            toml::Value::Boolean(_) => {}
            other => bail!(
                "rows.toml: row '{}': report = {other} is not a number or boolean",
                r.id
            ),
        }
    }
    for p in &spec.plots {
        if !ids.insert(p.id.clone()) {
            bail!("rows.toml: duplicate id '{}'", p.id);
        }
        if !compute::PLOT_FUNCTIONS.iter().any(|(n, _)| *n == p.compute) {
            bail!(
                "rows.toml: plot '{}': no compute function '{}'",
                p.id,
                p.compute
            );
        }
    }
    Ok(spec)
}

/// The report's value of a numeric row.
pub fn report_number(spec: &RowSpec) -> Option<f64> {
    match &spec.report {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// The allowed deviation of a numeric row, in its unit.
pub fn allowed(spec: &RowSpec, report: f64) -> f64 {
    let rel = spec.tolerance_pct.map_or(0.0, |p| p / 100.0 * report.abs());
    rel.max(spec.tolerance_abs.unwrap_or(0.0))
}

fn judge(spec: &RowSpec, sim: &std::result::Result<Sim, String>) -> Status {
    let ok = match (sim, &spec.report) {
        (
            Ok(Sim {
                value: Value::Bool(b),
                ..
            }),
            toml::Value::Boolean(r),
        ) => b == r,
        (
            Ok(Sim {
                value: Value::Number(x),
                ..
            }),
            _,
        ) => match report_number(spec) {
            Some(r) if x.is_finite() => {
                let tol = allowed(spec, r);
                match spec.compare {
                    Compare::Within => (x - r).abs() <= tol,
                    Compare::AtMost => *x <= r + tol,
                    Compare::AtLeast => *x >= r - tol,
                }
            }
            _ => false,
        },
        _ => false,
    };
    match (ok, &spec.differs, sim) {
        (true, _, _) => Status::Pass,
        (false, Some(_), Ok(_)) => Status::Differs,
        _ => Status::Fail,
    }
}

/// Evaluates the rows and plots of `part` ("A", "B" or both), the
/// experiments on `threads` worker threads (each scenario runs once).
pub fn evaluate(part: Option<&str>, threads: usize) -> Result<Report> {
    let wall = Instant::now();
    let spec = spec()?;
    let keep = |p: &str| part.is_none_or(|want| want.eq_ignore_ascii_case(p));
    let rows: Vec<RowSpec> = spec.rows.into_iter().filter(|r| keep(&r.part)).collect();
    let plots: Vec<PlotSpec> = spec.plots.into_iter().filter(|p| keep(&p.part)).collect();
    let ctx = compute::Ctx::default();
    // One job per row and per plot; a scenario several need runs once (the
    // others wait for it).
    let n = rows.len() + plots.len();
    let next = AtomicUsize::new(0);
    let row_out: Mutex<Vec<Option<Row>>> = Mutex::new(vec![None; rows.len()]);
    let plot_out: Mutex<Vec<Option<Plot>>> = Mutex::new(vec![None; plots.len()]);
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= n {
                    break;
                }
                if i < rows.len() {
                    let r = &rows[i];
                    let sim =
                        compute::row_value(&ctx, &r.compute, &r.args).map_err(|e| format!("{e:#}"));
                    let status = judge(r, &sim);
                    let row = Row {
                        spec: r.clone(),
                        sim,
                        status,
                    };
                    if let Ok(mut v) = row_out.lock() {
                        v[i] = Some(row);
                    }
                } else {
                    let p = &plots[i - rows.len()];
                    let svg =
                        compute::plot_svg(&ctx, &p.compute, &p.title).map_err(|e| format!("{e:#}"));
                    if let Ok(mut v) = plot_out.lock() {
                        v[i - rows.len()] = Some(Plot {
                            spec: p.clone(),
                            svg,
                        });
                    }
                }
            });
        }
    });
    let rows = row_out
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a reproduce worker panicked"))?
        .into_iter()
        .collect::<Option<Vec<_>>>()
        .context("a reproduce worker panicked")?;
    let plots = plot_out
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a reproduce worker panicked"))?
        .into_iter()
        .collect::<Option<Vec<_>>>()
        .context("a reproduce worker panicked")?;
    Ok(Report {
        rows,
        plots,
        wall_time_s: wall.elapsed().as_secs_f64(),
    })
}

/// `skytop reproduce`: evaluates and writes `DIR/report.md` and
/// `DIR/report.html`; returns the report and the two paths.
pub fn reproduce(out: &Path, part: Option<&str>) -> Result<(Report, PathBuf, PathBuf)> {
    if let Some(p) = part {
        if !p.eq_ignore_ascii_case("A") && !p.eq_ignore_ascii_case("B") {
            bail!("--part {p}: must be A or B");
        }
    }
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    let report = evaluate(part, threads)?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let md = out.join("report.md");
    let html = out.join("report.html");
    std::fs::write(&md, render::markdown(&report))
        .with_context(|| format!("writing {}", md.display()))?;
    std::fs::write(&html, render::html(&report))
        .with_context(|| format!("writing {}", html.display()))?;
    Ok((report, md, html))
}

/// The statuses of the rows of a `report.md` (the committed baseline
/// `docs/reproduce.md`):
/// (id, status) in order.
pub fn parse_statuses(md: &str) -> Vec<(String, String)> {
    md.lines()
        .filter_map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            // | `id` | status | ...
            if cells.len() > 3 && cells[1].starts_with('`') && cells[1].ends_with('`') {
                Some((cells[1].trim_matches('`').to_string(), cells[2].to_string()))
            } else {
                None
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(report: toml::Value, compare: Compare, differs: Option<&str>) -> RowSpec {
        RowSpec {
            id: "x".into(),
            part: "A".into(),
            section: None,
            source: String::new(),
            what: String::new(),
            report,
            unit: String::new(),
            compute: String::new(),
            args: toml::Table::new(),
            compare,
            tolerance_pct: Some(10.0),
            tolerance_abs: None,
            reason: "r".into(),
            differs: differs.map(str::to_string),
        }
    }

    fn sim(v: Value) -> std::result::Result<Sim, String> {
        Ok(Sim {
            value: v,
            detail: String::new(),
        })
    }

    #[test]
    fn judging_numbers_bounds_booleans_and_errors() {
        let within = row(toml::Value::Float(2.0), Compare::Within, None);
        assert_eq!(judge(&within, &sim(Value::Number(2.19))), Status::Pass);
        assert_eq!(judge(&within, &sim(Value::Number(2.21))), Status::Fail);
        assert_eq!(judge(&within, &sim(Value::Number(f64::NAN))), Status::Fail);
        let explained = row(toml::Value::Float(2.0), Compare::Within, Some("why"));
        assert_eq!(judge(&explained, &sim(Value::Number(3.0))), Status::Differs);
        assert_eq!(judge(&explained, &Err("no run".into())), Status::Fail);
        let at_most = row(toml::Value::Float(2.0), Compare::AtMost, None);
        assert_eq!(judge(&at_most, &sim(Value::Number(-5.0))), Status::Pass);
        assert_eq!(judge(&at_most, &sim(Value::Number(2.3))), Status::Fail);
        let at_least = row(toml::Value::Float(2.0), Compare::AtLeast, None);
        assert_eq!(judge(&at_least, &sim(Value::Number(1.7))), Status::Fail);
        let b = row(toml::Value::Boolean(true), Compare::Within, None);
        assert_eq!(judge(&b, &sim(Value::Bool(true))), Status::Pass);
        assert_eq!(judge(&b, &sim(Value::Bool(false))), Status::Fail);
        assert_eq!(judge(&b, &sim(Value::Number(1.0))), Status::Fail);
    }

    #[test]
    fn statuses_read_back_from_the_markdown() {
        let spec = row(toml::Value::Float(2.0), Compare::Within, Some("a | b"));
        let report = Report {
            rows: vec![Row {
                spec,
                sim: sim(Value::Number(3.0)),
                status: Status::Differs,
            }],
            plots: Vec::new(),
            wall_time_s: 0.0,
        };
        let md = render::markdown(&report);
        assert_eq!(
            parse_statuses(&md),
            vec![("x".to_string(), "differs".to_string())]
        );
    }

    /// A row with a section is put under its own heading after the
    /// part's main table, in both pages, and read back from the Markdown.
    #[test]
    fn sections_get_their_own_heading() {
        let main = row(toml::Value::Float(2.0), Compare::Within, None);
        let mut chart = main.clone();
        chart.id = "y".into();
        chart.section = Some("Design chart".into());
        let rows = [main, chart]
            .into_iter()
            .map(|spec| Row {
                spec,
                sim: sim(Value::Number(2.0)),
                status: Status::Pass,
            })
            .collect();
        let report = Report {
            rows,
            plots: Vec::new(),
            wall_time_s: 0.0,
        };
        let md = render::markdown(&report);
        let (x, h, y) = (
            md.find("| `x` |").unwrap(),
            md.find("### Design chart").unwrap(),
            md.find("| `y` |").unwrap(),
        );
        assert!(x < h && h < y, "{md}");
        assert_eq!(parse_statuses(&md).len(), 2);
        let html = render::html(&report);
        let h = html
            .find("<h3 id=\"part-A-design-chart\">Design chart</h3>")
            .unwrap();
        assert!(html.find("row-x").unwrap() < h && h < html.find("row-y").unwrap());
    }

    /// A row's arguments are read as its function reads them: the value
    /// with all of them, an error naming a missing, mistyped or unread one.
    #[test]
    fn row_arguments_are_checked_by_name() {
        let ctx = compute::Ctx::default();
        let table = |text: &str| -> toml::Table { toml::from_str(text).expect("toml") };
        let value = |text: &str| compute::row_value(&ctx, "minor_root", &table(text));
        let fast = value(
            r#"gain = 28.0
pair = "fast"
part = "re""#,
        )
        .expect("all arguments");
        let slow = value(
            r#"gain = 28
pair = "slow"
part = "re""#,
        )
        .expect("an integer gain is a number");
        assert!(
            matches!((fast.value, slow.value), (Value::Number(f), Value::Number(s)) if f < s && s < 0.0)
        );
        let err = |text: &str| format!("{:#}", value(text).expect_err(text));
        assert!(err(r#"pair = "fast"
part = "re""#)
        .contains("missing argument 'gain'"));
        assert!(err(r#"gain = "28"
pair = "fast"
part = "re""#)
        .contains("'gain' is not a number"));
        assert!(err(r#"gain = 28.0
pair = "middle"
part = "re""#)
        .contains("pair \"middle\""));
        assert!(err(r#"gain = 28.0
pair = "fast"
part = "re"
gian = 1.0"#)
        .contains("minor_root takes no argument gian"));
        assert!(format!(
            "{:#}",
            compute::row_value(&ctx, "no_such", &toml::Table::new()).expect_err("unknown")
        )
        .contains("no row function no_such"));
    }
}
