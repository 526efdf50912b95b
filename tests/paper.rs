//! `drtk paper` end to end: every number the paper prints, reproduced within its rounding.

mod common;

use common::repo_path;
use serde_json::Value;

/// Half a unit of the last printed digit.
fn half_unit(printed: &str) -> f64 {
    let decimals = printed.split_once('.').map_or(0, |(_, f)| f.len());
    0.5 * 10f64.powi(-(decimals as i32))
}

#[test]
fn drtk_paper_reproduces_every_printed_number() {
    let out = std::env::temp_dir().join(format!("drtk-paper-test-{}", std::process::id()));
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_drtk"))
        .args(["paper", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let text = std::fs::read_to_string(out.join("paper/design.json")).unwrap();
    let json: Value = serde_json::from_str(&text).unwrap();
    let refs: toml::Value = toml::from_str(
        &std::fs::read_to_string(repo_path("data/reference/paper_numbers.toml")).unwrap(),
    )
    .unwrap();
    let rows = json["table"].as_array().unwrap();
    assert_eq!(rows.len(), refs["row"].as_array().unwrap().len());
    let mut compared = 0;
    for (row, r) in rows.iter().zip(refs["row"].as_array().unwrap()) {
        assert_eq!(row["id"].as_str(), r["id"].as_str());
        let computed = row["computed"].as_f64().unwrap();
        for column in ["paper", "recomputed"] {
            let Some(printed) = r.get(column).and_then(|v| v.as_str()) else {
                continue;
            };
            let value: f64 = printed.parse().unwrap();
            let rel_tol = r
                .get(format!("{column}_rel_tol"))
                .and_then(|t| t.as_float());
            let tol = rel_tol.map_or_else(|| half_unit(printed), |t| t * value.abs());
            assert!(
                (computed - value).abs() <= tol * (1.0 + 1e-9),
                "{}: computed {computed} vs {column} {printed} (tolerance {tol})",
                row["id"]
            );
            compared += 1;
        }
    }
    assert!(compared >= 40, "only {compared} comparisons");
    assert_eq!(json["designs"].as_array().unwrap().len(), 2);
    // beyond the paper: the acceleration and distributed laws at both wd, every one a verified
    // resonator on this plant, with the 40-digit reference's gains (data/reference/laws.json)
    let laws = json["laws"].as_array().unwrap();
    assert_eq!(laws.len(), 4);
    let reference: Value = serde_json::from_str(
        &std::fs::read_to_string(repo_path("data/reference/laws.json")).unwrap(),
    )
    .unwrap();
    for want in reference["cases"].as_array().unwrap() {
        let wd: f64 = want["wd"].as_str().unwrap().parse().unwrap();
        let got = laws
            .iter()
            .find(|l| l["law"]["law"] == want["law"] && l["wd"].as_f64() == Some(wd))
            .unwrap();
        assert_eq!(got["status"], "verified");
        let g: f64 = want["g"].as_str().unwrap().parse().unwrap();
        assert!((got["law"]["g"].as_f64().unwrap() - g).abs() < 1e-12 * g);
    }
    // the identification step on held, noisy, quantised synthetic records: the time-domain
    // fit recovers Table I to 1e-4 and its designs leave the root within 1e-4 per s of the
    // axis on the true plant; peak picking misses c by a few tenths of a percent, which moves
    // the root off the axis by more than 1e-3 per s
    let id = &json["identification"];
    for (name, want) in [("m", 1.861), ("c", 2.495), ("k", 355.6)] {
        let got = id["time_domain"][name].as_f64().unwrap();
        assert!(((got - want) / want).abs() < 1e-4, "{name} {got}");
    }
    for d in id["designs"].as_array().unwrap() {
        assert!(
            d["time_domain_growth"].as_f64().unwrap().abs() < 1e-4,
            "{d}"
        );
        assert!(
            d["peak_picking_growth"].as_f64().unwrap().abs() > 1e-3,
            "{d}"
        );
    }
    // Fig. 1: Gamma written as CSV, both designs on its boundary
    let gamma = &json["gamma"];
    assert!(out.join("paper/gamma.csv").exists());
    assert!((gamma["w_hat"].as_f64().unwrap() - 139.997_930_936_292_08).abs() < 1e-9);
    for d in gamma["designs"].as_array().unwrap() {
        assert!(d["distance_to_polygon"].as_f64().unwrap() < 1e-3, "{d}");
    }
    // the receptance curves of each design: their highest samples are the certified peaks (the
    // grid holds each peak's frequency), and the figure is drawn
    for d in json["receptances"].as_array().unwrap() {
        let wd = d["wd"].as_f64().unwrap();
        let csv = out.join(format!("paper/receptance_wd{wd}.csv"));
        let mut reader = csv::Reader::from_path(&csv).unwrap();
        let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
        let rows: Vec<Vec<f64>> = reader
            .records()
            .map(|r| r.unwrap().iter().map(|v| v.parse().unwrap()).collect())
            .collect();
        assert!(rows.len() > 2000);
        for r in d["receptances"].as_array().unwrap() {
            let mass = r["mass"].as_str().unwrap();
            for (law, column) in [("law_on", "on"), ("law_off", "off")] {
                let col = header
                    .iter()
                    .position(|h| *h == format!("{mass}_{column}"))
                    .unwrap();
                let (w, top) = rows
                    .iter()
                    .map(|row| (row[0], row[col]))
                    .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
                let peak = &r[law];
                let norm = peak["norm"].as_f64().unwrap();
                assert!(
                    (top - norm).abs() <= 1e-9 * norm,
                    "{mass} {law}: {top} vs {norm}"
                );
                assert_eq!(w.to_bits(), peak["frequency"].as_f64().unwrap().to_bits());
            }
        }
        assert!(out.join(format!("paper/receptance_wd{wd}.svg")).exists());
    }
    std::fs::remove_dir_all(&out).unwrap();
}
