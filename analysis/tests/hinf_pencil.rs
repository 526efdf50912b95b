//! H-infinity norms of input-output systems with `E` and neutral terms `H` (`docs/theory.md`
//! 17.9) against 40-digit references computed from the matrices themselves
//! (`scripts/reference_hinf_pencil.py`), and against the same systems written without `E`.

use analysis::hinf::{
    HinfError, HinfSettings, HinfStatus, IoSpec, IoSystem, distance_to_instability, hinf_norm,
    sigma_max,
};
use proptest::prelude::*;

fn spec(text: &str) -> IoSpec {
    serde_json::from_str(text).unwrap()
}

fn data(path: &str) -> String {
    let full = format!("{}/../data/{path}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{full}: {e}"))
}

fn system(name: &str) -> IoSystem {
    spec(&data(&format!("systems/{name}.json")))
        .to_system()
        .unwrap()
}

fn reference(name: &str) -> serde_json::Value {
    let all: serde_json::Value = serde_json::from_str(&data("reference/hinf_pencil.json")).unwrap();
    all[name].clone()
}

fn number(v: &serde_json::Value) -> f64 {
    v.as_str().unwrap().parse().unwrap()
}

/// A neutral oscillator (`x2' + 0.3 x2'(t - 1) = ...`), an invertible `E` with a delayed
/// coupling, and a singular `E` whose algebraic row carries a delay: norm to 1e-9 relative,
/// peak frequency to 1e-6, the proved bracket around the reference.
#[test]
fn neutral_and_descriptor_norms_match_the_references() {
    for name in ["io_neutral", "io_descriptor_proper", "io_descriptor_peak"] {
        let r = hinf_norm(&system(name), &HinfSettings::default()).unwrap();
        let want = reference(name);
        let (norm, w) = (number(&want["norm"]), number(&want["frequency"]));
        assert_eq!(r.status, HinfStatus::Verified, "{name}: {r:?}");
        assert!(
            (r.norm - norm).abs() <= 1e-9 * norm,
            "{name}: {} vs {norm}",
            r.norm
        );
        assert!(r.lower <= norm * (1.0 + 1e-15) && r.upper >= norm * (1.0 - 1e-15));
        let found = r.frequency.expect("a finite peak");
        assert!(
            (found - w).abs() <= 1e-6 * w,
            "{name}: peak at {found}, not {w}"
        );
        assert!(r.stability.spectral_abscissa.unwrap() < 0.0);
    }
}

/// `io_descriptor_limit.json`: `G(i w)` tends to the algebraic part's `1 / (1 - 0.9 e^{-i w})`,
/// whose supremum 10 no finite frequency reaches. The norm is 10, approached as `w -> inf`
/// (no frequency), inside the proved bracket; the bracket cannot close to `rtol` (the gap to
/// the asymptote falls like `1 / w`), so the status says bounded.
#[test]
fn an_algebraic_asymptote_is_approached_not_attained() {
    let settings = HinfSettings {
        max_evaluations: 200_000,
        ..HinfSettings::default()
    };
    let r = hinf_norm(&system("io_descriptor_limit"), &settings).unwrap();
    assert_eq!(reference("io_descriptor_limit")["norm"], "10");
    assert!((r.norm - 10.0).abs() <= 1e-10, "{}", r.norm);
    assert_eq!(r.frequency, None);
    assert!(
        r.lower <= 10.0 && r.upper >= 10.0 && r.upper < 10.1,
        "{r:?}"
    );
    assert_eq!(r.status, HinfStatus::Bounded);
    assert!(r.strong >= 10.0 - 1e-10 && r.strong_upper >= 10.0);
}

