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

use crate::plot::{draw, Axis, Series};

use crate::run::{Recording, RunSummary};

/// The input columns of the replayed instance (`--record-for-replay`):
/// (input variable name, column of the recording).
#[derive(Debug, Clone)]
pub struct Replay {
    pub columns: Vec<(String, usize)>,
}

/// The first of `<parent>/<name>`, `<parent>/<name>-2`, `-3`, … that does
/// not exist: a new run never replaces an earlier one.
pub fn free_result_dir(parent: &Path, name: &str) -> PathBuf {
    let first = parent.join(name);
    if !first.exists() {
        return first;
    }
    (2u32..)
        .map(|n| parent.join(format!("{name}-{n}")))
        .find(|p| !p.exists())
        .unwrap_or(first)
}

/// Writes the result directory (the first free of `<parent>/<scenario>`,
/// `<scenario>-2`, …; see [`free_result_dir`]); returns its path. With
/// `replay`, also `replay.csv`.
pub fn write_results(
    parent: &Path,
    summary: &mut RunSummary,
    rec: &Recording,
    replay: Option<&Replay>,
) -> Result<PathBuf> {
    if parent.exists() && !parent.is_dir() {
        anyhow::bail!("{}: exists and is not a directory", parent.display());
    }
    std::fs::create_dir_all(parent)
        .with_context(|| format!("{}: cannot create the output directory", parent.display()))?;
    let tmp = tempfile::Builder::new()
        .prefix(&format!(".{}.partial-", summary.scenario))
        .tempdir_in(parent)
        .with_context(|| format!("{}: cannot create a temporary directory", parent.display()))?;

    write_csv(&tmp.path().join("results.csv"), rec)?;
    if let Some(r) = replay {
        write_replay_csv(&tmp.path().join("replay.csv"), rec, r)?;
    }
    summary
        .warnings
        .extend(write_plots(tmp.path(), rec, summary));
    // Rename into the first free name; retry if another run took it meanwhile.
    for _ in 0..100 {
        let target = free_result_dir(parent, &summary.scenario);
        summary.out_dir = Some(target.clone());
        let json = serde_json::to_string_pretty(summary).context("serialising the summary")?;
        let json_path = tmp.path().join("summary.json");
        std::fs::write(&json_path, json)
            .with_context(|| format!("{}: cannot write", json_path.display()))?;
        if crate::run::interrupted() {
            anyhow::bail!("interrupted");
        }
        if target.exists() {
            continue;
        }
        match std::fs::rename(tmp.path(), &target) {
            Ok(()) => {
                // Renamed: nothing left for the TempDir to remove.
                let _ = tmp.keep();
                return Ok(target);
            }
            Err(_) if target.exists() => continue,
            Err(e) => {
                return Err(e).with_context(|| {
                    format!("{}: cannot move the result into place", target.display())
                })
            }
        }
    }
    anyhow::bail!(
        "{}: no free result directory name for '{}'",
        parent.display(),
        summary.scenario
    )
}

/// `replay.csv`: an input file for the replayed instance alone, as fmpy
/// takes it (`--input-file`): `time,<input>,...` with the input variables'
/// own names. The row at t_k holds the inputs the instance stepped with
/// from t_k to t_(k+1) (recorded at t_(k+1)), which is what fmpy applies
/// before `fmi2DoStep(t_k, h)`; Booleans are 0/1.
pub fn write_replay_csv(path: &Path, rec: &Recording, replay: &Replay) -> Result<()> {
    let file = std::fs::File::create(path)
        .with_context(|| format!("{}: cannot create", path.display()))?;
    let mut w = std::io::BufWriter::with_capacity(1 << 16, file);
    let mut line = String::from("time");
    for (name, _) in &replay.columns {
        line.push(',');
        line.push_str(name);
    }
    line.push('\n');
    let mut ryu = ryu::Buffer::new();
    let n = rec.time.len();
    for k in 0..n.saturating_sub(1) {
        push_f64(&mut line, &mut ryu, rec.time[k]);
        for &(_, c) in &replay.columns {
            line.push(',');
            push_f64(&mut line, &mut ryu, rec.columns[c][k + 1]);
        }
        line.push('\n');
        if line.len() > 1 << 15 {
            w.write_all(line.as_bytes())
                .with_context(|| format!("{}: cannot write", path.display()))?;
            line.clear();
        }
    }
    w.write_all(line.as_bytes())
        .and_then(|_| w.flush())
        .with_context(|| format!("{}: cannot write", path.display()))?;
    Ok(())
}

