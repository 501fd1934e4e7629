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

struct Series<'a> {
    label: &'a str,
    values: Vec<f64>,
    color: RGBColor,
}

/// The recorded ones of `(column, label, color)`, as plot series.
fn recorded_series(
    rec: &Recording,
    wanted: [(&str, &'static str, RGBColor); 2],
) -> Vec<Series<'static>> {
    wanted
        .into_iter()
        .filter_map(|(n, label, color)| {
            rec.column(n).map(|c| Series {
                label,
                values: c.to_vec(),
                color,
            })
        })
        .collect()
}

/// One figure per available signal group; returns warnings for the ones
/// that could not be drawn.
fn write_plots(dir: &Path, rec: &Recording) -> Vec<String> {
    let mut warnings = Vec::new();
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut figures: Vec<(&str, &str, Vec<Series<'_>>)> = Vec::new();
    let mass = recorded_series(
        rec,
        [
            ("controller.mass", "mass estimate", BLUE),
            ("stand.mass", "true mass", RED),
        ],
    );
    if !mass.is_empty() {
        figures.push(("mass", "mass [kg]", mass));
    }
    // The drive frequency the stand actually runs at (tachometer or shaker
    // speed); the controller's `drive_frequency` output is only the shaker
    // command, unused by the 1963 power train.
    let mut freq = Vec::new();
    if let Some(c) = rec.column("stand.drive_speed") {
        freq.push(Series {
            label: "drive frequency",
            values: c.iter().map(|w| w / two_pi).collect(),
            color: BLUE,
        });
    } else if let Some(c) = rec.column("controller.drive_frequency") {
        freq.push(Series {
            label: "drive frequency command",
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
    let time_axis = Axis {
        values: rec.time.clone(),
        label: "time [s]",
    };
    let mut plots: Vec<(&str, &str, Axis, Vec<Series<'_>>)> = figures
        .into_iter()
        .map(|(n, y, s)| (n, y, time_axis.clone(), s))
        .collect();
    if let Some(p) = sweep_response(rec) {
        plots.push(p);
    }
    for (name, ylabel, x, series) in &plots {
        let png = dir.join(format!("{name}.png"));
        let svg = dir.join(format!("{name}.svg"));
        let r = draw(
            BitMapBackend::new(&png, (1000, 600)).into_drawing_area(),
            x,
            ylabel,
            series,
        )
        .and_then(|_| {
            draw(
                SVGBackend::new(&svg, (1000, 600)).into_drawing_area(),
                x,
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

/// The abscissa of a figure.
#[derive(Clone)]
struct Axis {
    values: Vec<f64>,
    label: &'static str,
}

/// For a frequency sweep (the drive frequency spans more than 10 % of its
/// mean): the front and rear displacements against the drive frequency, the
/// report's Figs 19/20 (their envelope is the resonance curve).
fn sweep_response(
    rec: &Recording,
) -> Option<(&'static str, &'static str, Axis, Vec<Series<'static>>)> {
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
    let series = recorded_series(
        rec,
        [
            ("stand.z_front", "front displacement", BLUE),
            ("stand.z_rear", "rear displacement", RED),
        ],
    );
    if series.is_empty() {
        return None;
    }
    let x = Axis {
        values: w.iter().map(|v| v / two_pi).collect(),
        label: "drive frequency [Hz]",
    };
    Some(("response", "displacement [m]", x, series))
}

fn draw<DB: DrawingBackend>(
    area: DrawingArea<DB, plotters::coord::Shift>,
    x: &Axis,
    ylabel: &str,
    series: &[Series<'_>],
) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: &dyn std::fmt::Display| e.to_string();
    area.fill(&WHITE).map_err(|e| err(&e))?;
    let time = &x.values;
    let (t0, t1) = time
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if !t0.is_finite() {
        return Err("no finite abscissa".into());
    }
    let t1 = t1.max(t0 + 1e-9);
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
        .x_desc(x.label)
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
