//! H-infinity norms, strong norms and distances to instability against closed forms and a
//! second method (a fine scan with Newton on the closed form).

use analysis::hinf::{
    HinfSettings, HinfStatus, IoSpec, distance_to_instability, hinf_norm, sigma_max,
};
use analysis::plant::Plant;
use proptest::prelude::*;

fn spec(text: &str) -> IoSpec {
    serde_json::from_str(text).unwrap()
}

/// `G(s) = 1 + e^{-s} - e^{-2s}` (feedthrough only): `||G||_inf = sqrt 5` at `w = pi / 2`
/// (`G(i pi/2) = 2 - i`), the strong norm `1 + 1 + 1 = 3`.
#[test]
fn delayed_feedthrough_has_norm_sqrt_5_and_strong_norm_3() {
    let sys = spec(r#"{"D": [[[1]], [[1]], [[-1]]], "hD": [0, 1, 2]}"#)
        .to_system()
        .unwrap();
    let r = hinf_norm(&sys, &HinfSettings::default()).unwrap();
    assert_eq!(r.status, HinfStatus::Verified, "{r:?}");
    assert!((r.norm - 5f64.sqrt()).abs() <= 1e-10, "{}", r.norm);
    assert!(r.lower <= 5f64.sqrt() + 1e-15 && r.upper >= 5f64.sqrt() - 1e-15);
    let w = r.frequency.unwrap();
    let period = 2.0 * std::f64::consts::PI;
    let off = (w - std::f64::consts::FRAC_PI_2).rem_euclid(period);
    assert!(off.min(period - off) <= 1e-6, "peak at {w}");
    assert!((r.strong - 3.0).abs() <= 1e-10 && r.strong_upper >= 3.0);
}

/// `m x'' + c x' + k x = u(t - tau)`, `y = x(t - 0.3)`: the delays do not change the gain,
/// `|G(i w)| = 1 / |k - m w^2 + i c w|`, whose peak is `1 / (c sqrt(k/m - c^2/(4 m^2)))` at
/// `w^2 = k/m - c^2/(2 m^2)`.
#[test]
fn a_delayed_oscillator_peaks_at_its_resonance() {
    let (m, c, k): (f64, f64, f64) = (1.5, 0.3, 2.0);
    let text = format!(
        r#"{{"A": [[[0, 1], [{}, {}]]], "hA": [0], "B": [[[0], [{}]]], "hB": [0.7],
            "C": [[[1, 0]]], "hC": [0.3]}}"#,
        -k / m,
        -c / m,
        1.0 / m
    );
    let sys = spec(&text).to_system().unwrap();
    let r = hinf_norm(&sys, &HinfSettings::default()).unwrap();
    assert_eq!(r.status, HinfStatus::Verified, "{r:?}");
    let peak = 1.0 / (c * (k / m - c * c / (4.0 * m * m)).sqrt());
    let w_peak = (k / m - c * c / (2.0 * m * m)).sqrt();
    assert!((r.norm - peak).abs() <= 1e-9 * peak, "{} vs {peak}", r.norm);
    assert!((r.frequency.unwrap() - w_peak).abs() <= 1e-4 * w_peak);
    assert!(r.upper >= peak && r.lower <= peak * (1.0 + 1e-15));
    assert_eq!(r.strong.to_bits(), r.norm.to_bits(), "no feedthrough");
    assert!(r.stability.spectral_abscissa.unwrap() < 0.0);
}

