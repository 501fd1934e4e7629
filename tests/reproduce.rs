//! `skytop reproduce` end to end (both reports, every row and plot, the
//! scenarios through the packaged FMUs), run once per test process:
//!
//! * the committed `docs/reproduce.md` (a copy of `report.md`) is the
//!   baseline: a row that passed there and does not now fails the test,
//!   and so does any other change (the copy is stale: `SKYTOP_BLESS=1`
//!   regenerates it);
//! * no row FAILs (outside its tolerance without an explanation);
//! * `report.html` rendered by headless Chromium (`$SKYTOP_CHROMIUM`, else
//!   `chromium` on the PATH; `.ci/run` installs it) to a PNG without console
//!   messages, and its DOM holds every row and every plot; the page fetches
//!   nothing.
//!
//! The pages and the screenshot are left in `target/reproduce/`.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use skytop::reproduce::{self, parse_statuses, Report, Status};

/// The evaluation, once: (report, markdown, html path).
fn evaluated() -> &'static (Report, String, PathBuf) {
    static R: OnceLock<(Report, String, PathBuf)> = OnceLock::new();
    R.get_or_init(|| {
        let dir = out_dir();
        let (report, md, html) = reproduce::reproduce(&dir, None).expect("skytop reproduce");
        // The file names the issue (and the README) give.
        assert_eq!(md, dir.join("report.md"));
        assert_eq!(html, dir.join("report.html"));
        print!("{}", reproduce::render::summary(&report));
        let md = std::fs::read_to_string(md).expect("report.md");
        (report, md, html)
    })
}

fn out_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("target/reproduce")
}

fn committed() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reproduce.md")
}

/// The whole evaluation must stay well inside CI's 10 minutes on two
/// cores: 5 minutes is the alarm (it takes tens of seconds today; the
/// figure is printed).
#[test]
fn reproduce_runs_well_inside_ten_minutes() {
    let (report, ..) = evaluated();
    println!("skytop reproduce: {:.1} s wall", report.wall_time_s);
    assert!(report.wall_time_s < 300.0, "{:.1} s", report.wall_time_s);
}

#[test]
fn no_row_fails_unexplained_and_every_plot_is_drawn() {
    let (report, ..) = evaluated();
    let failed: Vec<String> = report
        .rows
        .iter()
        .filter(|r| r.status == Status::Fail)
        .map(|r| format!("{}: {:?}", r.spec.id, r.sim.as_ref().map(|s| &s.detail)))
        .collect();
    assert!(
        failed.is_empty(),
        "rows outside their tolerance with no explanation: {failed:#?}"
    );
    for p in &report.plots {
        assert!(
            p.svg.is_ok(),
            "plot {}: {:?}",
            p.spec.id,
            p.svg.as_ref().err()
        );
    }
}

/// The committed report is the baseline: no row that passed there may
/// stop passing, and the copy must be the current output.
#[test]
fn committed_report_is_current_and_no_row_regressed() {
    let (_, md, _) = evaluated();
    let path = committed();
    if std::env::var_os("SKYTOP_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().expect("docs/")).expect("docs/");
        std::fs::write(&path, md).expect("writing docs/reproduce.md");
        println!("wrote {}", path.display());
        return;
    }
    let baseline = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; generate it with SKYTOP_BLESS=1 cargo test --release --test reproduce",
            path.display()
        )
    });
    let now = parse_statuses(md);
    let regressed: Vec<String> = parse_statuses(&baseline)
        .into_iter()
        .filter(|(_, st)| st == "pass")
        .filter_map(|(id, _)| match now.iter().find(|(i, _)| *i == id) {
            Some((_, st)) if st == "pass" => None,
            Some((_, st)) => Some(format!("{id}: pass → {st}")),
            None => Some(format!("{id}: pass → removed")),
        })
        .collect();
    assert!(
        regressed.is_empty(),
        "rows that passed in the committed docs/reproduce.md no longer pass: {regressed:#?}"
    );
    if *md != baseline {
        let diff: Vec<String> = md
            .lines()
            .zip(baseline.lines())
            .filter(|(a, b)| a != b)
            .take(5)
            .map(|(a, b)| format!("now:       {a}\ncommitted: {b}"))
            .collect();
        panic!(
            "docs/reproduce.md is stale (regenerate with SKYTOP_BLESS=1 cargo test --release --test reproduce); first differences:\n{}",
            diff.join("\n")
        );
    }
}

fn chromium() -> PathBuf {
    if let Some(p) = std::env::var_os("SKYTOP_CHROMIUM") {
        return PathBuf::from(p);
    }
    let found = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join("chromium"))
            .find(|p| p.is_file())
    });
    found.unwrap_or_else(|| {
        panic!("no chromium: install Debian's `chromium` (.ci/run does) or set SKYTOP_CHROMIUM")
    })
}

/// Runs headless Chromium on `page` with `args`; (stdout, stderr).
fn headless(page: &Path, args: &[&str]) -> (String, String) {
    let profile = tempfile::tempdir().expect("tempdir");
    let url = format!("file://{}", page.display());
    let out = Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .args(args)
        .arg(&url)
        .output()
        .expect("running chromium");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "chromium failed: {stderr}");
    (String::from_utf8_lossy(&out.stdout).into_owned(), stderr)
}

#[test]
fn report_html_renders_in_chromium_with_every_row_and_plot() {
    let (report, _, html) = evaluated();
    let text = std::fs::read_to_string(html).expect("report.html");
    // Self-contained: the only URL is the SVG namespace; no scripts.
    let urls = text
        .match_indices("http")
        .filter(|(i, _)| !text[*i..].starts_with("http://www.w3.org/"))
        .count();
    assert_eq!(urls, 0, "report.html refers to a URL");
    for bad in ["<script", "<link", "<img", "<iframe", "@import", "url("] {
        assert!(!text.contains(bad), "report.html contains {bad}");
    }

    let png = out_dir().join("report.png");
    let _ = std::fs::remove_file(&png);
    let shot = format!("--screenshot={}", png.display());
    let (_, err) = headless(html, &[&shot, "--window-size=1400,16000"]);
    let console: Vec<&str> = err.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(console.is_empty(), "console messages: {console:#?}");
    let bytes = std::fs::read(&png).expect("screenshot");
    assert!(
        bytes.len() > 10_000 && bytes.starts_with(b"\x89PNG"),
        "screenshot {} bytes",
        bytes.len()
    );
    println!("screenshot: {} ({} bytes)", png.display(), bytes.len());

    let (dom, err) = headless(html, &["--dump-dom"]);
    let console: Vec<&str> = err.lines().filter(|l| l.contains(":CONSOLE")).collect();
    assert!(console.is_empty(), "console messages: {console:#?}");
    for r in &report.rows {
        let tag = format!(
            "<tr id=\"row-{}\" class=\"{}\">",
            r.spec.id,
            r.status.as_str()
        );
        assert!(
            dom.contains(&tag),
            "row {} not in the rendered page",
            r.spec.id
        );
    }
    for p in &report.plots {
        let at = dom
            .find(&format!("<figure id=\"plot-{}\">", p.spec.id))
            .unwrap_or_else(|| panic!("plot {} not in the rendered page", p.spec.id));
        let figure = &dom[at..at + dom[at..].find("</figure>").expect("</figure>")];
        assert!(
            figure.contains("<svg") && (figure.contains("<polyline") || figure.contains("<path")),
            "plot {}: no drawn SVG",
            p.spec.id
        );
    }
    println!(
        "rendered: {} rows, {} plots present",
        report.rows.len(),
        report.plots.len()
    );
}
