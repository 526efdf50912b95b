//! The command line, end to end: outputs of `drtk design` and `drtk qp`, and bad usage or input
//! giving exit code 2 with a one-line message that names the problem.

mod common;

use common::{drtk, ok_json, table_one};

use serde_json::Value;

const PAPER: [&str; 11] = [
    "design", "--m", "1.861", "--c", "2.495", "--k", "355.6", "--h", "0.012", "--wd", "13.823",
];

#[test]
fn design_json_has_the_contract_fields() {
    let mut args = PAPER.to_vec();
    args.push("--json");
    let out = drtk(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    for field in [
        "wn",
        "zeta",
        "kd",
        "a",
        "d",
        "h",
        "h_bounds",
        "w_hat",
        "b1",
        "b2",
        "g1",
        "g2",
        "theorem_applies",
    ] {
        assert!(!v[field].is_null(), "missing field {field}");
    }
    assert!((v["g1"].as_f64().unwrap() - 58.705_961_956_203).abs() < 1e-10);
    assert!((v["g2"].as_f64().unwrap() + 25.371_929_123_599_37).abs() < 1e-10);
    assert!((v["h_bounds"][1].as_f64().unwrap() - 0.012_411_976_359_719).abs() < 1e-14);
    assert_eq!(v["theorem_applies"], Value::Bool(true));
}

#[test]
fn design_table_is_readable() {
    let out = drtk(&PAPER);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("58.70596196"), "{text}");
    assert!(text.contains("Theorem 1 applies"));
}

#[test]
fn design_from_config_gives_both_paper_designs() {
    let out = drtk(&["design", "--config", "data/paper.toml", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    assert!((lines[1]["g1"].as_f64().unwrap() - 234.190_535_473_458).abs() < 1e-9);
    // a flag overrides the file
    let out = drtk(&[
        "design",
        "--config",
        "data/paper.toml",
        "--wd",
        "16.537",
        "--json",
    ]);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["g2"].as_f64().unwrap() + 23.392_125_590_673_39).abs() < 1e-9);
}

