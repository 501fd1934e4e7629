//! Recorded-output regression files for the model crates' tests.
//!
//! A golden file holds one line per value, `label bits value`: the label,
//! the f64's bits in hex (what is compared) and the value in decimal (for
//! the reader). [`check`] compares a test's values with the file, or writes
//! the file when `SKYTOP_WRITE_GOLDEN` is set.

/// Compares `now` (label, value) with the golden file at `path`: the same
/// labels in the same order, and each value bit-identical or within
/// `max_rel` of the recorded one (0: bit for bit). Prints how many are
/// bit-identical and the largest relative difference; panics naming the
/// first label outside the band. With `SKYTOP_WRITE_GOLDEN` set, writes
/// the file from `now` instead.
pub fn check(path: &str, now: &[(String, f64)], max_rel: f64) {
    if std::env::var_os("SKYTOP_WRITE_GOLDEN").is_some() {
        let text: String = now.iter().map(|(k, v)| line(k, *v)).collect();
        std::fs::write(path, text).unwrap_or_else(|e| panic!("writing {path}: {e}"));
        return;
    }
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("reading {path}: {e}"));
    let recorded: Vec<(&str, f64)> = text.lines().map(|l| parse_line(path, l)).collect();
    assert_eq!(recorded.len(), now.len(), "{path}: number of values");
    let (mut identical, mut worst, mut worst_at) = (0, 0.0f64, None);
    for ((label, g), (l, v)) in recorded.iter().zip(now) {
        assert_eq!(label, l, "{path}: labels out of order");
        if g.to_bits() == v.to_bits() {
            identical += 1;
            continue;
        }
        // A difference involving a NaN is outside any band.
        let rel = (v - g).abs() / g.abs().max(f64::MIN_POSITIVE);
        let rel = if rel.is_nan() { f64::INFINITY } else { rel };
        if worst_at.is_none() || rel > worst {
            worst = rel;
            worst_at = Some(format!("{l}: {v:e} (recorded {g:e})"));
        }
    }
    println!(
        "{identical} of {} values bit-identical; largest relative difference {worst:.3e}",
        now.len()
    );
    if let Some(at) = worst_at {
        assert!(
            worst <= max_rel,
            "{} values differ; the largest relative difference {worst:.3e} (band {max_rel:e}) at {at}",
            now.len() - identical
        );
    }
}

/// One line of a golden file.
fn line(label: &str, value: f64) -> String {
    format!("{label} {:016x} {value:e}\n", value.to_bits())
}

fn parse_line<'a>(path: &str, line: &'a str) -> (&'a str, f64) {
    let bad = || panic!("{path}: not `label bits value`: {line}");
    let Some((rest, _value)) = line.rsplit_once(' ') else {
        bad()
    };
    let Some((label, bits)) = rest.rsplit_once(' ') else {
        bad()
    };
    let Ok(bits) = u64::from_str_radix(bits, 16) else {
        bad()
    };
    (label, f64::from_bits(bits))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(values: &[(&str, f64)]) -> (tempdir::Dir, String) {
        let dir = tempdir::Dir::new();
        let path = dir.path("golden.txt");
        let text: String = values.iter().map(|(k, v)| line(k, *v)).collect();
        std::fs::write(&path, text).expect("write");
        (dir, path)
    }

    /// A directory removed on drop (no dependency for one test).
    mod tempdir {
        pub struct Dir(std::path::PathBuf);
        impl Dir {
            pub fn new() -> Self {
                let p = std::env::temp_dir().join(format!(
                    "golden-test-{}-{:?}",
                    std::process::id(),
                    std::thread::current().id()
                ));
                std::fs::create_dir_all(&p).expect("temp dir");
                Dir(p)
            }
            pub fn path(&self, name: &str) -> String {
                self.0.join(name).display().to_string()
            }
        }
        impl Drop for Dir {
            fn drop(&mut self) {
                let _ = std::fs::remove_dir_all(&self.0);
            }
        }
    }

    fn owned(v: &[(&str, f64)]) -> Vec<(String, f64)> {
        v.iter().map(|(k, x)| ((*k).to_owned(), *x)).collect()
    }

    #[test]
    fn identical_values_pass_and_the_band_is_relative() {
        let (_d, path) = file(&[("a", 1.0), ("b", -2.5e-7)]);
        check(&path, &owned(&[("a", 1.0), ("b", -2.5e-7)]), 0.0);
        check(&path, &owned(&[("a", 1.0 + 1e-13), ("b", -2.5e-7)]), 1e-12);
    }

    #[test]
    #[should_panic(expected = "band 0e0")]
    fn bit_for_bit_rejects_the_last_bit() {
        let (_d, path) = file(&[("a", 1.0)]);
        check(
            &path,
            &owned(&[("a", f64::from_bits(1.0f64.to_bits() + 1))]),
            0.0,
        );
    }

    #[test]
    #[should_panic(expected = "at a: NaN")]
    fn a_nan_is_outside_any_band() {
        let (_d, path) = file(&[("a", 1.0)]);
        check(&path, &owned(&[("a", f64::NAN)]), 1.0);
    }

    #[test]
    #[should_panic(expected = "labels out of order")]
    fn labels_must_match() {
        let (_d, path) = file(&[("a", 1.0)]);
        check(&path, &owned(&[("b", 1.0)]), 0.0);
    }
}