/// `time,<instance>.<variable>,...`, one row per communication point.
///
/// The header goes through the csv writer (quoting); the rows are numbers
/// only, formatted with [`push_f64`] (the same text as `{}` of an f64,
/// from ryu's shortest digits) into one reused line buffer.
pub fn write_csv(path: &Path, rec: &Recording) -> Result<()> {
    let file = std::fs::File::create(path)
        .with_context(|| format!("{}: cannot create", path.display()))?;
    let mut w = csv::Writer::from_writer(std::io::BufWriter::with_capacity(1 << 16, file));
    let mut header = vec!["time".to_owned()];
    header.extend(rec.names.iter().cloned());
    w.write_record(&header)
        .with_context(|| format!("{}: cannot write", path.display()))?;
    let mut inner = w
        .into_inner()
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let mut line = String::with_capacity(32 * header.len());
    let mut ryu = ryu::Buffer::new();
    for (k, t) in rec.time.iter().enumerate() {
        line.clear();
        push_f64(&mut line, &mut ryu, *t);
        for c in &rec.columns {
            line.push(',');
            push_f64(&mut line, &mut ryu, c[k]);
        }
        line.push('\n');
        inner
            .write_all(line.as_bytes())
            .with_context(|| format!("{}: cannot write", path.display()))?;
    }
    inner
        .flush()
        .with_context(|| format!("{}: cannot write", path.display()))?;
    Ok(())
}

/// Appends `v` to `out` in the layout of `format!("{v}")` (shortest
/// round-trip digits, plain decimal notation, `NaN`, `inf`, `-0`), using
/// ryu for the digits: ryu's `1.5e-7` / `1e16` / `2.0` are laid out as
/// `0.00000015` / `10000000000000000` / `2`. The text parses back to the
/// same f64, bit for bit. It is the text of `{}` except, rarely, in the
/// 17th significant digit where two 17-digit strings both round-trip and
/// ryu and the standard library pick different ones (48 of 200,000 random
/// bit patterns in the test; none in simulation-sized values).
pub fn push_f64(out: &mut String, buf: &mut ryu::Buffer, v: f64) {
    if !v.is_finite() {
        out.push_str(if v.is_nan() {
            "NaN"
        } else if v > 0.0 {
            "inf"
        } else {
            "-inf"
        });
        return;
    }
    let text = buf.format_finite(v);
    let (negative, text) = match text.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, text),
    };
    let (mantissa, exp) = match text.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().unwrap_or(0)),
        None => (text, 0),
    };
    // Digits without the point; `point` = how many of them precede it.
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    // At most 17 significant digits plus the zeros of "0.000ddd" (ryu
    // writes at most 4 leading zeros before it switches to an exponent).
    let mut all = [0u8; 32];
    let len = int.len() + frac.len();
    all[..int.len()].copy_from_slice(int.as_bytes());
    all[int.len()..len].copy_from_slice(frac.as_bytes());
    let mut digits = &all[..len];
    let mut point = int.len() as i32 + exp;
    while let [b'0', rest @ ..] = digits {
        digits = rest;
        point -= 1;
    }
    while let [rest @ .., b'0'] = digits {
        digits = rest;
    }
    if negative {
        out.push('-');
    }
    let n = digits.len() as i32;
    let digits = std::str::from_utf8(digits).unwrap_or("0");
    if n == 0 {
        out.push('0');
    } else if point <= 0 {
        out.push_str("0.");
        out.extend(std::iter::repeat_n('0', (-point) as usize));
        out.push_str(digits);
    } else if point >= n {
        out.push_str(digits);
        out.extend(std::iter::repeat_n('0', (point - n) as usize));
    } else {
        out.push_str(&digits[..point as usize]);
        out.push('.');
        out.push_str(&digits[point as usize..]);
    }
}