/// `x1' = -2 x1 + x2(t - 0.5)`, `0 = x1 - x2 + u`, `y = x2` is `x1' = -2 x1 + x1(t - 0.5) +
/// u(t - 0.5)`, `y = x1 + u`: the descriptor form and the eliminated one have the same gain at
/// every frequency (to 1e-13) and the same norm (to 1e-9 relative).
#[test]
fn a_descriptor_system_equals_its_eliminated_form() {
    let descriptor = spec(
        r#"{"E": [[1, 0], [0, 0]], "A": [[[-2, 0], [1, -1]], [[0, 1], [0, 0]]], "hA": [0, 0.5],
            "B": [[[0], [1]]], "C": [[[0, 1]]]}"#,
    )
    .to_system()
    .unwrap();
    let eliminated = spec(
        r#"{"A": [[[-2]], [[1]]], "hA": [0, 0.5], "B": [[[1]]], "hB": [0.5], "C": [[[1]]],
            "D": [[[1]]]}"#,
    )
    .to_system()
    .unwrap();
    for w in [0.0, 0.3, 1.7, 12.0, 250.0] {
        let (a, b) = (
            sigma_max(&descriptor.eval(w).g).0,
            sigma_max(&eliminated.eval(w).g).0,
        );
        assert!((a - b).abs() <= 1e-13 * b.max(1.0), "w = {w}: {a} vs {b}");
    }
    let settings = HinfSettings::default();
    let (a, b) = (
        hinf_norm(&descriptor, &settings).unwrap(),
        hinf_norm(&eliminated, &settings).unwrap(),
    );
    assert_eq!(b.status, HinfStatus::Verified);
    assert!(
        matches!(a.status, HinfStatus::Verified | HinfStatus::Bounded),
        "{a:?}"
    );
    assert!(
        (a.norm - b.norm).abs() <= 1e-9 * b.norm,
        "{} vs {}",
        a.norm,
        b.norm
    );
    assert!(a.lower <= b.upper && b.lower <= a.upper);
}

/// A mechanical file with acceleration feedback (`m q'' + c q' + k q = f - a q''(t - h)`) is a
/// neutral input-output system: its receptance equals the file written with `H` (gains to
/// 1e-12, norms within the certificates).
#[test]
fn an_acceleration_feedback_receptance_is_the_neutral_form() {
    use analysis::model::SystemSpec;
    let (m, c, k, a, h): (f64, f64, f64, f64, f64) = (1.861, 2.495, 355.6, 0.4, 0.05);
    let mech: SystemSpec = toml::from_str(&format!(
        "M = [[{m}]]\nC = [[{c}]]\nK = [[{k}]]\ninput = [1.0]\n\
         [[feedback]]\ndelay = {h}\nacceleration = [[{a}]]\n"
    ))
    .unwrap();
    let from_file = IoSystem::from_tds(&mech.to_tds().unwrap(), &[0]).unwrap();
    let written = spec(&format!(
        r#"{{"A": [[[0, 1], [{}, {}]]], "H": [[[0, 0], [0, {}]]], "hH": [{h}],
            "B": [[[0], [{}]]], "C": [[[1, 0]]]}}"#,
        -k / m,
        -c / m,
        a / m,
        1.0 / m
    ))
    .to_system()
    .unwrap();
    let settings = HinfSettings::default();
    let (x, y) = (
        hinf_norm(&from_file, &settings).unwrap(),
        hinf_norm(&written, &settings).unwrap(),
    );
    assert_eq!(x.status, HinfStatus::Verified, "{x:?}");
    // the same gain (the file's state is balanced by powers of two: only the rounding
    // differs), the same norm within the certificates
    for w in [0.0, 5.0, 13.8, 60.0] {
        let (g, h) = (
            sigma_max(&from_file.eval(w).g).0,
            sigma_max(&written.eval(w).g).0,
        );
        assert!((g - h).abs() <= 1e-12 * h, "w = {w}: {g} vs {h}");
    }
    assert!(x.lower <= y.upper && y.lower <= x.upper);
    assert!(
        (x.norm - y.norm).abs() <= 2e-9 * y.norm,
        "{} vs {}",
        x.norm,
        y.norm
    );
    // the plant alone peaks at 1 / (c sqrt(k/m - c^2/(4 m^2))); the feedback moves it
    let passive = 1.0 / (c * (k / m - c * c / (4.0 * m * m)).sqrt());
    assert!((x.norm - passive).abs() > 1e-3 * passive);
}

/// What the norm cannot bound is refused naming what: a singular `E` without zero rows and
/// columns, neutral terms with a singular `E`, a neutral term without delay; the distance to
/// instability is for retarded systems.
#[test]
fn unsupported_pencils_are_refused() {
    for (text, why) in [
        (
            r#"{"E": [[1, 1], [1, 1]], "A": [[[-1, 0], [0, -1]]], "B": [[[1], [0]]], "C": [[[1, 0]]]}"#,
            "a singular E must be",
        ),
        (
            r#"{"E": [[1, 0], [0, 0]], "A": [[[-1, 0], [0, -1]]], "H": [[[0.1, 0], [0, 0]]],
                "hH": [1], "B": [[[1], [0]]], "C": [[[1, 0]]]}"#,
            "neutral terms H with a singular E",
        ),
        (
            r#"{"A": [[[-1]]], "H": [[[0.5]]], "hH": [0], "B": [[[1]]], "C": [[[1]]]}"#,
            "hH[0]",
        ),
        (r#"{"E": [[1]], "B": [[[1]]]}"#, "without A"),
        (
            r#"{"E": [[1, 0]], "A": [[[-1]]], "B": [[[1]]], "C": [[[1]]]}"#,
            "E[0]",
        ),
    ] {
        let err = spec(text).to_system().unwrap_err().to_string();
        assert!(err.contains(why), "{text}: {err}");
    }
    let neutral = system("io_neutral");
    let err = distance_to_instability(&neutral, None, &HinfSettings::default()).unwrap_err();
    assert!(matches!(err, HinfError::NotRetarded(_)), "{err}");
}

