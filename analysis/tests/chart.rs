//! Stability charts and delay margins against closed forms and 40-digit references.

use analysis::chart::{
    Axis, ChartSettings, ChartStatus, CurveKind, Direction, MarginSettings, MarginStatus, chart,
    delay_margin,
};
use analysis::quasipoly::Quasipolynomial;
use std::f64::consts::PI;

fn scalar(a: f64, b: f64) -> impl Fn(&[f64]) -> Result<Quasipolynomial, String> {
    move |p: &[f64]| {
        Quasipolynomial::new(vec![0.0, p[0]], vec![vec![-a, 1.0], vec![-b]])
            .map_err(|e| e.to_string())
    }
}

#[test]
fn scalar_margin_is_the_closed_form() {
    let t0 = std::time::Instant::now();
    let m = delay_margin(
        &scalar(-1.0, -2.0),
        &MarginSettings {
            up_to: 20.0,
            ..MarginSettings::default()
        },
    )
    .unwrap();
    eprintln!("{:?} {:?}", t0.elapsed(), m.grid);
    for c in &m.crossings {
        eprintln!("{c:?}");
    }
    for i in &m.intervals {
        eprintln!("{i:?}");
    }
    assert_eq!(m.status, MarginStatus::Verified);
    let w = 3f64.sqrt();
    let exact = 2.0 * PI / (3.0 * w);
    assert!((m.margin.unwrap() - exact).abs() <= 1e-12 * exact);
    // every crossing tau_k = (2 pi / 3 + 2 pi k) / sqrt 3, destabilising
    let expected: Vec<f64> = (0..)
        .map(|k| (2.0 * PI / 3.0 + 2.0 * PI * k as f64) / w)
        .take_while(|&t| t <= 20.0)
        .collect();
    assert_eq!(m.crossings.len(), expected.len());
    for (c, e) in m.crossings.iter().zip(&expected) {
        assert!((c.delay - e).abs() <= 1e-12 * e, "{} vs {e}", c.delay);
        assert!((c.w - w).abs() <= 1e-12 * w);
        assert_eq!(c.direction, Direction::Destabilising);
    }
}

#[test]
fn two_delay_chart() {
    // s + 1 + 0.9 e^{-t1 s} + 0.8 e^{-t2 s}... a system with a crossing set
    let family = |p: &[f64]| {
        Quasipolynomial::new(
            vec![0.0, p[0], p[1]],
            vec![vec![0.5, 1.0], vec![1.0], vec![0.8]],
        )
        .map_err(|e| e.to_string())
    };
    let t0 = std::time::Instant::now();
    let c = chart(
        &family,
        &Axis { name: "tau1".into(), lo: 0.0, hi: 6.0 },
        &Axis { name: "tau2".into(), lo: 0.0, hi: 6.0 },
        &ChartSettings::default(),
    )
    .unwrap();
    eprintln!("{:?} status {:?} curves {} regions {} w_max {}", t0.elapsed(), c.status, c.curves.len(), c.regions.len(), c.w_max);
    for k in &c.curves {
        eprintln!("{:?} {} {:?} first {:?}", k.kind, k.points.len(), k.ends, k.points[0]);
    }
    for r in &c.regions {
        eprintln!("{r:?}");
    }
    for d in &c.disagreements {
        eprintln!("{d:?}");
    }
    assert_eq!(c.status, ChartStatus::Verified);
    let _ = CurveKind::Pair;
}
