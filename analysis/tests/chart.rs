//! Stability charts and delay margins against closed forms and the 40-digit references of
//! `scripts/reference_charts.py` (`data/reference/charts.json`).

use analysis::boundary::{BoundaryPoint, DrFamily};
use analysis::chart::{
    Axis, ChartSettings, ChartStatus, CurveKind, Direction, MarginSettings, MarginStatus, chart,
    crossings_on_line, delay_margin,
};
use analysis::model::SystemSpec;
use analysis::quasipoly::Quasipolynomial;
use analysis::roots::Determinant;
use serde_json::Value;

fn reference() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/reference/charts.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn num(v: &Value) -> f64 {
    v.as_str().unwrap().parse().unwrap()
}

fn qp(delays: Vec<f64>, coefs: Vec<Vec<f64>>) -> Result<Quasipolynomial, String> {
    Quasipolynomial::new(delays, coefs).map_err(|e| e.to_string())
}

fn direction(sign: i64) -> Direction {
    match sign {
        1 => Direction::Destabilising,
        -1 => Direction::Stabilising,
        _ => Direction::Touching,
    }
}

/// Every reference crossing found, to `tol` relative in delay and frequency, with its
/// direction, and no other.
fn assert_crossings(m: &analysis::chart::DelayMargin, expected: &[Value], tol: f64) {
    assert_eq!(
        m.crossings.len(),
        expected.len(),
        "crossings {:?}",
        m.crossings
    );
    for e in expected {
        let (t, w) = (num(&e["delay"]), num(&e["w"]));
        let c = m
            .crossings
            .iter()
            .find(|c| (c.delay - t).abs() <= tol * t && (c.w - w).abs() <= tol * w)
            .unwrap_or_else(|| panic!("no crossing at {t} (w {w}) in {:?}", m.crossings));
        assert_eq!(c.direction, direction(e["direction"].as_i64().unwrap()));
    }
    // the counts follow the crossings
    assert!(
        m.intervals
            .iter()
            .all(|i| i.predicted.is_none_or(|p| p == i.rhp_count))
    );
}

#[test]
fn scalar_margins_are_the_closed_form() {
    for case in reference()["scalar"].as_array().unwrap() {
        let (a, b) = (case["a"].as_f64().unwrap(), case["b"].as_f64().unwrap());
        // x' = a x + b x(t - tau): q = s - a - b e^{-tau s}
        let family = |p: &[f64]| qp(vec![0.0, p[0]], vec![vec![-a, 1.0], vec![-b]]);
        let settings = MarginSettings {
            up_to: case["up_to"].as_f64().unwrap(),
            ..MarginSettings::default()
        };
        let m = delay_margin(&family, &settings).unwrap();
        assert_eq!(m.status, MarginStatus::Verified);
        assert_eq!(m.nominal_count, 0);
        let margin = num(&case["margin"]);
        assert!((m.margin.unwrap() - margin).abs() <= 1e-12 * margin);
        assert_crossings(&m, case["crossings"].as_array().unwrap(), 1e-12);
        // each destabilising pair adds two roots
        let last = m.intervals.last().unwrap();
        assert_eq!(last.rhp_count, 2 * m.crossings.len());
    }
}

#[test]
fn neutral_margin_matches_the_reference() {
    let case = &reference()["neutral"];
    let (a, b, c) = (
        case["a"].as_f64().unwrap(),
        case["b"].as_f64().unwrap(),
        case["c"].as_f64().unwrap(),
    );
    // s + a + (b + c s) e^{-tau s}: strongly stable (|c| < 1), neutral
    let family = |p: &[f64]| qp(vec![0.0, p[0]], vec![vec![a, 1.0], vec![b, c]]);
    let settings = MarginSettings {
        lo: 0.05,
        nominal: 0.05,
        up_to: case["up_to"].as_f64().unwrap(),
        ..MarginSettings::default()
    };
    let m = delay_margin(&family, &settings).unwrap();
    assert_eq!(m.status, MarginStatus::Verified, "{m:?}");
    assert_crossings(&m, case["crossings"].as_array().unwrap(), 1e-12);
    let first = num(&case["crossings"][0]["delay"]);
    assert!((m.margin.unwrap() - first).abs() <= 1e-12 * first);
}

fn michiels3(tau: f64) -> Result<Determinant, String> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/systems/michiels3.json"
    );
    let mut spec: SystemSpec =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    spec.ha.as_mut().unwrap()[1] = tau;
    Ok(Determinant::new(&spec.to_tds().map_err(|e| e.to_string())?))
}

#[test]
fn matrix_margin_has_every_reference_crossing() {
    let case = &reference()["matrix"];
    let settings = MarginSettings {
        up_to: case["up_to"].as_f64().unwrap(),
        ..MarginSettings::default()
    };
    let m = delay_margin(&|p: &[f64]| michiels3(p[0]), &settings).unwrap();
    assert_eq!(m.status, MarginStatus::Verified);
    assert_crossings(&m, case["crossings"].as_array().unwrap(), 1e-10);
    // stable without delay, lost at the first destabilising crossing
    assert_eq!(m.nominal_count, 0);
    assert_eq!(m.margin, Some(m.crossings[0].delay));
}

