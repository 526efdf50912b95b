//! `drtk hinf` end to end: the JSON fields, the exit codes (0 proved, 1 unstable, 2 bad
//! input), TOML and JSON files alike.

mod common;

use common::{drtk, ok_json, tmp};

/// `G(s) = 1 + e^{-s} - e^{-2s}` and `x' = -x(t - 1)` with an input and an output: the norm
/// `sqrt 5`, the strong norm 3, the distance to instability 0.214868910259 (unit weights
/// on TDS-CONTROL's `A = {0, -1}`), each inside its proved bounds.
#[test]
fn hinf_prints_the_proved_norms() {
    let dir = tmp("hinf");
    let g = dir.join("g.json");
    std::fs::write(&g, r#"{"D": [[[1]], [[1]], [[-1]]], "hD": [0, 1, 2]}"#).unwrap();
    let v = ok_json(&drtk(&["hinf", g.to_str().unwrap(), "--json"]));
    let h = &v["hinf"];
    assert_eq!(h["status"], "verified");
    let norm = h["norm"].as_f64().unwrap();
    assert!((norm - 5f64.sqrt()).abs() <= 1e-10, "{norm}");
    assert!(h["lower"].as_f64().unwrap() <= norm && norm <= h["upper"].as_f64().unwrap());
    assert!((h["strong"].as_f64().unwrap() - 3.0).abs() <= 1e-10);
    assert_eq!(v["input_sha256"].as_str().unwrap().len(), 64);
    assert!(v["distance"].is_null());

    let d = dir.join("d.toml");
    std::fs::write(
        &d,
        "A = [[[0.0]], [[-1.0]]]\nhA = [0.0, 1.0]\nB = [[[1.0]]]\nC = [[[1.0]]]\n",
    )
    .unwrap();
    let v = ok_json(&drtk(&[
        "hinf",
        d.to_str().unwrap(),
        "--distance",
        "--json",
    ]));
    let dist = &v["distance"];
    assert_eq!(dist["status"], "verified");
    assert!((dist["distance"].as_f64().unwrap() - 0.214868910259).abs() <= 1e-10);
    let sa = v["hinf"]["stability"]["spectral_abscissa"]
        .as_f64()
        .unwrap();
    assert!(sa < 0.0);
    // its 0.1-pseudospectral abscissa (unit weights), bracketed around the 40-digit value
    let p = ok_json(&drtk(&[
        "hinf",
        d.to_str().unwrap(),
        "--pseudospectral",
        "0.1",
        "--json",
    ]));
    let ps = &p["pseudospectral"];
    assert_eq!(ps["status"], "verified");
    let (a, u) = (
        ps["abscissa"].as_f64().unwrap(),
        ps["upper"].as_f64().unwrap(),
    );
    // 40 digits: scripts/reference_pseudospectrum.py
    assert!(a <= -0.165_168_205_022_571_8 && -0.165_168_205_022_571_8 <= u);
    assert!(u - a <= 2e-8);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An unstable system exits 1 with its verdict (no infinite number in the output); a bad
/// file exits 2 with one line naming the field; bad weights too.
#[test]
fn hinf_refuses_what_it_cannot_prove() {
    let dir = tmp("hinf-bad");
    let unstable = dir.join("u.json");
    std::fs::write(&unstable, r#"{"A": [[[1]]], "B": [[[1]]], "C": [[[1]]]}"#).unwrap();
    let out = drtk(&["hinf", unstable.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "unstable");
    let text = String::from_utf8(drtk(&["hinf", unstable.to_str().unwrap()]).stdout).unwrap();
    assert!(text.contains("infinite"), "{text}");

    let bad = dir.join("b.json");
    std::fs::write(&bad, r#"{"A": [[[-1]]], "B": [[[1]]], "C": [[[1, 2]]]}"#).unwrap();
    let out = drtk(&["hinf", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("C[0]") && err.lines().count() == 1, "{err}");

    let good = dir.join("g.json");
    std::fs::write(&good, r#"{"A": [[[-1]]], "B": [[[1]]], "C": [[[1]]]}"#).unwrap();
    for (weights, why) in [
        ("1,2", "2 given for 1 A terms"),
        ("x", "not a finite number"),
    ] {
        let out = drtk(&["hinf", good.to_str().unwrap(), "--distance", weights]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.contains(why), "{err}");
    }
    let out = drtk(&["hinf", good.to_str().unwrap(), "--rtol", "2"]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--output` reads a mechanical file as the gain from its force `input` to displacements:
/// the three-mass chain of `data/systems/dr_chain.toml` excited at mass 1, its receptance
/// with the DR on, and with `--passive` the same number as the file without its feedback.
#[test]
fn hinf_output_gives_a_structures_receptance_with_the_dr_on_and_off() {
    let dir = tmp("hinf-output");
    let chain = std::fs::read_to_string(common::repo_path("data/systems/dr_chain.toml")).unwrap();
    let with_input = chain.replacen("M = ", "input = [1.0, 0.0, 0.0, 0.0]\nM = ", 1);
    let on = dir.join("on.toml");
    std::fs::write(&on, &with_input).unwrap();
    let bare = with_input.split("[[feedback]]").next().unwrap().to_string();
    let off = dir.join("off.toml");
    std::fs::write(&off, bare).unwrap();
    let run = |file: &std::path::Path, extra: &[&str]| {
        let mut args = vec![
            "hinf",
            file.to_str().unwrap(),
            "--output",
            "0",
            "--rtol",
            "1e-6",
        ];
        args.extend_from_slice(extra);
        args.push("--json");
        let v = ok_json(&drtk(&args));
        assert_eq!(v["hinf"]["status"], "verified", "{v}");
        v["hinf"]["norm"].as_f64().unwrap()
    };
    let dr_on = run(&on, &[]);
    let passive = run(&on, &["--passive"]);
    let without = run(&off, &[]);
    assert_eq!(passive.to_bits(), without.to_bits());
    assert!(
        (dr_on - passive).abs() > 1e-3 * passive,
        "{dr_on} vs {passive}"
    );
    let out = drtk(&["hinf", on.to_str().unwrap(), "--output", "8"]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A descriptor input-output file (`E = diag(1, 1, 0)`, a delayed algebraic row) read as
/// written: `drtk hinf` gives the 40-digit reference's norm (`data/reference/hinf_pencil.json`),
/// and `drtk roots --tds` roots the same file's state equation, whose spectral abscissa is the
/// one the norm's stability check reports; `drtk simulate --tds` refuses it.
#[test]
fn a_descriptor_file_has_its_norm_and_its_roots() {
    let file = common::repo_path("data/systems/io_descriptor_peak.json");
    let file = file.to_str().unwrap();
    let v = ok_json(&drtk(&["hinf", file, "--json"]));
    let h = &v["hinf"];
    assert_eq!(h["status"], "verified", "{v}");
    let norm = h["norm"].as_f64().unwrap();
    assert!(
        (norm - 19.278_087_561_131_39).abs() <= 1e-9 * norm,
        "{norm}"
    );
    let sa = h["stability"]["spectral_abscissa"].as_f64().unwrap();
    let r = ok_json(&drtk(&["roots", "--tds", file, "--json"]));
    let roots_sa = r["spectral_abscissa"].as_f64().unwrap();
    assert!((sa - roots_sa).abs() <= 1e-12, "{sa} vs {roots_sa}");
    // simulating it would drop its inputs: drtk simulate --tds refuses it, naming the field
    let out = drtk(&[
        "simulate",
        "--tds",
        file,
        "--history",
        "const:0,0,0",
        "--t-end",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("`B`"));
    // the distance to instability is for retarded systems: refused, exit 2
    let out = drtk(&["hinf", file, "--distance"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("retarded"));
}
