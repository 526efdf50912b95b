//! Descriptor systems `E x' = ...` read from their matrices against their determinants expanded
//! by hand, and quasipolynomials with coefficient radii against the functions at the corners of
//! their radii (`docs/theory.md` 12.9, 16.9).

use analysis::Complex64;
use analysis::model::SystemSpec;
use analysis::quasipoly::Quasipolynomial;
use analysis::roots::{
    Characteristic, MatrixSystem, Region, RootSettings, Status, find_roots, rightmost,
};

fn system(text: &str) -> MatrixSystem {
    let spec: SystemSpec = serde_json::from_str(text).unwrap();
    MatrixSystem::from_spec(&spec).unwrap()
}

fn qp(delays: Vec<f64>, coefs: Vec<Vec<f64>>) -> Quasipolynomial {
    Quasipolynomial::new(delays, coefs).unwrap()
}

/// The spectral abscissa and the rightmost roots of `f` (certified down to -5).
fn abscissa<F: Characteristic + ?Sized>(f: &F) -> (f64, Status, Vec<Complex64>) {
    let r = rightmost(f, -5.0, &RootSettings::default()).unwrap();
    let roots = r.roots.iter().map(|r| r.s()).collect();
    (r.abscissa.unwrap(), r.report.status, roots)
}

/// An algebraic equation with a delayed term: `x1' = -2 x1 + x2 - x1(t-1)`,
/// `0 = x1 - x2 + x2(t-1)/2`. By hand, `det = (s + 2 + e^{-s})(1 - e^{-s}/2) - 1
/// = s + 1 - s e^{-s}/2 - e^{-2s}/2`: neutral, its chains on `Re s = ln(1/2)`. Dyadic data: the
/// expansion is exact.
#[test]
fn an_algebraic_constraint_with_delay_equals_its_hand_expansion() {
    let d = system(
        r#"{"E": [[1, 0], [0, 0]],
            "A": [[[-2, 1], [1, -1]], [[-1, 0], [0, 0.5]]], "hA": [0, 1]}"#,
    );
    let MatrixSystem::Descriptor(e) = &d else {
        panic!("not the descriptor path")
    };
    assert!(e.expansion.quasipolynomial.is_exact());
    assert_eq!(e.expansion.inexact_delay, None);
    let hand = qp(
        vec![0.0, 1.0, 2.0],
        vec![vec![1.0, 1.0], vec![0.0, -0.5], vec![-0.5]],
    );
    assert_eq!(e.expansion.quasipolynomial, hand);
    let (a, status, roots) = abscissa(&d);
    let (b, hand_status, _) = abscissa(&hand);
    assert_eq!(
        (&status, &hand_status),
        (&Status::Verified, &Status::Verified)
    );
    assert!((a - b).abs() <= 1e-10, "{a} vs {b}");
    // a root of the matrix itself: det M(s) at the reported root is zero to rounding
    for s in roots {
        let z = (-s).exp();
        let m = [
            [s + 2.0 + z, Complex64::new(-1.0, 0.0)],
            [Complex64::new(-1.0, 0.0), 1.0 - 0.5 * z],
        ];
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        assert!(det.norm() <= 1e-12 * (1.0 + s.norm()), "{s}: {det}");
    }
}

/// Decimal data round in the expansion: `E = diag(1, 0)`, `A0 = [[-0.3, 0.7], [0.2, -1.1]]`,
/// `A1 = diag(-0.1, 0.4)` at delay 1. By hand,
/// `det = 1.1 s + 0.19 - 0.01 e^{-s} - 0.4 s e^{-s} - 0.04 e^{-2s}`. The expansion carries radii, still verifies, and its spectral abscissa is
/// the hand expansion's to 1e-10 (the functions differ by the rounding of 0.19 and 0.01).
#[test]
fn decimal_data_expand_with_radii_and_still_verify() {
    let d = system(
        r#"{"E": [[1, 0], [0, 0]],
            "A": [[[-0.3, 0.7], [0.2, -1.1]], [[-0.1, 0], [0, 0.4]]], "hA": [0, 1]}"#,
    );
    let MatrixSystem::Descriptor(e) = &d else {
        panic!("not the descriptor path")
    };
    let q = &e.expansion.quasipolynomial;
    let radii = q.radii().expect("decimal products round");
    assert!(radii.iter().flatten().all(|&r| r <= 1e-15), "{radii:?}");
    let hand = qp(
        vec![0.0, 1.0, 2.0],
        vec![vec![0.19, 1.1], vec![-0.01, -0.4], vec![-0.04]],
    );
    let (a, status, roots) = abscissa(&d);
    let (b, hand_status, hand_roots) = abscissa(&hand);
    assert_eq!(
        (&status, &hand_status),
        (&Status::Verified, &Status::Verified)
    );
    assert!((a - b).abs() <= 1e-10, "{a} vs {b}");
    assert_eq!(roots.len(), hand_roots.len());
    for (s, t) in roots.iter().zip(&hand_roots) {
        assert!((s - t).norm() <= 1e-10 * (1.0 + t.norm()), "{s} vs {t}");
    }
}

