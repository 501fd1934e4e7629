//! The result directory: `results.csv`, `summary.json`, plots (PNG + SVG),
//! and the printed summary table.
//!
//! Everything is written into a temporary directory inside the output
//! parent and renamed into place at the end, so no half-written result
//! directory looks complete; on failure the temporary directory is removed
//! (it is a `tempfile::TempDir`).

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use plotters::prelude::*;

use crate::run::{Recording, RunSummary};

/// Writes the result directory `<parent>/<scenario>`; returns its path.
pub fn write_results(parent: &Path, summary: &mut RunSummary, rec: &Recording) -> Result<PathBuf> {
    std::fs::create_dir_all(parent)
        .with_context(|| format!("{}: cannot create the output directory", parent.display()))?;
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".{}.partial-", summary.scenario))
        .tempdir_in(parent)
        .with_context(|| format!("{}: cannot create a temporary directory", parent.display()))?;
    let target = parent.join(&summary.scenario);

    write_csv(&tmp.path().join("results.csv"), rec)?;
    summary.warnings.extend(write_plots(tmp.path(), rec));
    summary.out_dir = Some(target.clone());
    let json = serde_json::to_string_pretty(summary).context("serialising the summary")?;
    let json_path = tmp.path().join("summary.json");
    std::fs::write(&json_path, json)
        .with_context(|| format!("{}: cannot write", json_path.display()))?;

    // Move a previous result aside, put the new one in place, then delete the old.
    let old = parent.join(format!(".{}.old", summary.scenario));
    if old.exists() {
        std::fs::remove_dir_all(&old)
            .with_context(|| format!("{}: cannot remove", old.display()))?;
    }
    if target.exists() {
        std::fs::rename(&target, &old).with_context(|| {
            format!(
                "{}: cannot move the previous result aside",
                target.display()
            )
        })?;
    }
    let tmp_path = tmp.keep();
    if let Err(e) = std::fs::rename(&tmp_path, &target) {
        let _ = std::fs::remove_dir_all(&tmp_path);
        return Err(e)
            .with_context(|| format!("{}: cannot move the result into place", target.display()));
    }
    if old.exists() {
        let _ = std::fs::remove_dir_all(&old);
    }
    Ok(target)
}

/// `time,<instance>.<variable>,...`, one row per communication point.
pub fn write_csv(path: &Path, rec: &Recording) -> Result<()> {
    let file = std::fs::File::create(path)
        .with_context(|| format!("{}: cannot create", path.display()))?;
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(file));
    let mut header = vec!["time".to_owned()];
    header.extend(rec.names.iter().cloned());
    w.write_record(&header)
        .with_context(|| format!("{}: cannot write", path.display()))?;
    let mut row: Vec<String> = Vec::with_capacity(header.len());
    for (k, t) in rec.time.iter().enumerate() {
        row.clear();
        row.push(format!("{t}"));
        for c in &rec.columns {
            row.push(format!("{}", c[k]));
        }
        w.write_record(&row)
            .with_context(|| format!("{}: cannot write", path.display()))?;
    }
    let mut inner = w
        .into_inner()
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    inner
        .flush()
        .with_context(|| format!("{}: cannot write", path.display()))?;
    Ok(())
}

struct Series<'a> {
    label: &'a str,
    values: Vec<f64>,
    color: RGBColor,
}

/// One figure per available signal group; returns warnings for the ones
/// that could not be drawn.
fn write_plots(dir: &Path, rec: &Recording) -> Vec<String> {
    let mut warnings = Vec::new();
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut figures: Vec<(&str, &str, Vec<Series<'_>>)> = Vec::new();
    let mass: Vec<Series<'_>> = [
        ("controller.mass", "mass estimate", BLUE),
        ("stand.mass", "true mass", RED),
    ]
    .into_iter()
    .filter_map(|(n, label, color)| {
        rec.column(n).map(|c| Series {
            label,
            values: c.to_vec(),
            color,
        })
    })
    .collect();
    if !mass.is_empty() {
        figures.push(("mass", "mass [kg]", mass));
    }
    let mut freq = Vec::new();
    if let Some(c) = rec.column("controller.drive_frequency") {
        freq.push(Series {
            label: "drive frequency",
            values: c.iter().map(|w| w / two_pi).collect(),
            color: BLUE,
        });
    } else if let Some(c) = rec.column("stand.drive_speed") {
        freq.push(Series {
            label: "drive speed",
            values: c.iter().map(|w| w / two_pi).collect(),
            color: BLUE,
        });
    }
    if let Some(c) = rec.column("stand.omega_n") {
        freq.push(Series {
            label: "fn",
            values: c.iter().map(|w| w / two_pi).collect(),
            color: RED,
        });
    }
    if !freq.is_empty() {
        figures.push(("frequency", "frequency [Hz]", freq));
    }
    if let Some(c) = rec.column("controller.phase_error") {
        figures.push((
            "phase_error",
            "phase error [deg]",
            vec![Series {
                label: "phase error",
                values: c.iter().map(|p| p.to_degrees()).collect(),
                color: BLUE,
            }],
        ));
    }
    for (name, ylabel, series) in &figures {
        let png = dir.join(format!("{name}.png"));
        let svg = dir.join(format!("{name}.svg"));
        let r = draw(
            BitMapBackend::new(&png, (1000, 600)).into_drawing_area(),
            &rec.time,
            ylabel,
            series,
        )
        .and_then(|_| {
            draw(
                SVGBackend::new(&svg, (1000, 600)).into_drawing_area(),
                &rec.time,
                ylabel,
                series,
            )
        });
        if let Err(e) = r {
            warnings.push(format!("plot '{name}' not drawn: {e}"));
        }
    }
    warnings
}