#[test]
fn two_delay_curves_pass_through_the_triangle_points() {
    let case = &reference()["two_delay"];
    let (p0, a1, a2) = (
        case["p"].as_f64().unwrap(),
        case["a1"].as_f64().unwrap(),
        case["a2"].as_f64().unwrap(),
    );
    let side = case["box"].as_f64().unwrap();
    let family = |p: &[f64]| {
        qp(
            vec![0.0, p[0], p[1]],
            vec![vec![p0, 1.0], vec![a1], vec![a2]],
        )
    };
    let axis = |name: &str| Axis {
        name: name.into(),
        lo: 0.0,
        hi: side,
    };
    let c = chart(
        &family,
        &axis("tau1"),
        &axis("tau2"),
        &ChartSettings::default(),
    )
    .unwrap();
    assert_eq!(c.status, ChartStatus::Verified);
    // s + p0 + a1 + a2 > 0 at the origin: stable there; every count even (pairs)
    let origin = c
        .regions
        .iter()
        .min_by(|a, b| (a.x + a.y).total_cmp(&(b.x + b.y)))
        .unwrap();
    assert_eq!(origin.rhp_count, 0);
    assert!(c.regions.iter().all(|r| r.rhp_count % 2 == 0));
    let points = case["points"].as_array().unwrap();
    assert!(points.len() > 20);
    for r in points {
        let (w, t1, t2) = (num(&r["w"]), num(&r["tau1"]), num(&r["tau2"]));
        // exact: the crossings on the line tau1 = t1
        let on_line = crossings_on_line(&family, [t1, 0.0], 1, [0.0, side], c.w_max).unwrap();
        assert!(
            on_line
                .iter()
                .any(|z| (z[0] - w).abs() <= 1e-9 * w && (z[1] - t2).abs() <= 1e-9 * t2.max(1.0)),
            "({t1}, {t2}) at w {w} not among {on_line:?}"
        );
        // the traced curves pass by it (their points are 1 % of the box apart at most)
        let near = c.curves.iter().flat_map(|k| &k.points).any(|q| {
            ((q.x - t1) / side).hypot((q.y - t2) / side) < 0.01 && (q.w - w).abs() < 0.01 * c.w_max
        });
        assert!(near, "no curve point near ({t1}, {t2}, w {w})");
    }
}

const M: f64 = 1.861;
const C: f64 = 2.495;
const K: f64 = 355.6;

/// m s^2 + (c + kd) s + k + (g1 + g2 s) e^{-h s}
fn dr(h: f64, g1: f64, g2: f64, kd: f64) -> Result<Quasipolynomial, String> {
    qp(vec![0.0, h], vec![vec![K, C + kd, M], vec![g1, g2]])
}

