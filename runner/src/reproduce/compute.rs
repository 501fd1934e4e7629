//! The simulated side of every row of `rows.toml`, one named function each,
//! and the plots. Experiments are the shipped scenarios run through the
//! packaged FMUs (`run::run_scenario_recorded`), each once per evaluation;
//! the linear analysis of A5-A7 uses the report's printed transfer
//! functions, with polynomial roots as companion-matrix eigenvalues
//! (nalgebra), and `fmu_controller::loop_analysis` for the loop as it is
//! modelled; the 2-DOF lock points are `fmu_stand::dynamics::lock_points`;
//! Part B's closed-loop roots are identified from the recorded responses
//! (`fmu_pilot::identify`, Prony).

use std::cell::RefCell;
use std::collections::HashMap;
use std::f64::consts::PI;
use std::sync::{Arc, Mutex, OnceLock};

use anyhow::{anyhow, bail, Result};
use fmi2::units::{FT, LBF, SLUG};
use fmu_pilot::identify::{fmt_roots, identify, least_damped, Root};
use nalgebra::{Complex, DMatrix};

use super::plot::{self, Curve, Figure};
use super::render::fmt_num;
use super::{Sim, Value};
use crate::run::{run_scenario_recorded, Recording, RunOptions, RunSummary};
use crate::scenario::Scenario;

type Run = Arc<(RunSummary, Recording)>;
type RunCell = Arc<OnceLock<std::result::Result<Run, String>>>;

/// The runs of one evaluation, each scenario (with its overrides) once.
#[derive(Default)]
pub struct Ctx {
    runs: Mutex<HashMap<String, RunCell>>,
    /// The lunar design chart, built once.
    chart: OnceLock<std::result::Result<Chart, String>>,
}

impl Ctx {
    /// The built-in scenario `name` with `--set`-style `overrides`, run
    /// once per evaluation (concurrent callers wait for the first).
    pub fn run(&self, name: &str, overrides: &[&str]) -> Result<Run> {
        let key = std::iter::once(name)
            .chain(overrides.iter().copied())
            .collect::<Vec<_>>()
            .join(" ");
        self.run_built(&key, || {
            let mut s =
                Scenario::builtin(name).ok_or_else(|| anyhow!("no built-in scenario {name}"))??;
            for o in overrides {
                s.apply_override(o)?;
            }
            Ok(s)
        })
    }

    /// The scenario `build` makes, run once per evaluation under `key`.
    pub fn run_built(&self, key: &str, build: impl FnOnce() -> Result<Scenario>) -> Result<Run> {
        let cell = {
            let mut map = self
                .runs
                .lock()
                .map_err(|_| anyhow!("run cache poisoned"))?;
            map.entry(key.to_string()).or_default().clone()
        };
        cell.get_or_init(|| {
            let go = || -> Result<Run> {
                let s = build()?;
                Ok(Arc::new(run_scenario_recorded(&s, &RunOptions::default())?))
            };
            go().map_err(|e| format!("{key}: {e:#}"))
        })
        .clone()
        .map_err(|e| anyhow!(e))
    }
}

type RowFn = fn(&Ctx, &Args) -> Result<Sim>;
type PlotFn = fn(&Ctx) -> Result<Figure>;

/// The functions rows.toml may name.
pub const ROW_FUNCTIONS: &[(&str, RowFn)] = &[
    ("drive_frequency_at_lock", drive_frequency_at_lock),
    ("sweep_peak_1dof", sweep_peak_1dof),
    ("mass_at_lock", mass_at_lock),
    ("k_dynamic_eq53", k_dynamic_eq53),
    ("f0_carcass", f0_carcass),
    ("accel_carcass_g", accel_carcass_g),
    ("damping_c_carcass", damping_c_carcass),
    ("power_carcass", power_carcass),
    (
        "uncompensated_unstable_all_gains",
        uncompensated_unstable_all_gains,
    ),
    ("minor_root", minor_root),
    (
        "outer_carcass_zeta_at_printed_k",
        outer_carcass_zeta_at_printed_k,
    ),
    ("outer_carcass_wn_at_zeta_044", outer_carcass_wn_at_zeta_044),
    ("outer_live_wn_at_zeta_055", outer_live_wn_at_zeta_055),
    ("outer_carcass_crossing_cps", outer_carcass_crossing_cps),
    ("peak_time_eq45", peak_time_eq45),
    ("mode2_limit_cycle_carcass", mode2_limit_cycle_carcass),
    ("step_figure", step_figure),
    ("sweep_2dof", sweep_2dof),
    ("motor_lag", motor_lag),
    ("firing_max", firing_max),
    ("firing_2dof_mode1_locked", firing_2dof_mode1_locked),
    ("firing_2dof_after_15", firing_2dof_after_15),
    ("lock_point_7e5", lock_point_7e5),
    ("eq52_correction_at_ignition", eq52_correction_at_ignition),
    ("jet_unaffected", jet_unaffected),
    ("jet_builds_up", jet_builds_up),
    ("jet_mode4_unaffected", jet_mode4_unaffected),
    ("single_loop", single_loop),
    ("servo_onset", servo_onset),
    ("identified_mode", identified_mode),
    ("b_cable_first_mode_eq_b3", b_cable_first_mode_eq_b3),
    ("b_omega_h_eq7", b_omega_h_eq7),
    ("inner_loop_root", inner_loop_root),
    ("outer_real_root", outer_real_root),
    ("b_fig4_high_gain_grows", b_fig4_high_gain_grows),
    ("b_fig4_low_gain_decays", b_fig4_low_gain_decays),
    ("period_of", period_of),
    ("b_fig6_free_t90", b_fig6_free_t90),
    ("b_fig6_low_gain_unstable", b_fig6_low_gain_unstable),
    ("b_cable_second_mode_eq_b3", b_cable_second_mode_eq_b3),
    ("cable_coefficient", cable_coefficient),
    (
        "b_fig5_stable_with_cable_modes",
        b_fig5_stable_with_cable_modes,
    ),
    ("b_fig11_free_t90", b_fig11_free_t90),
    ("b_fig11_low_gain_worse", b_fig11_low_gain_worse),
    ("lock_2dof", lock_2dof),
    ("step2_figure", step2_figure),
    (
        "step2_carcass_mode2_limit_cycle",
        step2_carcass_mode2_limit_cycle,
    ),
    ("b_eq3_free_pivot", b_eq3_free_pivot),
    ("b_eq3_held_bridge", b_eq3_held_bridge),
    ("eq6_at", eq6_at),
    ("b_chart_deviation_falls", b_chart_deviation_falls),
    ("b_chart_highest_stable", b_chart_highest_stable),
];

/// The plot functions rows.toml may name.
pub const PLOT_FUNCTIONS: &[(&str, PlotFn)] = &[
    ("plot_step_live", plot_step_live),
    ("plot_step_carcass", plot_step_carcass),
    ("plot_live_firing", plot_live_firing),
    ("plot_sweep_live_2dof", plot_sweep_live_2dof),
    ("plot_motor_lag", plot_motor_lag),
    ("plot_jetavator_triangle", plot_jetavator_triangle),
    ("plot_single_loop", plot_single_loop),
    ("plot_translation", plot_translation),
    ("plot_thrust_impulse", plot_thrust_impulse),
    ("plot_step_2dof", plot_step_2dof),
    ("plot_design_chart", plot_design_chart),
    ("plot_design_chart_growth", plot_design_chart_growth),
];

/// The `args` table of a row, as its function reads it: a missing or
/// mistyped argument is an error naming it, and so is one the function
/// never reads (see [`row_value`]), so that a misspelt key in rows.toml
/// cannot pass unnoticed.
pub struct Args<'a> {
    table: &'a toml::Table,
    read: RefCell<Vec<&'a str>>,
}

impl<'a> Args<'a> {
    pub fn new(table: &'a toml::Table) -> Self {
        Args {
            table,
            read: RefCell::new(Vec::new()),
        }
    }

    fn get(&self, key: &str) -> Option<&'a toml::Value> {
        let (k, v) = self.table.get_key_value(key)?;
        self.read.borrow_mut().push(k.as_str());
        Some(v)
    }

    fn need(&self, key: &str) -> Result<&'a toml::Value> {
        self.get(key)
            .ok_or_else(|| anyhow!("missing argument '{key}'"))
    }

    pub fn str(&self, key: &str) -> Result<&'a str> {
        self.need(key)?
            .as_str()
            .ok_or_else(|| anyhow!("argument '{key}' is not a string"))
    }

    pub fn opt_str(&self, key: &str) -> Result<Option<&'a str>> {
        self.get(key)
            .map(|v| {
                v.as_str()
                    .ok_or_else(|| anyhow!("argument '{key}' is not a string"))
            })
            .transpose()
    }

    pub fn f64(&self, key: &str) -> Result<f64> {
        number(self.need(key)?).ok_or_else(|| anyhow!("argument '{key}' is not a number"))
    }

    pub fn usize(&self, key: &str) -> Result<usize> {
        self.need(key)?
            .as_integer()
            .and_then(|i| usize::try_from(i).ok())
            .ok_or_else(|| anyhow!("argument '{key}' is not a count"))
    }

    pub fn bool_or(&self, key: &str, default: bool) -> Result<bool> {
        self.get(key).map_or(Ok(default), |v| {
            v.as_bool()
                .ok_or_else(|| anyhow!("argument '{key}' is not true or false"))
        })
    }

    /// A two-number array, `[lo, hi]`.
    pub fn pair(&self, key: &str) -> Result<(f64, f64)> {
        match self.need(key)?.as_array().map(|a| a.as_slice()) {
            Some([a, b]) => number(a).zip(number(b)),
            _ => None,
        }
        .ok_or_else(|| anyhow!("argument '{key}' is not a pair of numbers [lo, hi]"))
    }

    /// The keys of the table not read.
    pub fn unread(&self) -> Vec<&'a str> {
        let read = self.read.borrow();
        self.table
            .keys()
            .map(|k| k.as_str())
            .filter(|k| !read.contains(k))
            .collect()
    }
}

fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// The value of the row function `name` with the row's `args`.
pub fn row_value(ctx: &Ctx, name: &str, args: &toml::Table) -> Result<Sim> {
    let f = ROW_FUNCTIONS
        .iter()
        .find(|(n, _)| *n == name)
        .ok_or_else(|| anyhow!("no row function {name}"))?;
    let a = Args::new(args);
    let sim = (f.1)(ctx, &a).map_err(|e| e.context(name.to_string()))?;
    let unread = a.unread();
    if !unread.is_empty() {
        bail!("{name} takes no argument {}", unread.join(", "));
    }
    Ok(sim)
}

/// The SVG of the plot function `name`.
pub fn plot_svg(ctx: &Ctx, name: &str, title: &str) -> Result<String> {
    let f = PLOT_FUNCTIONS
        .iter()
        .find(|(n, _)| *n == name)
        .ok_or_else(|| anyhow!("no plot function {name}"))?;
    plot::svg(title, &(f.1)(ctx)?)
}

fn num(value: f64, detail: impl Into<String>) -> Result<Sim> {
    Ok(Sim {
        value: Value::Number(value),
        detail: detail.into(),
    })
}

fn boolean(value: bool, detail: impl Into<String>) -> Result<Sim> {
    Ok(Sim {
        value: Value::Bool(value),
        detail: detail.into(),
    })
}

// ------------------------------------------------------------ recordings

fn col<'a>(rec: &'a Recording, name: &str) -> Result<&'a [f64]> {
    rec.column(name)
        .ok_or_else(|| anyhow!("{name} not recorded"))
}

fn indices(rec: &Recording, t0: f64, t1: f64) -> Vec<usize> {
    (0..rec.time.len())
        .filter(|&k| rec.time[k] >= t0 && rec.time[k] <= t1)
        .collect()
}

/// max and RMS of (M̂ − M)/M [%] over [t0, t1].
fn mass_error(rec: &Recording, t0: f64, t1: f64) -> Result<(f64, f64)> {
    let (est, truth) = (col(rec, "controller.mass")?, col(rec, "stand.mass")?);
    let e: Vec<f64> = indices(rec, t0, t1)
        .into_iter()
        .map(|k| (est[k] - truth[k]) / truth[k] * 100.0)
        .collect();
    if e.is_empty() {
        bail!("no samples in [{t0}, {t1}]");
    }
    let max = e.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
    Ok((max, rms))
}

