//! dGamma traced, membership decided two ways, and the admissible-space map.

mod common;

use analysis::admissible::{MapGrid, MapSettings, evaluate_point, map};
use analysis::boundary::{BoundaryPoint, DrFamily, TraceSettings};
use analysis::roots::RootSettings;
use common::*;
use proptest::prelude::*;
use std::f64::consts::{PI, SQRT_2};

const A: f64 = 13.823_171_288_870_784;

fn paper_family() -> DrFamily {
    DrFamily::new(A, 1.0, 0.012).unwrap()
}

#[test]
fn paper_boundary_ends_and_design_points() {
    let b = paper_family().trace(&TraceSettings::default()).unwrap();
    let v = &b.curve.vertices;
    let reference = reference_json("design_reference.json");
    let r = &reference["values"];
    let (first, last) = (v[0], v[v.len() - 1]);
    assert!((first.b1 + A * A).abs() < 1e-10 && (last.b1 + A * A).abs() < 1e-9);
    assert!((first.b2 - num(&r["b2_0"])).abs() < 1e-12);
    assert!((last.b2 - num(&r["b2_w_hat"])).abs() < 1e-9);
    assert!((last.w - num(&r["w_hat"])).abs() < 1e-12);
    // the curve passes through both designs: their points lie on the polygon
    let extent = v
        .iter()
        .map(|p| p.b1.abs().max(p.b2.abs()))
        .fold(0.0, f64::max);
    for (wd, key) in [(13.823, "wd1"), (16.537, "wd2")] {
        let p = BoundaryPoint {
            b1: num(&r[format!("{key}_b1")]),
            b2: num(&r[format!("{key}_b2")]),
        };
        let dist = b.distance(p);
        assert!(dist < 1e-5 * extent, "wd = {wd}: {dist} from the polygon");
    }
    // vertices are ordered by w and the sampling is adaptive: more vertices where it turns
    assert!(v.windows(2).all(|w| w[0].w < w[1].w));
    assert!(v.len() > 100 && v.len() < 20_000, "{} vertices", v.len());
    // the pair is in the right half-plane outside Gamma: at the design point, step along the
    // side the vertex names and count
    let fam = paper_family();
    let settings = RootSettings::default();
    let (inside, _) = fam
        .rhp_count(BoundaryPoint { b1: 0.0, b2: 0.0 }, &settings)
        .unwrap();
    assert_eq!(inside, 0, "the open-loop plant (b = 0) is stable");
    assert!(b.contains(BoundaryPoint { b1: 0.0, b2: 0.0 }));
}

#[test]
fn further_d_subdivision_branches_are_traced() {
    let settings = TraceSettings {
        branches: 2,
        ..TraceSettings::default()
    };
    let b = paper_family().trace(&settings).unwrap();
    assert_eq!(b.branches.len(), 2);
    for (k, br) in b.branches.iter().enumerate() {
        assert_eq!(br.index, k + 1);
        assert_eq!(br.crossing_roots, 2);
        assert!((br.w_range[1] - br.w_range[0] - 2.0 * PI / 0.012).abs() < 1e-9);
        // every vertex is a point where q has the pair +-i w
        for v in br.vertices.iter().step_by(97) {
            let q = paper_family().quasipolynomial(BoundaryPoint { b1: v.b1, b2: v.b2 });
            let s = analysis::Complex64::new(0.0, v.w);
            assert!(q.eval(s).norm() <= 1e-12 * q.term_scale(s));
        }
    }
}

