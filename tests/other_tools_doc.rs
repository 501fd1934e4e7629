//! docs/other-tools.md, run as a reader would: every code block of the
//! page, in order, in one fresh directory. A `python` or `xml` block is a
//! file whose first line names it (`# drop_in.py`,
//! `<!-- fmus/OspSystemStructure.xml -->`) and is written there; each line
//! of an `sh` block runs in bash with `skytop` the release binary beside
//! this test and the Python environment of `.ci/run` (`$SKYTOP_PYTHON`)
//! first on PATH, and is checked on its output. A block of another kind, or
//! a command without a check here, fails the test. The page's two tables
//! are checked against MassController's variable table: names, causality,
//! units, and every input and output listed.

use std::path::{Path, PathBuf};
use std::process::Command;

use fmi2::{Causality, VarType, Variable};

mod pycheck;
use pycheck::python;

const PAGE: &str = "docs/other-tools.md";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `target/release/skytop`, beside this test's binary.
fn skytop_binary() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let bin = exe.parent().unwrap().parent().unwrap().join("skytop");
    assert!(
        bin.is_file(),
        "{}: run `cargo build --release --workspace` first",
        bin.display()
    );
    bin
}

enum Block {
    Sh(Vec<String>),
    File { path: String, text: String },
}

/// The page's code blocks, in order.
fn blocks(page: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut open: Option<(String, Vec<&str>)> = None;
    for line in page.lines() {
        let Some(rest) = line.trim_start().strip_prefix("```") else {
            if let Some((_, body)) = &mut open {
                body.push(line);
            }
            continue;
        };
        match open.take() {
            None => open = Some((rest.trim().to_owned(), Vec::new())),
            Some((lang, body)) => out.push(block(&lang, &body)),
        }
    }
    assert!(open.is_none(), "{PAGE}: a code block is not closed");
    out
}

fn block(lang: &str, body: &[&str]) -> Block {
    let first = body.first().copied().unwrap_or("").trim();
    let named = |path: Option<&str>| {
        let path = path
            .map(str::trim)
            .filter(|p| !p.is_empty() && !p.contains(' '))
            .unwrap_or_else(|| {
                panic!("{PAGE}: a {lang} block must start with a comment naming its file, not `{first}`")
            });
        Block::File {
            path: path.to_owned(),
            text: body.join("\n") + "\n",
        }
    };
    match lang {
        "sh" => Block::Sh(
            body.iter()
                .filter(|l| !l.trim().is_empty())
                .map(|l| l.to_string())
                .collect(),
        ),
        "python" => named(first.strip_prefix('#')),
        "xml" => named(
            first
                .strip_prefix("<!--")
                .and_then(|s| s.strip_suffix("-->")),
        ),
        other => panic!("{PAGE}: a code block of kind `{other}`, which this test does not run"),
    }
}

struct Ran {
    stdout: String,
    stderr: String,
    ok: bool,
}