/// A neutral term whose difference operator has a root on the axis (`1 + e^{-i w}` vanishes at
/// `w = pi`): no bound of the gain at high frequency, said so (the stability check is not
/// verified either: the chain sits on the axis).
#[test]
fn a_critical_difference_operator_has_no_high_frequency_bound() {
    let sys = spec(r#"{"A": [[[-1]]], "H": [[[1]]], "hH": [1], "B": [[[1]]], "C": [[[1]]]}"#)
        .to_system()
        .unwrap();
    assert!(sys.high_frequency().is_err());
}

/// TDS-CONTROL's example 2.6 with an input and an output (`x' - 3/4 x'(t - 1) + 1/2 x'(t - 2) =
/// x/4 - x(t - 1)/3 + u`, `y = x`): stable for the exact delays, its difference operator not
/// strongly stable (`gamma(0) = 1.25`). The norm is finite and proved (it agrees with a fine
/// scan of the closed form `1 / |i w (1 - 3/4 e^{-i w} + 1/2 e^{-2 i w}) - 1/4 + e^{-i w}/3|`),
/// but no strong bound is claimed: small changes of the neutral delays can destabilise it.
#[test]
fn a_loop_stable_only_for_exact_delays_has_no_strong_bound() {
    let sys = spec(
        r#"{"A": [[[0.25]], [[-0.3333333333333333]]], "hA": [0, 1], "H": [[[-0.75]], [[0.5]]],
            "hH": [1, 2], "B": [[[1]]], "C": [[[1]]]}"#,
    )
    .to_system()
    .unwrap();
    let r = hinf_norm(&sys, &HinfSettings::default()).unwrap();
    assert_eq!(r.status, HinfStatus::Verified, "{r:?}");
    assert!(r.strong_upper.is_infinite(), "{r:?}");
    let gain = |w: f64| {
        let s = num_complex::Complex64::new(0.0, w);
        let z = (-s).exp();
        1.0 / (s * (1.0 - 0.75 * z + 0.5 * z * z) - 0.25 + z / 3.0).norm()
    };
    let scan = (0..200_000)
        .map(|k| gain(k as f64 * 1e-4))
        .fold(0.0, f64::max);
    assert!(
        scan <= r.upper && r.norm >= scan * (1.0 - 1e-8),
        "{scan} vs {r:?}"
    );
    assert!((r.norm - scan).abs() <= 1e-6 * scan, "{} vs {scan}", r.norm);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// For random neutral oscillators `x2' + eta x2'(t - g) = -k x1 - c x2 + u`, the norm is at
    /// least the gain at any frequency and the proved upper bound at least the norm.
    #[test]
    fn a_neutral_norm_bounds_every_sampled_gain(
        c in 0.3f64..2.0, k in 0.5f64..4.0, eta in -0.6f64..0.6, g in 0.2f64..2.0,
        w in 0.0f64..30.0,
    ) {
        let text = format!(
            r#"{{"A": [[[0, 1], [{}, {}]]], "H": [[[0, 0], [0, {eta}]]], "hH": [{g}],
                "B": [[[0], [1]]], "C": [[[1, 0]]]}}"#,
            -k, -c
        );
        let sys = spec(&text).to_system().unwrap();
        let settings = HinfSettings { rtol: 1e-6, ..HinfSettings::default() };
        let r = hinf_norm(&sys, &settings).unwrap();
        prop_assume!(r.status != HinfStatus::Unstable);
        prop_assert_eq!(r.status, HinfStatus::Verified, "{:?}", r);
        let (gain, err) = sigma_max(&sys.eval(w).g);
        prop_assert!(gain - err <= r.upper, "gain {} above the bound {}", gain, r.upper);
        prop_assert!(gain <= r.norm * (1.0 + 1e-6) + 1e-12, "gain {} above the norm {}", gain, r.norm);
    }
}
