//! Matrix time-delay systems end to end: `drtk roots --tds` against the independent 30-digit
//! references of data/reference/tds_roots.json (scripts/reference_tds.py: Newton at 40 digits
//! and an argument-principle count by quadrature), `drtk simulate --tds`, and bad system files.

mod common;

use common::{drtk, ok, ok_json, repo_path, tmp};
use serde_json::Value;

fn num(v: &Value) -> f64 {
    v.as_str().unwrap().parse().unwrap()
}

#[test]
fn matrix_systems_match_the_references_root_for_root() {
    let text = std::fs::read_to_string(repo_path("data/reference/tds_roots.json")).unwrap();
    let reference: Value = serde_json::from_str(&text).unwrap();
    for case in reference["cases"].as_array().unwrap() {
        let system = case["system"].as_str().unwrap();
        let r: Vec<f64> = case["region"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        // the upper half of the symmetric reference region, mirrored by drtk
        let region = format!("{},{},0,{}", r[0], r[1], r[3]);
        let out = ok_json(&drtk(&[
            "roots", "--tds", system, "--region", &region, "--json",
        ]));
        assert_eq!(out["status"], "verified", "{system}");
        let expected: Vec<(f64, f64)> = case["roots_upper"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| (num(&p[0]), num(&p[1])))
            .collect();
        let found: Vec<&Value> = out["roots"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|x| x["conjugate"] == false)
            .collect();
        // the certified count, conjugates included, is the reference's independent count
        let count = found
            .iter()
            .map(|x| {
                let m = x["multiplicity"].as_u64().unwrap() as usize;
                if x["im"].as_f64().unwrap() > 0.0 {
                    2 * m
                } else {
                    m
                }
            })
            .sum::<usize>();
        assert_eq!(count, case["count"].as_u64().unwrap() as usize, "{system}");
        // nothing duplicated, nothing missed: a one-to-one match within 1e-10
        assert_eq!(found.len(), expected.len(), "{system}");
        for (re, im) in &expected {
            let near: Vec<&&Value> = found
                .iter()
                .filter(|x| {
                    let d = (x["re"].as_f64().unwrap() - re).hypot(x["im"].as_f64().unwrap() - im);
                    d <= 1e-10 * re.hypot(*im).max(1.0)
                })
                .collect();
            assert_eq!(near.len(), 1, "{system}: reference root {re} + {im} i");
            // the certified enclosure holds the reference root
            let x = near[0];
            let d = (x["re"].as_f64().unwrap() - re).hypot(x["im"].as_f64().unwrap() - im);
            assert!(
                d <= x["radius"].as_f64().unwrap(),
                "{system}: {d:e} outside the enclosure"
            );
        }
    }
}

/// The JSON names the evaluation path: the DR chain's delayed block (two rows, two columns of
/// eight states) is not small enough for the modal grid, the 16-mass chain's (one row, two
/// columns of 32 states) is, once a damper makes its damping non-proportional (with
/// proportional damping it goes through its undamped modes); all verified. A scalar problem
/// says so.
#[test]
fn the_json_names_the_evaluation_path() {
    let roots = |file: &str| {
        ok_json(&drtk(&[
            "roots",
            "--tds",
            file,
            "--region",
            "-30,5,0,500",
            "--json",
        ]))
    };
    let lu = roots("data/systems/dr_chain.toml");
    assert_eq!(lu["method"], "determinant-lu");
    assert_eq!(lu["status"], "verified");
    // the 16-mass chain's damping follows its modes: the second-order modal form (theory 12.7)
    let structure = roots("data/systems/chain16.json");
    assert_eq!(structure["method"], "second-order-modal");
    assert_eq!(structure["status"], "verified");
    assert_eq!(structure["dimension"], 32);
    // a damper between the first two masses does not: the determinant, its grids modal
    let mut spec: Value = serde_json::from_str(
        &std::fs::read_to_string(repo_path("data/systems/chain16.json")).unwrap(),
    )
    .unwrap();
    for (i, j, d) in [(0, 0, 5.0), (1, 1, 5.0), (0, 1, -5.0), (1, 0, -5.0)] {
        let c = spec["C"][i][j].as_f64().unwrap();
        spec["C"][i][j] = (c + d).into();
    }
    let dir = tmp("tds-path");
    let damped = dir.join("chain16_damper.json");
    std::fs::write(&damped, spec.to_string()).unwrap();
    let modal = roots(damped.to_str().unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(modal["method"], "determinant-modal");
    assert_eq!(modal["status"], "verified");
    assert_eq!(modal["dimension"], 32);

    // 16 structural modes and the delay's roots in the upper half, each enclosed
    let found = modal["roots"].as_array().unwrap();
    assert!(found.len() > 32, "{} roots", found.len());
    assert!(found.iter().all(|r| r["radius"].as_f64().unwrap() > 0.0));
    let design = common::table_one(
        "roots",
        &["--design", "--h", "0.012", "--wd", "13.823", "--json"],
    );
    assert_eq!(ok_json(&drtk(&design))["method"], "quasipolynomial");
}

#[test]
fn a_neutral_system_reports_its_strip_and_strong_abscissa_bound() {
    let out = ok_json(&drtk(&[
        "roots",
        "--tds",
        "data/systems/neutral2.json",
        "--above",
        "-0.5",
        "--json",
    ]));
    assert_eq!(out["kind"], "neutral");
    // H = [[0.5, 0.1], [0, -0.3]], g = 0.7: chains at ln 0.3 / 0.7 and ln 0.5 / 0.7
    let strip = &out["neutral_strip"];
    assert!((strip[0].as_f64().unwrap() - 0.3f64.ln() / 0.7).abs() < 1e-12);
    assert!((strip[1].as_f64().unwrap() - 0.5f64.ln() / 0.7).abs() < 1e-12);
    // the norm bound lies right of the exact strip (||H||_2 >= its spectral radius)
    let c = out["strong_abscissa_bound"].as_f64().unwrap();
    assert!(c >= strip[1].as_f64().unwrap() && c < -0.5, "{c}");
    assert_eq!(out["status"], "verified");
    // left of the bound no region can hold every root: refused with the reason
    let bad = drtk(&[
        "roots",
        "--tds",
        "data/systems/neutral2.json",
        "--above",
        "-2",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("neutral"));
}

#[test]
fn the_delayed_resonator_chain_is_simulated_at_its_spectral_abscissa() {
    let dir = tmp("tds-simulate");
    let csv = dir.join("chain.csv");
    let abscissa = ok_json(&drtk(&[
        "roots",
        "--tds",
        "data/systems/dr_chain.toml",
        "--json",
    ]))["spectral_abscissa"]
        .as_f64()
        .unwrap();
    ok(&drtk(&[
        "simulate",
        "--tds",
        "data/systems/dr_chain.toml",
        "--history",
        "const:0,0,0,0.01,0,0,0,0",
        "--t-end",
        "60",
        "--dt",
        "0.001",
        "--stride",
        "1",
        "--out",
        csv.to_str().unwrap(),
    ]));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,x1,x2,x3,x4,x5,x6,x7,x8"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // the envelope of x1 over two late windows decays at the abscissa (the next roots are
    // at least 0.36 / s to the left: after 30 s their share is below e^-10)
    let peak = |from: f64, to: f64| {
        rows.iter()
            .filter(|r| r[0] >= from && r[0] < to)
            .map(|r| r[1].abs())
            .fold(0.0, f64::max)
    };
    // windows a whole number of periods apart, so that the peaks are at the same phase
    let period = 2.0 * std::f64::consts::PI / 6.994_551;
    let (t0, t1) = (30.0, 30.0 + 28.0 * period);
    let (a, b) = (peak(t0, t0 + period), peak(t1, t1 + period));
    let rate = (b / a).ln() / (t1 - t0);
    assert!(
        (rate - abscissa).abs() < 2e-3 * abscissa.abs(),
        "simulated {rate}, abscissa {abscissa}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_neutral_system_is_simulated_at_its_rightmost_root() {
    // neutral2's rightmost root is real (-0.3738...); its chains are left of -0.99, so after
    // 30 s their share of x1 is below e^-18 and ln|x1| falls at that root's rate
    let dir = tmp("tds-neutral");
    let csv = dir.join("neutral.csv");
    let roots = ok_json(&drtk(&[
        "roots",
        "--tds",
        "data/systems/neutral2.json",
        "--above",
        "-0.6",
        "--json",
    ]));
    assert_eq!(roots["status"], "verified");
    let abscissa = roots["roots"][0]["re"].as_f64().unwrap();
    ok(&drtk(&[
        "simulate",
        "--tds",
        "data/systems/neutral2.json",
        "--history",
        "const:1,0",
        "--t-end",
        "40",
        "--dt",
        "0.001",
        "--out",
        csv.to_str().unwrap(),
    ]));
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let at = |t: f64| {
        rows.iter()
            .min_by(|a, b| (a[0] - t).abs().total_cmp(&(b[0] - t).abs()))
            .unwrap()[1]
    };
    let rate = (at(40.0) / at(30.0)).abs().ln() / 10.0;
    assert!(
        (rate - abscissa).abs() < 1e-6,
        "simulated {rate}, abscissa {abscissa}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A chain of `n` unit masses (springs 400 N/m, dampers 0.5 N s/m, a delayed position and
/// velocity feedback on the last mass), with an extra damper between the first two masses when
/// `damper`, as a system file.
fn chain_file(n: usize, damper: bool) -> String {
    let mut m = vec![vec![0.0; n]; n];
    let (mut c, mut k, mut p, mut v) = (m.clone(), m.clone(), m.clone(), m.clone());
    for i in 0..n {
        m[i][i] = 1.0;
        for (x, e) in [(&mut k, 400.0), (&mut c, 0.5)] {
            x[i][i] += e;
            if i > 0 {
                x[i - 1][i - 1] += e;
                x[i][i - 1] -= e;
                x[i - 1][i] -= e;
            }
        }
    }
    if damper {
        c[0][0] += 5.0;
        c[1][1] += 5.0;
        c[0][1] -= 5.0;
        c[1][0] -= 5.0;
    }
    p[n - 1][n - 1] = 60.0;
    v[n - 1][n - 1] = 8.0;
    serde_json::json!({"M": m, "C": c, "K": k,
        "feedback": [{"delay": 0.1, "position": p, "velocity": v}]})
    .to_string()
}

/// Beyond the first-order determinant's 200 states a structure goes through its undamped modes
/// (verified, `second-order-modal`, the first-order dimension reported); one whose damping does
/// not follow the modes is refused in one line naming both limits.
#[test]
fn structures_beyond_the_determinant_go_through_their_modes() {
    let dir = tmp("tds-structure");
    let good = dir.join("chain120.json");
    std::fs::write(&good, chain_file(120, false)).unwrap();
    let out = ok_json(&drtk(&[
        "roots",
        "--tds",
        good.to_str().unwrap(),
        "--region",
        "-30,5,0,25",
        "--json",
    ]));
    assert_eq!(out["status"], "verified");
    assert_eq!(out["method"], "second-order-modal");
    assert_eq!(out["dimension"], 240);
    assert!(out["count"].as_u64().unwrap() > 40, "{}", out["count"]);
    let bad = dir.join("chain120_damper.json");
    std::fs::write(&bad, chain_file(120, true)).unwrap();
    let out = drtk(&[
        "roots",
        "--tds",
        bad.to_str().unwrap(),
        "--region",
        "-30,5,0,25",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("states = 240 is above the limit 200 of the first-order determinant")
            && err.contains("the damping is not proportional"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_system_files_name_the_field() {
    let dir = tmp("tds-bad");
    let cases = [
        (
            r#"{"A": [[[1, 0], [0, 1]], [[1, 0]]], "hA": [0, 1]}"#,
            "A[1]: expected a 2 x 2 matrix",
        ),
        (
            r#"{"A": [[[1]]], "hA": [0, -1]}"#,
            "A has 1 matrices but hA has 2 delays",
        ),
        (r#"{"A": [[[1]], [[2]]], "hA": [0, -1]}"#, "hA[1] = -1"),
        (r#"{"A": [[[NaN]]], "hA": [0]}"#, "not a system file"),
        (r#"{"A": [[[1]]], "hA": [0], "K": [[1]]}"#, "not both"),
        (
            r#"{"M": [[1, 2], [0, 1]], "C": [[0, 0], [0, 0]], "K": [[1, 0], [0, 1]]}"#,
            "M is not symmetric",
        ),
        (
            r#"{"A": [[[1]]], "hA": [0], "H": [[[0.5]]], "hH": [0]}"#,
            "hH[0] = 0",
        ),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let path = dir.join(format!("s{i}.json"));
        std::fs::write(&path, text).unwrap();
        let out = drtk(&["roots", "--tds", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{text}: {err}");
        assert!(err.contains(needle), "{text}: '{needle}' not in {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A descriptor system read as written (`E = diag(1, 0)`: a plant and its controller's
/// algebraic row): its determinant is expanded exactly, its rightmost roots match the 40-digit
/// references computed from the matrices (data/reference/descriptor.json), and they are the
/// roots of the hand-expanded quasipolynomial `s + 1/2 + (3/4 - s/2) e^{-s}`, bit for bit.
#[test]
fn a_descriptor_system_is_read_as_written() {
    let reference: Value = serde_json::from_str(
        &std::fs::read_to_string(repo_path("data/reference/descriptor.json")).unwrap(),
    )
    .unwrap();
    let r = ok_json(&drtk(&[
        "roots",
        "--tds",
        "data/systems/descriptor_loop.json",
        "--json",
    ]));
    assert_eq!(r["method"], "descriptor-expansion");
    assert_eq!(r["status"], "verified");
    let sa = r["spectral_abscissa"].as_f64().unwrap();
    assert!(
        (sa - num(&reference["spectral_abscissa"])).abs() <= 1e-12,
        "{sa}"
    );
    for (root, want) in r["roots"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|x| x["im"].as_f64().unwrap() > 0.0)
        .zip(reference["roots"].as_array().unwrap())
    {
        let (re, im) = (root["re"].as_f64().unwrap(), root["im"].as_f64().unwrap());
        assert!((re - num(&want[0])).abs() <= 1e-12, "{re}");
        assert!((im - num(&want[1])).abs() <= 1e-12, "{im}");
    }
    let dir = tmp("descriptor");
    let qp = dir.join("expanded.json");
    std::fs::write(
        &qp,
        r#"{"delays": [0, 1], "coefs": [[0.5, 1], [0.75, -0.5]]}"#,
    )
    .unwrap();
    let hand = ok_json(&drtk(&["roots", "--qp", qp.to_str().unwrap(), "--json"]));
    assert_eq!(hand["spectral_abscissa"], r["spectral_abscissa"]);
    assert_eq!(hand["roots"], r["roots"]);
    // and the stability summary reads it the same way
    let s = ok_json(&drtk(&[
        "stability",
        "--tds",
        "data/systems/descriptor_loop.json",
        "--json",
    ]));
    assert_eq!(s["verdict"], "strongly_stable");
}