/// The recorded ones of `(column, label, color)`, as plot series.
fn recorded_series(rec: &Recording, wanted: [(&str, &str, RGBColor); 2]) -> Vec<Series> {
    wanted
        .into_iter()
        .filter_map(|(n, label, color)| {
            rec.column(n)
                .map(|c| Series::line(label, c.to_vec(), color))
        })
        .collect()
}

/// The figures' title: the scenario and its key parameters (stand degrees
/// of freedom and actuator, controller mode, where the run has them; the
/// overrides).
pub fn plot_title(summary: &RunSummary) -> String {
    let mut keys = Vec::new();
    for (inst, params) in &summary.parameters {
        for k in ["dof", "actuator", "mode"] {
            if let Some(v) = params.get(k) {
                keys.push(format!("{inst}.{k}={v}"));
            }
        }
    }
    let mut title = summary.scenario.clone();
    if !keys.is_empty() {
        title.push_str(&format!("  ({})", keys.join(", ")));
    }
    if !summary.overrides.is_empty() {
        title.push_str(&format!("  --set {}", summary.overrides.join(" ")));
    }
    title
}

/// The lock points of a 2-DOF ThrustStand instance named `stand` (its
/// resolved parameters), sampled over the run: for each sample time the
/// masses K/ω² of the drive frequencies where the summed sensor lags the
/// force by 90° with the coefficients frozen
/// ([`fmu_stand::dynamics::lock_points`]), i.e. what a loop holding 90°
/// reads; with the true mass at that time. `None` where the stand is 1-DOF
/// (its one lock point is the true mass) or not a ThrustStand.
fn lock_point_masses(summary: &RunSummary, rec: &Recording) -> Option<Vec<(f64, f64, f64)>> {
    use fmi2::Model;
    use fmu_stand::{ThrustStand, Var};
    let params = summary.parameters.get("stand")?;
    if params.get("dof")?.as_i64()? != 2 {
        return None;
    }
    let mut values = fmi2::Values::from_table(Var::VARIABLES);
    for (k, v) in params {
        let Some(i) = Var::VARIABLES.iter().position(|var| var.name == k) else {
            continue;
        };
        match Var::VARIABLES[i].var_type() {
            fmi2::VarType::Real => values.set_real(i, v.as_f64()?),
            fmi2::VarType::Integer => values.set_integer(i, v.as_i64()? as i32),
            fmi2::VarType::Boolean => values.set_boolean(i, v.as_bool()?),
        }
    }
    let p = *ThrustStand::new(&values).stand().params();
    let (t0, t1) = (*rec.time.first()?, *rec.time.last()?);
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut out = Vec::new();
    const SAMPLES: usize = 300;
    for i in 0..=SAMPLES {
        let t = t0 + (t1 - t0) * i as f64 / SAMPLES as f64;
        let c = fmu_stand::dynamics::coefficients(&p, t);
        for w in
            fmu_stand::dynamics::lock_points(&c, p.l_front, p.l_rear, two_pi * 9.0, two_pi * 19.0)
        {
            out.push((t, p.k / (w * w), c.mass));
        }
    }
    Some(out)
}

/// A figure: file name, y label, abscissa, series.
type Figure = (String, String, Axis, Vec<Series>);

