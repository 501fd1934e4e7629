//! The pages: `report.md` (the table; the committed copy
//! `docs/reproduce.md` is the baseline) and `report.html` (the same table
//! and the plots inline as SVG; no scripts, no external resources).

use super::{allowed, report_number, Compare, Plot, Report, Row, Status, Value};

const TITLE: &str = "skytop reproduce: the reports beside the simulation";

const INTRO: &str = "Every figure and number of NAVWEPS Report 8354 (1963, Part A) and of \
Adams & Goode, NASA 1969 (Part B) that skytop reproduces, beside the simulated value: the \
report's value with its source (figure / page and the section of REFERENCE.md), the value the \
shipped scenarios give through the packaged FMUs (or the linear analysis of the printed \
transfer functions), the tolerance and its reason, and the status. `pass`: within the \
tolerance; `differs`: outside it, with the explanation; `FAIL`: outside it, unexplained. \
Values and tolerances are in `runner/src/reproduce/rows.toml`.";

/// Four significant digits (fixed for the baseline comparison).
pub fn fmt_num(x: f64) -> String {
    if !x.is_finite() {
        return "—".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-3..6).contains(&mag) {
        return format!("{x:.3e}");
    }
    let decimals = (3 - mag).max(0) as usize;
    format!("{x:.decimals$}")
}

fn report_text(r: &Row) -> String {
    let s = &r.spec;
    let v = match &s.report {
        toml::Value::Boolean(b) => if *b { "yes" } else { "no" }.to_string(),
        _ => report_number(s).map_or("?".into(), fmt_num),
    };
    let bound = match s.compare {
        Compare::Within => "",
        Compare::AtMost => "≤ ",
        Compare::AtLeast => "≥ ",
    };
    if s.unit.is_empty() {
        format!("{bound}{v}")
    } else {
        format!("{bound}{v} {}", s.unit)
    }
}

fn sim_text(r: &Row) -> String {
    match &r.sim {
        Ok(sim) => match sim.value {
            Value::Bool(b) => if b { "yes" } else { "no" }.to_string(),
            Value::Number(x) => fmt_num(x),
        },
        Err(_) => "error".into(),
    }
}

fn tolerance_text(r: &Row) -> String {
    let s = &r.spec;
    let tol = match report_number(s) {
        Some(v) => {
            let mut parts = Vec::new();
            if let Some(p) = s.tolerance_pct {
                parts.push(format!("±{} %", fmt_num(p)));
            }
            if let Some(a) = s.tolerance_abs {
                parts.push(format!("±{} {}", fmt_num(a), s.unit));
            }
            format!("{} (= {})", parts.join(" or "), fmt_num(allowed(s, v)))
        }
        None => "the criterion".into(),
    };
    if s.reason.is_empty() {
        tol
    } else {
        format!("{tol}: {}", s.reason)
    }
}

/// Detail and explanation of a row (what the value came from; why it
/// differs).
fn notes(r: &Row) -> String {
    let mut n = match &r.sim {
        Ok(s) => s.detail.clone(),
        Err(e) => format!("error: {e}"),
    };
    if r.status != Status::Pass {
        if let Some(why) = &r.spec.differs {
            n = format!("**Why it differs:** {why} — {n}");
        }
    }
    n
}

fn md_cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

fn counts(rows: &[&Row]) -> (usize, usize, usize) {
    let c = |st| rows.iter().filter(|r| r.status == st).count();
    (c(Status::Pass), c(Status::Differs), c(Status::Fail))
}

fn part_title(p: &str) -> &'static str {
    if p == "A" {
        "Part A: NAVWEPS Report 8354 (1963), resonance mass measurement"
    } else {
        "Part B: NASA (Adams & Goode 1969), lunar-landing simulator and pilot models"
    }
}

fn parts(report: &Report) -> Vec<&'static str> {
    ["A", "B"]
        .into_iter()
        .filter(|p| report.rows.iter().any(|r| r.spec.part == *p))
        .collect()
}