fn draw<DB: DrawingBackend>(
    area: DrawingArea<DB, plotters::coord::Shift>,
    time: &[f64],
    ylabel: &str,
    series: &[Series<'_>],
) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: &dyn std::fmt::Display| e.to_string();
    area.fill(&WHITE).map_err(|e| err(&e))?;
    let (t0, t1) = (
        time.first().copied().unwrap_or(0.0),
        time.last()
            .copied()
            .unwrap_or(1.0)
            .max(time.first().copied().unwrap_or(0.0) + 1e-9),
    );
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for v in s.values.iter().filter(|v| v.is_finite()) {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return Err("no finite values".into());
    }
    let pad = ((hi - lo) * 0.05).max(hi.abs() * 1e-6).max(1e-12);
    let mut chart = ChartBuilder::on(&area)
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc(ylabel)
        .draw()
        .map_err(|e| err(&e))?;
    // At most ~4000 points per series: plenty for a 1000-px-wide figure.
    let stride = (time.len() / 4000).max(1);
    for s in series {
        let color = s.color;
        chart
            .draw_series(LineSeries::new(
                time.iter()
                    .zip(&s.values)
                    .step_by(stride)
                    .filter(|(_, v)| v.is_finite())
                    .map(|(t, v)| (*t, *v)),
                color,
            ))
            .map_err(|e| err(&e))?
            .label(s.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    area.present().map_err(|e| err(&e))?;
    Ok(())
}

fn fmt_opt(v: Option<f64>, unit: &str) -> String {
    match v {
        Some(x) => format!("{x:.4} {unit}"),
        None => "–".to_owned(),
    }
}

/// The printed summary table.
pub fn summary_table(s: &RunSummary) -> String {
    let m = &s.metrics;
    let rows: Vec<(&str, String)> = vec![
        ("scenario", s.scenario.clone()),
        (
            "simulated",
            format!(
                "{} → {} s (max step {} s)",
                s.start_s, s.stop_s, s.max_step_s
            ),
        ),
        (
            "metrics window",
            format!("{} → {} s", m.window.0, m.window.1),
        ),
        ("mass error max", fmt_opt(m.mass_error_max_pct, "%")),
        ("mass error RMS", fmt_opt(m.mass_error_rms_pct, "%")),
        ("lock time", fmt_opt(m.lock_time_s, "s")),
        ("settling time (1 %)", fmt_opt(m.settling_time_s, "s")),
        (
            "limit-cycle frequency",
            fmt_opt(m.limit_cycle_frequency_hz, "Hz"),
        ),
        (
            "limit-cycle amplitude",
            fmt_opt(m.limit_cycle_amplitude_pct, "% of fn"),
        ),
        ("steps", s.stats.steps.to_string()),
        (
            "crossings",
            format!(
                "{}{}",
                s.stats.crossings,
                if s.stats.event_location {
                    " (located)"
                } else {
                    " (counted, fixed step)"
                }
            ),
        ),
        ("rolled-back steps", s.stats.rejected_steps.to_string()),
        ("wall time", format!("{:.3} s", s.wall_time_s)),
        (
            "output",
            s.out_dir
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_else(|| "–".into()),
        ),
    ];
    let width = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
    let mut out = String::new();
    for (k, v) in rows {
        out.push_str(&format!("  {k:<width$}  {v}\n"));
    }
    for w in &s.warnings {
        out.push_str(&format!("  warning: {w}\n"));
    }
    out
}