#[test]
fn design_writes_a_quasipolynomial_that_qp_reads_back() {
    let dir = std::env::temp_dir().join(format!("drtk-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("dr.json");
    let mut args = PAPER.to_vec();
    args.extend(["--qp-out", path.to_str().unwrap()]);
    assert!(drtk(&args).status.success());
    let out = drtk(&[
        "qp",
        "--qp",
        path.to_str().unwrap(),
        "--at",
        "0,13.823",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["kind"], "retarded");
    let residual = v["evaluations"][0]["relative_residual"].as_f64().unwrap();
    assert!(residual < 1e-14, "q(i wd) relative residual {residual}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn qp_accepts_qpmr_layout() {
    let dir = std::env::temp_dir().join(format!("drtk-cli-qpmr-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("neutral.toml");
    // s + 0.5 s e^{-s} + e^{-2s}, rows in descending powers
    std::fs::write(
        &path,
        "delays = [0.0, 1.0, 2.0]\ncoefs = [[1.0, 0.0], [0.5, 0.0], [0.0, 1.0]]\n",
    )
    .unwrap();
    let out = drtk(&[
        "qp",
        "--qp",
        path.to_str().unwrap(),
        "--qpmr-layout",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["kind"], "neutral");
    assert_eq!(v["difference_operator"]["coefs"][1].as_f64(), Some(0.5));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs drtk, expects exit code 2 and a one-line stderr containing every `needle`.
fn assert_usage_error(args: &[&str], needles: &[&str]) {
    let out = drtk(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "args {args:?}: stderr {err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "args {args:?}: '{n}' not in: {err}");
    }
}

fn with(flag: &str, value: &str) -> Vec<String> {
    let mut args: Vec<String> = PAPER.iter().map(|s| s.to_string()).collect();
    match args.iter().position(|a| a == flag) {
        Some(i) => args[i + 1] = value.to_string(),
        None => args.extend([flag.to_string(), value.to_string()]),
    }
    args
}

#[test]
fn bad_input_exits_2_naming_the_parameter_and_bound() {
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        (with("--m", "-1.861"), vec!["m = -1.861", "> 0"]),
        (with("--k", "0"), vec!["k = 0", "> 0"]),
        (with("--c", "-2"), vec!["c = -2", ">= 0"]),
        (with("--m", "nan"), vec!["m = NaN", "finite"]),
        (
            with("--h", "0.02"),
            vec!["h = 0.02", "bound (8)", "0.0124119"],
        ),
        (with("--h", "-0.01"), vec!["h = -0.01", "> 0"]),
        (with("--wd", "150"), vec!["wd = 150", "w_hat", "139.9979"]),
        (with("--wd", "0"), vec!["wd = 0", "> 0"]),
        (with("--kd", "1"), vec!["zeta_bar", "kd >="]),
    ];
    for (args, needles) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_usage_error(&args, &needles);
        let out = drtk(&args);
        assert_eq!(
            String::from_utf8_lossy(&out.stderr).trim().lines().count(),
            1
        );
    }
    assert_usage_error(&["design", "--m", "1"], &["missing --c"]);
    assert_usage_error(&["design", "--config", "no/such.toml"], &["no/such.toml"]);
    assert_usage_error(&["design", "--frobnicate"], &["--frobnicate"]);
    assert_usage_error(&["qp", "--qp", "no/such.json"], &["no/such.json"]);
    assert_usage_error(
        &["qp", "--qp", "data/reference/roots.json"],
        &["roots.json", "not a quasipolynomial"],
    );
}

/// Messages that say what was given: a negative force keeps its sign and the signed interval,
/// a far point of `boundary --point` is a bound (not a panic), `qp --at` where `e^{-tau s}`
/// overflows is refused (not NaN with exit 0), an empty system says it is empty.
#[test]
fn hostile_values_get_messages_that_name_them() {
    assert_usage_error(
        &["simulate", "sdof", "--force=-1e10"],
        &["force = -1e10", "[-1e9, 1e9]"],
    );
    assert_usage_error(
        &table_one("boundary", &["--h", "0.012", "--point", "1e308,-1e308"]),
        &["b1 = 1e308", "[-1e21, 1e21]"],
    );
    let d = common::tmp("hostile-messages");
    let q = d.join("q.json");
    let q_path = q.to_str().unwrap();
    let design = table_one(
        "design",
        &["--h", "0.012", "--wd", "13.823", "--qp-out", q_path],
    );
    assert!(drtk(&design).status.success());
    assert_usage_error(
        &["qp", "--qp", q_path, "--at=-1e5,0"],
        &["--at -100000,0", "floating-point range"],
    );
    // a config value of the wrong form names the key and both forms, not serde's Rust type
    let config = d.join("kd.toml");
    std::fs::write(
        &config,
        "[plant]\nm = 1.861\nc = 2.495\nk = 355.6\n[design]\nh = 0.012\nwd = 13.823\nvirtual_damping = \"abc\"\n",
    )
    .unwrap();
    assert_usage_error(
        &["design", "--config", config.to_str().unwrap()],
        &[
            "line 8",
            "virtual_damping = \"abc\"",
            "\"minimal\" or a number",
        ],
    );
    let empty = d.join("empty.json");
    std::fs::write(&empty, r#"{"A": [[]], "hA": [0]}"#).unwrap();
    assert_usage_error(
        &[
            "roots",
            "--tds",
            empty.to_str().unwrap(),
            "--region",
            "-1,1,0,1",
        ],
        &["A[0] is empty", "at least one state"],
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn the_simulation_summary_reads_after_the_switch_and_a_mirrored_force_mirrors_it() {
    let d = common::tmp("sim-window");
    let run = |force: &str, t_end: &str| {
        let out = d.join("s.csv");
        let arg = format!("--force={force}");
        ok_json(&drtk(&[
            "simulate",
            "sdof",
            &arg,
            "--t-end",
            t_end,
            "--json",
            "--out",
            out.to_str().unwrap(),
        ]))
    };
    let (up, down) = (run("5", "6"), run("-5", "6"));
    let window = |v: &serde_json::Value| {
        [
            v["window"][0].as_f64().unwrap(),
            v["window"][1].as_f64().unwrap(),
        ]
    };
    let [from, to] = window(&up);
    assert!(
        (from - 3.6).abs() < 1e-12 && (to - 6.0).abs() < 1e-12,
        "{from} {to}"
    );
    for v in [&up, &down] {
        assert_eq!(v["status"], "oscillating");
        // experiment 1's undamped oscillation at wd (the step phase is not in the window)
        assert!(
            (v["frequency"].as_f64().unwrap() - 13.823).abs() < 1e-5,
            "{v}"
        );
        assert!(
            v["envelope_growth_rate"].as_f64().unwrap().abs() < 1e-6,
            "{v}"
        );
    }
    let rel = (up["peak_amplitude"].as_f64().unwrap() - down["peak_amplitude"].as_f64().unwrap())
        .abs()
        / up["peak_amplitude"].as_f64().unwrap();
    assert!(rel < 1e-3, "{up} {down}");
    // a run that ends 1 s after the switch: the window starts at the switch, and one second
    // holds fewer than three peaks, for either sign
    for f in ["5", "-5"] {
        let v = run(f, "4");
        assert!(
            (window(&v)[0] - 3.0).abs() < 1e-12 && (window(&v)[1] - 4.0).abs() < 1e-12,
            "{v}"
        );
        assert_eq!(v["status"], "no_oscillation", "{v}");
    }
    // a stride that does not divide h / dt is refused up front, saying so
    assert_usage_error(
        &["simulate", "sdof", "--stride", "100"],
        &["stride = 100", "divides h / dt"],
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_map_with_an_impossible_implementation_or_no_valid_row_fails() {
    let d = common::tmp("map-invalid");
    let out = d.join("m.csv");
    let args = |extra: &[&str]| -> Vec<String> {
        let mut args: Vec<String> = [
            "map", "--m", "1.861", "--c", "2.495", "--k", "355.6", "--wd", "10:20:3", "--out",
        ]
        .map(String::from)
        .to_vec();
        args.push(out.to_str().unwrap().into());
        args.extend(extra.iter().map(|s| s.to_string()));
        args
    };
    let map = |extra: &[&str]| {
        let a = args(extra);
        drtk(&a.iter().map(String::as_str).collect::<Vec<_>>())
    };
    // a cut-off beyond its bound is the implementation's error, before any output
    let bad = args(&["--h", "0.01", "--sampled", "fs=1000,fc=1e308"]);
    assert_usage_error(
        &bad.iter().map(String::as_str).collect::<Vec<_>>(),
        &["--sampled", "cutoff_hz = 1e308", "[0.001, 1e9]"],
    );
    assert!(!out.exists(), "nothing is written for a refused map");
    // delays that are no whole number of 1 ms samples: every sampled verdict invalid, exit 1
    let r = map(&["--h", "0.0101,0.0203", "--sampled", "fs=1000"]);
    let text = String::from_utf8_lossy(&r.stdout);
    assert_eq!(r.status.code(), Some(1), "{text}");
    assert!(text.contains("every sampled verdict is invalid"), "{text}");
    // the same grid at whole samples: every verdict is a number, exit 0, rows streamed whole
    let r = map(&["--h", "0.01,0.02", "--sampled", "fs=1000"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let csv = std::fs::read_to_string(&out).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6, "{csv}");
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with("compensable,sampled_status")
    );
    assert!(csv.lines().skip(1).all(|l| l.ends_with(",ok")), "{csv}");
    // every point invalid (zeta_bar below the plant's damping): exit 1
    let r = map(&["--h", "0.01", "--zeta-bar", "0.01"]);
    let text = String::from_utf8_lossy(&r.stdout);
    assert_eq!(r.status.code(), Some(1), "{text}");
    assert!(text.contains("every point is invalid"), "{text}");
    std::fs::remove_dir_all(&d).ok();
}

/// Ctrl-C during a long map: the process stops at the library's next check and the
/// unfinished CSV's temporary goes with it (the target is left as it was).
#[cfg(unix)]
#[test]
fn an_interrupted_map_leaves_nothing_behind() {
    let d = common::tmp("map-interrupt");
    let out = d.join("big.csv");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_drtk"))
        .args([
            "map",
            "--m",
            "1.861",
            "--c",
            "2.495",
            "--k",
            "355.6",
            "--h",
            "0.001:0.05:100",
            "--zeta-bar",
            "0.1:0.9:100",
            "--wd",
            "5:40:100",
            "--out",
        ])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // a million points take about 16 s; the signal comes after the first batches
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let done = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(2), "{err}");
    assert!(err.contains("interrupted: nothing written"), "{err}");
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "{left:?}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn outside_theorem_on_request_is_reported() {
    let mut args: Vec<String> = with("--h", "0.02");
    args.extend(["--outside-theorem".into(), "--json".into()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = drtk(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["theorem_applies"], Value::Bool(false));
    assert_eq!(
        v["admissibility"]["conditions"][2]["holds"],
        Value::Bool(false)
    );
}

#[test]
fn roots_of_a_design_give_the_pair_and_the_decay_margin() {
    let mut args = PAPER.to_vec();
    args[0] = "roots";
    args.extend(["--design", "--json"]);
    let out = drtk(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "verified");
    let margin = v["decay_margin"].as_f64().unwrap();
    assert!((margin + 287.999_260_798_262_06).abs() < 1e-9, "{margin}");
    assert!(v["designed_root"]["re"].as_f64().unwrap().abs() < 1e-12);
    assert!((v["designed_root"]["im"].as_f64().unwrap() - 13.823).abs() < 1e-12);
    let first = &v["roots"][0];
    for field in ["re", "im", "multiplicity", "residual"] {
        assert!(!first[field].is_null(), "missing {field}");
    }
    assert!(v["count"].as_u64().unwrap() >= 2);
    assert!(v["counters"]["grid_nodes"].as_u64().is_some());
}

#[test]
fn roots_of_a_file_in_a_region_and_in_qpmr_layout() {
    let dir = std::env::temp_dir().join(format!("drtk-cli-roots-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("lambert.json");
    // s + e^{-s}, QPmR rows (descending powers)
    std::fs::write(&path, r#"{"delays": [0, 1], "coefs": [[1, 0], [0, 1]]}"#).unwrap();
    let p = path.to_str().unwrap();
    let out = drtk(&[
        "roots",
        "--qp",
        p,
        "--qpmr-layout",
        "--region",
        "-10,2,0,30",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "verified");
    assert_eq!(v["count"], 5);
    assert!((v["roots"][0]["re"].as_f64().unwrap() + 0.318_131_505_204_764_1).abs() < 1e-12);
    // rightmost mode: the spectral abscissa is W_0(-1)'s real part
    let out = drtk(&["roots", "--qp", p, "--qpmr-layout", "--json"]);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["spectral_abscissa"].as_f64().unwrap() + 0.318_131_505_204_764_1).abs() < 1e-12);
    assert_usage_error(
        &["roots", "--qp", p, "--region", "1,0,0,1"],
        &["region has no area", "re_min = 1"],
    );
    assert_usage_error(
        &["roots", "--qp", p, "--region", "0,1,2"],
        &["--region", "four numbers"],
    );
    assert_usage_error(
        &[
            "roots",
            "--qp",
            p,
            "--region",
            "-10,2,0,30",
            "--grid-step",
            "1e-6",
        ],
        &["grid would have", "nodes"],
    );
    assert_usage_error(&["roots", "--qp", "no/such.json"], &["no/such.json"]);
    assert_usage_error(&["roots"], &["--qp FILE, --tds FILE or --design"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn boundary_writes_csv_and_decides_membership_two_ways() {
    let dir = std::env::temp_dir().join(format!("drtk-cli-boundary-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv_path = dir.join("gamma.csv");
    let args = [
        "boundary",
        "--m",
        "1.861",
        "--c",
        "2.495",
        "--k",
        "355.6",
        "--h",
        "0.012",
        "--branches",
        "1",
        "--csv",
        csv_path.to_str().unwrap(),
    ];
    assert!(drtk(&args).status.success());
    let text = std::fs::read_to_string(&csv_path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("branch,w,b1,b2,rhp_side"));
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(
        (first[2] + 191.080_064_481_461_6).abs() < 1e-9
            && (first[3] + 16.116_132_062_648).abs() < 1e-9
    );
    assert!(
        text.lines().any(|l| l.starts_with("1,")),
        "branch 1 missing"
    );
    // membership: the design point's neighbourhood inside, a far point outside
    let json = |p: &str| -> Value {
        let out = drtk(&[
            "boundary",
            "--a",
            "13.823171288870784",
            "--d",
            "1",
            "--h",
            "0.012",
            "--point",
            p,
            "--json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let inside = json("30,-10");
    assert_eq!(inside["membership"]["inside_polygon"], true);
    assert_eq!(inside["membership"]["rhp_count"], 0);
    let outside = json("-300,0");
    assert_eq!(outside["membership"]["inside_polygon"], false);
    assert_eq!(
        outside["membership"]["rhp_count"], 1,
        "b1 < -a^2: one real root in the RHP"
    );
    assert_eq!(outside["membership"]["agree"], true);
    assert_usage_error(&["boundary", "--a", "13.8", "--d", "1"], &["missing --h"]);
    assert_usage_error(
        &["boundary", "--a", "-1", "--d", "1", "--h", "0.01"],
        &["a = -1", "> 0"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn map_writes_one_row_per_point_and_a_sidecar() {
    let dir = std::env::temp_dir().join(format!("drtk-cli-map-{}", std::process::id()));
    let out = dir.join("m.csv");
    let args = table_one(
        "map",
        &[
            "--h",
            "0.006,0.012",
            "--zeta-bar",
            "0.3:0.5:3",
            "--wd",
            "5:140:4",
            "--band",
            "0,50.26",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let run = drtk(&args);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let mut reader = csv::Reader::from_path(&out).unwrap();
    let headers = reader.headers().unwrap().clone();
    for col in [
        "h",
        "zeta_bar",
        "wd",
        "theorem_applies",
        "w_hat",
        "g1",
        "g2",
        "kd",
        "rhp_count",
        "decay_margin",
        "is_dr",
        "status",
    ] {
        assert!(headers.iter().any(|h| h == col), "column {col}");
    }
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 2 * 3 * 4);
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    // the paper's point family: h = 0.012, zeta_bar = 0.5 is a DR at wd = 50 (in band)
    let paper = rows
        .iter()
        .find(|r| {
            &r[col("h")] == "0.012" && &r[col("zeta_bar")] == "0.5" && &r[col("wd")] == "50.0"
        })
        .unwrap();
    assert_eq!(&paper[col("is_dr")], "true");
    assert_eq!(&paper[col("in_band")], "true");
    let beyond = rows
        .iter()
        .find(|r| {
            &r[col("wd")] == "140.0" && &r[col("h")] == "0.012" && &r[col("zeta_bar")] == "0.5"
        })
        .unwrap();
    assert_eq!(&beyond[col("in_band")], "false");
    let sidecar: Value =
        serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap())
            .unwrap();
    assert_eq!(sidecar["grid_points"], 24);
    assert_eq!(sidecar["summary"]["points"], 24);
    assert!(!sidecar["tool_version"].is_null());
    assert_usage_error(
        &[
            "map", "--m", "1", "--c", "0.1", "--k", "1", "--h", "0:1:0", "--wd", "1",
        ],
        &["--h", "empty"],
    );
    assert_usage_error(
        &[
            "map", "--m", "1", "--c", "0.1", "--k", "1", "--h", "0.01", "--wd", "1", "--band",
            "5,1",
        ],
        &["--band", "LO < HI"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn simulate_writes_the_experiments_and_the_sampled_loop() {
    let dir = std::env::temp_dir().join(format!("drtk-cli-sim-{}", std::process::id()));
    let csv_path = dir.join("sdof.csv");
    let out = drtk(&[
        "simulate",
        "sdof",
        "--t-end",
        "6",
        "--out",
        csv_path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv_path).unwrap();
    assert_eq!(text.lines().next(), Some("t,x,v,f,u"));
    assert_eq!(text.lines().count(), 1 + 6001);
    let sampled = dir.join("sampled.csv");
    let out = drtk(&[
        "simulate",
        "sdof",
        "--sampled",
        "--velocity",
        "difference",
        "--t-end",
        "10",
        "--out",
        sampled.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let said = String::from_utf8(out.stdout).unwrap();
    assert!(said.contains("-0.006634"), "{said}");
    // the encoder study: amplitude spread over offsets beside the linear loop's, the same run
    // for the same seed; a required argument is named in the one-line usage error
    let args = [
        "simulate",
        "sdof",
        "--sampled",
        "--quantum",
        "1e-5",
        "--seeds",
        "6",
        "--t-end",
        "8",
        "--json",
        "--out",
        sampled.to_str().unwrap(),
    ];
    let a = ok_json(&drtk(&args));
    let b = ok_json(&drtk(&args));
    assert_eq!(a["encoder"], b["encoder"]);
    let e = &a["encoder"];
    assert_eq!(e["amplitudes"].as_array().unwrap().len(), 6);
    let (lin, mean) = (
        e["linear_amplitude"].as_f64().unwrap(),
        e["mean"].as_f64().unwrap(),
    );
    // a 1e-5 m encoder on a ~1 cm oscillation: within 1e-3 of the linear amplitude
    assert!(lin > 5e-3 && ((mean - lin) / lin).abs() < 1e-3, "{e}");
    assert!(e["std"].as_f64().unwrap() > 0.0);
    assert_usage_error(
        &[
            "simulate",
            "sdof",
            "--sampled",
            "--quantum",
            "1e-5",
            "--seeds",
            "0",
        ],
        &["seeds = 0"],
    );
    assert_usage_error(&["simulate", "--sampled"], &["<SCENARIO>"]);
    assert_usage_error(&["simulate", "absorber", "--sampled"], &["sdof"]);
    assert_usage_error(
        &["simulate", "sdof", "--dt", "7e-4"],
        &["not a multiple of dt"],
    );
    assert_usage_error(
        &["simulate", "sdof", "--dt", "2.5e-3"],
        &["not a whole number of steps"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sensitivity_lists_every_parameter() {
    let mut args = PAPER.to_vec();
    args[0] = "sensitivity";
    args.push("--json");
    let out = drtk(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v["sensitivities"].as_array().unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["parameter"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["m", "c", "k", "h", "g1", "g2", "kd"]);
    // c and kd enter the loop identically
    assert_eq!(rows[1]["d_re"], rows[6]["d_re"]);
}

#[test]
fn sensitivity_monte_carlo_worst_case_and_sampled_write_their_files() {
    let dir = std::env::temp_dir().join(format!("drtk-cli-sensitivity-{}", std::process::id()));
    let mut args = PAPER.to_vec();
    args[0] = "sensitivity";
    let dir_s = dir.to_str().unwrap();
    args.extend([
        "--monte-carlo",
        "300",
        "--errors",
        "m=1%,k=uniform:2%,g2=0.5%",
        "--absorber",
        "--primary",
        "2.793,4.325,763.8",
        "--worst-case",
        "--sampled",
        "fs=1000/2000,fc=100/none",
        "--json",
        "--out",
        dir_s,
    ]);
    let out = drtk(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let mc = &v["monte_carlo"];
    assert_eq!(mc["samples"], 300);
    assert_eq!(mc["errors"][1][1]["kind"], "uniform");
    assert!(mc["growth_rate"]["p95"].as_f64().unwrap() > 0.0);
    assert!(mc["residual_amplitude"]["p50"].as_f64().unwrap() > 0.0);
    let g = &v["worst_case"]["growth"];
    // the box's half-widths are the percentages: m 1 %, k 2 %, g2 0.5 %
    let errs = g["errors"].as_array().unwrap();
    assert!((errs[1][1].as_f64().unwrap().abs() - 2.0).abs() < 1e-15);
    assert!(g["value"].as_f64().unwrap() > 0.0);
    assert_eq!(v["sampled"].as_array().unwrap().len(), 4);
    let csv = std::fs::read_to_string(dir.join("monte_carlo.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "index,error_m_percent,error_k_percent,error_g2_percent,growth_rate,frequency,\
         decay_margin,rhp_count,stable,status,residual_amplitude,coupled_stable"
    );
    assert_eq!(lines.count(), 300);
    for f in [
        "sensitivity.csv",
        "monte_carlo.json",
        "worst_case.json",
        "sampled.csv",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let sampled = std::fs::read_to_string(dir.join("sampled.csv")).unwrap();
    assert!(sampled.starts_with("fs_hz,velocity,cutoff_hz,latency,growth_rate,"));
    // the same seed gives the same samples
    let again = drtk(&args);
    assert_eq!(again.stdout, out.stdout);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sensitivity_rejects_bad_errors_and_settings() {
    let base = {
        let mut a = PAPER.to_vec();
        a[0] = "sensitivity";
        a
    };
    let with_args = |extra: &[&'static str]| {
        let mut a = base.clone();
        a.extend_from_slice(extra);
        a
    };
    assert_usage_error(
        &with_args(&["--monte-carlo", "10", "--errors", "mass=1%"]),
        &["unknown parameter 'mass'"],
    );
    assert_usage_error(
        &with_args(&["--monte-carlo", "10", "--errors", "m=-1%"]),
        &["m = -1", ">= 0"],
    );
    assert_usage_error(&with_args(&["--worst-case"]), &["need --errors"]);
    assert_usage_error(
        &with_args(&["--sampled", "fs=1000,q=3"]),
        &["unknown key 'q'"],
    );
}

#[test]
fn identify_reads_csv_writes_a_plant_and_names_bad_lines() {
    let dir = std::env::temp_dir().join(format!("drtk-cli-identify-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let out = drtk(&["identify", "--synthetic", d]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let plant = dir.join("plant.toml");
    let steps: Vec<String> = ["1", "2", "3"]
        .iter()
        .map(|f| dir.join(format!("steps_{f}N.csv")).display().to_string())
        .collect();
    let sweep = dir.join("sweep.csv").display().to_string();
    let mut args = vec!["identify", "--step"];
    args.extend(steps.iter().map(String::as_str));
    args.extend([
        "--sweep",
        &sweep,
        "--json",
        "--write-plant",
        plant.to_str().unwrap(),
    ]);
    let out = drtk(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    // the synthetic records are held by a DAC (zero-order hold): the identified plant, the
    // time-domain fit on the exact sampled plant, is Table I's to rounding; the frequency-domain
    // fit, which treats the held samples as a continuous force, carries the hold's lag
    for (name, want) in [("m", 1.861), ("c", 2.495), ("k", 355.6)] {
        let got = v["plant"][name].as_f64().unwrap();
        assert!(((got - want) / want).abs() < 1e-9, "{name} {got}");
    }
    let m = v["fit"]["plant"]["m"].as_f64().unwrap();
    assert!((m - 1.861).abs() > 1e-4, "{m}");
    let fd = v["validation_fit_percent"]["fit"].as_f64().unwrap();
    assert!(fd > 99.0 && fd < 99.9999, "{fd}");
    assert!(v["validation_time_domain_percent"].as_f64().unwrap() > 99.99999);
    for s in v["step_validation"].as_array().unwrap() {
        assert!(s["fit_percent"].as_f64().unwrap() > 99.99999, "{s}");
    }
    assert!(v.get("coherence").is_none());
    // a continuous force, only sampled: the frequency-domain fit is exact again
    let cont = dir.join("continuous");
    let c = cont.to_str().unwrap();
    let out = drtk(&["identify", "--synthetic", c, "--input-hold", "continuous"]);
    assert!(out.status.success());
    let cont_sweep = cont.join("sweep.csv").display().to_string();
    let v = ok_json(&drtk(&[
        "identify",
        "--sweep",
        &cont_sweep,
        "--input-hold",
        "continuous",
        "--json",
    ]));
    let m = v["fit"]["plant"]["m"].as_f64().unwrap();
    assert!((m - 1.861).abs() < 1e-5, "{m}");
    // two noisy sweeps at once: coherence, one initial state and validation fit per record
    let noisy: Vec<String> = (0..2)
        .map(|i| {
            let d = dir.join(format!("noisy{i}"));
            let out = drtk(&[
                "identify",
                "--synthetic",
                d.to_str().unwrap(),
                "--noise",
                &format!("{}e-5", i + 1),
            ]);
            assert!(out.status.success());
            d.join("sweep.csv").display().to_string()
        })
        .collect();
    let v = ok_json(&drtk(&[
        "identify", "--sweep", &noisy[0], &noisy[1], "--json",
    ]));
    let records = v["time_domain"]["records"].as_array().unwrap();
    assert_eq!(records.len(), 2);
    let coherence = &v["coherence"];
    assert!(coherence["min"].as_f64().unwrap() < coherence["mean"].as_f64().unwrap());
    assert!(coherence["mean"].as_f64().unwrap() > 0.99, "{coherence}");
    for (name, want) in [("m", 1.861), ("c", 2.495), ("k", 355.6)] {
        let got = v["plant"][name].as_f64().unwrap();
        assert!(((got - want) / want).abs() < 1e-3, "{name} {got}");
    }
    // the plant file is a config that drtk design reads
    let out = drtk(&[
        "design",
        "--config",
        plant.to_str().unwrap(),
        "--h",
        "0.012",
        "--wd",
        "13.823",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // bad files name the file and the line
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "t,u,x\n0,0,0\n0.001,0,0\n0.001,0,0\n").unwrap();
    let b = bad.to_str().unwrap();
    assert_usage_error(
        &["identify", "--sweep", b],
        &["bad.csv, line 4", "does not increase"],
    );
    std::fs::write(&bad, "t,u,x\n0,0,0\n0.001,NaN,0\n0.002,0,0\n").unwrap();
    assert_usage_error(&["identify", "--sweep", b], &["bad.csv, line 3", "u = NaN"]);
    std::fs::write(&bad, "t,u,x\n0,0,0\n0.001,abc,0\n").unwrap();
    assert_usage_error(
        &["identify", "--sweep", b],
        &["bad.csv, line 3", "'abc' is not a number"],
    );
    std::fs::write(&bad, "time,force,pos\n0,0,0\n").unwrap();
    assert_usage_error(
        &["identify", "--sweep", b],
        &["bad.csv, line 1", "no column 't'", "--columns"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The control force of a simulation CSV against the law with the design's numbers:
/// `u = -g1 x(t-h) - g2 v(t-h) - kd v(t)` from the CSV's own columns, lag `h / step` rows.
fn max_law_error(csv: &std::path::Path, x: &str, v: &str, d: &Value, g: (f64, f64)) -> f64 {
    let mut r = csv::Reader::from_path(csv).unwrap();
    let head = r.headers().unwrap().clone();
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let (ix, iv, iu, it) = (col(x), col(v), col("u"), col("t"));
    let rows: Vec<Vec<f64>> = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|c| c.parse().unwrap()).collect())
        .collect();
    let step = rows[1][it] - rows[0][it];
    let lag = (d["h"].as_f64().unwrap() / step).round() as usize;
    let kd = d["kd"].as_f64().unwrap();
    let mut worst = 0.0f64;
    for (i, row) in rows.iter().enumerate().skip(lag) {
        let u = row[iu];
        if u.abs() > 0.0 {
            let law = -g.0 * rows[i - lag][ix] - g.1 * rows[i - lag][iv] - kd * row[iv];
            worst = worst.max((u - law).abs() / law.abs().max(1e-3));
        }
    }
    worst
}

#[test]
fn a_config_with_its_own_kd_is_the_design_simulated() {
    use common::{ok, ok_json, tmp};
    let dir = tmp("kd40");
    let text = std::fs::read_to_string("data/paper.toml")
        .unwrap()
        .replace("virtual_damping = \"minimal\"", "virtual_damping = 40.0");
    assert!(text.contains("virtual_damping = 40.0"));
    let config = dir.join("kd40.toml");
    std::fs::write(&config, text).unwrap();
    let config = config.to_str().unwrap();
    let designed: Value = serde_json::from_str(
        ok(&drtk(&[
            "design", "--config", config, "--wd", "13.823", "--json",
        ]))
        .trim(),
    )
    .unwrap();
    assert!((designed["kd"].as_f64().unwrap() - 40.0).abs() <= 0.0);
    let (g1, g2) = (
        designed["g1"].as_f64().unwrap(),
        designed["g2"].as_f64().unwrap(),
    );
    assert!((g1 - 96.98).abs() < 0.01, "{g1}");
    // one simulation with the config: its JSON summary and the CSV it wrote
    let simulate = |scenario: &str, file: &str, extra: &[&str]| {
        let out = dir.join(file);
        let mut args = vec![
            "simulate", scenario, "--config", config, "--wd", "13.823", "--json", "--out",
        ];
        let o = out.to_str().unwrap().to_string();
        args.push(&o);
        args.extend_from_slice(extra);
        (ok_json(&drtk(&args)), out)
    };
    // ideal, sdof: the summary reports the design, the CSV's u is its law
    let (s, out) = simulate("sdof", "sdof.csv", &[]);
    for f in ["g1", "g2", "kd", "h"] {
        assert_eq!(s["design"][f], designed[f], "{f}");
    }
    assert_eq!(s["status"], "oscillating");
    assert!(max_law_error(&out, "x", "v", &designed, (g1, g2)) < 1e-12);
    // absorber: the law acts on the absorber's own coordinates
    let (s, out) = simulate("absorber", "absorber.csv", &[]);
    assert_eq!(s["design"]["kd"], designed["kd"]);
    assert!(max_law_error(&out, "xa", "va", &designed, (g1, g2)) < 1e-12);
    // sampled: the same gains and kd go to the controller
    let (s, _) = simulate("sdof", "sampled.csv", &["--sampled", "--velocity", "exact"]);
    assert_eq!(s["design"]["g1"], designed["g1"]);
    assert_eq!(s["sampled"]["delay_samples"], 12);
    // drtk paper runs to the end for this design (exit 1: it is not the paper's), files written
    let paper = drtk(&["paper", "--config", config, "--out", dir.to_str().unwrap()]);
    assert_eq!(
        paper.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&paper.stderr)
    );
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("paper/design.json")).unwrap())
            .unwrap();
    assert_eq!(json["designs"][0]["kd"], designed["kd"]);
    assert_eq!(json["designs"][0]["g1"], designed["g1"]);
}

/// A sweep record made as a 1 kHz rig makes it (the force held over each sample; generated
/// here by RK4 on the held force, independently of drtk) of a plant that is not the paper's:
/// the default zero-order-hold time-domain fit returns the plant to 1e-6, the frequency-domain
/// fit beside it carries the hold's lag in its damping, and `--input-hold continuous` keeps
/// the frequency-domain fit alone.
#[test]
fn identify_with_the_dac_hold_recovers_an_unseen_plant() {
    let (m, c, k) = (2.6, 3.3, 540.0);
    let period = 1e-3;
    let chirp = analysis::simulate::Signal::Chirp {
        amplitude: 0.772,
        f0_hz: 0.1,
        f1_hz: 6.0,
        duration: 90.0,
        ramp: 2.0,
    };
    let (mut x, mut v) = (0.0f64, 0.0f64);
    let mut text = String::from("t,u,x\n");
    let sub = 50;
    let h = period / sub as f64;
    let f = |x: f64, v: f64, u: f64| (v, (u - c * v - k * x) / m);
    for i in 0..=110_000 {
        let t = i as f64 * period;
        let u = chirp.at(t);
        text.push_str(&format!("{t},{u},{x}\n"));
        for _ in 0..sub {
            let (a1, b1) = f(x, v, u);
            let (a2, b2) = f(x + 0.5 * h * a1, v + 0.5 * h * b1, u);
            let (a3, b3) = f(x + 0.5 * h * a2, v + 0.5 * h * b2, u);
            let (a4, b4) = f(x + h * a3, v + h * b3, u);
            x += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            v += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
        }
    }
    let dir = common::tmp("identify-hold");
    let path = dir.join("sweep.csv");
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap();
    let out = common::ok_json(&drtk(&["identify", "--sweep", p, "--json"]));
    let rel = |v: &Value, want: f64| (v.as_f64().unwrap() - want).abs() / want;
    assert_eq!(out["time_domain"]["hold"], "zoh");
    for (name, want) in [("m", m), ("c", c), ("k", k)] {
        assert!(
            rel(&out["plant"][name], want) < 1e-6,
            "{name}: {}",
            out["plant"][name]
        );
        assert!(out["time_domain"]["std_errors"].is_array());
    }
    assert!(
        rel(&out["fit"]["plant"]["c"], c) > 1e-3,
        "{}",
        out["fit"]["plant"]["c"]
    );
    let cont = common::ok_json(&drtk(&[
        "identify",
        "--sweep",
        p,
        "--input-hold",
        "continuous",
        "--json",
    ]));
    assert!(cont.get("time_domain").is_none());
    assert_eq!(cont["plant"], cont["fit"]["plant"]);
    let bad = drtk(&["identify", "--sweep", p, "--input-hold", "sampled"]);
    assert_eq!(bad.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `drtk map --sampled`: the implemented loop's columns beside the ideal ones; bad specs exit 2.
#[test]
fn map_sampled_adds_the_implemented_loops_columns() {
    let dir = common::tmp("map-sampled");
    let out = dir.join("map.csv");
    let text = common::ok(&common::drtk(&table_one(
        "map",
        &[
            "--h",
            "0.012",
            "--zeta-bar",
            "0.5",
            "--wd",
            "13.823,16.537",
            "--sampled",
            "fs=1000,fc=100",
            "--out",
            out.to_str().unwrap(),
        ],
    )));
    assert!(text.contains("2 compensable"), "{text}");
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    let growth: f64 = first[col("sampled_growth_rate")].parse().unwrap();
    // the paper's first design at 1 kHz with the 100 Hz filter decays at -2.8e-2 per s
    assert!((growth + 2.8e-2).abs() < 1e-3, "{growth}");
    assert_eq!(first[col("sampled_is_dr")], "false");
    assert_eq!(first[col("compensable")], "true");
    assert_eq!(first[col("sampled_status")], "ok");
    for bad in [
        "fs=abc",
        "fc=100",
        "fs=1000,velocity=magic",
        "fs=1000,latency=-1",
    ] {
        let o = common::drtk(&table_one(
            "map",
            &[
                "--h",
                "0.012",
                "--wd",
                "13.823",
                "--sampled",
                bad,
                "--out",
                out.to_str().unwrap(),
            ],
        ));
        assert_eq!(o.status.code(), Some(2), "{bad}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("--sampled") && err.lines().count() == 1,
            "{err}"
        );
    }
}

/// `[plant]` of data/reference/laws.json's case `law` at `wd`.
fn laws_case(law: &str, wd: &str) -> Value {
    let text = std::fs::read_to_string(common::repo_path("data/reference/laws.json")).unwrap();
    let all: Value = serde_json::from_str(&text).unwrap();
    all["cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["law"] == law && c["wd"] == wd)
        .unwrap()
        .clone()
}

#[test]
fn design_with_the_other_laws_matches_the_reference_and_says_where_they_fail() {
    let num = |v: &Value| -> f64 { v.as_str().unwrap().parse().unwrap() };
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    for (law, extra, wd) in [
        ("acceleration", None, "13.823"),
        ("acceleration", None, "16.537"),
        ("distributed", Some("0.05"), "13.823"),
    ] {
        let mut args = table_one("design", &["--law", law, "--wd", wd, "--json"]);
        if let Some(w) = extra {
            args.extend(["--window", w]);
        }
        let v = ok_json(&drtk(&args));
        let want = laws_case(law, wd);
        assert_eq!(v["status"], "verified", "{law} {wd}");
        assert!(rel(v["law"]["g"].as_f64().unwrap(), num(&want["g"])) < 1e-12);
        assert!(rel(v["law"]["tau"].as_f64().unwrap(), num(&want["tau"])) < 1e-12);
        assert_eq!(v["law"]["law"], law);
        let b = &v["branches"][0];
        assert_eq!(b["verdict"], "resonator");
        assert!(b["pair"]["re"].as_f64().unwrap().abs() < 1e-12);
    }
    // from the parameter file's [design] law and window, both frequencies, the table
    let dir = common::tmp("laws-config");
    let cfg = dir.join("laws.toml");
    std::fs::write(
        &cfg,
        "[plant]\nm = 1.861\nc = 2.495\nk = 355.6\n[design]\nwd = [13.823, 16.537]\nlaw = \"distributed\"\nwindow = 0.05\nbranches = 2\n",
    )
    .unwrap();
    let text = common::ok(&drtk(&["design", "--config", cfg.to_str().unwrap()]));
    assert_eq!(text.matches("status: verified").count(), 2, "{text}");
    assert!(text.contains("averaging window"), "{text}");
    // below the minimum frequency: not strongly stable, exit 1, never verified
    let out = drtk(&table_one(
        "design",
        &["--law", "acceleration", "--wd", "5", "--json"],
    ));
    assert_eq!(out.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "not_strongly_stable");
    assert!((v["min_frequency"].as_f64().unwrap() - 9.797525678).abs() < 1e-8);
    // what each law does not take
    let base = table_one("design", &["--wd", "13.823"]);
    let args = |rest: &[&'static str]| -> Vec<&str> {
        let mut a = base.clone();
        a.extend_from_slice(rest);
        a
    };
    assert_usage_error(&args(&["--law", "distributed"]), &["missing --window"]);
    assert_usage_error(
        &args(&["--law", "acceleration", "--h", "0.012"]),
        &["--h", "position-velocity"],
    );
    assert_usage_error(
        &args(&["--law", "acceleration", "--window", "0.1"]),
        &["--window", "distributed"],
    );
    assert_usage_error(
        &args(&["--h", "0.012", "--window", "0.1"]),
        &["--window", "acceleration and distributed"],
    );
    assert_usage_error(
        &args(&["--law", "distributed", "--window", "nan"]),
        &["window"],
    );
    assert_usage_error(
        &args(&["--law", "acceleration", "--branches", "101"]),
        &["branches = 101"],
    );
    assert_usage_error(&args(&["--law", "position"]), &["--structure"]);
    // a window of whole periods cannot act at wd: 2 pi / 13.823
    assert_usage_error(
        &args(&["--law", "distributed", "--window", "0.45454570695070434"]),
        &["whole number of periods"],
    );
    // a window just off whole periods asks for a huge gain: its branches are not certified
    let out = drtk(&args(&[
        "--law",
        "distributed",
        "--window",
        "0.4545",
        "--json",
    ]));
    assert_eq!(out.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "not_certified");
    assert_eq!(v["branches"][0]["verdict"], "unstable");
    assert!(
        v["branches"][1]["reason"]
            .as_str()
            .unwrap()
            .contains("grid")
    );
    assert_usage_error(
        &[
            "design",
            "--structure",
            "data/structures/three_carts.toml",
            "--law",
            "acceleration",
            "--window",
            "0.1",
        ],
        &["--window"],
    );
}

#[test]
fn simulate_with_the_other_laws_sustains_the_designed_oscillation() {
    let dir = common::tmp("laws-simulate");
    for (law, window, wd) in [
        ("acceleration", None, "13.823"),
        ("distributed", Some("0.05"), "16.537"),
    ] {
        let out = dir.join(format!("{law}.csv"));
        let mut args = vec![
            "simulate",
            "sdof",
            "--law",
            law,
            "--wd",
            wd,
            "--t-end",
            "20",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ];
        if let Some(w) = window {
            args.extend(["--window", w]);
        }
        let v = ok_json(&drtk(&args));
        assert_eq!(v["design"]["status"], "verified", "{law}");
        assert_eq!(v["status"], "oscillating");
        let wd: f64 = wd.parse().unwrap();
        let growth = v["envelope_growth_rate"].as_f64().unwrap();
        assert!(growth.abs() < 1e-8, "{law}: growth {growth:e}");
        let w = v["frequency"].as_f64().unwrap();
        assert!((w - wd).abs() < 1e-6 * wd, "{law}: frequency {w}");
        // the acceleration law's neutral delay is a whole number of steps of at most 1e-4 s
        let dt = v["integration"]["dt"].as_f64().unwrap();
        let tau = v["design"]["law"]["tau"].as_f64().unwrap();
        assert!(dt <= 1e-4);
        if law == "acceleration" {
            let steps = tau / dt;
            assert!((steps - steps.round()).abs() < 1e-9, "{steps}");
        }
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.starts_with("t,x,v,f\n"));
    }
    // experiment 2: the law on the absorber holds the primary still at wd
    for (law, window) in [("acceleration", None), ("distributed", Some("0.05"))] {
        let out = dir.join(format!("{law}-absorber.csv"));
        let mut args = vec![
            "simulate",
            "absorber",
            "--law",
            law,
            "--wd",
            "16.537",
            "--t-end",
            "120",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ];
        if let Some(w) = window {
            args.extend(["--window", w]);
        }
        let v = ok_json(&drtk(&args));
        // the primary's peak over the last 40 %: transients at e^{-0.22 t} from 3.8e-3 m
        let peak = v["peak_amplitude"].as_f64().unwrap();
        assert!(peak < 1e-9, "{law}: primary {peak}");
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.starts_with("t,xp,vp,xa,va,f\n"));
    }
    assert_usage_error(
        &["simulate", "passive", "--law", "acceleration"],
        &["no law"],
    );
    assert_usage_error(
        &["simulate", "absorber", "--law", "acceleration", "--sampled"],
        &["--sampled"],
    );
    // as implemented at 1 kHz: the run's envelope grows at the implemented eigenvalue's rate
    for (law, window) in [("acceleration", None), ("distributed", Some("0.05"))] {
        let out = dir.join(format!("{law}-sampled.csv"));
        let mut args = vec![
            "simulate",
            "sdof",
            "--law",
            law,
            "--wd",
            "16.537",
            "--sampled",
            "--t-end",
            "30",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ];
        if let Some(w) = window {
            args.extend(["--window", w]);
        }
        let v = ok_json(&drtk(&args));
        let eig = v["sampled_pair"]["growth_rate"].as_f64().unwrap();
        let run = v["envelope_growth_rate"].as_f64().unwrap();
        assert!(
            (run - eig).abs() < 1e-6,
            "{law}: run {run:e}, eigenvalue {eig:e}"
        );
        // the implementation moves the pair: off the axis by more than 1e-3 per s here
        assert!(eig.abs() > 1e-3, "{law}: {eig:e}");
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.starts_with("t,x,v,u\n"));
    }
    assert_usage_error(
        &[
            "simulate",
            "sdof",
            "--law",
            "acceleration",
            "--sampled",
            "--quantum",
            "1e-5",
        ],
        &["--quantum"],
    );
    assert_usage_error(&["simulate", "sdof", "--window", "0.1"], &["--window"]);
    assert_usage_error(
        &["simulate", "sdof", "--law", "distributed"],
        &["missing --window"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn map_with_the_other_laws_writes_every_point_s_design() {
    let dir = common::tmp("laws-map");
    let out = dir.join("acc.csv");
    let text = common::ok(&drtk(&table_one(
        "map",
        &[
            "--law",
            "acceleration",
            "--wd",
            "5,13.823,16.537",
            "--out",
            out.to_str().unwrap(),
        ],
    )));
    assert!(
        text.contains("3 points, 2 verified resonators, 1 not strongly stable"),
        "{text}"
    );
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("wd,window,g,tau,branch,decay_margin,strongly_stable,chain_abscissa,status")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows[0][8], "not_strongly_stable");
    assert_eq!(rows[1][8], "verified");
    let g: f64 = rows[1][2].parse().unwrap();
    assert!((g - 0.180496280218089).abs() < 1e-12);
    let out = dir.join("dist.csv");
    common::ok(&drtk(&table_one(
        "map",
        &[
            "--law",
            "distributed",
            "--wd",
            "13.823",
            "--window",
            "0.02:0.1:3",
            "--out",
            out.to_str().unwrap(),
        ],
    )));
    let csv = std::fs::read_to_string(&out).unwrap();
    assert_eq!(csv.lines().count(), 4, "{csv}");
    let base = table_one("map", &["--wd", "13.823", "--out", "/dev/null"]);
    let args = |rest: &[&'static str]| -> Vec<&str> {
        let mut a = base.clone();
        a.extend_from_slice(rest);
        a
    };
    assert_usage_error(&args(&["--law", "distributed"]), &["missing --window"]);
    assert_usage_error(
        &args(&["--law", "acceleration", "--window", "0.1"]),
        &["--window"],
    );
    assert_usage_error(&args(&["--law", "acceleration", "--h", "0.012"]), &["--h"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sensitivity_with_the_other_laws_gives_derivatives_and_a_monte_carlo() {
    let args = [
        "sensitivity",
        "--config",
        "data/paper.toml",
        "--wd",
        "16.537",
        "--law",
        "distributed",
        "--window",
        "0.05",
        "--monte-carlo",
        "50",
        "--percent",
        "0.5",
        "--json",
    ];
    let v = ok_json(&drtk(&args));
    let names: Vec<&str> = v["sensitivities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["parameter"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["m", "c", "k", "g", "tau", "window"]);
    // more gain pushes the pair right, more damping left (the law feeds energy in)
    let per = |name: &str| {
        v["sensitivities"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["parameter"] == name)
            .unwrap()["growth_per_percent"]
            .as_f64()
            .unwrap()
    };
    assert!(per("g") > 0.0 && per("c") < 0.0);
    let mc = &v["monte_carlo"];
    assert_eq!(mc["samples"], 50);
    assert_eq!(mc["failed"], 0);
    // the same seed, the same study
    assert_eq!(ok_json(&drtk(&args)), v);
    let base = [
        "sensitivity",
        "--config",
        "data/paper.toml",
        "--wd",
        "13.823",
    ];
    let with = |rest: &[&'static str]| -> Vec<&str> {
        let mut a = base.to_vec();
        a.extend_from_slice(rest);
        a
    };
    assert_usage_error(
        &with(&["--law", "acceleration", "--worst-case"]),
        &["--worst-case"],
    );
    assert_usage_error(
        &with(&[
            "--law",
            "acceleration",
            "--monte-carlo",
            "10",
            "--percent",
            "nan",
        ]),
        &["percent"],
    );
    assert_usage_error(&with(&["--law", "distributed"]), &["missing --window"]);
}
