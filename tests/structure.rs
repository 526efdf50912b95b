//! `drtk design --structure` end to end: the non-collocated three-cart design against the
//! 40-digit reference (data/reference/structure_design.json, scripts/reference_structure.py),
//! experiment 2 as a structure against `drtk design`, the response files, and bad input.

mod common;

use common::{drtk, ok, ok_json, tmp};
use serde_json::Value;

fn num(v: &Value) -> f64 {
    match v {
        Value::String(s) => s.parse().unwrap(),
        other => other.as_f64().unwrap(),
    }
}

fn reference() -> Value {
    let text =
        std::fs::read_to_string(common::repo_path("data/reference/structure_design.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

#[test]
fn three_carts_design_is_the_reference_and_holds_the_target() {
    let r = reference();
    let dir = tmp("structure-carts");
    let (fr, tr) = (dir.join("fr.csv"), dir.join("tr.csv"));
    let out = ok_json(&drtk(&[
        "design",
        "--structure",
        "data/structures/three_carts.toml",
        "--branches",
        "2",
        "--json",
        "--response",
        fr.to_str().unwrap(),
        "--time-response",
        tr.to_str().unwrap(),
        "--t-end",
        "75",
    ]));
    assert_eq!(out["status"], "verified");
    let chosen = &r["branches"][1];
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(rel(out["g"].as_f64().unwrap(), num(&chosen["g"])) < 1e-9);
    assert!(rel(out["tau"].as_f64().unwrap(), num(&chosen["tau"])) < 1e-9);
    let top = &chosen["roots_upper"][0];
    assert!((out["spectral_abscissa"].as_f64().unwrap() - num(&top[0])).abs() < 1e-10);
    assert!((out["rightmost"][0]["im"].as_f64().unwrap() - num(&top[1])).abs() < 1e-9);
    let branches = out["branches"].as_array().unwrap();
    assert_eq!(branches.len(), 4);
    for (b, want) in branches.iter().zip(r["branches"].as_array().unwrap()) {
        assert!(rel(b["g"].as_f64().unwrap(), num(&want["g"])) < 1e-9);
        assert!(rel(b["tau"].as_f64().unwrap(), num(&want["tau"])) < 1e-9);
        assert_eq!(b["status"], "verified");
    }
    assert_eq!(branches[0]["stable"], false);
    assert_eq!(branches[1]["stable"], true);
    let residual = out["residual_amplitudes"].as_array().unwrap();
    let passive = out["passive_amplitudes"].as_array().unwrap();
    assert!(residual[1].as_f64().unwrap() < 1e-13 * passive[1].as_f64().unwrap());
    // the simulation: the target at rest once the transients (e^{-0.29 t}) have decayed
    assert!(out["time_response"]["ratio"].as_f64().unwrap() < 1e-6);
    // the frequency response: the target's DR curve dips to zero at w = 28
    let text = std::fs::read_to_string(&fr).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let at_w = rows
        .iter()
        .min_by(|a, b| (a[0] - 28.0).abs().total_cmp(&(b[0] - 28.0).abs()))
        .unwrap();
    assert!((at_w[0] - 28.0).abs() < 1e-9, "the band's grid holds w");
    assert!(
        at_w[4 + 2] < 1e-12 * at_w[2],
        "dr_q1 {} vs passive_q1 {}",
        at_w[6],
        at_w[2]
    );
    let header = text.lines().next().unwrap();
    assert_eq!(
        header,
        "w,passive_q0,passive_q1,passive_q2,passive_q3,dr_q0,dr_q1,dr_q2,dr_q3"
    );
    assert!(
        std::fs::read_to_string(&tr)
            .unwrap()
            .starts_with("t,q0,q1,q2,q3\n")
    );
}

#[test]
fn experiment_2_as_a_structure_gives_the_paper_gains() {
    let d = ok_json(&drtk(&[
        "design",
        "--config",
        "data/paper.toml",
        "--wd",
        "16.537",
        "--json",
    ]));
    let s = ok_json(&drtk(&[
        "design",
        "--structure",
        "data/structures/experiment2.toml",
        "--w",
        "16.537",
        "--json",
    ]));
    for key in ["g1", "g2"] {
        let (a, b) = (s[key].as_f64().unwrap(), d[key].as_f64().unwrap());
        assert!((a - b).abs() < 1e-12 * b.abs(), "{key}: {a} vs {b}");
    }
    assert_eq!(s["kd"], d["kd"]);
    assert_eq!(s["h"].as_f64(), Some(0.012));
    assert_eq!(s["status"], "verified");
    let text = ok(&drtk(&[
        "design",
        "--structure",
        "data/structures/experiment2.toml",
    ]));
    assert!(text.contains("q0 (target)"), "{text}");
}

#[test]
fn bad_structure_input_is_one_line_naming_the_bound() {
    let dir = tmp("structure-bad");
    let cases = [
        (
            "[structure]\nmasses = [1.0]\nsprings = [10.0]\ndisturbance = 0\ntarget = 3\nabsorber = { m = 0.1, k = 5.0, host = 0 }\n",
            "target = 3: the structure has coordinates 0 to 1",
        ),
        (
            "[structure]\nmasses = [1.0, 0.0]\nsprings = [10.0, 1.0]\ndisturbance = 0\ntarget = 0\nabsorber = { m = 0.1, k = 5.0, host = 0 }\n",
            "masses[1] = 0",
        ),
        (
            "[structure]\nM = [[1.0]]\nC = [[0.0]]\nK = [[1.0]]\nactuator = 0\nsensor = 0\ntarget = 0\n",
            "missing [structure] disturbance",
        ),
        (
            "[structure]\nmasses = [1.0]\nsprings = [10.0]\ndisturbance = 0\nabsorber = { m = 0.1, k = 5.0, host = 0 }\n[design]\nw = -3.0\n",
            "w = -3",
        ),
    ];
    for (i, (text, want)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad{i}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = drtk(&["design", "--structure", path.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{want}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(want), "{err} lacks {want}");
    }
    let out = drtk(&[
        "design",
        "--structure",
        "data/structures/three_carts.toml",
        "--m",
        "2",
    ]);
    assert_eq!(out.status.code(), Some(2));
}

/// The DR's cart decoupled from the carts it should still (no spring or damper between carts
/// 1 and 2): the identity's gain exists in floating point, but the target keeps its passive
/// amplitude. That is `unreachable`, exit 1, and the loop's root at `s = 0` (the free cart,
/// `Re s ~ 1e-14`) makes no branch `stable`.
#[test]
fn a_target_the_actuator_cannot_reach_is_unreachable_not_verified() {
    let dir = tmp("structure-unreachable");
    let path = dir.join("decoupled.toml");
    std::fs::write(
        &path,
        "[structure]\nmasses = [1.4, 1.2, 1.0]\nsprings = [600.0, 500.0, 0.0]\ndampers = [1.5, 1.2, 0.0]\n\
         absorber = { m = 0.5, c = 0.3, k = 150.0, host = 2 }\ndisturbance = 0\ntarget = 1\n\
         [design]\nw = 28.0\nlaw = \"position\"\nbranches = 1\n",
    )
    .unwrap();
    let out = drtk(&["design", "--structure", path.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "unreachable");
    let (rest, passive) = (
        v["residual_amplitudes"][1].as_f64().unwrap(),
        v["passive_amplitudes"][1].as_f64().unwrap(),
    );
    assert!((rest / passive - 1.0).abs() < 1e-9, "{rest} vs {passive}");
    for b in v["branches"].as_array().unwrap() {
        assert_eq!(b["stable"], false, "{b}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The chain's absorber written as a table with `m, c, k, host`, with `ma, ca, ka, on`, or flat
/// in `[structure]`: one structure, the same design.
#[test]
fn the_absorber_can_be_written_three_ways() {
    let dir = tmp("structure-absorber-forms");
    let chain = "[structure]\nmasses = [1.4, 1.2, 1.0]\nsprings = [600.0, 500.0, 400.0]\ndampers = [1.5, 1.2, 1.0]\ndisturbance = 0\ntarget = 1\n";
    let forms = [
        "absorber = { m = 0.5, c = 0.3, k = 150.0, host = 2 }\n",
        "absorber = { ma = 0.5, ca = 0.3, ka = 150.0, on = 2 }\n",
        "ma = 0.5\nca = 0.3\nka = 150.0\non = 2\n",
    ];
    let mut designs = Vec::new();
    for (i, form) in forms.iter().enumerate() {
        let path = dir.join(format!("form{i}.toml"));
        std::fs::write(
            &path,
            format!("{chain}{form}[design]\nw = 28.0\nbranches = 2\n"),
        )
        .unwrap();
        let out = ok_json(&drtk(&[
            "design",
            "--structure",
            path.to_str().unwrap(),
            "--json",
        ]));
        designs.push((out["g"].as_f64().unwrap(), out["tau"].as_f64().unwrap()));
    }
    assert!(designs.windows(2).all(|w| w[0] == w[1]), "{designs:?}");
    assert!((designs[0].0 - 94.558_613_442_387).abs() < 1e-9);
}

#[test]
fn the_distributed_law_on_a_structure_from_flags_or_the_file() {
    let v = ok_json(&drtk(&[
        "design",
        "--structure",
        "data/structures/three_carts.toml",
        "--law",
        "distributed",
        "--window",
        "0.05",
        "--branches",
        "2",
        "--json",
    ]));
    assert_eq!(v["status"], "verified");
    assert_eq!(v["law"], "distributed");
    assert_eq!(v["window"].as_f64(), Some(0.05));
    let ratio = v["residual_amplitudes"][1].as_f64().unwrap()
        / v["passive_amplitudes"][1].as_f64().unwrap();
    assert!(ratio < 1e-12, "{ratio}");
    assert!(v["decay_margin"].as_f64().unwrap() > 0.0);
    // [design] law and window in the structure file do the same
    let dir = tmp("structure-distributed");
    let text = std::fs::read_to_string("data/structures/three_carts.toml")
        .unwrap()
        .replace("law = \"position\"", "law = \"distributed\"\nwindow = 0.05")
        .replace("branches = 5", "branches = 2");
    let file = dir.join("carts.toml");
    std::fs::write(&file, text).unwrap();
    let w = ok_json(&drtk(&[
        "design",
        "--structure",
        file.to_str().unwrap(),
        "--json",
    ]));
    assert_eq!(w["tau"], v["tau"]);
    assert_eq!(w["branches"], v["branches"]);
    // the acceleration law too (a neutral loop), its gain in kg
    let a = ok_json(&drtk(&[
        "design",
        "--structure",
        "data/structures/three_carts.toml",
        "--law",
        "acceleration",
        "--branches",
        "2",
        "--json",
    ]));
    assert_eq!(a["status"], "verified");
    assert_eq!(a["law"], "acceleration");
    assert!(a["branches"][0]["acceleration"].as_bool().unwrap());
    // without its window, or a window for another law: one line naming what is wrong
    for (args, needle) in [
        (vec!["--law", "distributed"], "window"),
        (vec!["--law", "acceleration", "--window", "0.1"], "--window"),
        (vec!["--law", "position", "--window", "0.1"], "--window"),
    ] {
        let mut all = vec!["design", "--structure", "data/structures/three_carts.toml"];
        all.extend(args);
        let out = drtk(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{all:?}: {err}");
        assert!(err.contains(needle), "{all:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