fn bash(dir: &Path, line: &str) -> Ran {
    let venv_bin = python().parent().unwrap().to_path_buf();
    let path = format!(
        "{}:{}",
        venv_bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let script = format!(
        "skytop() {{ '{}' \"$@\"; }}\n{line}\n",
        skytop_binary().display()
    );
    let out = Command::new("bash")
        .arg("-c")
        .arg(script)
        .current_dir(dir)
        .env("PATH", path)
        .env_remove("SKYTOP_FMU_DIR")
        .output()
        .expect("bash");
    Ran {
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        ok: out.status.success(),
    }
}

/// The percentage the last line of `stdout` states after `prefix`.
fn printed_percent(cmd: &str, stdout: &str, prefix: &str) -> f64 {
    let last = stdout.trim().lines().last().unwrap_or("");
    let value = last
        .strip_prefix(prefix)
        .and_then(|s| s.trim().strip_suffix('%'))
        .unwrap_or_else(|| panic!("`{cmd}`: expected '{prefix} X %', got '{last}'"));
    value.trim().parse().unwrap()
}

/// Checks a command's outcome; `None`: the command has no check.
fn check(line: &str, r: &Ran, dir: &Path) -> Option<()> {
    let (cmd, comment) = line.split_once('#').unwrap_or((line, ""));
    let cmd = cmd.trim();
    assert!(r.ok, "`{cmd}` failed:\n{}{}", r.stdout, r.stderr);
    // The band the page states in the command's comment.
    let states = |band: f64| {
        assert!(
            comment.contains(&format!("below {band} %")),
            "{PAGE}: `{cmd}` should state 'below {band} %', says '{comment}'"
        );
    };
    match cmd {
        "skytop package --out fmus" => {
            for f in ["MassController.fmu", "ThrustStand.fmu"] {
                assert!(dir.join("fmus").join(f).is_file(), "{f}");
            }
        }
        "python3 drop_in.py" => {
            let prefix = "max mass error from 2 s after ignition to burnout:";
            let err = printed_percent(cmd, &r.stdout, prefix);
            println!("    fmpy, the page's 2-DOF stand, mode 4: {prefix} {err} %");
            // Mode 4's target on this stand: fmu-controller/tests/
            // mode4_drop_in.rs runs the same stand (with the loop closed at
            // 0.5 s, here from the start) and asserts the same band.
            states(0.5);
            assert!(err < 0.5, "{err} %");
        }
        "python3 osp_run.py" => {
            let prefix = "max mass error from 7 s to 30 s:";
            let err = printed_percent(cmd, &r.stdout, prefix);
            println!("    libcosim, ThrustStand 2-DOF + MassController mode 4: {prefix} {err} %");
            // The operational system's band on ThrustStand in third-party
            // masters (tests/third_party.rs, the README's SSP example);
            // the lock point of the coupled stand is off by up to 8 % (the
            // README), a controller not locked by far more.
            states(0.1);
            assert!(err < 0.1, "{err} %");
        }
        _ => return None,
    }
    Some(())
}

#[test]
fn every_code_block_of_the_page_runs_and_does_what_it_says() {
    let page = std::fs::read_to_string(root().join(PAGE)).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let mut commands = 0;
    for b in blocks(&page) {
        match b {
            Block::File { path, text } => {
                let p = dir.join(&path);
                std::fs::create_dir_all(p.parent().unwrap()).unwrap();
                std::fs::write(&p, text).unwrap();
                println!("file  {path}");
            }
            Block::Sh(lines) => {
                for line in lines {
                    let t = std::time::Instant::now();
                    let r = bash(dir, &line);
                    println!("run   ({:.1} s) {line}", t.elapsed().as_secs_f64());
                    check(&line, &r, dir)
                        .unwrap_or_else(|| panic!("{PAGE}: no check for the command `{line}`"));
                    commands += 1;
                }
            }
        }
    }
    assert!(commands >= 3, "{PAGE}: only {commands} commands");
}

/// The backticked names of the first cell of each table row under the
/// header whose first cell is `header`, with the row's cells.
fn table_rows<'a>(page: &'a str, header: &str) -> Vec<(Vec<&'a str>, Vec<&'a str>)> {
    let mut rows = Vec::new();
    let mut inside = false;
    for line in page.lines() {
        let Some(inner) = line.trim().strip_prefix('|') else {
            inside = false;
            continue;
        };
        let cells: Vec<&str> = inner
            .trim_end_matches('|')
            .split('|')
            .map(str::trim)
            .collect();
        if cells[0] == header {
            inside = true;
            continue;
        }
        if !inside || cells[0].starts_with("---") {
            continue;
        }
        let names = cells[0].split('`').skip(1).step_by(2).collect();
        rows.push((names, cells));
    }
    assert!(!rows.is_empty(), "{PAGE}: no table headed '{header}'");
    rows
}

/// The page's unit cell for `v`: its unit, "1" for a dimensionless Real,
/// "–" for an Integer or Boolean.
fn unit_cell(v: &Variable) -> &'static str {
    match (v.var_type(), v.unit) {
        (VarType::Real, Some(u)) => u,
        (VarType::Real, None) => "1",
        _ => "–",
    }
}

#[test]
fn the_tables_match_the_variable_table() {
    let page = std::fs::read_to_string(root().join(PAGE)).unwrap();
    let table = skytop::registry::find("MassController")
        .expect("MassController registered")
        .info
        .variables;
    let var = |name: &str| {
        table
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("{PAGE}: MassController has no variable `{name}`"))
    };
    let mut listed = Vec::new();
    for (names, cells) in table_rows(&page, "MassController variable") {
        for name in names {
            let v = var(name);
            let causality = match v.causality {
                Causality::Input => "input",
                Causality::Output => "output",
                c => panic!("{PAGE}: `{name}` is a {c:?}, not a signal"),
            };
            assert_eq!(cells[1], causality, "{PAGE}: causality of `{name}`");
            assert_eq!(cells[2], unit_cell(v), "{PAGE}: unit of `{name}`");
            listed.push(name);
        }
    }
    for v in table {
        if matches!(v.causality, Causality::Input | Causality::Output) {
            assert!(
                listed.contains(&v.name),
                "{PAGE}: the signal table misses `{}`",
                v.name
            );
        }
    }
    for (names, cells) in table_rows(&page, "parameter") {
        for name in names {
            let v = var(name);
            assert_eq!(
                v.causality,
                Causality::Parameter,
                "{PAGE}: `{name}` is not a parameter"
            );
            assert_eq!(cells[1], unit_cell(v), "{PAGE}: unit of `{name}`");
        }
    }
}
