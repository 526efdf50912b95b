//! No panic, no abort, no hang and no exit 0 with a non-finite result, whatever the arguments:
//! a property test that draws argument vectors for every command from a hostile distribution
//! (NaN, infinities, 0, negatives, 1e308, 1e-320, 2^64 - 1, empty, lists where numbers go, text)
//! mixed with sane values, and runs the binary on each.
//!
//! Invariants: the exit code is 0, 1 or 2; standard error never says "panicked"; the run ends
//! within 20 s; a run that exits 0 prints and writes only finite numbers (no `NaN` or `inf`
//! token in its output or files; the input file `q.json` it writes itself is not counted).
//! Bounded (120 cases, a few seconds each at most) so that it runs in CI.

mod common;

use proptest::prelude::*;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Values that break naive parsing or arithmetic.
const HOSTILE: [&str; 14] = [
    "nan",
    "inf",
    "-inf",
    "0",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    "18446744073709551615",
    "",
    "1,2",
    "abc",
    "-0",
    "1e5",
];

/// A template: the command with `{}` where a drawn value goes, and sane values for each slot.
struct Template {
    args: &'static [&'static str],
    sane: &'static [&'static str],
}

const TEMPLATES: [Template; 30] = [
    Template {
        args: &[
            "optimise",
            "OUT/q3.json",
            "--param",
            "b={}:{}",
            "--starts",
            "{}",
            "--max-evaluations",
            "{}",
            "--sigma-min",
            "{}",
            "--json",
        ],
        sane: &["-3", "1", "2", "2000", "-50"],
    },
    Template {
        args: &[
            "hinf",
            "OUT/io.json",
            "--rtol",
            "{}",
            "--distance",
            "--json",
        ],
        sane: &["1e-9"],
    },
    Template {
        args: &["stability", "--qp", "OUT/q.json", "--json"],
        sane: &[],
    },
    Template {
        args: &[
            "margin",
            "OUT/q.json",
            "--delay",
            "tau[1]={}",
            "--from",
            "{}",
            "--up-to",
            "{}",
            "--json",
        ],
        sane: &["1", "0", "5"],
    },
    Template {
        args: &[
            "chart",
            "--qp",
            "OUT/q2.json",
            "--x",
            "t1={}:{}",
            "--y",
            "t2={}:{}",
            "--raster",
            "{}",
            // the JSON goes to OUT/chart/chart.json (on standard output it would fill the
            // pipe this test reads only at the end)
            "--out",
            "OUT/chart",
        ],
        sane: &["0", "3", "0", "3", "60"],
    },
    Template {
        args: &[
            "design", "--m", "{}", "--c", "{}", "--k", "{}", "--h", "{}", "--wd", "{}", "--kd",
            "{}", "--json",
        ],
        sane: &["1.861", "2.495", "355.6", "0.012", "13.823", "23.23"],
    },
    Template {
        args: &[
            "boundary",
            "--a",
            "{}",
            "--d",
            "{}",
            "--h",
            "{}",
            "--branches",
            "{}",
        ],
        sane: &["13.82", "1", "0.012", "1"],
    },
    Template {
        args: &[
            "simulate",
            "sdof",
            "--wd",
            "{}",
            "--force",
            "{}",
            "--t-end",
            "{}",
            "--dt",
            "{}",
            "--json",
            "--out",
            "OUT/sdof.csv",
        ],
        sane: &["13.823", "5", "6", "0.0001"],
    },
    Template {
        args: &[
            "simulate",
            "sdof",
            "--sampled",
            "--period",
            "{}",
            "--cutoff-hz",
            "{}",
            "--quantum",
            "{}",
            "--latency",
            "{}",
            "--t-end",
            "6",
            "--json",
            "--out",
            "OUT/sampled.csv",
        ],
        sane: &["0.001", "100", "0.0000016", "1"],
    },
    Template {
        args: &[
            "map",
            "--m",
            "1.861",
            "--c",
            "2.495",
            "--k",
            "355.6",
            "--h",
            "{}",
            "--zeta-bar",
            "{}",
            "--wd",
            "{}",
            "--max-g1",
            "{}",
            "--out",
            "OUT/map.csv",
        ],
        sane: &["0.012", "0.5", "5:20:3", "1000"],
    },
    Template {
        args: &[
            "map",
            "--m",
            "1.861",
            "--c",
            "2.495",
            "--k",
            "355.6",
            "--h",
            "{}",
            "--wd",
            "10,20",
            "--sampled",
            "fs={},fc={},latency={}",
            "--out",
            "OUT/sampled.csv",
        ],
        sane: &["0.012", "1000", "100", "0"],
    },
    Template {
        args: &[
            "design",
            "--structure",
            "data/structures/three_carts.toml",
            "--w",
            "{}",
            "--branches",
            "{}",
            "--json",
        ],
        sane: &["28", "2"],
    },
    Template {
        args: &[
            "simulate",
            "sdof",
            "--stride",
            "{}",
            "--dt",
            "{}",
            "--t-end",
            "{}",
            "--json",
            "--out",
            "OUT/stride.csv",
        ],
        sane: &["10", "0.0001", "4"],
    },
    Template {
        args: &[
            "roots",
            "--design",
            "--config",
            "data/paper.toml",
            "--wd",
            "{}",
            "--above",
            "{}",
            "--json",
        ],
        sane: &["13.823", "-50"],
    },
    Template {
        args: &[
            "sensitivity",
            "--config",
            "data/paper.toml",
            "--wd",
            "{}",
            "--monte-carlo",
            "{}",
            "--errors",
            "m={}%",
            "--json",
        ],
        sane: &["13.823", "20", "1"],
    },
    Template {
        args: &[
            "identify",
            "--synthetic",
            "OUT/syn",
            "--noise",
            "{}",
            "--quantum",
            "{}",
        ],
        sane: &["0.00001", "0"],
    },
    Template {
        args: &["qp", "--qp", "OUT/q.json", "--at", "{},{}", "--json"],
        sane: &["1", "1"],
    },
    Template {
        args: &[
            "roots",
            "--qp",
            "OUT/q.json",
            "--region",
            "{},{},{},{}",
            "--json",
        ],
        sane: &["-10", "2", "0", "30"],
    },
    Template {
        args: &[
            "sweep",
            "slurm",
            "sweeps/admissible.toml",
            "--tasks",
            "{}",
            "--cpus-per-task",
            "{}",
            "--partition",
            "{}",
            "--out",
            "OUT/sweep",
        ],
        sane: &["2", "1", "debug"],
    },
    Template {
        args: &[
            "boundary",
            "--config",
            "data/paper.toml",
            "--point",
            "{},{}",
            "--h",
            "{}",
            "--json",
        ],
        sane: &["-50", "10", "0.012"],
    },
    Template {
        args: &[
            "roots",
            "--tds",
            "data/systems/michiels3.json",
            "--region",
            "{},{},{},{}",
            "--json",
        ],
        sane: &["-3", "2", "-10", "10"],
    },
    Template {
        args: &[
            "roots",
            "--tds",
            "data/systems/neutral2.json",
            "--above",
            "{}",
            "--json",
        ],
        sane: &["-0.5"],
    },
    Template {
        args: &[
            "roots",
            "--tds",
            "data/systems/descriptor_loop.json",
            "--above",
            "{}",
            "--json",
        ],
        sane: &["-0.6"],
    },
    Template {
        args: &[
            "simulate",
            "--tds",
            "data/systems/michiels3.json",
            "--history",
            "const:{},{},{}",
            "--t-end",
            "{}",
            "--dt",
            "{}",
            "--json",
            "--out",
            "OUT/tds.csv",
        ],
        sane: &["1", "0", "0", "2", "0.001"],
    },
    Template {
        args: &[
            "design",
            "--structure",
            "data/structures/three_carts.toml",
            "--w",
            "{}",
            "--response",
            "OUT/response.csv",
            "--json",
        ],
        sane: &["28"],
    },
    Template {
        args: &[
            "design",
            "--m",
            "{}",
            "--c",
            "{}",
            "--k",
            "{}",
            "--wd",
            "{}",
            "--law",
            "acceleration",
            "--branches",
            "{}",
            "--json",
        ],
        sane: &["1.861", "2.495", "355.6", "13.823", "3"],
    },
    Template {
        args: &[
            "design",
            "--config",
            "data/paper.toml",
            "--wd",
            "{}",
            "--law",
            "distributed",
            "--window",
            "{}",
            "--branches",
            "{}",
            "--json",
        ],
        sane: &["16.537", "0.05", "2"],
    },
    Template {
        args: &[
            "sensitivity",
            "--config",
            "data/paper.toml",
            "--wd",
            "{}",
            "--law",
            "acceleration",
            "--monte-carlo",
            "{}",
            "--percent",
            "{}",
            "--json",
        ],
        sane: &["13.823", "20", "1"],
    },
    Template {
        args: &[
            "map",
            "--m",
            "1.861",
            "--c",
            "2.495",
            "--k",
            "355.6",
            "--law",
            "distributed",
            "--wd",
            "{}",
            "--window",
            "{}",
            "--out",
            "OUT/law_map.csv",
        ],
        sane: &["10:20:3", "0.05"],
    },
    Template {
        args: &[
            "simulate",
            "sdof",
            "--law",
            "acceleration",
            "--wd",
            "{}",
            "--t-end",
            "{}",
            "--sampled",
            "--period",
            "{}",
            "--json",
            "--out",
            "OUT/law_sim.csv",
        ],
        sane: &["16.537", "5", "0.001"],
    },
];