/// One figure per available signal group, each drawn as soon as it is made
/// (its data dropped before the next is made); returns warnings for the
/// ones that could not be drawn.
fn write_plots(dir: &Path, rec: &Recording, summary: &RunSummary) -> Vec<String> {
    let mut warnings = Vec::new();
    let two_pi = 2.0 * std::f64::consts::PI;
    let time_axis = Axis {
        values: rec.time.clone(),
        label: "time [s]".into(),
    };
    let title = plot_title(summary);
    let drawn = std::cell::Cell::new(0);
    let mut plot = |(name, ylabel, x, series): Figure| {
        drawn.set(drawn.get() + 1);
        let png = dir.join(format!("{name}.png"));
        let svg = dir.join(format!("{name}.svg"));
        let r = draw(
            BitMapBackend::new(&png, (1000, 600)).into_drawing_area(),
            &title,
            &x,
            &ylabel,
            &series,
        )
        .and_then(|_| {
            draw(
                SVGBackend::new(&svg, (1000, 600)).into_drawing_area(),
                &title,
                &x,
                &ylabel,
                &series,
            )
        });
        if let Err(e) = r {
            warnings.push(format!("plot '{name}' not drawn: {e}"));
        }
    };
    let lock = lock_point_masses(summary, rec);
    // An open-loop sweep's controller estimate means nothing.
    let sweep = summary.metrics.kind == Some(crate::scenario::MetricsKind::Sweep);
    let mut mass = recorded_series(
        rec,
        [
            ("controller.mass", "mass estimate", BLUE),
            ("stand.mass", "true mass", RED),
        ],
    );
    if sweep {
        mass.retain(|s| s.label != "mass estimate");
    }
    if let Some(lock) = &lock {
        // Drawn first, under the lines.
        mass.insert(
            0,
            Series {
                label: "lock points (90° of z_sensor, frozen coefficients)".into(),
                x: Some(lock.iter().map(|p| p.0).collect()),
                values: lock.iter().map(|p| p.1).collect(),
                color: GREEN,
                dots: Some(1),
            },
        );
    }
    if !mass.is_empty() {
        plot(("mass".into(), "mass [kg]".into(), time_axis.clone(), mass));
    }
    if let (false, Some(est), Some(truth)) = (
        sweep,
        rec.column("controller.mass"),
        rec.column("stand.mass"),
    ) {
        let err: Vec<f64> = est
            .iter()
            .zip(truth)
            .map(|(e, m)| {
                if *m > 0.0 {
                    (e / m - 1.0) * 100.0
                } else {
                    f64::NAN
                }
            })
            .collect();
        // Clip the pre-lock transient so the burn's percent-level error shows.
        let (w0, _) = summary.metrics.window;
        let mut series = vec![Series::line(
            "mass error",
            rec.time
                .iter()
                .zip(err)
                .map(|(t, e)| if *t >= w0 { e } else { f64::NAN })
                .collect(),
            BLUE,
        )];
        if let Some(lock) = &lock {
            series.insert(
                0,
                Series {
                    label: "lock points".into(),
                    x: Some(lock.iter().map(|p| p.0).collect()),
                    values: lock.iter().map(|p| (p.1 / p.2 - 1.0) * 100.0).collect(),
                    color: GREEN,
                    dots: Some(1),
                },
            );
        }
        plot((
            "mass_error".into(),
            "mass error [%]".into(),
            time_axis.clone(),
            series,
        ));
    }
    // The drive frequency the stand actually runs at (tachometer or shaker
    // speed); the controller's `drive_frequency` output is only the shaker
    // command, unused by the 1963 power train.
    let mut freq = Vec::new();
    if let Some(c) = rec.column("stand.drive_speed") {
        freq.push(Series::line(
            "drive frequency",
            c.iter().map(|w| w / two_pi).collect(),
            BLUE,
        ));
    } else if let Some(c) = rec.column("controller.drive_frequency") {
        freq.push(Series::line(
            "drive frequency command",
            c.iter().map(|w| w / two_pi).collect(),
            BLUE,
        ));
    }
    if let Some(c) = rec.column("stand.omega_n") {
        freq.push(Series::line(
            "fn",
            c.iter().map(|w| w / two_pi).collect(),
            RED,
        ));
    }
    if !freq.is_empty() {
        plot((
            "frequency".into(),
            "frequency [Hz]".into(),
            time_axis.clone(),
            freq,
        ));
    }
    if let Some(c) = rec.column("controller.phase_error") {
        plot((
            "phase_error".into(),
            "phase error [deg]".into(),
            time_axis.clone(),
            vec![Series::line(
                "phase error",
                c.iter().map(|p| p.to_degrees()).collect(),
                BLUE,
            )],
        ));
    }
    if let Some(p) = sweep_response(rec) {
        plot(p);
    }
    if drawn.get() == 0 {
        signal_plots(rec, &time_axis).for_each(plot);
    }
    warnings
}