/// An unstable state equation (`x' = x + u`) has an infinite norm, certified.
#[test]
fn an_unstable_system_has_an_infinite_norm() {
    let sys = spec(r#"{"A": [[[1]]], "B": [[[1]]], "C": [[[1]]]}"#)
        .to_system()
        .unwrap();
    let r = hinf_norm(&sys, &HinfSettings::default()).unwrap();
    assert_eq!(r.status, HinfStatus::Unstable);
    assert!(r.norm.is_infinite());
}

/// `x' = -x(t - 1)` in TDS-CONTROL's form (`A = {0, -1}`, `hA = {0, 1}`), unit weights:
/// `min_w |i w + e^{-i w}| / 2 = min_w sqrt(1 + w^2 - 2 w sin w) / 2 = 0.214868910259` (the
/// issue's reference; here also Newton on the closed form's derivative `w - sin w - w cos w`
/// from the minimum of a scan).
#[test]
fn the_distance_to_instability_of_the_delayed_decay() {
    let sys = spec(r#"{"A": [[[0]], [[-1]]], "hA": [0, 1], "B": [[[1]]], "C": [[[1]]]}"#)
        .to_system()
        .unwrap();
    let d = distance_to_instability(&sys, None, &HinfSettings::default()).unwrap();
    assert_eq!(d.status, HinfStatus::Verified, "{d:?}");
    let modulus = |w: f64| (1.0 + w * w - 2.0 * w * w.sin()).sqrt();
    let mut w = (1..5000)
        .map(|i| i as f64 * 1e-3)
        .min_by(|a, b| modulus(*a).total_cmp(&modulus(*b)))
        .unwrap();
    for _ in 0..50 {
        let f = w - w.sin() - w * w.cos();
        let df = 1.0 - 2.0 * w.cos() + w * w.sin();
        w -= f / df;
    }
    let closed = modulus(w) / 2.0;
    assert!((closed - 0.214868910259).abs() < 1e-11, "{closed}");
    assert!(
        (d.distance - closed).abs() <= 1e-10,
        "{} vs {closed}",
        d.distance
    );
    assert!(d.lower <= closed && d.upper >= closed - 1e-15);
    assert!((d.frequency.unwrap() - w).abs() <= 1e-4);
    // weights scale it: all on the delayed term
    let one = distance_to_instability(&sys, Some(&[0.0, 1.0]), &HinfSettings::default()).unwrap();
    assert!((one.distance - 2.0 * closed).abs() <= 1e-10);
    assert!(distance_to_instability(&sys, Some(&[1.0]), &HinfSettings::default()).is_err());
}

/// Bad files name the field.
#[test]
fn bad_files_name_the_field() {
    for (text, why) in [
        (r#"{"A": [[[1, 0]]], "B": [[[1]]], "C": [[[1]]]}"#, "A[0]"),
        (r#"{"A": [[[-1]]], "B": [[[1]]], "C": [[[1, 2]]]}"#, "C[0]"),
        (
            r#"{"A": [[[-1]]], "hA": [-1], "B": [[[1]]], "C": [[[1]]]}"#,
            "hA[0]",
        ),
        (
            r#"{"A": [[[-1]]], "hA": [1, 2], "B": [[[1]]], "C": [[[1]]]}"#,
            "hA",
        ),
        (r#"{"B": [[[1]]]}"#, "without A"),
        (r#"{"A": [[[-1]]]}"#, "no input-output"),
    ] {
        let err = spec(text).to_system().unwrap_err().to_string();
        assert!(err.contains(why), "{text}: {err}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    /// The norm is at least the gain at any frequency and the proved upper bound at least the
    /// norm, for random delayed oscillators.
    #[test]
    fn the_norm_bounds_every_sampled_gain(
        c in 0.2f64..2.0, k in 0.5f64..4.0, tau in 0.0f64..2.0, w in 0.0f64..10.0,
    ) {
        let text = format!(
            r#"{{"A": [[[0, 1], [{}, {}]]], "B": [[[0], [1]]], "hB": [{tau}], "C": [[[1, 0]]],
                "D": [[[0.1]]], "hD": [0.5]}}"#,
            -k, -c
        );
        let sys = spec(&text).to_system().unwrap();
        let settings = HinfSettings { rtol: 1e-6, ..HinfSettings::default() };
        let r = hinf_norm(&sys, &settings).unwrap();
        prop_assert_eq!(r.status, HinfStatus::Verified);
        let (g, err) = sigma_max(&sys.eval(w).g);
        prop_assert!(g - err <= r.upper, "gain {} above the bound {}", g, r.upper);
        prop_assert!(g <= r.norm * (1.0 + 1e-6) + 1e-12, "gain {} above the norm {}", g, r.norm);
        prop_assert!(r.lower <= r.norm && r.norm <= r.upper * (1.0 + 1e-12));
    }
}

/// The receptance of a mechanical file (force `input` to a displacement): the paper's Table I
/// plant alone peaks at `1 / (c sqrt(k/m - c^2/(4 m^2)))`; with a delayed feedback the
/// mechanical path equals the same system written out in TDS-CONTROL's layout (gains to 1e-12,
/// norms within the certificates).
#[test]
fn mechanical_receptances_are_the_input_output_form() {
    use analysis::hinf::IoSystem;
    use analysis::model::SystemSpec;
    let (m, c, k): (f64, f64, f64) = (1.861, 2.495, 355.6);
    let plant: SystemSpec =
        toml::from_str("M = [[1.861]]\nC = [[2.495]]\nK = [[355.6]]\ninput = [1.0]\n").unwrap();
    let sys = IoSystem::from_tds(&plant.to_tds().unwrap(), &[0]).unwrap();
    let r = hinf_norm(&sys, &HinfSettings::default()).unwrap();
    let peak = 1.0 / (c * (k / m - c * c / (4.0 * m * m)).sqrt());
    assert_eq!(r.status, HinfStatus::Verified);
    assert!((r.norm - peak).abs() <= 1e-9 * peak, "{} vs {peak}", r.norm);

    let fed: SystemSpec = toml::from_str(
        "M = [[1.861]]\nC = [[2.495]]\nK = [[355.6]]\ninput = [1.0]\n\
         [[feedback]]\ndelay = 0.05\nposition = [[-40.0]]\nvelocity = [[3.0]]\n",
    )
    .unwrap();
    let mech = IoSystem::from_tds(&fed.to_tds().unwrap(), &[0]).unwrap();
    let text = format!(
        r#"{{"A": [[[0, 1], [{}, {}]], [[0, 0], [{}, {}]]], "hA": [0, 0.05],
            "B": [[[0], [{}]]], "C": [[[1, 0]]]}}"#,
        -k / m,
        -c / m,
        40.0 / m,
        -3.0 / m,
        1.0 / m
    );
    let written = spec(&text).to_system().unwrap();
    // the same gain at every frequency (the mechanical path's state is balanced by powers of
    // two, so only the rounding differs), the same norm within the certificates (rtol 1e-9)
    for w in [0.0, 3.0, 13.8, 40.0, 500.0] {
        let (x, y) = (
            sigma_max(&mech.eval(w).g).0,
            sigma_max(&written.eval(w).g).0,
        );
        assert!((x - y).abs() <= 1e-12 * y, "w = {w}: {x} vs {y}");
    }
    let a = hinf_norm(&mech, &HinfSettings::default()).unwrap();
    let b = hinf_norm(&written, &HinfSettings::default()).unwrap();
    assert_eq!(a.status, HinfStatus::Verified);
    assert!(a.lower <= b.upper && b.lower <= a.upper);
    assert!(
        (a.norm - b.norm).abs() <= 2e-9 * b.norm,
        "{} vs {}",
        a.norm,
        b.norm
    );
    assert!(IoSystem::from_tds(&fed.to_tds().unwrap(), &[2]).is_err());
}

/// `|X/F|` of experiment 2's loop from the closed form of its transfer function (a second
/// method beside the state-space resolvent): the primary `(kp + ka - mp w^2 + i cp w) Xp - ka Xa
/// = F`, the absorber `-ka Xp + (ka - ma w^2 + i ca w + i kd w + (g1 + i w g2) e^{-i w h}) Xa =
/// 0` (the law off: `g1 = g2 = kd = 0`).
fn absorber_receptance(
    primary: &Plant,
    absorber: &Plant,
    law: Option<&analysis::plant::DrLaw>,
    w: f64,
    of_primary: bool,
) -> f64 {
    use num_complex::Complex64 as C;
    let i = C::new(0.0, 1.0);
    let (p, a) = (primary, absorber);
    let zp = C::from(p.k + a.k - p.m * w * w) + i * p.c * w;
    let mut za = C::from(a.k - a.m * w * w) + i * a.c * w;
    if let Some(l) = law {
        za += i * l.kd * w + (C::from(l.g1) + i * w * l.g2) * (-i * w * l.h).exp();
    }
    let det = zp * za - a.k * a.k;
    if of_primary {
        (za / det).norm()
    } else {
        (C::from(a.k) / det).norm()
    }
}

/// The peak of `f` over `(0, 100]` rad/s (the loops' peaks lie below 25 rad/s, and the
/// receptances fall like `1 / (m w^2)` beyond): a scan every 1e-3 rad/s, then golden sections.
fn peak_by_scan(f: impl Fn(f64) -> f64) -> (f64, f64) {
    let step = 1e-3;
    let best = (1..=100_000)
        .map(|k| k as f64 * step)
        .max_by(|a, b| f(*a).total_cmp(&f(*b)))
        .unwrap();
    let (mut lo, mut hi) = (best - step, best + step);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if f(x1) < f(x2) {
            lo = x1;
        } else {
            hi = x2;
        }
    }
    let w = 0.5 * (lo + hi);
    (f(w), w)
}

/// Experiment 2 at both designs: the certified worst-case receptances of the primary and the
/// absorber, DR on and off, equal the closed form's peaks (to 1e-8 relative, frequencies to
/// 1e-6), and the designed DR raises the primary's peak elsewhere while it zeroes its response
/// at `wd`.
#[test]
fn absorber_receptances_match_the_closed_form() {
    use analysis::design::{DesignInput, design};
    use analysis::hinf::receptances;
    let absorber = Plant::new(1.861, 2.495, 355.6).unwrap();
    let primary = Plant::new(2.793, 4.325, 763.8).unwrap();
    let settings = HinfSettings {
        rtol: 1e-8,
        ..HinfSettings::default()
    };
    for wd in [13.823, 16.537] {
        let d = design(&absorber, &DesignInput::new(0.012, wd)).unwrap();
        let law = d.law();
        let r = receptances(&d.on_primary(primary).unwrap(), &settings).unwrap();
        assert_eq!(r.len(), 2);
        for (e, of_primary) in r.iter().zip([true, false]) {
            assert_eq!(e.mass, if of_primary { "primary" } else { "absorber" });
            for (peak, law) in [(&e.law_on, Some(&law)), (&e.law_off, None)] {
                let (norm, w) =
                    peak_by_scan(|w| absorber_receptance(&primary, &absorber, law, w, of_primary));
                assert_eq!(peak.status, HinfStatus::Verified, "{wd} {e:?}");
                assert!(
                    (peak.norm - norm).abs() <= 1e-8 * norm,
                    "{wd} {peak:?} vs {norm}"
                );
                assert!(peak.lower <= norm * (1.0 + 1e-12) && norm <= peak.upper * (1.0 + 1e-12));
                let at = peak.frequency.unwrap();
                assert!((at - w).abs() <= 1e-6 * w, "{wd} {at} vs {w}");
            }
        }
        // the DR zeroes the primary's response at wd, and pays for it elsewhere
        assert!(absorber_receptance(&primary, &absorber, Some(&law), wd, true) < 1e-12);
        assert!(r[0].law_on.norm > 2.0 * r[0].law_off.norm);
        // the curves for figures are the closed form along a grid; frequencies are checked
        let cl = d.on_primary(primary).unwrap();
        let grid = [0.0, 0.5 * wd, wd, 1.7 * wd];
        let curves = analysis::hinf::receptance_curves(&cl, &grid).unwrap();
        for (c, of_primary) in curves.iter().zip([true, false]) {
            for (i, &w) in grid.iter().enumerate() {
                let on = absorber_receptance(&primary, &absorber, Some(&law), w, of_primary);
                let off = absorber_receptance(&primary, &absorber, None, w, of_primary);
                assert!((c.law_on[i] - on).abs() <= 1e-10 * on.max(1e-6), "{w}");
                assert!((c.law_off[i] - off).abs() <= 1e-12 * off, "{w}");
            }
        }
        let err = analysis::hinf::receptance_curves(&cl, &[1.0, f64::NAN]).unwrap_err();
        assert!(err.to_string().contains("frequency"), "{err}");
    }
}

/// The pseudospectral abscissa of `x' = -x(t - 1)` (unit weights on `A0 = 0` and `A1 = -1`):
/// the rightmost point of `|s + e^{-s}| <= eps (1 + e^{-Re s})`, against 40 digits of the
/// tangency conditions `F = 0`, `dF/dw = 0` (`scripts/reference_pseudospectrum.py`); it grows
/// with `eps` from the spectral abscissa and reaches the axis at the distance to instability.
#[test]
fn the_pseudospectral_abscissa_of_the_delayed_decay() {
    use analysis::hinf::pseudospectral_abscissa;
    let sys = spec(r#"{"A": [[[0]], [[-1]]], "hA": [0, 1], "B": [[[1]]], "C": [[[1]]]}"#)
        .to_system()
        .unwrap();
    let settings = HinfSettings::default();
    // eps, abscissa, frequency (40-digit references, rounded)
    for (eps, want, at) in [
        (0.01, -0.302_369_204_814_604_4, 1.337_161_936_335_51),
        (0.1, -0.165_168_205_022_571_8, 1.330_240_712_318_67),
        (0.2, -0.020_858_490_149_714_997, 1.310_493_769_560_854),
    ] {
        let p = pseudospectral_abscissa(&sys, eps, None, &settings).unwrap();
        assert_eq!(p.status, HinfStatus::Verified, "{p:?}");
        assert!(
            p.abscissa <= want + 1e-12 && want <= p.upper + 1e-12,
            "{eps}: {p:?} vs {want}"
        );
        assert!(
            (p.abscissa - want).abs() <= 1e-8,
            "{eps}: {} vs {want}",
            p.abscissa
        );
        assert!(
            (p.frequency - at).abs() <= 1e-3,
            "{eps}: {} vs {at}",
            p.frequency
        );
    }
    let d = distance_to_instability(&sys, None, &settings).unwrap();
    let at_distance = pseudospectral_abscissa(&sys, d.distance, None, &settings).unwrap();
    assert!(at_distance.abscissa.abs() <= 1e-7, "{at_distance:?}");
}