/// Fraction of [t0, t1] with `controller.locked` true.
fn locked_fraction(rec: &Recording, t0: f64, t1: f64) -> Result<f64> {
    let l = col(rec, "controller.locked")?;
    let idx = indices(rec, t0, t1);
    if idx.is_empty() {
        bail!("no samples in [{t0}, {t1}]");
    }
    Ok(idx.iter().filter(|&&k| l[k] != 0.0).count() as f64 / idx.len() as f64)
}

fn max_abs(rec: &Recording, name: &str, t0: f64, t1: f64) -> Result<f64> {
    let c = col(rec, name)?;
    Ok(indices(rec, t0, t1)
        .into_iter()
        .fold(0.0f64, |a, k| a.max(c[k].abs())))
}

/// The stand's ignition time and burn duration in a firing scenario.
fn burn_window(s: &RunSummary, rec: &Recording) -> Result<(f64, f64)> {
    // The burn: where stand.mass decreases.
    let m = col(rec, "stand.mass")?;
    let first = (1..m.len()).find(|&k| m[k] < m[k - 1]);
    let last = (1..m.len()).rev().find(|&k| m[k] < m[k - 1]);
    match (first, last) {
        (Some(a), Some(b)) => Ok((rec.time[a - 1], rec.time[b])),
        _ => bail!("{}: the mass does not burn", s.scenario),
    }
}

// ------------------------------------------------------ sweeps and statics

/// Local maxima of the 0.25 s envelope of `var` against the drive
/// frequency [Hz], largest first, at least 0.3 Hz apart.
pub fn sweep_peaks(rec: &Recording, var: &str) -> Result<Vec<(f64, f64)>> {
    let z = col(rec, var)?;
    let w = col(rec, "stand.drive_speed")?;
    let mut env: Vec<(f64, f64)> = Vec::new();
    let mut k = 0;
    while k < rec.time.len() {
        let t0 = rec.time[k];
        let mut j = k;
        let mut a = 0.0f64;
        while j < rec.time.len() && rec.time[j] < t0 + 0.25 {
            a = a.max(z[j].abs());
            j += 1;
        }
        env.push((w[(k + j) / 2] / (2.0 * PI), a));
        k = j;
    }
    if env.len() < 3 {
        bail!("sweep too short");
    }
    let mut peaks: Vec<(f64, f64)> = (1..env.len() - 1)
        .filter(|&i| env[i].1 >= env[i - 1].1 && env[i].1 > env[i + 1].1)
        .map(|i| env[i])
        .collect();
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut kept: Vec<(f64, f64)> = Vec::new();
    for p in peaks {
        if kept.iter().all(|q| (q.0 - p.0).abs() > 0.3) {
            kept.push(p);
        }
    }
    Ok(kept)
}

/// The mean drive frequency of `scenario` over its last 2 s [Hz].
fn drive_frequency_at_lock(ctx: &Ctx, a: &Args) -> Result<Sim> {
    let name = a.str("scenario")?;
    let f = lock_frequency(ctx, name, &[])?;
    num(
        f,
        format!("mean drive frequency of {name} over its last 2 s: {f:.4} Hz"),
    )
}

/// K/ωn² at `scenario`'s drive frequency at lock.
fn mass_at_lock(ctx: &Ctx, a: &Args) -> Result<Sim> {
    let f = lock_frequency(ctx, a.str("scenario")?, &[])?;
    num(
        mass_from(f),
        format!("K/ωn² with K = 3.72e6 lbf/ft and the measured fn {f:.4} Hz"),
    )
}

/// The largest envelope peak of `scenario`, a 1-DOF sweep [Hz].
fn sweep_peak_1dof(ctx: &Ctx, a: &Args) -> Result<Sim> {
    let name = a.str("scenario")?;
    let f = sweep_fn(ctx, name)?;
    num(
        f,
        format!("largest envelope peak of z in {name}: {f:.3} Hz"),
    )
}

/// The largest envelope peak of a 1-DOF sweep [Hz].
fn sweep_fn(ctx: &Ctx, name: &str) -> Result<f64> {
    let r = ctx.run(name, &[])?;
    sweep_peaks(&r.1, "stand.z")?
        .first()
        .map(|p| p.0)
        .ok_or_else(|| anyhow!("{name}: no peak"))
}

/// The spring constant of the stand, lbf/ft.
const K_LBF_FT: f64 = 3.72e6;

fn mass_from(f: f64) -> f64 {
    K_LBF_FT / (2.0 * PI * f).powi(2)
}

/// Eq (53) as the report used it: K(dy) = (ML − MB)/(1/ωn1² − 1/ωn2²) with
/// ML − MB = 15,000 lb of propellant and the swept end-point frequencies.
fn k_dynamic_eq53(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let f1 = lock_frequency(ctx, "step-response-live-mode3", &[])?;
    let f2 = lock_frequency(ctx, "step-response-carcass-mode3", &[])?;
    let dm = 15_000.0 / 32.2;
    let (w1, w2) = (2.0 * PI * f1, 2.0 * PI * f2);
    let k = dm / (1.0 / (w1 * w1) - 1.0 / (w2 * w2));
    num(
        k,
        format!("ML − MB = {dm:.1} slug, fn measured by the mode-3 loop {f1:.4} and {f2:.4} Hz"),
    )
}

/// The carcass at resonance: the mode-1 step response's last 2 s (fn, force
/// and displacement amplitudes in report units).
fn carcass_resonance(ctx: &Ctx) -> Result<(f64, f64, f64)> {
    let r = ctx.run("step-response-carcass-mode3", &[])?;
    let (s, rec) = (&r.0, &r.1);
    let f0 = max_abs(rec, "stand.force", s.stop_s - 2.0, s.stop_s)? / LBF;
    let z = max_abs(rec, "stand.z", s.stop_s - 2.0, s.stop_s)? / FT;
    let w = col(rec, "stand.omega_n")?
        .last()
        .copied()
        .ok_or_else(|| anyhow!("empty"))?;
    Ok((w, f0, z))
}

fn f0_carcass(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let (w, f0, _) = carcass_resonance(ctx)?;
    num(
        f0,
        format!("force amplitude of step-response-carcass-mode3 at ωn = {w:.2} rad/s (eq 23)"),
    )
}

fn accel_carcass_g(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let (w, _, z) = carcass_resonance(ctx)?;
    num(z * w * w / 32.2, format!("Z ωn² / g with Z = {z:.5} ft"))
}

/// C from the resonant amplitude, eq (14): Z = F0/(C ωn).
fn damping_c_carcass(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let (w, f0, z) = carcass_resonance(ctx)?;
    num(
        f0 / (z * w),
        format!("F0/(Z ωn), F0 = {f0:.1} lb, Z = {z:.5} ft, ωn = {w:.2} rad/s"),
    )
}

/// Eq (28) with the simulated Z' = ωn Z and C from eq (14).
fn power_carcass(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let (w, f0, z) = carcass_resonance(ctx)?;
    let c = f0 / (z * w);
    let v = w * z;
    num(
        v * v * c,
        format!("Z'²C, Z' = {v:.3} ft/s, C = {c:.0} lb·s/ft"),
    )
}

// ------------------------------------------------------ linear analysis

/// Polynomial, highest power first.
type Poly = Vec<f64>;

fn pmul(a: &[f64], b: &[f64]) -> Poly {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

fn padd(a: &[f64], b: &[f64]) -> Poly {
    let n = a.len().max(b.len());
    let mut out = vec![0.0; n];
    for (i, x) in a.iter().rev().enumerate() {
        out[n - 1 - i] += x;
    }
    for (i, x) in b.iter().rev().enumerate() {
        out[n - 1 - i] += x;
    }
    out
}

fn pscale(a: &[f64], k: f64) -> Poly {
    a.iter().map(|x| x * k).collect()
}

fn product(factors: &[&[f64]]) -> Poly {
    factors.iter().fold(vec![1.0], |acc, f| pmul(&acc, f))
}

/// Roots of `p` as the eigenvalues of its companion matrix.
fn roots(p: &[f64]) -> Vec<Complex<f64>> {
    let lead = p.iter().position(|x| *x != 0.0).unwrap_or(p.len());
    let p = &p[lead..];
    let n = p.len().saturating_sub(1);
    if n == 0 {
        return Vec::new();
    }
    let mut m = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        m[(0, j)] = -p[j + 1] / p[0];
    }
    for i in 1..n {
        m[(i, i - 1)] = 1.0;
    }
    m.complex_eigenvalues().iter().copied().collect()
}

fn fmt_c(r: &Complex<f64>) -> String {
    if r.im.abs() < 1e-9 {
        format!("{:.3}", r.re)
    } else {
        format!("{:.3} ± j{:.3}", r.re, r.im.abs())
    }
}

fn fmt_cs(rs: &[Complex<f64>]) -> String {
    let mut v: Vec<Complex<f64>> = rs.iter().filter(|r| r.im >= -1e-9).copied().collect();
    v.sort_by(|a, b| a.re.total_cmp(&b.re));
    v.iter().map(fmt_c).collect::<Vec<_>>().join(", ")
}

/// The closed minor loop (37)/(41): (s+10)²(s+2)² + g s(s+1).
fn minor_loop(g: f64) -> Poly {
    padd(
        &product(&[&[1.0, 10.0], &[1.0, 10.0], &[1.0, 2.0], &[1.0, 2.0]]),
        &pscale(&[1.0, 1.0, 0.0], g),
    )
}

/// The fast and slow complex pairs of the minor loop (upper half plane).
fn minor_pairs(g: f64) -> Result<(Complex<f64>, Complex<f64>, String)> {
    let rs = roots(&minor_loop(g));
    let mut up: Vec<Complex<f64>> = rs.iter().filter(|r| r.im > 1e-9).copied().collect();
    up.sort_by(|a, b| a.re.total_cmp(&b.re));
    if up.len() != 2 {
        bail!("minor loop g = {g}: roots {}", fmt_cs(&rs));
    }
    Ok((
        up[0],
        up[1],
        format!("roots of (s+10)²(s+2)² + {g} s(s+1): {}", fmt_cs(&rs)),
    ))
}

/// A root of the minor loop at `gain`: the `pair` (fast | slow), its `part`
/// (re | im).
fn minor_root(_: &Ctx, a: &Args) -> Result<Sim> {
    let (fast, slow, d) = minor_pairs(a.f64("gain")?)?;
    let r = match a.str("pair")? {
        "fast" => fast,
        "slow" => slow,
        other => bail!("pair \"{other}\": fast or slow"),
    };
    let v = match a.str("part")? {
        "re" => r.re,
        "im" => r.im,
        other => bail!("part \"{other}\": re or im"),
    };
    num(v, d)
}

/// The uncompensated loop of Figs 11/12, K/(s²(s+1/γ)(s+10)²): the number
/// of right-half-plane roots, minimum over K = 1e-2 … 1e6, carcass and live.
fn uncompensated_unstable_all_gains(_: &Ctx, _: &Args) -> Result<Sim> {
    let mut min_rhp = usize::MAX;
    for inv_gamma in [3.0, 2.0] {
        let den = product(&[
            &[1.0, 0.0, 0.0],
            &[1.0, inv_gamma],
            &[1.0, 10.0],
            &[1.0, 10.0],
        ]);
        for i in 0..=80 {
            let k = 10f64.powf(-2.0 + 8.0 * i as f64 / 80.0);
            let rhp = roots(&padd(&den, &[k]))
                .iter()
                .filter(|r| r.re > 0.0)
                .count();
            min_rhp = min_rhp.min(rhp);
        }
    }
    boolean(
        min_rhp >= 1,
        format!(
            "fewest right-half-plane roots over K = 1e-2…1e6 (81 gains, 1/γ = 3 and 2): {min_rhp}"
        ),
    )
}

/// The compensated outer loop (39): s²(s+11)(s+50)(s+1/γ)·minor(s) +
/// K (s+1)²(s+2)², with the minor-loop gain g.
fn outer_poly(g: f64, inv_gamma: f64, k: f64) -> Poly {
    let den = product(&[
        &[1.0, 0.0, 0.0],
        &[1.0, 11.0],
        &[1.0, 50.0],
        &[1.0, inv_gamma],
        &minor_loop(g),
    ]);
    let num = product(&[&[1.0, 1.0], &[1.0, 1.0], &[1.0, 2.0], &[1.0, 2.0]]);
    padd(&den, &pscale(&num, k))
}

/// The least-damped complex pair of the outer loop at gain `k`.
fn dominant(g: f64, inv_gamma: f64, k: f64) -> Option<Complex<f64>> {
    roots(&outer_poly(g, inv_gamma, k))
        .into_iter()
        .filter(|r| r.im > 1e-6)
        .max_by(|a, b| (a.re / a.norm()).total_cmp(&(b.re / b.norm())))
}