/// For a scenario of other FMUs (nothing of the stand's plots applies):
/// one figure per recorded variable name against time, with a line for
/// each instance that records it, so that e.g. the free-flight vehicle and
/// the simulated ones of the lunar scenarios are drawn side by side.
/// Recorded names are `<instance>.<variable>`; figures are named
/// `signal_<variable>` in the order the names first occur, each figure's
/// data copied out as it is taken.
fn signal_plots<'a>(rec: &'a Recording, time_axis: &'a Axis) -> impl Iterator<Item = Figure> + 'a {
    const COLORS: [RGBColor; 6] = [
        BLUE,
        RED,
        GREEN,
        RGBColor(230, 140, 0),
        MAGENTA,
        RGBColor(90, 90, 90),
    ];
    // (variable, [(instance, values)]), in the order the names first occur.
    let mut groups: Vec<(&str, Vec<_>)> = Vec::new();
    for (name, values) in rec.names.iter().zip(&rec.columns) {
        let Some((instance, variable)) = name.split_once('.') else {
            continue;
        };
        let k = match groups.iter().position(|(v, _)| *v == variable) {
            Some(k) => k,
            None => {
                groups.push((variable, Vec::new()));
                groups.len() - 1
            }
        };
        groups[k].1.push((instance, values));
    }
    groups.into_iter().map(|(variable, lines)| {
        let series = lines
            .iter()
            .zip(COLORS.iter().cycle())
            .map(|(&(instance, values), &color)| Series::line(instance, values.to_vec(), color))
            .collect();
        (
            format!("signal_{variable}"),
            variable.to_owned(),
            time_axis.clone(),
            series,
        )
    })
}

/// Amplitude envelope of `z` against the drive frequency `f` [Hz]: the
/// largest |z| over each stretch of one period of the slowest drive
/// frequency, at that stretch's mean drive frequency.
fn envelope(time: &[f64], f: &[f64], z: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let f_min = f
        .iter()
        .copied()
        .filter(|x| *x > 0.0)
        .fold(f64::INFINITY, f64::min);
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    if !f_min.is_finite() || time.is_empty() {
        return (xs, ys);
    }
    let width = 1.0 / f_min;
    let mut start = 0;
    while start < time.len() {
        let end = start + time[start..].partition_point(|t| *t < time[start] + width);
        let end = end.max(start + 1);
        let peak = z[start..end].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let mean_f = f[start..end].iter().sum::<f64>() / (end - start) as f64;
        xs.push(mean_f);
        ys.push(peak);
        start = end;
    }
    (xs, ys)
}

/// For a frequency sweep (the drive frequency spans more than 10 % of its
/// mean): the amplitude envelopes of the front and rear displacements
/// against the drive frequency, the report's Figs 19/20 (resonance curves).
fn sweep_response(rec: &Recording) -> Option<Figure> {
    let w = rec.column("stand.drive_speed")?;
    let (lo, hi) = w
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if (hi - lo).partial_cmp(&(0.1 * 0.5 * (hi + lo))) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    let f: Vec<f64> = w.iter().map(|v| v / two_pi).collect();
    let mut series = Vec::new();
    for (n, label, color) in [
        ("stand.z_front", "front displacement amplitude", BLUE),
        ("stand.z_rear", "rear displacement amplitude", RED),
    ] {
        if let Some(z) = rec.column(n) {
            let (x, y) = envelope(&rec.time, &f, z);
            series.push(Series {
                label: label.into(),
                x: Some(x),
                values: y,
                color,
                dots: None,
            });
        }
    }
    if series.is_empty() {
        return None;
    }
    let x = Axis {
        values: f,
        label: "drive frequency [Hz]".into(),
    };
    Some((
        "response".into(),
        "displacement amplitude [m]".into(),
        x,
        series,
    ))
}