/// The sections of `part`: the main table (`None`) first, then the named
/// sections in the order rows.toml first names them.
fn sections<'a>(report: &'a Report, part: &str) -> Vec<Option<&'a str>> {
    let mut out: Vec<Option<&str>> = vec![None];
    let named = report
        .rows
        .iter()
        .filter(|r| r.spec.part == part)
        .map(|r| r.spec.section.as_deref())
        .chain(
            report
                .plots
                .iter()
                .filter(|p| p.spec.part == part)
                .map(|p| p.spec.section.as_deref()),
        );
    for s in named {
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// The rows and plots of one section of a part.
fn section_of<'a>(
    report: &'a Report,
    part: &str,
    section: Option<&str>,
) -> (Vec<&'a Row>, Vec<&'a Plot>) {
    (
        report
            .rows
            .iter()
            .filter(|r| r.spec.part == part && r.spec.section.as_deref() == section)
            .collect(),
        report
            .plots
            .iter()
            .filter(|p| p.spec.part == part && p.spec.section.as_deref() == section)
            .collect(),
    )
}

/// The HTML anchor of a section heading.
fn section_anchor(part: &str, section: &str) -> String {
    let slug: String = section
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    format!("part-{part}-{slug}")
}

/// The Markdown page (deterministic: no times, no plots).
pub fn markdown(report: &Report) -> String {
    let mut out = format!("# {TITLE}\n\n{INTRO}\n\n`skytop reproduce --out DIR` writes this page as `DIR/report.md` and, with the plots, `DIR/report.html`; this copy is regenerated by `SKYTOP_BLESS=1 cargo test --release --test reproduce`.\n\n");
    let all: Vec<&Row> = report.rows.iter().collect();
    let (p, d, f) = counts(&all);
    out += &format!("{} rows: {p} pass, {d} differ, {f} fail.\n", all.len());
    for part in parts(report) {
        let rows: Vec<&Row> = report.rows.iter().filter(|r| r.spec.part == part).collect();
        let (p, d, f) = counts(&rows);
        out += &format!(
            "\n## {}\n\n{} rows: {p} pass, {d} differ, {f} fail.\n",
            part_title(part),
            rows.len()
        );
        for section in sections(report, part) {
            let (rows, plots) = section_of(report, part, section);
            if let Some(name) = section {
                let (p, d, f) = counts(&rows);
                out += &format!(
                    "\n### {name}\n\n{} rows: {p} pass, {d} differ, {f} fail.\n",
                    rows.len()
                );
            }
            if !rows.is_empty() {
                out +=
                    "\n| id | status | what | source | report | simulated | tolerance | notes |\n";
                out += "|---|---|---|---|---|---|---|---|\n";
            }
            for r in rows {
                out += &format!(
                    "| `{}` | {} | {} | {} | {} | {} | {} | {} |\n",
                    r.spec.id,
                    r.status.as_str(),
                    md_cell(&r.spec.what),
                    md_cell(&r.spec.source),
                    md_cell(&report_text(r)),
                    md_cell(&sim_text(r)),
                    md_cell(&tolerance_text(r)),
                    md_cell(&notes(r)),
                );
            }
            if !plots.is_empty() {
                out += "\nPlots (in `report.html`): ";
                out += &plots
                    .iter()
                    .map(|p| format!("{} ({})", p.spec.title, p.spec.source))
                    .collect::<Vec<_>>()
                    .join("; ");
                out += ".\n";
            }
        }
    }
    out
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `**x**` → `<strong>x</strong>` (the only markup the notes use), and
/// back-ticked code.
fn inline(s: &str) -> String {
    let e = esc(s);
    let mut out = String::new();
    for (i, part) in e.split("**").enumerate() {
        if i % 2 == 1 {
            out += &format!("<strong>{part}</strong>");
        } else {
            out += part;
        }
    }
    let mut res = String::new();
    for (i, part) in out.split('`').enumerate() {
        if i % 2 == 1 {
            res += &format!("<code>{part}</code>");
        } else {
            res += part;
        }
    }
    res
}

const CSS: &str = "body{font-family:sans-serif;margin:1.5em;max-width:1400px;color:#222}\
table{border-collapse:collapse;font-size:13px;margin:1em 0}\
th,td{border:1px solid #bbb;padding:3px 6px;vertical-align:top;text-align:left}\
th{background:#eee}tr.pass td.status{background:#d6f5d6}\
tr.differs td.status{background:#fde9b8}tr.FAIL td.status{background:#f7b7b7;font-weight:bold}\
td.notes{font-size:12px;color:#444}figure{margin:1.5em 0}figcaption{font-size:13px}\
svg{max-width:100%;height:auto}";

/// The HTML page: table and plots, self-contained.
pub fn html(report: &Report) -> String {
    let mut out = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{TITLE}</title><style>{CSS}</style></head><body>\n<h1>{TITLE}</h1>\n<p>{}</p>\n",
        inline(INTRO)
    );
    let all: Vec<&Row> = report.rows.iter().collect();
    let (p, d, f) = counts(&all);
    out += &format!(
        "<p id=\"summary\">{} rows: {p} pass, {d} differ, {f} fail; {} plots.</p>\n",
        all.len(),
        report.plots.len()
    );
    for part in parts(report) {
        out += &format!("<h2 id=\"part-{part}\">{}</h2>\n", esc(part_title(part)));
        for section in sections(report, part) {
            let (rows, plots) = section_of(report, part, section);
            if let Some(name) = section {
                out += &format!(
                    "<h3 id=\"{}\">{}</h3>\n",
                    section_anchor(part, name),
                    esc(name)
                );
            }
            if !rows.is_empty() {
                out += "<table>\n<tr><th>id</th><th>status</th><th>what</th><th>source</th><th>report</th><th>simulated</th><th>tolerance</th><th>notes</th></tr>\n";
                for r in rows {
                    out += &format!(
                        "<tr id=\"row-{id}\" class=\"{st}\"><td><code>{id}</code></td><td class=\"status\">{st}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"notes\">{}</td></tr>\n",
                        inline(&r.spec.what),
                        inline(&r.spec.source),
                        esc(&report_text(r)),
                        esc(&sim_text(r)),
                        inline(&tolerance_text(r)),
                        inline(&notes(r)),
                        id = esc(&r.spec.id),
                        st = r.status.as_str(),
                    );
                }
                out += "</table>\n";
            }
            for p in plots {
                out += &format!("<figure id=\"plot-{}\">\n", esc(&p.spec.id));
                match &p.svg {
                    Ok(svg) => out += svg,
                    Err(e) => out += &format!("<p class=\"FAIL\">plot not drawn: {}</p>", esc(e)),
                }
                out += &format!(
                    "\n<figcaption>{} ({})</figcaption>\n</figure>\n",
                    inline(&p.spec.title),
                    inline(&p.spec.source)
                );
            }
        }
    }
    out += "</body></html>\n";
    out
}

/// A short console summary: counts, the rows that are not `pass`, wall time.
pub fn summary(report: &Report) -> String {
    let all: Vec<&Row> = report.rows.iter().collect();
    let (p, d, f) = counts(&all);
    let mut out = format!(
        "{} rows: {p} pass, {d} differ, {f} fail; {} plots; {:.1} s\n",
        all.len(),
        report.plots.len(),
        report.wall_time_s
    );
    for r in all.iter().filter(|r| r.status != Status::Pass) {
        out += &format!(
            "  {:<8} {:<34} report {:<14} simulated {}\n",
            r.status.as_str(),
            r.spec.id,
            report_text(r),
            sim_text(r)
        );
    }
    for p in report.plots.iter().filter(|p| p.svg.is_err()) {
        out += &format!("  plot {} not drawn\n", p.spec.id);
    }
    out
}