/// Random admissible (a, d, h): h a fraction of bound (8).
fn family() -> impl Strategy<Value = DrFamily> {
    (1.0f64..100.0, 1.0f64..3.0, 0.05f64..0.95).prop_map(|(a, d, hf)| {
        let bound = (3.0 * PI / (2.0 * a * d)).min(d / ((SQRT_2 + 1.0).powi(2) * a));
        DrFamily::new(a, d, hf * bound).unwrap()
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn polygon_and_root_count_agree_away_from_the_boundary(
        fam in family(), u in -0.2f64..1.2, v in -0.2f64..1.2,
    ) {
        let b = fam.trace(&TraceSettings::default()).unwrap();
        let vs = &b.curve.vertices;
        let (lo1, hi1, lo2, hi2) = vs.iter().fold(
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY),
            |(a, b, c, d), p| (a.min(p.b1), b.max(p.b1), c.min(p.b2), d.max(p.b2)),
        );
        let p = BoundaryPoint { b1: lo1 + u * (hi1 - lo1), b2: lo2 + v * (hi2 - lo2) };
        let extent = (hi1 - lo1).hypot(hi2 - lo2);
        prop_assume!(b.distance(p) > 0.01 * extent);
        let (rhp, status) = fam.rhp_count(p, &RootSettings::default()).unwrap();
        prop_assert_eq!(status, analysis::roots::Status::Verified);
        prop_assert_eq!(b.contains(p), rhp == 0, "point {:?}: polygon {}, {} roots in the RHP", p, b.contains(p), rhp);
    }

    #[test]
    fn just_inside_is_stable_and_just_outside_is_not(fam in family(), t in 0.05f64..0.95) {
        let b = fam.trace(&TraceSettings::default()).unwrap();
        let w = t * b.w_hat;
        let c = fam.point(w);
        // unit normal from the neighbouring curve points
        let (p0, p1) = (fam.point(w * (1.0 - 1e-6)), fam.point(w * (1.0 + 1e-6)));
        let (tx, ty) = (p1.b1 - p0.b1, p1.b2 - p0.b2);
        let n = tx.hypot(ty);
        prop_assume!(n > 0.0);
        // a step of 1e-4 of the local arc-length scale w |b'(w)| (the chord spans 2e-6 w)
        let delta = 1e-4 * n / 2e-6;
        let side = |sign: f64| BoundaryPoint { b1: c.b1 - sign * delta * ty / n, b2: c.b2 + sign * delta * tx / n };
        let (left, right) = (side(1.0), side(-1.0));
        prop_assume!(b.distance(left) > 0.5 * delta && b.distance(right) > 0.5 * delta);
        prop_assume!(b.contains(left) != b.contains(right));
        let settings = RootSettings::default();
        let (rl, sl) = fam.rhp_count(left, &settings).unwrap();
        let (rr, sr) = fam.rhp_count(right, &settings).unwrap();
        prop_assert_eq!(sl, analysis::roots::Status::Verified);
        prop_assert_eq!(sr, analysis::roots::Status::Verified);
        let (inside, outside) = if b.contains(left) { (rl, rr) } else { (rr, rl) };
        prop_assert_eq!(inside, 0);
        prop_assert_eq!(outside, 2, "the pair +-i w crosses the boundary");
    }

    #[test]
    fn where_theorem_1_applies_every_design_is_a_dr(
        m in 0.2f64..10.0, zeta in 0.0f64..0.45, k in 10.0f64..5000.0, hf in 0.05f64..0.95, wf in 0.02f64..0.98,
    ) {
        let wn = (k / m).sqrt();
        let plant = analysis::plant::Plant::new(m, 2.0 * zeta * m * wn, k).unwrap();
        let h = hf / ((SQRT_2 + 1.0).powi(2) * wn);
        let fam = DrFamily::new(wn, 1.0, h).unwrap();
        let wd = wf * fam.end_frequency().unwrap().w_hat;
        let (p, _) = evaluate_point(&plant, h, 0.5, wd, &MapSettings::default(), None).unwrap();
        prop_assert!(p.theorem_applies && p.wd_below_w_hat);
        prop_assert_eq!(p.status.to_string(), "verified");
        prop_assert_eq!(p.rhp_count, 0);
        prop_assert!(p.pair_simple);
        // no other root above the floor also means a negative margin
        prop_assert!(p.decay_margin.is_none_or(|m| m < 0.0));
        prop_assert!(p.is_dr && !p.contradicts_theorem);
    }
}

#[test]
fn map_is_the_same_for_any_thread_count_and_continuation_matches_fresh_points() {
    let plant = table_one();
    let grid = MapGrid {
        h: vec![0.006, 0.012],
        zeta_bar: vec![0.3, 0.5],
        wd: (1..=12).map(|i| 5.0 * i as f64).collect(),
    };
    let settings = MapSettings::default();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let a = one.install(|| map(&plant, &grid, &settings)).unwrap();
    let b = map(&plant, &grid, &settings).unwrap();
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    assert_eq!(a.len(), grid.len());
    // continuation only saves work: each point equals a fresh evaluation
    for p in a.iter().step_by(5) {
        let (fresh, _) = evaluate_point(&plant, p.h, p.zeta_bar, p.wd, &settings, None).unwrap();
        assert_eq!(
            fresh.rhp_count, p.rhp_count,
            "fresh {fresh:?}\ncontinued {p:?}"
        );
        assert_eq!(fresh.is_dr, p.is_dr);
        match (fresh.decay_margin, p.decay_margin) {
            (Some(x), Some(y)) => assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0)),
            (x, y) => assert_eq!(x, y),
        }
    }
    // continuation did skip the grid on most points
    let mapped = a.iter().filter(|p| p.grid_nodes > 0).count();
    assert!(
        mapped * 2 < a.len(),
        "{mapped} of {} points mapped a grid",
        a.len()
    );
}