fn fmt_opt(v: Option<f64>, unit: &str) -> String {
    match v {
        Some(x) => format!("{x:.4} {unit}"),
        None => "–".to_owned(),
    }
}

/// The printed summary table: the run, the metrics of the scenario's kind
/// (each defined in `summary.json` and [`crate::run::METRIC_DEFINITIONS`]),
/// notes on metrics without a value, the warnings.
pub fn summary_table(s: &RunSummary) -> String {
    let m = &s.metrics;
    let mut rows: Vec<(&str, String)> = vec![
        ("scenario", s.scenario.clone()),
        (
            "simulated",
            format!(
                "{} → {} s (max step {} s)",
                s.start_s, s.stop_s, s.max_step_s
            ),
        ),
    ];
    if !s.overrides.is_empty() {
        rows.push(("overrides", s.overrides.join(" ")));
    }
    use crate::scenario::MetricsKind;
    match m.kind {
        None => rows.push(("metrics", "none (the scenario has no [metrics])".into())),
        Some(kind) => {
            rows.push((
                "metrics",
                format!(
                    "{} over {} → {} s (times from {} s)",
                    kind.as_str(),
                    m.window.0,
                    m.window.1,
                    m.window.0
                ),
            ));
            if kind == MetricsKind::Sweep {
                rows.push((
                    "peak response at",
                    fmt_opt(m.peak_response_frequency_hz, "Hz"),
                ));
                rows.push(("peak response", fmt_opt(m.peak_response, "")));
            } else {
                rows.push(("mass error max", fmt_opt(m.mass_error_max_pct, "%")));
                rows.push(("mass error RMS", fmt_opt(m.mass_error_rms_pct, "%")));
                if kind == MetricsKind::Identification {
                    rows.push(("estimate valid after", fmt_opt(m.lock_time_s, "s")));
                    rows.push((
                        "drive − fn, RMS",
                        fmt_opt(m.drive_offset_rms_pct, "% of fn"),
                    ));
                    rows.push((
                        "drive − fn, max",
                        fmt_opt(m.drive_offset_max_pct, "% of fn"),
                    ));
                } else {
                    rows.push(("lock time", fmt_opt(m.lock_time_s, "s")));
                    rows.push(("settling time (1 %)", fmt_opt(m.settling_time_s, "s")));
                    rows.push((
                        "limit-cycle frequency",
                        fmt_opt(m.limit_cycle_frequency_hz, "Hz"),
                    ));
                    rows.push((
                        "limit-cycle amplitude",
                        fmt_opt(m.limit_cycle_amplitude_pct, "% of fn"),
                    ));
                }
            }
        }
    }
    rows.extend([
        ("steps", s.stats.steps.to_string()),
        (
            "crossings",
            if s.stats.event_location {
                format!("{} (located)", s.stats.crossings)
            } else if s.event_tolerance_s.is_none() && s.stats.crossings == 0 {
                "– (no event location)".to_owned()
            } else {
                format!("{} (counted, fixed step)", s.stats.crossings)
            },
        ),
        ("rolled-back steps", s.stats.rejected_steps.to_string()),
        ("wall time", format!("{:.3} s", s.wall_time_s)),
        ("FMUs", {
            let mut dirs: Vec<String> = s
                .fmu_files
                .values()
                .map(|p| p.parent().unwrap_or(p).display().to_string())
                .collect();
            dirs.dedup();
            dirs.join(", ")
        }),
        (
            "output",
            s.out_dir
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_else(|| "–".into()),
        ),
    ]);
    let width = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
    let mut out = String::new();
    for (k, v) in rows {
        out.push_str(&format!("  {k:<width$}  {v}\n"));
    }
    for n in &m.notes {
        out.push_str(&format!("  note: {n}\n"));
    }
    if m.kind.is_some() {
        out.push_str("  (each metric is defined in summary.json, metrics.definitions)\n");
    }
    for w in &s.warnings {
        out.push_str(&format!("  warning: {w}\n"));
    }
    if let Some(r) = &s.replay {
        let dir = s
            .out_dir
            .as_ref()
            .map(|p| p.display().to_string())
            .unwrap_or_else(|| "<result directory>".into());
        out.push_str(&format!(
            "  replay: replay.csv holds {}'s inputs: skytop replay {}/replay.csv, or in {}: {}\n",
            r.instance, dir, dir, r.fmpy_command
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn recording(speeds: impl Fn(f64) -> f64) -> Recording {
        let time: Vec<f64> = (0..100).map(|k| k as f64 * 0.1).collect();
        let names = ["stand.drive_speed", "stand.z_front", "stand.z_rear"];
        let columns = vec![
            time.iter().map(|&t| speeds(t)).collect(),
            time.iter().map(|&t| (10.0 * t).sin()).collect(),
            time.iter().map(|&t| (10.0 * t).cos()).collect(),
        ];
        Recording {
            names: names.iter().map(|n| n.to_string()).collect(),
            time,
            columns,
        }
    }

    #[test]
    fn a_sweep_gets_its_response_figure_and_a_fixed_drive_none() {
        // 9.5 → 13 cps: a sweep; plotted against the drive frequency in Hz.
        let sweep = recording(|t| 2.0 * std::f64::consts::PI * (9.5 + 0.35 * t));
        let (name, _, x, series) = sweep_response(&sweep).expect("a sweep");
        assert_eq!(name, "response");
        assert!(
            (x.values[0] - 9.5).abs() < 1e-12 && (x.values[99] - (9.5 + 0.35 * 9.9)).abs() < 1e-12
        );
        assert_eq!(series.len(), 2);
        // A drive held at 10.88 cps (±1 %) is not a sweep.
        let fixed = recording(|t| 2.0 * std::f64::consts::PI * 10.88 * (1.0 + 0.001 * t));
        assert!(sweep_response(&fixed).is_none());
    }

    /// Round-trips bit for bit; returns whether the text is that of `{}`.
    fn check(v: f64) -> bool {
        let mut out = String::new();
        push_f64(&mut out, &mut ryu::Buffer::new(), v);
        let display = format!("{v}");
        if v.is_nan() {
            return out == display;
        }
        let back: f64 = out.parse().expect("parses");
        assert_eq!(back.to_bits(), v.to_bits(), "{out} for {display}");
        assert_eq!(out.len(), display.len(), "{out} for {display}");
        out == display
    }

    #[test]
    fn f64_text_is_that_of_display() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -2.0,
            0.001,
            70.0,
            1e-9,
            60.000_000_001,
            1.5e-7,
            123_456.789,
            1e15,
            1e16,
            1e17,
            1e300,
            -1e-300,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            0.1 + 0.2,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            assert!(check(v), "{v}");
        }
        // Random bit patterns (SplitMix64) and random values of simulation size.
        let mut x = 0x1234_5678_9abc_def0u64;
        let mut next = || {
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        let (mut bits_differ, mut sized_differ) = (0, 0);
        for _ in 0..200_000 {
            bits_differ += usize::from(!check(f64::from_bits(next())));
            let u = (next() >> 11) as f64 / (1u64 << 53) as f64;
            sized_differ += usize::from(!check((u - 0.5) * 1e-3));
            sized_differ += usize::from(!check(u * 1e4));
        }
        println!(
            "text differs from {{}} in the 17th digit: {bits_differ} of 200000 bit patterns, {sized_differ} of 400000 sized values"
        );
        assert!(bits_differ <= 200 && sized_differ <= 20);
    }
}