fn zeta_of(r: Complex<f64>) -> f64 {
    -r.re / r.norm()
}

fn outer_carcass_zeta_at_printed_k(_: &Ctx, _: &Args) -> Result<Sim> {
    let r = dominant(28.0, 3.0, 7000.0).ok_or_else(|| anyhow!("no complex pair"))?;
    num(
        zeta_of(r),
        format!(
            "least-damped pair at K = 7000: {} (ωn {:.3} rad/s)",
            fmt_c(&r),
            r.norm()
        ),
    )
}

/// The gain in [1e3, 1e7] where the least-damped pair has damping `zeta`
/// (ζ falls with K there), by bisection on log K.
fn gain_at_zeta(g: f64, inv_gamma: f64, zeta: f64) -> Result<(f64, Complex<f64>)> {
    let z = |k: f64| dominant(g, inv_gamma, k).map_or(f64::NAN, zeta_of);
    let (mut lo, mut hi) = (1e3f64.ln(), 1e7f64.ln());
    // The damping of the dominant pair first rises with K then falls: scan
    // down from the top for the highest bracket.
    let grid: Vec<f64> = (0..=200)
        .map(|i| lo + (hi - lo) * i as f64 / 200.0)
        .collect();
    let w = grid
        .windows(2)
        .rev()
        .find(|w| (z(w[0].exp()) - zeta) * (z(w[1].exp()) - zeta) <= 0.0)
        .ok_or_else(|| anyhow!("ζ = {zeta} not reached for K in 1e3…1e7"))?;
    lo = w[0];
    hi = w[1];
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        if (z(lo.exp()) - zeta) * (z(m.exp()) - zeta) <= 0.0 {
            hi = m;
        } else {
            lo = m;
        }
    }
    let k = (0.5 * (lo + hi)).exp();
    let r = dominant(g, inv_gamma, k).ok_or_else(|| anyhow!("no complex pair"))?;
    Ok((k, r))
}

fn outer_carcass_wn_at_zeta_044(_: &Ctx, _: &Args) -> Result<Sim> {
    let (k, r) = gain_at_zeta(28.0, 3.0, 0.44)?;
    num(
        r.norm(),
        format!(
            "ζ = 0.44 on the carcass locus at K = {k:.3e}: {}",
            fmt_c(&r)
        ),
    )
}

fn outer_live_wn_at_zeta_055(_: &Ctx, _: &Args) -> Result<Sim> {
    let (k, r) = gain_at_zeta(12.9, 2.0, 0.55)?;
    num(
        r.norm(),
        format!(
            "ζ = 0.55 on the live locus (1/γ = 2) at K = {k:.3e}: {}",
            fmt_c(&r)
        ),
    )
}

/// The carcass locus's imaginary-axis crossing [cps]: where the least-damped
/// pair's damping reaches zero.
fn outer_carcass_crossing_cps(_: &Ctx, _: &Args) -> Result<Sim> {
    let (k, r) = gain_at_zeta(28.0, 3.0, 0.0)?;
    num(
        r.im / (2.0 * PI),
        format!(
            "ζ = 0 at K = {k:.3e}: {} (the describing-function limit cycle of an ideal relay)",
            fmt_c(&r)
        ),
    )
}

/// Eq (45) at the operating point the printed pole/zero set actually
/// gives for ζ = 0.44: tp = π/(ωn√(1−2ζ²)).
fn peak_time_eq45(_: &Ctx, _: &Args) -> Result<Sim> {
    let (k, r) = gain_at_zeta(28.0, 3.0, 0.44)?;
    let wn = r.norm();
    let tp = PI / (wn * (1.0 - 2.0 * 0.44f64.powi(2)).sqrt());
    num(
        tp,
        format!("π/ωr with ωn = {wn:.3} rad/s (K = {k:.3e}), ζ = 0.44"),
    )
}

/// Mode 2 (relay with sampling) on the carcass step response: the measured
/// limit-cycle frequency, beside the describing-function prediction of the
/// loop as modelled (`loop_analysis`, the physical phase plant).
fn mode2_limit_cycle_carcass(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let r = ctx.run("step-response-carcass", &["controller.mode=2"])?;
    let m = &r.0.metrics;
    let f = m
        .limit_cycle_frequency_hz
        .ok_or_else(|| anyhow!("no limit cycle measured"))?;
    let k = fmu_stand::params::K_DEFAULT;
    let mass = fmu_stand::params::MASS_BURNOUT_DEFAULT;
    let model = fmu_controller::loop_analysis::LoopModel::stand_default(
        k,
        mass,
        fmu_stand::params::DAMPING_DEFAULT,
    );
    let df = model
        .relay_limit_cycle(9.0)
        .map(|(w, _, sp)| format!("{:.2} Hz, ±{:.3} % of fn", w / (2.0 * PI), sp * 100.0))
        .unwrap_or_else(|| "none".into());
    num(
        f,
        format!(
            "measured {f:.2} Hz, ±{:.3} % of fn; describing function of the modelled loop (phase plant 1/(s+ζωn), sampling delay): {df}",
            m.limit_cycle_amplitude_pct.unwrap_or(f64::NAN)
        ),
    )
}

// ------------------------------------------------------ step responses

/// (peak time after closing, settling, oscillation Hz, oscillation %)
fn step_figures(ctx: &Ctx, name: &str) -> Result<(f64, f64, f64, f64, String)> {
    let r = ctx.run(name, &[])?;
    let (s, rec) = (&r.0, &r.1);
    let m = &s.metrics;
    let f = col(rec, "stand.drive_speed")?;
    let wn = col(rec, "stand.omega_n")?;
    let t_close = m.window.0;
    let idx = indices(rec, t_close, s.stop_s);
    let e: Vec<(f64, f64)> = idx
        .iter()
        .map(|&k| (rec.time[k] - t_close, f[k] / wn[k] - 1.0))
        .collect();
    let e0 = e.first().map_or(0.0, |p| p.1);
    // Peak overshoot: the extreme of the first lobe past fn, on the error
    // averaged over 0.5 s (the comparator's sampling ripple removed).
    let half = 0.25;
    let smooth: Vec<(f64, f64)> = e
        .iter()
        .map(|&(t, _)| {
            let w: Vec<f64> = e
                .iter()
                .filter(|p| (p.0 - t).abs() <= half)
                .map(|p| p.1)
                .collect();
            (t, w.iter().sum::<f64>() / w.len() as f64)
        })
        .collect();
    let cross = smooth.iter().position(|p| p.1 * e0 < 0.0);
    let peak = cross.map_or(f64::NAN, |c| {
        let back = smooth[c..]
            .iter()
            .position(|p| p.1 * e0 >= 0.0)
            .map_or(smooth.len(), |b| c + b);
        smooth[c..back]
            .iter()
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .map_or(f64::NAN, |p| p.0)
    });
    let settle = m.settling_time_s.unwrap_or(f64::NAN);
    let hz = m.limit_cycle_frequency_hz.unwrap_or(f64::NAN);
    let amp = m.limit_cycle_amplitude_pct.unwrap_or(f64::NAN);
    let detail = format!(
        "{name}: loop closed at {t_close} s from {:+.2} % of fn; settling to 1 % {settle:.2} s, steady oscillation ±{amp:.3} % at {hz:.2} Hz",
        e0 * 100.0
    );
    Ok((peak, settle, hz, amp, detail))
}

/// One of the step-response figures of `scenario`: `figure` peak_time |
/// settling | oscillation_hz | deviation (`step_figures`); `margins` (live
/// | carcass, optional) appends mode 1's loop margins at that mass.
fn step_figure(ctx: &Ctx, a: &Args) -> Result<Sim> {
    let (v, d) = pick_step_figure(step_figures(ctx, a.str("scenario")?)?, a.str("figure")?)?;
    let margins = match a.opt_str("margins")? {
        None => String::new(),
        Some("live") => mode1_margins(fmu_stand::params::MASS_LIVE_DEFAULT),
        Some("carcass") => mode1_margins(fmu_stand::params::MASS_BURNOUT_DEFAULT),
        Some(other) => bail!("margins \"{other}\": live or carcass"),
    };
    num(v, d + &margins)
}

/// The `figure` of a `step_figures` tuple, with its detail.
fn pick_step_figure(
    (peak, settling, hz, deviation, d): (f64, f64, f64, f64, String),
    figure: &str,
) -> Result<(f64, String)> {
    Ok(match figure {
        "peak_time" => (
            peak,
            format!("{d}; peak of the first overshoot (0.5 s average) {peak:.2} s after closing"),
        ),
        "settling" => (settling, d),
        "oscillation_hz" => (hz, d),
        "deviation" => (deviation, d),
        other => bail!("figure \"{other}\": peak_time, settling, oscillation_hz or deviation"),
    })
}

/// The modelled 1963 loop's linear margins (explains the steady state).
fn mode1_margins(mass: f64) -> String {
    let model = fmu_controller::loop_analysis::LoopModel::stand_default(
        fmu_stand::params::K_DEFAULT,
        mass,
        fmu_stand::params::DAMPING_DEFAULT,
    );
    match model.mode1_margins() {
        Some((wc, pm)) => format!(
            "; the modelled mode-1 loop is linearly stable: crossover {wc:.2} rad/s, phase margin {pm:.0}°"
        ),
        None => String::new(),
    }
}

// ------------------------------------------------------ 2-DOF sweeps

/// The envelope peak of the 2-DOF sweep `name` (front sensor) nearest `f`.
fn sweep_2dof(ctx: &Ctx, a: &Args) -> Result<Sim> {
    let (name, f) = (a.str("scenario")?, a.f64("near")?);
    let r = ctx.run(name, &[])?;
    let peaks = sweep_peaks(&r.1, "stand.z_front")?;
    let top: Vec<(f64, f64)> = peaks.iter().take(3).copied().collect();
    let near = top
        .iter()
        .map(|p| p.0)
        .min_by(|a, b| (a - f).abs().total_cmp(&(b - f).abs()))
        .ok_or_else(|| anyhow!("{name}: no peak"))?;
    let list = top
        .iter()
        .map(|p| format!("{:.3}", p.0))
        .collect::<Vec<_>>()
        .join(", ");
    num(
        near,
        format!("{name}: the three largest z_front envelope peaks {list} Hz"),
    )
}

// ------------------------------------------------------ motor lag

/// Lag of z behind the force at each upward zero crossing of z_sensor from
/// 0.3 s before the mass step (unwrapped) [(s after the step, deg)]: z =
/// A sin(θ − φ), so at the upward crossing θ = φ (mod 360°).
pub fn lag_series(rec: &Recording, t_step: f64) -> Result<Vec<(f64, f64)>> {
    let z = col(rec, "stand.z_sensor")?;
    let (s, c) = (col(rec, "stand.force_sin")?, col(rec, "stand.force_cos")?);
    let mut lags: Vec<(f64, f64)> = Vec::new();
    for k in 1..rec.time.len() {
        if z[k - 1] < 0.0 && z[k] >= 0.0 && rec.time[k] >= t_step - 0.3 {
            let lag = s[k].atan2(c[k]).to_degrees().rem_euclid(360.0);
            lags.push((rec.time[k] - t_step, lag));
        }
    }
    for i in 1..lags.len() {
        while lags[i].1 - lags[i - 1].1 > 180.0 {
            lags[i].1 -= 360.0;
        }
        while lags[i].1 - lags[i - 1].1 < -180.0 {
            lags[i].1 += 360.0;
        }
    }
    Ok(lags)
}

/// 63 % time of the phase change after the 40-slug step (Fig. 30), towards
/// the new steady lag of the stand's own figures after the step.
fn motor_lag(ctx: &Ctx, a: &Args) -> Result<Sim> {
    let name = a.str("scenario")?;
    let t_step = 15.0;
    let r = ctx.run(name, &[])?;
    let rec = &r.1;
    let lags = lag_series(rec, t_step)?;
    let before = lags
        .iter()
        .filter(|p| p.0 < 0.0)
        .map(|p| p.1)
        .next_back()
        .ok_or_else(|| anyhow!("no crossings before the step"))?;
    let k_end = rec.time.len() - 1;
    let m = col(rec, "stand.mass")?[k_end];
    let w = col(rec, "stand.drive_speed")?[k_end];
    let k_spring = fmu_stand::params::K_DEFAULT;
    let c_damp = fmu_stand::params::DAMPING_DEFAULT;
    let final_lag = (c_damp * w / m).atan2(k_spring / m - w * w).to_degrees();
    let target = before + 0.632 * (final_lag - before);
    let t63 = lags
        .iter()
        .find(|p| p.0 > 0.0 && (p.1 - target) * (before - target).signum() <= 0.0)
        .map_or(f64::NAN, |p| p.0);
    num(
        t63,
        format!(
            "{name}: lag {before:.1}° before the step, new steady {final_lag:.1}°; 63 % of the change at {t63:.3} s"
        ),
    )
}