/// `NaN` or an infinity among the tokens of `text`.
fn non_finite_token(text: &str) -> Option<String> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '+'))
        .map(|t| t.trim_start_matches(['-', '+']))
        .find(|t| t.eq_ignore_ascii_case("nan") || t.eq_ignore_ascii_case("inf"))
        .map(String::from)
}

/// Every file under `dir`, with a non-finite token, if any.
fn non_finite_file(dir: &Path) -> Option<String> {
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).ok()?.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "csv" || x == "json") {
                let text = std::fs::read_to_string(&p).unwrap_or_default();
                if let Some(t) = non_finite_token(&text) {
                    return Some(format!("{}: {t}", p.display()));
                }
            }
        }
    }
    None
}

/// Runs one case and checks the invariants; returns the exit code.
fn run_case(
    template: usize,
    picks: &[Option<usize>],
    case: u64,
) -> Result<Option<i32>, TestCaseError> {
    let t = &TEMPLATES[template];
    let out = common::tmp(&format!("hostile-{case}"));
    let out_s = out.to_str().unwrap().to_string();
    // s + e^{-s}, for the templates that read a quasipolynomial file
    std::fs::write(
        out.join("q.json"),
        r#"{"delays": [0, 1], "coefs": [[0, 1], [1]]}"#,
    )
    .unwrap();
    // s + b e^{-s} for the optimiser's; x' = -x(t - 1) + u, y = x for hinf's
    std::fs::write(
        out.join("q3.json"),
        r#"{"delays": [0, 1], "coefs": [[0, 1], [{b}]]}"#,
    )
    .unwrap();
    std::fs::write(
        out.join("io.json"),
        r#"{"A": [[[0]], [[-1]]], "hA": [0, 1], "B": [[[1]]], "C": [[[1]]]}"#,
    )
    .unwrap();
    // s + 0.5 + e^{-t1 s} + 0.8 e^{-t2 s}, for the chart's template
    std::fs::write(
        out.join("q2.json"),
        r#"{"delays": [0, {t1}, {t2}], "coefs": [[0.5, 1], [1], [0.8]]}"#,
    )
    .unwrap();
    let mut slot = 0;
    let args: Vec<String> = t
        .args
        .iter()
        .map(|a| {
            if a.contains("{}") {
                let mut filled = String::new();
                let mut rest = *a;
                while let Some(i) = rest.find("{}") {
                    let v = match picks[slot % picks.len()] {
                        Some(h) => HOSTILE[h],
                        None => t.sane[slot],
                    };
                    slot += 1;
                    filled.push_str(&rest[..i]);
                    filled.push_str(v);
                    rest = &rest[i + 2..];
                }
                filled.push_str(rest);
                filled.replace("OUT", &out_s)
            } else {
                a.replace("OUT", &out_s)
            }
        })
        .collect();
    let mut child = Command::new(env!("CARGO_BIN_EXE_drtk"))
        .args(&args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(20) {
            child.kill().ok();
            child.wait().ok();
            return Err(TestCaseError::fail(format!("hung past 20 s: {args:?}")));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let output = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    let code = status.code();
    prop_assert!(
        matches!(code, Some(0..=2)),
        "exit {code:?} for {args:?}: {stderr}"
    );
    prop_assert!(!stderr.contains("panicked"), "panic for {args:?}: {stderr}");
    if code == Some(2) {
        // one line, the cause first
        prop_assert_eq!(
            stderr.trim_end().lines().count(),
            1,
            "{:?}: {}",
            args,
            stderr
        );
    }
    if code == Some(0) {
        prop_assert!(
            non_finite_token(&stdout).is_none(),
            "exit 0 with a non-finite number in the output for {args:?}: {stdout}"
        );
        let bad = non_finite_file(&out);
        prop_assert!(bad.is_none(), "exit 0 with {bad:?} for {args:?}");
    }
    std::fs::remove_dir_all(&out).ok();
    Ok(code)
}

/// The number of cases: 120, or `DRTK_HOSTILE_CASES`.
fn hostile_cases() -> u32 {
    std::env::var("DRTK_HOSTILE_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(120)
}

proptest! {
    // 120 cases in CI; DRTK_HOSTILE_CASES=800 for the full corpus of issue 27
    #![proptest_config(ProptestConfig { cases: hostile_cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn no_panic_no_hang_no_non_finite_success(
        template in 0..TEMPLATES.len(),
        picks in prop::collection::vec(prop::option::weighted(0.6, 0..HOSTILE.len()), 1..8),
        case in any::<u64>(),
    ) {
        run_case(template, &picks, case)?;
    }
}

#[test]
fn every_template_runs_with_sane_values() {
    // the sane values must succeed, or the property above tests nothing but refusals
    for (i, t) in TEMPLATES.iter().enumerate() {
        let picks = vec![None; t.sane.len()];
        let code = run_case(i, &picks, 1_000_000 + i as u64).unwrap();
        assert_eq!(code, Some(0), "template {i}: {:?}", t.args);
    }
}