#[test]
fn the_vertex_cap_is_reported_not_hidden() {
    use analysis::boundary::TraceStatus;
    let fam = DrFamily::new(13.823_171_288_870_784, 1.0, 0.012).unwrap();
    let full = fam.trace(&TraceSettings::default()).unwrap();
    assert_eq!(full.status(), TraceStatus::Resolved);
    assert!(full.curve.vertices.len() > 50);
    let capped = fam
        .trace(&TraceSettings {
            max_vertices: 20,
            ..TraceSettings::default()
        })
        .unwrap();
    assert_eq!(capped.status(), TraceStatus::VertexCap);
    assert_eq!(capped.curve.status.to_string(), "vertex_cap");
}

#[test]
fn trace_settings_out_of_bounds_are_refused_before_tracing() {
    let fam = paper_family();
    let refused = |s: TraceSettings| fam.trace(&s).unwrap_err().to_string();
    let e = refused(TraceSettings {
        branches: 1001,
        ..TraceSettings::default()
    });
    assert!(e.starts_with("branches = 1001: must be <= 1000"), "{e}");
    let e = refused(TraceSettings {
        max_turn: f64::NAN,
        ..TraceSettings::default()
    });
    assert!(e.contains("max_turn"), "{e}");
    let e = refused(TraceSettings {
        max_chord: 0.0,
        ..TraceSettings::default()
    });
    assert!(e.contains("max_chord"), "{e}");
    let e = refused(TraceSettings {
        max_vertices: usize::MAX,
        ..TraceSettings::default()
    });
    assert!(e.contains("max_vertices"), "{e}");
    let e = refused(TraceSettings {
        initial_samples: 1,
        ..TraceSettings::default()
    });
    assert!(e.contains("initial_samples"), "{e}");
}

#[test]
fn a_streamed_map_is_the_collected_map_in_batches_and_stops_when_asked() {
    use analysis::admissible::{Streamed, map_streamed};
    use std::ops::ControlFlow;
    let plant = table_one();
    // 2 x 9000 lines of one point: more than one batch (16384 points), lines kept whole
    let grid = MapGrid {
        h: vec![0.006, 0.012],
        zeta_bar: (0..9000).map(|i| 0.3 + 1e-5 * i as f64).collect(),
        wd: vec![13.823],
    };
    let settings = MapSettings::default();
    let mut batches = Vec::new();
    let mut streamed = Vec::new();
    let end = map_streamed(&plant, &grid, &settings, |b| {
        batches.push(b.len());
        streamed.extend_from_slice(b);
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!(end, Streamed::Complete);
    assert!(batches.len() >= 2, "{batches:?}");
    assert_eq!(streamed.len(), grid.len());
    assert_eq!(streamed, map(&plant, &grid, &settings).unwrap());
    // grid order: h outermost
    assert_eq!(streamed[8999].h.to_bits(), 0.006f64.to_bits());
    assert_eq!(streamed[9000].h.to_bits(), 0.012f64.to_bits());
    // a sink that breaks ends the map after its first batch
    let mut calls = 0;
    let end = map_streamed(&plant, &grid, &settings, |_| {
        calls += 1;
        ControlFlow::Break(())
    })
    .unwrap();
    assert_eq!((end, calls), (Streamed::Stopped, 1));
}

#[test]
fn map_sizes_and_values_are_checked_before_any_point() {
    let plant = table_one();
    let settings = MapSettings::default();
    // 1001 x 1000 points: more than a map holds in memory, refused at once
    let big = MapGrid {
        h: vec![0.012; 1001],
        zeta_bar: vec![0.5; 1000],
        wd: vec![13.823],
    };
    let e = map(&plant, &big, &settings).unwrap_err().to_string();
    assert!(
        e.contains("map points held in memory = 1001000") && e.contains("1000000"),
        "{e}"
    );
    // a bad value at the end of an axis is found before the first point is evaluated
    let bad = MapGrid {
        h: vec![0.012, 0.012, f64::NAN],
        zeta_bar: vec![0.5],
        wd: vec![13.823],
    };
    let mut called = false;
    let e = analysis::admissible::map_streamed(&plant, &bad, &settings, |_| {
        called = true;
        std::ops::ControlFlow::Continue(())
    })
    .unwrap_err()
    .to_string();
    assert!(!called && e.contains("h = NaN"), "{e}");
    // an implementation that fits no design is refused, not 1e308 rows of "invalid"
    let spec = analysis::sampled::SampledSpec {
        fs: 1000.0,
        velocity: analysis::sampled::VelocityEstimate::Filtered { cutoff_hz: 1e308 },
        latency: 0,
    };
    let e = analysis::admissible::sampled_map(&plant, &[], &spec)
        .unwrap_err()
        .to_string();
    assert!(e.contains("cutoff_hz = 1e308"), "{e}");
}