// ------------------------------------------------------ live firing

/// max |mass error| from `after` s after ignition to burnout, with the
/// locked fraction and RMS in the detail.
fn firing_max(ctx: &Ctx, a: &Args) -> Result<Sim> {
    firing_max_of(ctx, a.str("scenario")?, a.f64("after")?)
}

fn firing_max_of(ctx: &Ctx, name: &str, after: f64) -> Result<Sim> {
    let r = ctx.run(name, &[])?;
    let (t0, t1) = burn_window(&r.0, &r.1)?;
    let (max, rms) = mass_error(&r.1, t0 + after, t1)?;
    let lk = locked_fraction(&r.1, t0, t1)?;
    num(
        max,
        format!(
            "{name}: {after} s after ignition to burnout: max {max:.3} %, RMS {rms:.3} %; locked {:.1} % of the burn",
            lk * 100.0
        ),
    )
}

fn firing_2dof_mode1_locked(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let r = ctx.run("live-firing", &[])?;
    let (t0, t1) = burn_window(&r.0, &r.1)?;
    let lk = locked_fraction(&r.1, t0, t1)?;
    boolean(
        lk == 1.0,
        format!("live-firing: locked {:.1} % of the burn", lk * 100.0),
    )
}

/// The worst 90° lock-point mass error of the frozen A10 coefficients over
/// [t0 + 15 s, burnout], once a second (the explanation of Fig. 21).
fn lock_point_worst(t_ign: f64, t_burn: f64) -> String {
    use fmu_stand::dynamics::{coefficients, lock_points};
    let mut p = fmu_stand::StandParams::DEFAULT;
    p.dof = fmu_stand::params::Dof::Two;
    p.t_ignition = t_ign;
    p.t_burn = t_burn;
    let mut worst = 0.0f64;
    for i in 15..=t_burn as i64 {
        let t = t_ign + i as f64;
        let c = coefficients(&p, t);
        for w in lock_points(&c, p.l_front, p.l_rear, 2.0 * PI * 9.0, 2.0 * PI * 19.0) {
            let e = (p.k / (w * w) / c.mass - 1.0) * 100.0;
            if e.abs() > worst.abs() {
                worst = e;
            }
        }
    }
    format!("; the stand's own 90° lock points (fmu_stand::dynamics::lock_points, frozen A10 coefficients with the default coupling ramp) are up to {worst:+.2} % off the true mass there")
}

fn firing_2dof_after_15(ctx: &Ctx, a: &Args) -> Result<Sim> {
    let name = a.str("scenario")?;
    let r = ctx.run(name, &[])?;
    let (t0, t1) = burn_window(&r.0, &r.1)?;
    let sim = firing_max_of(ctx, name, 15.0)?;
    Ok(Sim {
        detail: sim.detail + &lock_point_worst(t0, t1 - t0),
        ..sim
    })
}

/// Mode 3 (which holds the 90° point) on the 2-DOF firing with the static
/// coupling held at 7e5 lbf: the mass error `after` s after ignition.
fn lock_point_7e5(ctx: &Ctx, a: &Args) -> Result<Sim> {
    let after = a.f64("after")?;
    let set = format!("stand.lrkr_minus_lfkf_burnout={}", 7.0e5 * LBF);
    let r = ctx.run("live-firing-mode3", &[&set])?;
    let (t0, _) = burn_window(&r.0, &r.1)?;
    let rec = &r.1;
    let (est, truth) = (col(rec, "controller.mass")?, col(rec, "stand.mass")?);
    let k = rec
        .time
        .partition_point(|&t| t < t0 + after)
        .min(rec.time.len() - 1);
    let e = (est[k] - truth[k]) / truth[k] * 100.0;
    num(
        e,
        format!("live-firing-mode3, coupling 7e5 lbf throughout: mass error {e:+.2} % at {after} s after ignition (REFERENCE A10 computes +2.1 % at 0 s, −0.4 % at 60 s)"),
    )
}

/// live-firing-mode3 with the eq (52) pitch correction (fmu-controller's
/// option), given the stand's ignition J, K_θ and coupling and its arms,
/// the front and rear sensors connected.
fn eq52_run(ctx: &Ctx) -> Result<Run> {
    ctx.run_built("live-firing-mode3 + eq (52)", || {
        let mut s = Scenario::builtin("live-firing-mode3")
            .ok_or_else(|| anyhow!("no built-in scenario live-firing-mode3"))??;
        let p = fmu_stand::StandParams::DEFAULT;
        for o in [
            "controller.pitch_correction=true".to_string(),
            format!("controller.pitch_inertia={}", p.two_dof.inertia_pitch.live),
            format!("controller.k_pitch={}", p.two_dof.k_pitch),
            format!("controller.k_coupling={}", p.two_dof.lrkr_minus_lfkf.live),
            format!("controller.l_front={}", p.l_front),
            format!("controller.l_rear={}", p.l_rear),
        ] {
            s.apply_override(&o)?;
        }
        for v in ["z_front", "z_rear"] {
            s.connections.push(crate::scenario::ConnectionSpec {
                from: format!("stand.{v}"),
                to: format!("controller.{v}"),
            });
        }
        Ok(s)
    })
}

/// Mean mass error [%] over [t0, t1].
fn mean_error(rec: &Recording, t0: f64, t1: f64) -> Result<f64> {
    let (est, truth) = (col(rec, "controller.mass")?, col(rec, "stand.mass")?);
    let idx = indices(rec, t0, t1);
    if idx.is_empty() {
        bail!("no samples in [{t0}, {t1}]");
    }
    Ok(idx
        .iter()
        .map(|&k| (est[k] / truth[k] - 1.0) * 100.0)
        .sum::<f64>()
        / idx.len() as f64)
}

/// The size of the eq (52) correction in the first second after ignition
/// (where the supplied constants are the stand's): K/ωn² error minus the
/// corrected error.
fn eq52_correction_at_ignition(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let plain = ctx.run("live-firing-mode3", &[])?;
    let corrected = eq52_run(ctx)?;
    let (t0, _) = burn_window(&plain.0, &plain.1)?;
    let a = mean_error(&plain.1, t0, t0 + 1.0)?;
    let b = mean_error(&corrected.1, t0, t0 + 1.0)?;
    num(
        a - b,
        format!("first second after ignition, mean mass error: K/ωn² {a:+.3} %, eq (52) with the stand's ignition J, K_θ and coupling {b:+.3} %"),
    )
}

// ------------------------------------------------------ jetavator

/// The jetavator run against the same scenario with the jetavator force
/// zero, from 5 s (2 s after the jetavator starts): (z ratio, locked
/// fraction, mass error, mass error without).
fn jetavator(ctx: &Ctx, name: &str) -> Result<(f64, f64, f64, f64)> {
    let with = ctx.run(name, &[])?;
    let without = ctx.run(name, &["stand.jetavator_amplitude=0"])?;
    jet_figures(&with, &without)
}

/// The mode-3 jetavator scenario `base` run with the operational system's
/// identification mode instead (controller.mode = 4, its extra inputs
/// connected as in live-firing-mode4: z_front, z_rear, the measured force,
/// the probe into force_external), with and without the jetavator.
fn jetavator_mode4(ctx: &Ctx, base: &str) -> Result<(f64, f64, f64, f64)> {
    let build = |zero: bool| {
        move || -> Result<Scenario> {
            let mut s =
                Scenario::builtin(base).ok_or_else(|| anyhow!("no built-in scenario {base}"))??;
            s.apply_override("controller.mode=4")?;
            if zero {
                s.apply_override("stand.jetavator_amplitude=0")?;
            }
            for (from, to) in [
                ("stand.z_front", "controller.z_front"),
                ("stand.z_rear", "controller.z_rear"),
                ("stand.force", "controller.force"),
                ("controller.probe_force", "stand.force_external"),
            ] {
                s.connections.push(crate::scenario::ConnectionSpec {
                    from: from.into(),
                    to: to.into(),
                });
            }
            Ok(s)
        }
    };
    let with = ctx.run_built(&format!("{base} controller.mode=4"), build(false))?;
    let without = ctx.run_built(
        &format!("{base} controller.mode=4 stand.jetavator_amplitude=0"),
        build(true),
    )?;
    jet_figures(&with, &without)
}

/// (z ratio, locked fraction, mass error, mass error without) of a
/// jetavator run against the same run without the jetavator, from 5 s.
fn jet_figures(with: &Run, without: &Run) -> Result<(f64, f64, f64, f64)> {
    let stop = with.0.stop_s;
    let ratio =
        max_abs(&with.1, "stand.z", 5.0, stop)? / max_abs(&without.1, "stand.z", 5.0, stop)?;
    let lk = locked_fraction(&with.1, 3.0, stop)?;
    let (e, _) = mass_error(&with.1, 5.0, stop)?;
    let (e0, _) = mass_error(&without.1, 5.0, stop)?;
    Ok((ratio, lk, e, e0))
}

/// "Unaffected" (A11): locked and the max mass error at most 1 % of mass
/// worse than without the jetavator (A8: 1 % changes detectable).
fn unaffected(ctx: &Ctx, name: &str, extra: &str) -> Result<Sim> {
    unaffected_by(name, jetavator(ctx, name)?, extra)
}

fn unaffected_by(name: &str, figures: (f64, f64, f64, f64), extra: &str) -> Result<Sim> {
    let (ratio, lk, e, e0) = figures;
    boolean(
        lk == 1.0 && e <= e0 + 1.0,
        format!(
            "{name}: locked {:.1} %, max mass error {e:.2} % (without the jetavator {e0:.2} %), max |z| ×{ratio:.2}{extra}",
            lk * 100.0
        ),
    )
}

/// "Unstable" (A11): the displacement dominated by the jetavator, max |z|
/// at least `factor` × that without.
fn builds_up(ctx: &Ctx, name: &str, factor: f64) -> Result<Sim> {
    builds_up_by(name, jetavator(ctx, name)?, factor)
}

fn builds_up_by(name: &str, figures: (f64, f64, f64, f64), factor: f64) -> Result<Sim> {
    let (ratio, lk, e, _) = figures;
    boolean(
        ratio >= factor,
        format!(
            "{name}: max |z| ×{ratio:.2} of the run without the jetavator (criterion ×{factor}); locked {:.1} %, max mass error {e:.2} %",
            lk * 100.0
        ),
    )
}

/// The triangle wave's harmonics near the live fn: amplitude 8A/(π²n²) of
/// the odd harmonics n of 2 cps.
fn triangle_harmonics() -> String {
    let a = 10_000.0;
    let fn_live = fmu_stand::params::OMEGA_LIVE / (2.0 * PI);
    let h = [3.0, 5.0, 7.0]
        .iter()
        .map(|n: &f64| format!("{:.0} cps {:.0} lb", 2.0 * n, 8.0 * a / (PI * PI * n * n)))
        .collect::<Vec<_>>()
        .join(", ");
    format!("; odd harmonics of the 10,000 lb triangle: {h}; the live fn of this no-burn scenario is {fn_live:.2} cps, 206 lb of shaker force at 16.88 cps")
}

/// [`unaffected`] for `scenario`, with the triangle's harmonics in the
/// detail if `harmonics`.
fn jet_unaffected(ctx: &Ctx, a: &Args) -> Result<Sim> {
    unaffected(ctx, a.str("scenario")?, &jet_extra(a)?)
}

/// [`builds_up`] for `scenario` by `factor`.
fn jet_builds_up(ctx: &Ctx, a: &Args) -> Result<Sim> {
    builds_up(ctx, a.str("scenario")?, a.f64("factor")?)
}

fn jet_extra(a: &Args) -> Result<String> {
    Ok(if a.bool_or("harmonics", false)? {
        triangle_harmonics()
    } else {
        String::new()
    })
}

fn jet_mode4_unaffected(ctx: &Ctx, a: &Args) -> Result<Sim> {
    let (base, extra) = (a.str("scenario")?, jet_extra(a)?);
    let name = format!("{base} with controller.mode=4");
    unaffected_by(&name, jetavator_mode4(ctx, base)?, &extra)
}