/// The identity as `E` is the state-space system: the same roots by the determinant path.
#[test]
fn the_identity_descriptor_is_the_state_space_system() {
    let tds = r#""A": [[[0, 1], [-2, -0.5]], [[0, 0], [-1, 0]]], "hA": [0, 1]"#;
    let plain = system(&format!("{{{tds}}}"));
    let with_e = system(&format!(r#"{{"E": [[1, 0], [0, 1]], {tds}}}"#));
    assert!(matches!(with_e, MatrixSystem::Determinant(_)));
    assert_eq!(abscissa(&plain).0.to_bits(), abscissa(&with_e).0.to_bits());
}

/// A singular `E` with a neutral term and a delay sum that floating point rounds (0.1 + 0.2):
/// the roots are listed but not claimed proved.
#[test]
fn a_rounded_delay_sum_is_not_claimed_as_proved() {
    let d = system(
        r#"{"E": [[1, 0], [0, 0]],
            "A": [[[-1, 0.5], [1, -2]], [[-0.25, 0], [0, 0]], [[0, 0], [0, 0.5]]],
            "hA": [0, 0.1, 0.2]}"#,
    );
    let MatrixSystem::Descriptor(e) = &d else {
        panic!("not the descriptor path")
    };
    assert_eq!(e.expansion.inexact_delay, Some(0.1 + 0.2));
    let r = rightmost(&d, -5.0, &RootSettings::default()).unwrap();
    match &r.report.status {
        Status::NotConverged { reason } => assert!(reason.contains("rounded"), "{reason}"),
        s => panic!("claimed {s:?}"),
    }
}

/// Refusals name the problem: `E` of the wrong size, `E` with the mechanical form, a pencil
/// that is identically singular.
#[test]
fn bad_descriptors_are_refused_with_the_reason() {
    let err = |text: &str| {
        let spec: SystemSpec = serde_json::from_str(text).unwrap();
        MatrixSystem::from_spec(&spec).unwrap_err().to_string()
    };
    let e = err(r#"{"E": [[1]], "A": [[[-1, 0], [0, -1]]], "hA": [0]}"#);
    assert!(e.contains("E: expected a 2 x 2 matrix"), "{e}");
    let e = err(r#"{"E": [[1]], "M": [[1]], "C": [[0]], "K": [[1]]}"#);
    assert!(e.contains("E with M, C, K"), "{e}");
    // rows 2 = 2 x row 1 in every matrix: det M(s) = 0 for every s
    let e = err(r#"{"E": [[1, 0], [2, 0]], "A": [[[1, 1], [2, 2]]], "hA": [0]}"#);
    assert!(e.contains("det(s E - A(s))") && e.contains("zero"), "{e}");
    // a state-space command is told that a descriptor system has no state-space form
    let spec: SystemSpec =
        serde_json::from_str(r#"{"E": [[1, 0], [0, 0]], "A": [[[-1, 1], [1, -1]]], "hA": [0]}"#)
            .unwrap();
    assert!(
        spec.to_tds()
            .unwrap_err()
            .to_string()
            .contains("descriptor")
    );
}

/// Radii are covered: for `s + 1 + b e^{-s}` with radii on `1` and `b`, every function at a
/// corner of the radii has its roots inside the enclosures proved for the centre, and as many.
#[test]
fn enclosures_with_radii_hold_the_roots_of_every_corner() {
    let region = Region::new(-4.0, 1.0, 0.0, 40.0).unwrap();
    let settings = RootSettings::default();
    for (b, r) in [(0.5, 1e-6), (2.0, 1e-9), (-0.8, 1e-4)] {
        let centre = Quasipolynomial::with_radii(
            vec![0.0, 1.0],
            vec![vec![1.0, 1.0], vec![b]],
            vec![vec![r, 0.0], vec![r]],
        )
        .unwrap();
        let report = find_roots(&centre, &region, &settings).unwrap();
        assert_eq!(report.status, Status::Verified, "b = {b}");
        for (u, v) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            let corner = qp(
                vec![0.0, 1.0],
                vec![vec![1.0 + u * r, 1.0], vec![b + v * r]],
            );
            let c = find_roots(&corner, &region, &settings).unwrap();
            assert_eq!(c.count, report.count, "b = {b}, corner ({u}, {v})");
            for root in &c.roots {
                let held = report
                    .roots
                    .iter()
                    .any(|e| (e.s() - root.s()).norm() <= e.radius.unwrap() && e.multiplicity == 1);
                assert!(
                    held,
                    "b = {b}: corner root {} outside every enclosure",
                    root.s()
                );
            }
        }
    }
}

/// A regular, non-identity `E` with a neutral term: `E = diag(2, 1)` is the state-space system
/// with its first row halved (the determinant path), `det` twice as large, the same roots.
#[test]
fn a_regular_descriptor_with_neutral_terms_is_its_scaled_state_space_system() {
    let d = system(
        r#"{"E": [[2, 0], [0, 1]],
            "A": [[[-2, 1], [0.5, -1]], [[0, 0.5], [0, 0]]], "hA": [0, 1],
            "H": [[[0.25, 0], [0, 0.5]]], "hH": [0.5]}"#,
    );
    let scaled = system(
        r#"{"A": [[[-1, 0.5], [0.5, -1]], [[0, 0.25], [0, 0]]], "hA": [0, 1],
            "H": [[[0.125, 0], [0, 0.5]]], "hH": [0.5]}"#,
    );
    assert!(matches!(d, MatrixSystem::Descriptor(_)));
    assert!(matches!(scaled, MatrixSystem::Determinant(_)));
    let (a, status, roots) = abscissa(&d);
    let (b, scaled_status, scaled_roots) = abscissa(&scaled);
    assert_eq!(
        (&status, &scaled_status),
        (&Status::Verified, &Status::Verified)
    );
    assert!((a - b).abs() <= 1e-10, "{a} vs {b}");
    assert_eq!(roots.len(), scaled_roots.len());
    let s = Complex64::new(0.3, 0.7);
    let ratio = d.value(s) / scaled.value(s);
    assert!((ratio - 2.0).norm() <= 1e-13, "{ratio}");
}