#[test]
fn dr_crossings_in_h_g1_and_h_kd_match_the_references() {
    let r = reference();
    let case = &r["dr_h_g1"];
    let (g2, kd) = (case["g2"].as_f64().unwrap(), case["kd"].as_f64().unwrap());
    let family = |p: &[f64]| dr(p[0], p[1], g2, kd);
    let points = case["points"].as_array().unwrap();
    assert!(points.len() >= 4);
    for e in points.iter().filter(|e| num(&e["g1"]).abs() < 3000.0) {
        let (h, w, g1) = (num(&e["h"]), num(&e["w"]), num(&e["g1"]));
        let z = crossings_on_line(&family, [h, 0.0], 1, [-3000.0, 3000.0], 60.0).unwrap();
        assert!(
            z.iter()
                .any(|z| (z[0] - w).abs() <= 1e-9 * w && (z[1] - g1).abs() <= 1e-9 * g1.abs()),
            "h {h}: ({w}, {g1}) not among {z:?}"
        );
    }
    let case = &r["dr_h_kd"];
    let (g1, g2) = (case["g1"].as_f64().unwrap(), case["g2"].as_f64().unwrap());
    let up_to = case["up_to"].as_f64().unwrap();
    let by_kd: Vec<f64> = {
        let mut v: Vec<f64> = case["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| num(&e["kd"]))
            .collect();
        v.dedup();
        v
    };
    for kd in by_kd {
        let expected: Vec<Value> = case["points"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|e| (num(&e["kd"]) - kd).abs() <= 1e-12 * kd.abs().max(1.0))
            .map(|e| {
                let mut e = e.clone();
                e["delay"] = e["h"].clone();
                e
            })
            .collect();
        let family = |p: &[f64]| dr(p[0], g1, g2, kd);
        let m = delay_margin(
            &family,
            &MarginSettings {
                up_to,
                ..MarginSettings::default()
            },
        )
        .unwrap();
        assert_eq!(m.status, MarginStatus::Verified);
        assert_crossings(&m, &expected, 1e-10);
    }
}

#[test]
fn chart_in_b1_b2_reproduces_gamma() {
    // the paper's DR family at wd = 13.823 (a = wn, d = 2 zeta_bar = 1, h = 0.012): the
    // chart's pair curve is the boundary (9), its real-root curve b1 = -a^2
    let (a, d, h) = (13.823_171_288_870_784, 1.0, 0.012);
    let fam = DrFamily::new(a, d, h).unwrap();
    let family =
        |p: &[f64]| Ok::<_, String>(fam.quasipolynomial(BoundaryPoint { b1: p[0], b2: p[1] }));
    let x = Axis {
        name: "b1".into(),
        lo: -400.0,
        hi: 2000.0,
    };
    let y = Axis {
        name: "b2".into(),
        lo: -30.0,
        hi: 30.0,
    };
    let c = chart(&family, &x, &y, &ChartSettings::default()).unwrap();
    assert_eq!(c.status, ChartStatus::Verified);
    let pairs: Vec<_> = c
        .curves
        .iter()
        .filter(|k| k.kind == CurveKind::Pair)
        .collect();
    let reals: Vec<_> = c
        .curves
        .iter()
        .filter(|k| k.kind == CurveKind::Real)
        .collect();
    assert!(!pairs.is_empty());
    for k in &pairs {
        for p in &k.points {
            let b = fam.point(p.w);
            assert!(
                (p.x - b.b1).abs() <= 1e-9 * (1.0 + b.b1.abs()),
                "{p:?} vs {b:?}"
            );
            assert!(
                (p.y - b.b2).abs() <= 1e-9 * (1.0 + b.b2.abs()),
                "{p:?} vs {b:?}"
            );
        }
    }
    assert_eq!(reals.len(), 1);
    assert!(
        reals[0]
            .points
            .iter()
            .all(|p| (p.x + a * a).abs() <= 1e-9 * a * a)
    );
    // Gamma holds the origin (the plant alone is stable); left of b1 = -a^2 one real root
    assert_eq!(c.region_at(0.0, 0.0).unwrap().rhp_count, 0);
    assert_eq!(c.region_at(-300.0, 0.0).unwrap().rhp_count, 1);
    // the boundary's points from w = 0 to w_hat lie on the chart's curve
    let w_hat = fam.end_frequency().unwrap().w_hat;
    let curve = pairs
        .iter()
        .find(|k| k.points.iter().any(|p| p.w < 0.1 * w_hat))
        .unwrap();
    let mut checked = 0;
    for i in 0..=400 {
        let w = w_hat * i as f64 / 400.0;
        let b = fam.point(w);
        if b.b1 < x.lo || b.b1 > x.hi || b.b2 < y.lo || b.b2 > y.hi {
            continue;
        }
        checked += 1;
        let near = curve
            .points
            .iter()
            .any(|p| ((p.x - b.b1) / (x.hi - x.lo)).hypot((p.y - b.b2) / (y.hi - y.lo)) < 0.01);
        assert!(near, "boundary point at w {w} not on the chart's curve");
    }
    assert!(checked >= 10, "{checked}");
}

/// `s^2 + a s + 1` with `a = x^2 + y^2 - r^2`: the pair `+-i` crosses on the circle of radius
/// `r`, two roots in the right half-plane inside it.
fn damped_circle(r: f64) -> impl Fn(&[f64]) -> Result<Quasipolynomial, String> + Sync {
    move |p: &[f64]| {
        let a = p[0] * p[0] + p[1] * p[1] - r * r;
        qp(vec![0.0], vec![vec![1.0, a, 1.0]])
    }
}

#[test]
fn a_closed_curve_between_the_lines_is_caught_by_the_samples() {
    let axis = |name: &str| Axis {
        name: name.into(),
        lo: -1.0,
        hi: 1.0,
    };
    let family = damped_circle(0.3);
    // the box's edges alone miss the circle: one region, whose count (2 at the centre, 0
    // outside the circle) differs between its points
    let blind = ChartSettings {
        lines: 0,
        refinements: 0,
        ..ChartSettings::default()
    };
    let c = chart(&family, &axis("x"), &axis("y"), &blind).unwrap();
    assert!(c.curves.is_empty());
    assert_eq!(c.status, ChartStatus::Inconsistent);
    assert!(!c.uneven.is_empty());
    assert_eq!(c.regions.len(), 1);
    for u in &c.uneven {
        let inside = u.x.hypot(u.y) < 0.3;
        assert_eq!(u.rhp_count, if inside { 2 } else { 0 });
        assert_ne!(u.rhp_count, c.regions[0].rhp_count);
    }
    // one refinement adds the line through the centre, which finds it
    let refined = ChartSettings {
        lines: 0,
        refinements: 1,
        ..ChartSettings::default()
    };
    let c = chart(&family, &axis("x"), &axis("y"), &refined).unwrap();
    assert_eq!(c.status, ChartStatus::Verified, "{:?}", c.uneven);
    assert_eq!(c.curves.len(), 1);
    for p in &c.curves[0].points {
        assert!((p.x.hypot(p.y) - 0.3).abs() < 1e-9, "({}, {})", p.x, p.y);
        assert!((p.w - 1.0).abs() < 1e-9);
    }
    assert_eq!(c.region_at(0.0, 0.0).map(|r| r.rhp_count), Some(2));
    assert_eq!(c.region_at(0.9, 0.9).map(|r| r.rhp_count), Some(0));
}