// ------------------------------------------------------ Part B

/// The recording's communication step [s].
fn step_of(rec: &Recording) -> f64 {
    rec.time[1] - rec.time[0]
}

/// The least-damped root of one single-loop pair of `run`.
fn single_loop_mode(rec: &Recording, plant: &str, servo_states: usize) -> Result<(Root, String)> {
    let y: Vec<f64> = col(rec, &format!("{plant}.theta"))?
        .iter()
        .step_by(10)
        .copied()
        .collect();
    let roots = identify(&y, step_of(rec) * 10.0, 4 + servo_states);
    let m = least_damped(&roots).ok_or_else(|| anyhow!("{plant}: no oscillatory root"))?;
    let d = format!(
        "{plant}: identified from θ (Prony): ζ {:.3}, ωn {:.3} rad/s; roots {}",
        m.zeta(),
        m.wn(),
        fmt_roots(&roots)
    );
    Ok((m, d))
}

/// The least-damped root of single-loop-servo's `plant` (with
/// `servo_states` servo states): its `value` (zeta | wn).
fn single_loop(ctx: &Ctx, a: &Args) -> Result<Sim> {
    let r = ctx.run("single-loop-servo", &[])?;
    let (m, d) = single_loop_mode(&r.1, a.str("plant")?, a.usize("servo_states")?)?;
    num(root_value(&m, a.str("value")?)?, d)
}

/// ζ or ωn of a root, as `value` names it.
fn root_value(m: &Root, value: &str) -> Result<f64> {
    Ok(match value {
        "zeta" => m.zeta(),
        "wn" => m.wn(),
        other => bail!("value \"{other}\": zeta or wn"),
    })
}

/// [`onset`] of `plant`'s servo frequency, bracketed around `at`.
fn servo_onset(ctx: &Ctx, a: &Args) -> Result<Sim> {
    onset(
        ctx,
        a.str("plant")?,
        "servo_frequency",
        a.usize("servo_states")?,
        a.f64("at")?,
    )
}

/// The instability onset of a servo bracketed: unstable at 5 % below the
/// report's value, stable 5 % above.
fn onset(ctx: &Ctx, plant: &str, var: &str, states: usize, at: f64) -> Result<Sim> {
    let mut z = Vec::new();
    for f in [0.95 * at, 1.05 * at] {
        let set = format!("{plant}.{var}={f}");
        let r = ctx.run("single-loop-servo", &[&set])?;
        z.push((f, single_loop_mode(&r.1, plant, states)?.0.zeta()));
    }
    boolean(
        z[0].1 < 0.0 && z[1].1 > 0.0,
        format!(
            "{plant}: ζ {:+.4} at {:.3} rad/s, {:+.4} at {:.3} rad/s",
            z[0].1, z[0].0, z[1].1, z[1].0
        ),
    )
}

/// The samples of `name` from `t0` on, every `every` points.
fn tail(rec: &Recording, name: &str, t0: f64, every: usize) -> Result<Vec<f64>> {
    let y = col(rec, name)?;
    Ok((0..rec.time.len())
        .filter(|&k| rec.time[k] >= t0 - 1e-9)
        .step_by(every)
        .map(|k| y[k])
        .collect())
}

/// The least-damped oscillatory root of `name` from `t0` on with ωn in
/// `band` [rad/s] (order 8, as tests/lunar_e2e.rs).
fn mode_in_band(rec: &Recording, name: &str, t0: f64, band: (f64, f64)) -> Result<(Root, String)> {
    let every = 20;
    let y = tail(rec, name, t0, every)?;
    let roots = identify(&y, step_of(rec) * every as f64, 8);
    let m = roots
        .iter()
        .filter(|r| r.im > 1e-6 && r.wn() > band.0 && r.wn() < band.1)
        .min_by(|a, b| a.zeta().total_cmp(&b.zeta()))
        .copied()
        .ok_or_else(|| anyhow!("{name}: no root in {band:?}: {}", fmt_roots(&roots)))?;
    let d = format!(
        "{name}: ωn {:.3} rad/s, ζ {:.3}, period 2π/ωn {:.2} s (Prony, roots {})",
        m.wn(),
        m.zeta(),
        2.0 * PI / m.wn(),
        fmt_roots(&roots)
    );
    Ok((m, d))
}

/// The period of the least-damped mode of `signal` of `scenario` from
/// `from` s on, ωn in 0.3-4 rad/s.
fn period_of(ctx: &Ctx, a: &Args) -> Result<Sim> {
    let (scenario, var, t0) = (a.str("scenario")?, a.str("signal")?, a.f64("from")?);
    let r = ctx.run(scenario, &[])?;
    let (m, d) = mode_in_band(&r.1, var, t0, (0.3, 4.0))?;
    num(2.0 * PI / m.wn(), d)
}

/// The least-damped mode of `signal` of `scenario` from `from` s on with ωn
/// in `band` [rad/s]: its `value` (zeta | wn).
fn identified_mode(ctx: &Ctx, a: &Args) -> Result<Sim> {
    let r = ctx.run(a.str("scenario")?, &[])?;
    let (m, d) = mode_in_band(&r.1, a.str("signal")?, a.f64("from")?, a.pair("band")?)?;
    num(root_value(&m, a.str("value")?)?, d)
}

/// The first two cable modes and their Lagrange coefficients as fmu-lunar
/// computes them from the cable data (closed-form integrals of the
/// kinetic and strain energies, `fmu_lunar::cable`).
fn cable_modes() -> fmu_lunar::cable::CableModes {
    let data = fmu_lunar::facility::cable_data(&fmu_lunar::LunarParams::DEFAULT);
    fmu_lunar::cable::CableModes::new(&data, 2)
}

fn b_cable_second_mode_eq_b3(_: &Ctx, _: &Args) -> Result<Sim> {
    let m = cable_modes();
    num(
        m.omega[1],
        format!("(B3)'s second root: k2 = {:.5} /ft, ω2 = k2 a", m.k[1] * FT),
    )
}

/// The (B4)-(B6) `coefficient` from `cable_modes`, in the report's units.
fn cable_coefficient(_: &Ctx, a: &Args) -> Result<Sim> {
    use fmu_lunar::cable::CableModes;
    type Pick = fn(&CableModes) -> f64;
    let (value, unit, built): (Pick, f64, &str) = match a.str("coefficient")? {
        "added_mass" => (|m| m.added_mass, SLUG, "cable + whiffletree mass on xB"),
        "x_phi" => (|m| m.added_x_phi, SLUG_FT, "cable + whiffletree x-φ coupling"),
        "phi_phi" => (
            |m| m.added_phi_phi,
            SLUG_FT * FT,
            "cable + whiffletree φ-φ inertia",
        ),
        "x_h1" => (|m| m.x_h[0], SLUG, "x-h1 coupling"),
        "phi_h1" => (|m| m.phi_h[0], SLUG_FT, "φ-h1 coupling"),
        "h1_h1" => (|m| m.h_h[0][0], SLUG, "modal mass of h1"),
        "h1_stiffness" => (
            |m| m.stiffness[0][0],
            LBF / FT,
            "modal stiffness of h1 (strain energy: Rayleigh's M ω²)",
        ),
        other => bail!("coefficient \"{other}\": added_mass, x_phi, phi_phi, x_h1, phi_h1, h1_h1 or h1_stiffness"),
    };
    cable_coefficient_of(value, unit, built)
}

/// A (B4)-(B6) coefficient from `cable_modes`, in the report's units.
fn cable_coefficient_of(
    value: impl Fn(&fmu_lunar::cable::CableModes) -> f64,
    unit: f64,
    built: &str,
) -> Result<Sim> {
    let m = cable_modes();
    num(
        value(&m) / unit,
        format!(
            "{built}, at k1 = {:.5} /ft (the report: k = 0.015, sin 3 rounded to 0.139)",
            m.k[0] * FT
        ),
    )
}

const SLUG_FT: f64 = SLUG * FT;

/// The first root of (B3), (−m_w k² a² + T/d) tan(k l') = −T k, with the
/// printed data (m_w 6.2 slug, w' 0.8 lb/ft, T 8340 lb, l' 200 ft, d 6 ft):
/// ωn = k a, a² = T/(w'/g).
fn b_cable_first_mode_eq_b3(_: &Ctx, _: &Args) -> Result<Sim> {
    let (mw, w1, t, l, d, g): (f64, f64, f64, f64, f64, f64) = (6.2, 0.8, 8340.0, 200.0, 6.0, 32.2);
    let a = (t / (w1 / g)).sqrt();
    let f = |k: f64| (-mw * k * k * a * a + t / d) * (k * l).tan() + t * k;
    // The first branch of tan with a sign change: k l' in (π/2, π).
    let (mut lo, mut hi) = (PI / 2.0 / l + 1e-9, PI / l - 1e-9);
    if f(lo) * f(hi) > 0.0 {
        bail!("(B3): no root with k l' in (π/2, π)");
    }
    for _ in 0..100 {
        let m = 0.5 * (lo + hi);
        if f(lo) * f(m) <= 0.0 {
            hi = m;
        } else {
            lo = m;
        }
    }
    let k = 0.5 * (lo + hi);
    num(
        k * a,
        format!("(B3) with the printed data: k = {k:.5} /ft, a = {a:.1} ft/s"),
    )
}

/// Eq (7): ωh = Dm √(β/(V JL)) with the printed constants.
fn b_omega_h_eq7(_: &Ctx, _: &Args) -> Result<Sim> {
    let (dm, beta, v, jl): (f64, f64, f64, f64) = (28.0, 1e5, 600.0, 3050.0);
    let w = dm * (beta / (v * jl)).sqrt();
    num(
        w,
        "Dm = 28 in³/rad, β = 1e5 psi, V = 600 in³, JL = 3050 in-lb-s²",
    )
}

/// Inner loop: s(s+0.5)(s+p)² + 0.5 Kp (1 + T s), PilotModel's constants
/// with eq (8)'s vehicle; the least-damped pair.
fn inner_loop() -> Result<(Complex<f64>, String)> {
    use fmu_pilot::params::{INNER_GAIN, INNER_LEAD, INNER_POLE};
    let p = padd(
        &product(&[
            &[1.0, 0.0],
            &[1.0, 0.5],
            &[1.0, INNER_POLE],
            &[1.0, INNER_POLE],
        ]),
        &pscale(&[INNER_LEAD, 1.0], 0.5 * INNER_GAIN),
    );
    let rs = roots(&p);
    let r = rs
        .iter()
        .filter(|r| r.im > 1e-9)
        .min_by(|a, b| zeta_of(**a).total_cmp(&zeta_of(**b)))
        .copied()
        .ok_or_else(|| anyhow!("inner loop: no complex pair"))?;
    Ok((
        r,
        format!(
            "roots of s(s+0.5)(s+{INNER_POLE})² + 0.5·{INNER_GAIN}(1+{INNER_LEAD}s): {}",
            fmt_cs(&rs)
        ),
    ))
}

/// The inner loop's complex root: its `value` (wn | zeta).
fn inner_loop_root(_: &Ctx, a: &Args) -> Result<Sim> {
    let (r, d) = inner_loop()?;
    let v = match a.str("value")? {
        "wn" => r.norm(),
        "zeta" => zeta_of(r),
        other => bail!("value \"{other}\": wn or zeta"),
    };
    num(v, d)
}

/// The whole translation loop in free flight: D1 s² + N1 (s² + 5.36 Kx
/// (1 + Tx s)) with N1/D1 the inner pilot × vehicle; its real roots.
fn outer_real_roots() -> Result<(Vec<f64>, String)> {
    use fmu_pilot::params::{INNER_GAIN, INNER_LEAD, INNER_POLE, OUTER_GAIN, OUTER_LEAD};
    let kx = OUTER_GAIN * FT; // rad/ft
    let d1 = product(&[
        &[1.0, 0.0],
        &[1.0, 0.5],
        &[1.0, INNER_POLE],
        &[1.0, INNER_POLE],
    ]);
    let n1 = pscale(&[INNER_LEAD, 1.0], 0.5 * INNER_GAIN);
    let outer = padd(&[1.0, 0.0, 0.0], &pscale(&[OUTER_LEAD, 1.0], 5.36 * kx));
    let p = padd(&pmul(&d1, &[1.0, 0.0, 0.0]), &pmul(&n1, &outer));
    let rs = roots(&p);
    let mut real: Vec<f64> = rs
        .iter()
        .filter(|r| r.im.abs() < 1e-9 && r.re > -1.0)
        .map(|r| r.re)
        .collect();
    real.sort_by(|a, b| b.total_cmp(a));
    if real.len() != 2 {
        bail!("translation loop: roots {}", fmt_cs(&rs));
    }
    Ok((
        real,
        format!(
            "roots with Kx = {kx:.4} rad/ft, Tx = {OUTER_LEAD} s: {}",
            fmt_cs(&rs)
        ),
    ))
}

