//! Every output format drtk writes, compared byte for byte with the bytes this version wrote
//! (`data/golden/`): a refactor that changes one digit of a CSV or JSON, or a field's name or
//! order, fails here. When a change is intended, rewrite the files with
//! `DRTK_BLESS=1 cargo test --release --test golden` and commit them with the reason.
//! Timings and paths are not in these outputs (the sweep's sidecar, which holds them, is not
//! compared).

mod common;

use common::{drtk, ok, repo_path, tmp};
use std::path::Path;

const PLANT: [&str; 6] = ["--m", "1.861", "--c", "2.495", "--k", "355.6"];

/// One output: a name under `data/golden/`, the command (`OUT` stands for the scratch
/// directory), and the file it writes under `OUT` (`None`: its standard output).
struct Case {
    name: &'static str,
    args: Vec<String>,
    file: Option<&'static str>,
}

fn case(name: &'static str, args: &[&str], file: Option<&'static str>) -> Case {
    Case {
        name,
        args: args.iter().map(|a| a.to_string()).collect(),
        file,
    }
}

fn with_plant(name: &'static str, cmd: &[&str], rest: &[&str], file: Option<&'static str>) -> Case {
    let args: Vec<&str> = cmd
        .iter()
        .chain(PLANT.iter())
        .chain(rest.iter())
        .copied()
        .collect();
    case(name, &args, file)
}

fn cases() -> Vec<Case> {
    let design = ["--h", "0.012", "--wd", "13.823"];
    vec![
        case(
            "design.json",
            &["design", "--config", "data/paper.toml", "--json"],
            None,
        ),
        with_plant(
            "roots_design.json",
            &["roots", "--design"],
            &[&design[..], &["--json"]].concat(),
            None,
        ),
        case(
            "roots_tds.json",
            &["roots", "--tds", "data/systems/michiels3.json", "--json"],
            None,
        ),
        with_plant(
            "map.csv",
            &["map"],
            &[
                "--h",
                "0.008,0.012",
                "--zeta-bar",
                "0.5",
                "--wd",
                "10,13.823",
                "--out",
                "OUT/map.csv",
            ],
            Some("map.csv"),
        ),
        with_plant(
            "map_sampled.csv",
            &["map"],
            &[
                "--h",
                "0.008,0.012",
                "--zeta-bar",
                "0.5",
                "--wd",
                "10,13.823",
                "--sampled",
                "fs=1000",
                "--out",
                "OUT/map_sampled.csv",
            ],
            Some("map_sampled.csv"),
        ),
        case(
            "simulate_sdof.csv",
            &[
                "simulate",
                "sdof",
                "--t-end",
                "4",
                "--stride",
                "120",
                "--out",
                "OUT/sdof.csv",
            ],
            Some("sdof.csv"),
        ),
        case(
            "simulate_absorber.csv",
            &[
                "simulate",
                "absorber",
                "--t-end",
                "6",
                "--stride",
                "120",
                "--out",
                "OUT/absorber.csv",
            ],
            Some("absorber.csv"),
        ),
        with_plant(
            "sensitivity.csv",
            &["sensitivity"],
            &[&design[..], &["--out", "OUT/sensitivity"]].concat(),
            Some("sensitivity/sensitivity.csv"),
        ),
        with_plant(
            "boundary.csv",
            &["boundary"],
            &[&design[..], &["--csv", "OUT/boundary.csv"]].concat(),
            Some("boundary.csv"),
        ),
        case(
            "stability.json",
            &["stability", "--tds", "data/systems/neutral2.json", "--json"],
            None,
        ),
        case(
            "hinf.json",
            &["hinf", "data/systems/tdcpy_feedback.json", "--json"],
            None,
        ),
    ]
}

/// The output of `c` run into `out`.
fn output_of(c: &Case, out: &Path) -> Vec<u8> {
    let args: Vec<String> = c
        .args
        .iter()
        .map(|a| a.replace("OUT", &out.display().to_string()))
        .collect();
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    // exit 1 is a negative verdict (unstable, not verified) with its output written
    let run = drtk(&refs);
    assert!(
        matches!(run.status.code(), Some(0 | 1)),
        "{}: exit {:?}: {}",
        c.name,
        run.status.code(),
        String::from_utf8_lossy(&run.stderr)
    );
    let stdout = String::from_utf8(run.stdout).unwrap();
    match c.file {
        None => stdout.into_bytes(),
        Some(f) => std::fs::read(out.join(f)).unwrap_or_else(|e| panic!("{}: {f}: {e}", c.name)),
    }
}

/// A sweep's merged table: the roots analysis over 12 points in 3 chunks.
fn sweep_output(out: &Path) -> Vec<u8> {
    let spec = out.join("spec.toml");
    std::fs::write(
        &spec,
        "analysis = \"roots\"\n[fixed]\nm = 1.861\nc = 2.495\nk = 355.6\n[[axis]]\nname = \"h\"\n\
         values = \"0.006:0.012:3\"\n[[axis]]\nname = \"wd\"\nvalues = \"8:16:4\"\n\
         [output]\ndir = \"out/x\"\nchunk_size = 4\n",
    )
    .unwrap();
    let dir = out.join("sweep");
    let (s, d) = (spec.display().to_string(), dir.display().to_string());
    ok(&drtk(&["sweep", "run", &s, "--out", &d]));
    ok(&drtk(&["sweep", "merge", &d]));
    std::fs::read(dir.join("results.csv")).unwrap()
}

#[test]
fn every_output_is_the_bytes_this_version_wrote() {
    let out = tmp("golden");
    let bless = std::env::var_os("DRTK_BLESS").is_some();
    let golden = repo_path("data/golden");
    let mut outputs: Vec<(&str, Vec<u8>)> = cases()
        .iter()
        .map(|c| (c.name, output_of(c, &out)))
        .collect();
    outputs.push(("sweep_roots.csv", sweep_output(&out)));
    let mut differ = Vec::new();
    for (name, bytes) in &outputs {
        let path = golden.join(name);
        if bless {
            std::fs::create_dir_all(&golden).unwrap();
            std::fs::write(&path, bytes).unwrap();
            continue;
        }
        let want = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if &want != bytes {
            let line = want
                .split(|&b| b == b'\n')
                .zip(bytes.split(|&b| b == b'\n'))
                .position(|(a, b)| a != b)
                .map_or("the length".to_string(), |i| format!("line {}", i + 1));
            differ.push(format!("{name} ({line})"));
        }
    }
    std::fs::remove_dir_all(&out).ok();
    assert!(
        differ.is_empty(),
        "outputs differ from data/golden/: {}",
        differ.join(", ")
    );
    assert_eq!(outputs.len(), 12);
}
