//! Golden files of the four scenarios (repo root `tests/golden/`): the SHA-256 of each run's full
//! CSV (`Run::to_csv`) and every 500th row of it, so that a mismatch says where it starts. The
//! files are compiled in with `include_str!`, so the same test asserts the same bits natively, in
//! Node and in Chromium.
//!
//! Regenerate (natively only) after an intended change of the numbers:
//!
//! ```text
//! IMPEDANCE_BLESS=1 cargo test -p impedance-core --test golden
//! ```

#[cfg(all(target_arch = "wasm32", feature = "browser-tests"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

mod common;

use impedance_core::{Scenario, CSV_HEADER};
use sha2::{Digest, Sha256};
use wasm_bindgen_test::wasm_bindgen_test;

/// One golden row every this many samples (and the last one).
const EVERY: usize = 500;

struct Golden {
    sha256: &'static str,
    rows: &'static str,
}

fn golden(s: Scenario) -> Golden {
    match s {
        Scenario::Paper1 => Golden {
            sha256: include_str!("../../../tests/golden/paper-1.sha256"),
            rows: include_str!("../../../tests/golden/paper-1.rows.csv"),
        },
        Scenario::Paper2 => Golden {
            sha256: include_str!("../../../tests/golden/paper-2.sha256"),
            rows: include_str!("../../../tests/golden/paper-2.rows.csv"),
        },
        Scenario::Paper3 => Golden {
            sha256: include_str!("../../../tests/golden/paper-3.sha256"),
            rows: include_str!("../../../tests/golden/paper-3.rows.csv"),
        },
        Scenario::Paper4 => Golden {
            sha256: include_str!("../../../tests/golden/paper-4.sha256"),
            rows: include_str!("../../../tests/golden/paper-4.rows.csv"),
        },
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The sampled rows: the header, then rows 0, EVERY, 2 EVERY, ... and the last row.
fn sampled_rows(csv: &str) -> String {
    let mut lines = csv.lines();
    let header = lines.next().unwrap_or_default();
    let rows: Vec<&str> = lines.collect();
    let mut out = String::new();
    out.push_str(header);
    out.push('\n');
    for (i, r) in rows.iter().enumerate() {
        if i % EVERY == 0 || i + 1 == rows.len() {
            out.push_str(r);
            out.push('\n');
        }
    }
    out
}

#[cfg(not(target_arch = "wasm32"))]
fn bless(s: Scenario, sha: &str, rows: &str) -> bool {
    if std::env::var_os("IMPEDANCE_BLESS").is_none() {
        return false;
    }
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(format!("{}.sha256", s.name())), format!("{sha}\n")).unwrap();
    std::fs::write(dir.join(format!("{}.rows.csv", s.name())), rows).unwrap();
    eprintln!("blessed {}: {sha}", s.name());
    true
}

#[cfg(target_arch = "wasm32")]
fn bless(_: Scenario, _: &str, _: &str) -> bool {
    false
}

fn check(s: Scenario) {
    let run = common::preset_run(s);
    let csv = run.to_csv();
    assert_eq!(csv.lines().count(), run.samples.len() + 1);
    assert_eq!(csv.lines().next(), Some(CSV_HEADER));
    let sha = hex(&Sha256::digest(csv.as_bytes()));
    let rows = sampled_rows(&csv);
    if bless(s, &sha, &rows) {
        return;
    }
    let g = golden(s);
    assert!(
        !g.rows.is_empty() && !g.sha256.trim().is_empty(),
        "{}: empty golden files; run `IMPEDANCE_BLESS=1 cargo test -p impedance-core --test golden`",
        s.name()
    );
    // Where does it start to differ?
    let header: Vec<&str> = CSV_HEADER.split(',').collect();
    for (k, (got, want)) in rows.lines().zip(g.rows.lines()).enumerate().skip(1) {
        if got != want {
            let col = got
                .split(',')
                .zip(want.split(','))
                .position(|(a, b)| a != b)
                .unwrap_or(0);
            let a: Vec<&str> = got.split(',').collect();
            let b: Vec<&str> = want.split(',').collect();
            panic!(
                "{}: golden row {} (sample {}, t = {}) differs first in column `{}`: got {} want {}\n\
                 got:  {got}\nwant: {want}",
                s.name(),
                k,
                ((k - 1) * EVERY).min(run.samples.len() - 1),
                b.first().copied().unwrap_or("?"),
                header.get(col).copied().unwrap_or("?"),
                a.get(col).copied().unwrap_or("?"),
                b.get(col).copied().unwrap_or("?"),
            );
        }
    }
    assert_eq!(
        rows.lines().count(),
        g.rows.lines().count(),
        "{}: number of golden rows",
        s.name()
    );
    assert_eq!(
        sha,
        g.sha256.trim(),
        "{}: the sampled rows agree but the SHA-256 of the full CSV differs (between them)",
        s.name()
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn golden_paper_1() {
    check(Scenario::Paper1);
}

#[wasm_bindgen_test(unsupported = test)]
fn golden_paper_2() {
    check(Scenario::Paper2);
}

#[wasm_bindgen_test(unsupported = test)]
fn golden_paper_3() {
    check(Scenario::Paper3);
}

#[wasm_bindgen_test(unsupported = test)]
fn golden_paper_4() {
    check(Scenario::Paper4);
}

#[wasm_bindgen_test(unsupported = test)]
fn sampled_rows_picks_every_500th_and_the_last() {
    let csv = format!(
        "{CSV_HEADER}\n{}",
        (0..1002).map(|i| format!("{i}\n")).collect::<String>()
    );
    assert_eq!(
        sampled_rows(&csv),
        format!("{CSV_HEADER}\n0\n500\n1000\n1001\n")
    );
}