/// One of the translation loop's real roots: `root` slow | fast.
fn outer_real_root(_: &Ctx, a: &Args) -> Result<Sim> {
    let (r, d) = outer_real_roots()?;
    let k = match a.str("root")? {
        "slow" => 0,
        "fast" => 1,
        other => bail!("root \"{other}\": slow or fast"),
    };
    num(r[k], d)
}

/// Peak-to-peak of `name` over [t0, t1].
fn swing(rec: &Recording, name: &str, t0: f64, t1: f64) -> Result<f64> {
    let y = col(rec, name)?;
    let w: Vec<f64> = indices(rec, t0, t1).into_iter().map(|k| y[k]).collect();
    let hi = w.iter().copied().fold(f64::MIN, f64::max);
    let lo = w.iter().copied().fold(f64::MAX, f64::min);
    Ok(hi - lo)
}

fn fig4_ratio(ctx: &Ctx, inst: &str) -> Result<(f64, String)> {
    let r = ctx.run("lunar-cable-mode", &[])?;
    let name = format!("{inst}.cable_mode_1");
    let (a, b) = (
        swing(&r.1, &name, 5.0, 10.0)?,
        swing(&r.1, &name, 15.0, 20.0)?,
    );
    Ok((
        b / a,
        format!(
            "{inst}: first cable mode swing 5-10 s {a:.3e} m, 15-20 s {b:.3e} m, ratio {:.2}",
            b / a
        ),
    ))
}

fn b_fig4_high_gain_grows(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let (q, d) = fig4_ratio(ctx, "high_gain")?;
    boolean(q > 1.5, d + " (grows: ratio > 1.5)")
}
fn b_fig4_low_gain_decays(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let (q, d) = fig4_ratio(ctx, "low_gain")?;
    boolean(q < 1.0, d + " (decays: ratio < 1)")
}

const STEP_225_FT: f64 = 225.0 * FT;

/// (t90 [s], overshoot [%], max |x − x_free| [ft]) of one translation.
fn translation(rec: &Recording, vehicle: &str) -> Result<(f64, f64, f64)> {
    let x = col(rec, &format!("{vehicle}.x"))?;
    let free = col(rec, "free.x")?;
    let t90 = x
        .iter()
        .position(|v| *v >= 0.9 * STEP_225_FT)
        .map_or(f64::NAN, |k| rec.time[k]);
    let over = (x.iter().copied().fold(f64::MIN, f64::max) / STEP_225_FT - 1.0) * 100.0;
    let off = x
        .iter()
        .zip(free)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / FT;
    Ok((t90, over, off))
}

fn translations(rec: &Recording) -> Result<String> {
    let mut s = Vec::new();
    for v in ["free", "high", "low"] {
        let (t90, over, off) = translation(rec, v)?;
        s.push(format!(
            "{v}: 90 % at {t90:.2} s, overshoot {over:.2} %, max |x − x_free| {off:.2} ft"
        ));
    }
    Ok(s.join("; "))
}

fn b_fig6_free_t90(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let r = ctx.run("lunar-translation", &[])?;
    let (t90, ..) = translation(&r.1, "free")?;
    num(t90, translations(&r.1)?)
}

/// Fig. 6's low-gain simulator: unstable (the swing of the last 20 s larger
/// than that of the 20 s before, the vehicle not settling on the mark).
fn b_fig6_low_gain_unstable(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let r = ctx.run("lunar-translation", &[])?;
    let stop = r.0.stop_s;
    let a = swing(&r.1, "low.theta", stop - 40.0, stop - 20.0)?;
    let b = swing(&r.1, "low.theta", stop - 20.0, stop)?;
    boolean(
        b > a && b > 0.01,
        format!(
            "low gain: pitch swing {:.3}° over {:.0}-{:.0} s, {:.3}° over the last 20 s; {}",
            a.to_degrees(),
            stop - 40.0,
            stop - 20.0,
            b.to_degrees(),
            translations(&r.1)?
        ),
    )
}

fn b_fig5_stable_with_cable_modes(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let r = ctx.run(
        "lunar-thrust-impulse",
        &["p157.cable_modes=2", "p250.cable_modes=2"],
    )?;
    let unstable: Vec<&String> =
        r.0.warnings
            .iter()
            .filter(|w| w.contains("unstable on its own"))
            .collect();
    let detail = if unstable.is_empty() {
        "no warning: both facilities stable on their own".to_owned()
    } else {
        unstable
            .iter()
            .map(|w| w.as_str())
            .collect::<Vec<_>>()
            .join("; ")
    };
    boolean(unstable.is_empty(), detail)
}

fn b_fig11_free_t90(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let r = ctx.run("lunar-translation-iterated", &[])?;
    let (t90, ..) = translation(&r.1, "free")?;
    num(t90, translations(&r.1)?)
}

fn b_fig11_low_gain_worse(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let r = ctx.run("lunar-translation-iterated", &[])?;
    let (_, high, _) = translation(&r.1, "high")?;
    let (_, low, _) = translation(&r.1, "low")?;
    let (_, free, _) = translation(&r.1, "free")?;
    boolean(
        low > high && low > free,
        format!("overshoot: low gain {low:.2} %, high gain {high:.2} %, free flight {free:.2} %"),
    )
}

// ------------------------------------------------------ Figs 24/25: 2-DOF steps

/// Mean drive frequency over the last 2 s of `name` with `overrides` [Hz]
/// (where the loop holds the stand: on the 1-DOF stand mode 3's is fn).
fn lock_frequency(ctx: &Ctx, name: &str, overrides: &[&str]) -> Result<f64> {
    let r = ctx.run(name, overrides)?;
    let (s, rec) = (&r.0, &r.1);
    let w = col(rec, "stand.drive_speed")?;
    let idx = indices(rec, s.stop_s - 2.0, s.stop_s);
    if idx.is_empty() {
        bail!("{name}: no samples in the last 2 s");
    }
    Ok(idx.iter().map(|&k| w[k]).sum::<f64>() / idx.len() as f64 / (2.0 * PI))
}

/// Where the 2-DOF run `name` settles against fn, and the stand's own 90°
/// lock points (`fmu_stand::dynamics::lock_points` with the scenario's
/// coefficients): the explanation of the 2-DOF step rows.
fn lock_note(ctx: &Ctx, name: &str) -> Result<String> {
    use fmu_stand::dynamics::{coefficients, lock_points};
    let f = lock_frequency(ctx, name, &[])?;
    let r = ctx.run(name, &[])?;
    let wn = col(&r.1, "stand.omega_n")?
        .last()
        .copied()
        .ok_or_else(|| anyhow!("empty"))?;
    let fn1 = wn / (2.0 * PI);
    let s = Scenario::builtin(name).ok_or_else(|| anyhow!("no built-in scenario {name}"))??;
    let t_ign = s
        .instances
        .iter()
        .find(|i| i.name == "stand")
        .and_then(|i| i.parameters.get("t_ignition"))
        .and_then(toml::Value::as_float)
        .ok_or_else(|| anyhow!("{name}: no stand.t_ignition"))?;
    let mut p = fmu_stand::StandParams::DEFAULT;
    p.dof = fmu_stand::params::Dof::Two;
    p.t_ignition = t_ign;
    let c = coefficients(&p, 0.0);
    let pts = lock_points(&c, p.l_front, p.l_rear, 2.0 * PI * 9.0, 2.0 * PI * 19.0)
        .iter()
        .map(|w| {
            format!(
                "{:.3} Hz ({:+.2} % of fn, mass error {:+.2} %)",
                w / (2.0 * PI),
                (w / wn - 1.0) * 100.0,
                (p.k / (w * w) / c.mass - 1.0) * 100.0
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    Ok(format!(
        "; mean drive frequency over the last 2 s {f:.3} Hz, {:+.2} % of the 1-DOF fn {fn1:.3} Hz; the stand's own 90° lock points (frozen A10 coefficients, default coupling): {pts}",
        (f / fn1 - 1.0) * 100.0
    ))
}

fn lock_2dof(ctx: &Ctx, a: &Args) -> Result<Sim> {
    let name = a.str("scenario")?;
    let f = lock_frequency(ctx, name, &[])?;
    num(f, format!("{name}{}", lock_note(ctx, name)?))
}

/// `step_figures` of a 2-DOF run, the detail with [`lock_note`].
fn step2_figures(ctx: &Ctx, name: &str) -> Result<(f64, f64, f64, f64, String)> {
    let (p, s, hz, a, d) = step_figures(ctx, name)?;
    Ok((p, s, hz, a, d + &lock_note(ctx, name)?))
}

/// [`step_figure`] of a 2-DOF run, the detail with [`lock_note`].
fn step2_figure(ctx: &Ctx, a: &Args) -> Result<Sim> {
    let (v, d) = pick_step_figure(step2_figures(ctx, a.str("scenario")?)?, a.str("figure")?)?;
    num(v, d)
}

/// Mode 2 (relay with sampling) on the 2-DOF carcass step: the measured
/// limit cycle.
fn step2_carcass_mode2_limit_cycle(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let r = ctx.run("step-response-carcass-2dof", &["controller.mode=2"])?;
    let m = &r.0.metrics;
    let f = m
        .limit_cycle_frequency_hz
        .ok_or_else(|| anyhow!("no limit cycle measured"))?;
    num(
        f,
        format!(
            "step-response-carcass-2dof, controller.mode=2: steady oscillation ±{:.3} % of fn at {f:.2} Hz; settling to 1 % {:.2} s",
            m.limit_cycle_amplitude_pct.unwrap_or(f64::NAN),
            m.settling_time_s.unwrap_or(f64::NAN)
        ),
    )
}

// ------------------------------------------------------ Part B: eqs (3)/(6)

/// The bridge/vehicle system of eqs (1)-(2), or (4)-(5) with the force
/// gains Kφ, Kφ', as printed (restoring force mV g φ), SI: its
/// characteristic polynomial as the determinant of the 2×2 polynomial
/// matrix in s, [[(mB+mV)s² − Kφ' s − Kφ ... ]] written out entry by entry,
/// and the nonzero roots (companion matrix).
fn bridge_determinant(mb: f64, k_phi: f64, k_phi_rate: f64) -> (Poly, Vec<Complex<f64>>) {
    use fmu_lunar::params::{CABLE_LENGTH_DEFAULT as L, G, VEHICLE_MASS_DEFAULT as MV};
    // Rows: eq (4) [xB, φ], eq (2) [xB, φ].
    let a11 = [mb + MV, 0.0, 0.0];
    let a12 = [MV * L, -k_phi_rate, -k_phi];
    let a21 = [MV * L, 0.0, 0.0];
    let a22 = [MV * L * L, 0.0, MV * G * L];
    let det = padd(&pmul(&a11, &a22), &pscale(&pmul(&a12, &a21), -1.0));
    let rs = roots(&det)
        .into_iter()
        .filter(|r| r.norm() > 1e-9)
        .collect();
    (det, rs)
}

/// ωn of the oscillatory pair of a determinant's roots.
fn pair_wn(rs: &[Complex<f64>]) -> Result<Complex<f64>> {
    rs.iter()
        .find(|r| r.im > 1e-9)
        .copied()
        .ok_or_else(|| anyhow!("no oscillatory root: {}", fmt_cs(rs)))
}

/// Eq (3): the free bridge (no drive force) with fmu-lunar's bridge mass,
/// beside the fixed-pivot pendulum √(g/l) and the range of mB.
fn b_eq3_free_pivot(_: &Ctx, _: &Args) -> Result<Sim> {
    use fmu_lunar::params::{BRIDGE_MASS_DEFAULT as MB, VEHICLE_MASS_DEFAULT as MV};
    let (_, rs) = bridge_determinant(MB, 0.0, 0.0);
    let w = pair_wn(&rs)?.norm();
    let range = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|k: &f64| {
            let (_, rs) = bridge_determinant(k * MV, 0.0, 0.0);
            pair_wn(&rs).map_or("?".into(), |r| format!("{:.4} at mB = {k} mV", r.norm()))
        })
        .collect::<Vec<_>>()
        .join(", ");
    num(
        w,
        format!(
            "roots of the (1)-(2) determinant with mB = {:.2} mV = {:.0} slug (fmu-lunar's), mV = {:.1} slug, l = 200 ft: {} → {w:.4} rad/s, period {:.2} s, {:+.1} % above √(g/l) = {:.4}; over mB: {range} rad/s",
            MB / MV,
            MB / fmi2::units::SLUG,
            MV / fmi2::units::SLUG,
            fmt_cs(&rs),
            2.0 * PI / w,
            (w / (fmu_lunar::params::G / fmu_lunar::params::CABLE_LENGTH_DEFAULT).sqrt() - 1.0)
                * 100.0,
            (fmu_lunar::params::G / fmu_lunar::params::CABLE_LENGTH_DEFAULT).sqrt()
        ),
    )
}

/// Eq (6) with fmu-lunar's drive gains for the design point (ωp, ζp) as
/// eq (4) force gains (Kφ = mB b − T, Kφ' = mB a: `LunarParams::force_gains`)
/// and its bridge mass.
fn eq6_at(_: &Ctx, a: &Args) -> Result<Sim> {
    let (wp, zp) = (a.f64("omega")?, a.f64("zeta")?);
    let mut p = fmu_lunar::LunarParams::DEFAULT;
    p.pendulum_frequency = wp;
    p.pendulum_damping = zp;
    let (k, kr) = p.force_gains();
    let (_, rs) = bridge_determinant(p.bridge_mass, k, kr);
    let r = pair_wn(&rs)?;
    let range = [1.0, 5.0, 10.0]
        .iter()
        .map(|f: &f64| {
            let mut q = p;
            q.bridge_mass = f * p.vehicle_mass;
            let (k, kr) = q.force_gains();
            let (_, rs) = bridge_determinant(q.bridge_mass, k, kr);
            pair_wn(&rs).map_or("?".into(), |r| format!("{:.4} at mB = {f} mV", r.norm()))
        })
        .collect::<Vec<_>>()
        .join(", ");
    num(
        r.norm(),
        format!(
            "design point {wp:.4} rad/s, ζ {zp}: Kφ = {:.0} lb/rad, Kφ' = {:.0} lb·s/rad (mB = 2 mV); roots of the (4)-(5) determinant {} → ωn {:.4} rad/s, ζ {:.3}; with the other bridge masses (the same design point): {range} rad/s",
            k / LBF,
            kr / LBF,
            fmt_cs(&rs),
            r.norm(),
            zeta_of(r)
        ),
    )
}

/// Eq (3)'s fixed-pivot limit (mB → ∞) simulated: lunar-thrust-impulse's
/// 1.57 rad/s instance with the stroker gains zero (ωp = √(T/(mV l)),
/// ζp = 0: a = b = 0), so the drive holds the bridge; 60 s; the pendulum
/// mode identified from the cable angle.
fn b_eq3_held_bridge(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let p = fmu_lunar::LunarParams::DEFAULT;
    let wp = (p.restoring_acceleration() / p.cable_length).sqrt();
    let r = ctx.run_built("lunar-thrust-impulse, bridge held", || {
        let mut s = Scenario::builtin("lunar-thrust-impulse")
            .ok_or_else(|| anyhow!("no built-in scenario lunar-thrust-impulse"))??;
        s.apply_override(&format!("p157.pendulum_frequency={wp}"))?;
        s.apply_override("p157.pendulum_damping=0")?;
        s.stop = 60.0;
        Ok(s)
    })?;
    let (m, d) = mode_in_band(&r.1, "p157.cable_angle", 3.0, (0.2, 1.0))?;
    num(
        m.wn(),
        format!("stroker gains zero (ωp = {wp:.4} rad/s, ζp = 0): {d}"),
    )
}

// ------------------------------------------------------ Part B: design chart

/// The lunar design chart: the runs of the shipped sweep
/// (sweeps/lunar-design-chart.toml, its grid and metrics) on all cores.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Pendulum frequencies [rad/s] and dampings of the grid.
    pub frequencies: Vec<f64>,
    pub dampings: Vec<f64>,
    /// [frequency][damping]: (worst deviation [ft], deviation growth,
    /// cable-angle growth); NaN where a run failed.
    pub cells: Vec<Vec<(f64, f64, f64)>>,
    pub failed: Vec<String>,
}

impl Chart {
    /// A run is stable when neither the deviation nor the cable angle grows
    /// over the last 30 s (the sweep's growth metrics ≤ 1).
    pub fn stable(&self, i: usize, j: usize) -> bool {
        let (_, g1, g2) = self.cells[i][j];
        g1 <= 1.0 && g2 <= 1.0
    }
}

fn chart(ctx: &Ctx) -> Result<Chart> {
    ctx.chart
        .get_or_init(|| build_chart().map_err(|e| format!("lunar-design-chart: {e:#}")))
        .clone()
        .map_err(|e| anyhow!(e))
}

/// One run of the chart: (worst deviation [ft], deviation growth,
/// cable-angle growth), or its error.
type ChartCell = std::result::Result<(f64, f64, f64), String>;

fn build_chart() -> Result<Chart> {
    use crate::sweep::{reduce, SweepSpec};
    use rayon::prelude::*;
    let spec = SweepSpec::resolve("lunar-design-chart")?;
    let base = spec.base_scenario()?;
    if spec.parameters.len() != 2 || spec.metrics.len() != 3 {
        bail!("expected 2 parameters and 3 metrics");
    }
    let grid = |k: usize| -> Result<Vec<f64>> {
        let p = &spec.parameters[k];
        let r = p
            .range
            .as_ref()
            .ok_or_else(|| anyhow!("{}: no range", p.name))?;
        let f = |v: &toml::Value| {
            v.as_float()
                .or_else(|| v.as_integer().map(|i| i as f64))
                .ok_or_else(|| anyhow!("{}: range is not numeric", p.name))
        };
        let (a, b) = (f(&r[0])?, f(&r[1])?);
        let n = p
            .points
            .filter(|&n| n >= 2)
            .ok_or_else(|| anyhow!("{}: needs `points` ≥ 2", p.name))?;
        Ok((0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect())
    };
    let (fs, zs) = (grid(0)?, grid(1)?);
    let jobs: Vec<(usize, usize)> = (0..fs.len())
        .flat_map(|i| (0..zs.len()).map(move |j| (i, j)))
        .collect();
    let results: Vec<(usize, usize, ChartCell)> = jobs
        .par_iter()
        .map(|&(i, j)| {
            let go = || -> Result<(f64, f64, f64)> {
                let mut s = base.clone();
                s.apply_override(&format!("{}={}", spec.parameters[0].name, fs[i]))?;
                s.apply_override(&format!("{}={}", spec.parameters[1].name, zs[j]))?;
                let (_, rec) = run_scenario_recorded(&s, &RunOptions::default())?;
                let m: Vec<f64> = spec
                    .metrics
                    .iter()
                    .map(|m| reduce(m, &rec).map(|v| v.unwrap_or(f64::NAN)))
                    .collect::<Result<_>>()?;
                Ok((m[0] / FT, m[1], m[2]))
            };
            (i, j, go().map_err(|e| format!("{e:#}")))
        })
        .collect();
    let mut cells = vec![vec![(f64::NAN, f64::NAN, f64::NAN); zs.len()]; fs.len()];
    let mut failed = Vec::new();
    for (i, j, r) in results {
        match r {
            Ok(v) => cells[i][j] = v,
            Err(e) => failed.push(format!("{} rad/s, ζ {}: {e}", fs[i], zs[j])),
        }
    }
    Ok(Chart {
        frequencies: fs,
        dampings: zs,
        cells,
        failed,
    })
}

/// The worst deviations at one damping, against frequency, as text.
fn chart_column(c: &Chart, j: usize) -> String {
    c.frequencies
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let (d, ..) = c.cells[i][j];
            let st = if c.stable(i, j) { "" } else { " (grows)" };
            format!("{f:.2}: {} ft{st}", fmt_num(d))
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// "Run the drive as fast as possible" (B5): at every damping of the
/// chart the worst deviation from free flight falls from one stable
/// frequency to the next higher one.
fn b_chart_deviation_falls(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let c = chart(ctx)?;
    if !c.failed.is_empty() {
        bail!("runs failed: {}", c.failed.join("; "));
    }
    let mut falls = true;
    let mut rises = Vec::new();
    for j in 0..c.dampings.len() {
        let stable: Vec<usize> = (0..c.frequencies.len())
            .filter(|&i| c.stable(i, j))
            .collect();
        for w in stable.windows(2) {
            if c.cells[w[1]][j].0 >= c.cells[w[0]][j].0 {
                falls = false;
                rises.push(format!(
                    "ζ {:.1}: {:.1} → {:.1} rad/s",
                    c.dampings[j], c.frequencies[w[0]], c.frequencies[w[1]]
                ));
            }
        }
    }
    let mid = c.dampings.len() / 2;
    boolean(
        falls,
        format!(
            "{}×{} grid ({} rad/s × ζ {}); worst deviation at ζ {:.1} against ωp: {}; rises between stable neighbours: {}",
            c.frequencies.len(),
            c.dampings.len(),
            fmt_list(&c.frequencies),
            fmt_list(&c.dampings),
            c.dampings[mid],
            chart_column(&c, mid),
            if rises.is_empty() { "none".into() } else { rises.join("; ") }
        ),
    )
}

fn fmt_list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.2}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The stability boundary of the chart: the highest grid frequency with
/// a stable run at some damping [rad/s]; the highest stable frequency at
/// each damping and the runs that grow in the detail.
fn b_chart_highest_stable(ctx: &Ctx, _: &Args) -> Result<Sim> {
    let c = chart(ctx)?;
    if !c.failed.is_empty() {
        bail!("runs failed: {}", c.failed.join("; "));
    }
    let nf = c.frequencies.len();
    let per_damping: Vec<(f64, Option<f64>)> = (0..c.dampings.len())
        .map(|j| {
            let top = (0..nf).rev().find(|&i| c.stable(i, j));
            (c.dampings[j], top.map(|i| c.frequencies[i]))
        })
        .collect();
    let highest = per_damping
        .iter()
        .filter_map(|p| p.1)
        .fold(f64::NAN, f64::max);
    let boundary = per_damping
        .iter()
        .map(|(z, f)| match f {
            Some(f) => format!("ζ {z:.1}: {f:.2}"),
            None => format!("ζ {z:.1}: none"),
        })
        .collect::<Vec<_>>()
        .join(", ");
    let unstable: Vec<String> = (0..nf)
        .flat_map(|i| (0..c.dampings.len()).map(move |j| (i, j)))
        .filter(|&(i, j)| !c.stable(i, j))
        .map(|(i, j)| {
            let (_, g1, g2) = c.cells[i][j];
            format!(
                "{:.2}/{:.1} ({}, {})",
                c.frequencies[i],
                c.dampings[j],
                fmt_num(g1),
                fmt_num(g2)
            )
        })
        .collect();
    num(
        highest,
        format!(
            "highest stable ωp at each damping [rad/s]: {boundary} (the chart's top is {:.2}); runs that grow, ωp/ζp (growth of max |x − x_free|, of the cable angle: 45-60 s against 30-45 s, above 1): {}",
            c.frequencies[nf - 1],
            if unstable.is_empty() { "none".into() } else { unstable.join(", ") }
        ),
    )
}

// ------------------------------------------------------ plots

fn series(
    rec: &Recording,
    x: &[f64],
    name: &str,
    f: impl Fn(f64) -> f64,
) -> Result<Vec<(f64, f64)>> {
    let y = col(rec, name)?;
    Ok(plot::thin(
        x.iter().zip(y).map(|(a, b)| (*a, f(*b))).collect(),
        1500,
    ))
}

/// The drive frequency's offset from fn, f/fn − 1 [%], of scenario `name`
/// with `overrides`, from half a second before the loop closes (the
/// drive's run-up to its open-loop speed is not part of the figures).
fn drive_offset_curve(ctx: &Ctx, name: &str, overrides: &[&str], label: &str) -> Result<Curve> {
    let r = ctx.run(name, overrides)?;
    let rec = &r.1;
    let f = col(rec, "stand.drive_speed")?;
    let wn = col(rec, "stand.omega_n")?;
    let t_close = r.0.metrics.window.0;
    let pts = indices(rec, t_close - 0.5, r.0.stop_s)
        .into_iter()
        .map(|k| (rec.time[k], (f[k] / wn[k] - 1.0) * 100.0))
        .collect();
    Ok(Curve {
        label: label.into(),
        points: plot::thin(pts, 1500),
    })
}

/// f/fn − 1 [%] against time for mode 1 and mode 3.
fn step_plot(ctx: &Ctx, mode1: &str, mode3: &str) -> Result<Figure> {
    let mut curves = Vec::new();
    for (name, label) in [
        (mode1, "mode 1 (1963 straight sampling)"),
        (mode3, "mode 3 (phase tracking)"),
    ] {
        curves.push(drive_offset_curve(ctx, name, &[], label)?);
    }
    Ok(Figure {
        x_label: "time [s]".into(),
        y_label: "drive frequency − fn [% of fn]".into(),
        curves,
    })
}

fn plot_step_live(ctx: &Ctx) -> Result<Figure> {
    step_plot(ctx, "step-response-live", "step-response-live-mode3")
}
fn plot_step_carcass(ctx: &Ctx) -> Result<Figure> {
    step_plot(ctx, "step-response-carcass", "step-response-carcass-mode3")
}

fn plot_live_firing(ctx: &Ctx) -> Result<Figure> {
    let mut curves = Vec::new();
    for (name, label) in [
        ("live-firing", "mode 1, 2-DOF (Fig. 21 replica)"),
        ("live-firing-mode3", "mode 3, 2-DOF"),
        ("live-firing-mode4", "mode 4, 2-DOF"),
        ("live-firing-1dof", "mode 1, 1-DOF"),
    ] {
        let r = ctx.run(name, &[])?;
        let rec = &r.1;
        let (t0, t1) = burn_window(&r.0, rec)?;
        let (est, truth) = (col(rec, "controller.mass")?, col(rec, "stand.mass")?);
        let pts = indices(rec, t0 + 1.0, t1)
            .into_iter()
            .map(|k| (rec.time[k] - t0, (est[k] / truth[k] - 1.0) * 100.0))
            .collect();
        curves.push(Curve {
            label: label.into(),
            points: plot::thin(pts, 1500),
        });
    }
    Ok(Figure {
        x_label: "time after ignition [s]".into(),
        y_label: "mass error [% of true mass]".into(),
        curves,
    })
}

fn plot_sweep_live_2dof(ctx: &Ctx) -> Result<Figure> {
    let r = ctx.run("frequency-sweep-live-2dof", &[])?;
    let rec = &r.1;
    let f: Vec<f64> = col(rec, "stand.drive_speed")?
        .iter()
        .map(|w| w / (2.0 * PI))
        .collect();
    let to_in = |z: f64| z / FT * 12.0;
    Ok(Figure {
        x_label: "drive frequency [cps]".into(),
        y_label: "displacement [in]".into(),
        curves: vec![
            Curve {
                label: "front".into(),
                points: series(rec, &f, "stand.z_front", to_in)?,
            },
            Curve {
                label: "rear".into(),
                points: series(rec, &f, "stand.z_rear", to_in)?,
            },
        ],
    })
}

fn plot_motor_lag(ctx: &Ctx) -> Result<Figure> {
    let mut curves = Vec::new();
    for (name, label) in [
        ("motor-lag", "live motor"),
        ("motor-lag-carcass", "carcass"),
    ] {
        let r = ctx.run(name, &[])?;
        curves.push(Curve {
            label: label.into(),
            points: lag_series(&r.1, 15.0)?
                .into_iter()
                .filter(|p| p.0 <= 1.0)
                .collect(),
        });
    }
    Ok(Figure {
        x_label: "time after the 40-slug step [s]".into(),
        y_label: "phase lag of z behind the force [deg]".into(),
        curves,
    })
}

fn plot_jetavator_triangle(ctx: &Ctx) -> Result<Figure> {
    let mut curves = Vec::new();
    for (name, over, label) in [
        ("jetavator-triangle-2", None, "triangle 2 cps, mode 1"),
        (
            "jetavator-triangle-2",
            Some("stand.jetavator_amplitude=0"),
            "no jetavator, mode 1",
        ),
        ("jetavator-triangle-2-mode3", None, "triangle 2 cps, mode 3"),
    ] {
        let o: Vec<&str> = over.into_iter().collect();
        let r = ctx.run(name, &o)?;
        let rec = &r.1;
        let (est, truth) = (col(rec, "controller.mass")?, col(rec, "stand.mass")?);
        let pts = indices(rec, 3.0, r.0.stop_s)
            .into_iter()
            .map(|k| (rec.time[k], (est[k] / truth[k] - 1.0) * 100.0))
            .collect();
        curves.push(Curve {
            label: label.into(),
            points: plot::thin(pts, 1500),
        });
    }
    Ok(Figure {
        x_label: "time [s]".into(),
        y_label: "mass error [% of true mass]".into(),
        curves,
    })
}

fn plot_single_loop(ctx: &Ctx) -> Result<Figure> {
    let r = ctx.run("single-loop-servo", &[])?;
    let rec = &r.1;
    let mut curves = Vec::new();
    for (inst, label) in [
        ("none", "no servo"),
        ("lag20", "first-order lag, 20 rad/s"),
        ("lag10", "first-order lag, 10 rad/s"),
        ("second10", "second-order servo ζ 0.7, 10 rad/s"),
    ] {
        curves.push(Curve {
            label: label.into(),
            points: series(rec, &rec.time, &format!("{inst}.theta"), |v| v.to_degrees())?,
        });
    }
    Ok(Figure {
        x_label: "time [s]".into(),
        y_label: "θ [deg]".into(),
        curves,
    })
}

fn plot_translation(ctx: &Ctx) -> Result<Figure> {
    let r = ctx.run("lunar-translation", &[])?;
    let rec = &r.1;
    let mut curves = Vec::new();
    for (inst, label) in [
        ("free", "free flight"),
        ("high", "simulator, high gain"),
        ("low", "simulator, low gain"),
    ] {
        curves.push(Curve {
            label: label.into(),
            points: series(rec, &rec.time, &format!("{inst}.x"), |v| v / FT)?,
        });
    }
    Ok(Figure {
        x_label: "time [s]".into(),
        y_label: "vehicle position [ft]".into(),
        curves,
    })
}

fn plot_thrust_impulse(ctx: &Ctx) -> Result<Figure> {
    let r = ctx.run("lunar-thrust-impulse", &[])?;
    let rec = &r.1;
    let mut curves = Vec::new();
    for (inst, label) in [("p157", "1.57 rad/s drive"), ("p250", "2.5 rad/s drive")] {
        curves.push(Curve {
            label: label.into(),
            points: series(rec, &rec.time, &format!("{inst}.velocity"), |v| v / FT)?,
        });
    }
    Ok(Figure {
        x_label: "time [s]".into(),
        y_label: "vehicle velocity [ft/s]".into(),
        curves,
    })
}

/// Figs 24/25: the 2-DOF step responses, f/fn − 1 [%] against time.
fn plot_step_2dof(ctx: &Ctx) -> Result<Figure> {
    let mut curves = Vec::new();
    for (name, over, label) in [
        ("step-response-carcass-2dof", None, "carcass, mode 1"),
        (
            "step-response-carcass-2dof",
            Some("controller.mode=2"),
            "carcass, mode 2 (relay)",
        ),
        ("step-response-live-2dof", None, "live, mode 1"),
        ("step-response-live-2dof-mode3", None, "live, mode 3"),
    ] {
        let o: Vec<&str> = over.into_iter().collect();
        curves.push(drive_offset_curve(ctx, name, &o, label)?);
    }
    Ok(Figure {
        x_label: "time [s]".into(),
        y_label: "drive frequency − fn (1-DOF) [% of fn]".into(),
        curves,
    })
}

/// The design chart: worst deviation from free flight against the
/// pendulum frequency, one curve per second damping of the grid (runs
/// that grow left out).
fn plot_design_chart(ctx: &Ctx) -> Result<Figure> {
    let c = chart(ctx)?;
    let curves = (0..c.dampings.len())
        .step_by(2)
        .map(|j| Curve {
            label: format!("ζp = {:.1}", c.dampings[j]),
            points: (0..c.frequencies.len())
                .filter(|&i| c.stable(i, j))
                .map(|i| (c.frequencies[i], c.cells[i][j].0))
                .collect(),
        })
        .collect();
    Ok(Figure {
        x_label: "pendulum frequency ωp [rad/s]".into(),
        y_label: "worst deviation from free flight [ft]".into(),
        curves,
    })
}

/// The design chart's stability: for each second damping, log10 of the
/// larger of the two growth figures against the pendulum frequency (above
/// 0: the run grows).
fn plot_design_chart_growth(ctx: &Ctx) -> Result<Figure> {
    let c = chart(ctx)?;
    let mut curves: Vec<Curve> = (0..c.dampings.len())
        .step_by(2)
        .map(|j| Curve {
            label: format!("ζp = {:.1}", c.dampings[j]),
            points: (0..c.frequencies.len())
                .map(|i| {
                    let (_, g1, g2) = c.cells[i][j];
                    (c.frequencies[i], g1.max(g2).log10())
                })
                .collect(),
        })
        .collect();
    let (f0, f1) = (c.frequencies[0], c.frequencies[c.frequencies.len() - 1]);
    curves.push(Curve {
        label: "growth 1 (the stability boundary)".into(),
        points: vec![(f0, 0.0), (f1, 0.0)],
    });
    Ok(Figure {
        x_label: "pendulum frequency ωp [rad/s]".into(),
        y_label: "log10 of the growth over the last 30 s".into(),
        curves,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Companion-matrix roots of a polynomial with known roots.
    #[test]
    fn roots_of_a_known_polynomial() {
        let p = product(&[&[1.0, 1.0], &[1.0, 2.0], &[1.0, 0.0, 4.0]]);
        let mut r = roots(&p);
        r.sort_by(|a, b| {
            (a.re, a.im)
                .partial_cmp(&(b.re, b.im))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        let want = [
            Complex::new(-2.0, 0.0),
            Complex::new(-1.0, 0.0),
            Complex::new(0.0, -2.0),
            Complex::new(0.0, 2.0),
        ];
        for (a, b) in r.iter().zip(want) {
            assert!((a - b).norm() < 1e-9, "{a} vs {b}");
        }
    }

    /// REFERENCE A6's computed minor-loop roots (carcass, g = 28).
    #[test]
    fn minor_loop_matches_the_reference_computation() {
        let (f, s, d) = minor_pairs(28.0).unwrap();
        println!("{d}");
        assert!((f.re + 10.44).abs() < 0.01 && (f.im - 5.92).abs() < 0.01);
        assert!((s.re + 1.563).abs() < 0.001 && (s.im - 0.580).abs() < 0.001);
    }

    /// The determinant of (4)-(5) has REFERENCE B1's closed form, ωn² =
    /// [(mB+mV)g + Kφ]/(mB l), 2ζωn = Kφ'/(mB l); (1)-(2) eq (3)'s.
    #[test]
    fn bridge_determinant_is_eqs_3_and_6() {
        use fmu_lunar::params::{CABLE_LENGTH_DEFAULT as L, G, VEHICLE_MASS_DEFAULT as MV};
        let mb = 3.0 * MV;
        let (k, kr) = (2.0e6, 4.0e5);
        let (det, rs) = bridge_determinant(mb, k, kr);
        assert_eq!(det.len(), 5);
        assert!(
            det[3].abs() < 1e-9 * det[2].abs() && det[4] == 0.0,
            "s² factor"
        );
        let r = pair_wn(&rs).unwrap();
        let wn2 = ((mb + MV) * G + k) / (mb * L);
        assert!((r.norm_sqr() / wn2 - 1.0).abs() < 1e-9, "{r}");
        assert!((-2.0 * r.re / (kr / (mb * L)) - 1.0).abs() < 1e-9, "{r}");
        let (_, rs) = bridge_determinant(mb, 0.0, 0.0);
        let w = pair_wn(&rs).unwrap().norm();
        assert!((w * w / (G / L * (1.0 + MV / mb)) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn every_row_and_plot_names_a_function() {
        let spec = super::super::spec().unwrap();
        assert!(!spec.rows.is_empty() && !spec.plots.is_empty());
    }

    #[test]
    fn context_reports_an_unknown_scenario() {
        let ctx = Ctx::default();
        let e = ctx
            .run("no-such-scenario", &[])
            .err()
            .map(|e| e.to_string());
        assert!(e.unwrap_or_default().contains("no built-in scenario"));
    }
}
