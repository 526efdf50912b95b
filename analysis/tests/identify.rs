//! Identification from synthetic experiments of Table I's plant (m = 1.861, c = 2.495,
//! k = 355.6): step tests, the paper's 0.1-6 Hz sweep, peak picking and the clarabel fit.

use analysis::identify::{
    FitSettings, FrfPoint, FrfSettings, Record, fit, frequency_response, measured, peak_pick,
    static_stiffness, synthetic, validate,
};
use analysis::plant::Plant;
use analysis::simulate::Signal;
use num_complex::Complex64;

fn table_one() -> Plant {
    Plant::new(1.861, 2.495, 355.6).unwrap()
}

/// The paper's sweep: 0.772 N from 0.1 to 6 Hz in 90 s at 1 kHz (tapered over 2 s at both
/// ends), then 30 s of rest (e^-20 of the response left).
fn sweep() -> Record {
    let input = Signal::Chirp {
        amplitude: 0.772,
        f0_hz: 0.1,
        f1_hz: 6.0,
        duration: 90.0,
        ramp: 2.0,
    };
    synthetic(&table_one(), input, 1e-3, 120.0).unwrap()
}

fn steps() -> Vec<Record> {
    [1.0, 2.0, 3.0]
        .iter()
        .map(|&f| synthetic(&table_one(), Signal::Constant { value: f }, 1e-3, 30.0).unwrap())
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn noise_free_experiments_give_the_plant_to_1e_6() {
    let p = table_one();
    let k = static_stiffness(&steps(), 0.3).unwrap();
    assert!(rel(k.k, p.k) < 1e-6, "k {}", k.k);
    let frf = frequency_response(&sweep(), &FrfSettings::default()).unwrap();
    // the measured response is the plant's, 1/(k - m w^2 + i c w), at every frequency
    let worst = frf
        .iter()
        .map(|pt| {
            let h = 1.0 / Complex64::new(p.k - p.m * pt.omega * pt.omega, p.c * pt.omega);
            (pt.h - h).norm() / h.norm()
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "frequency response off by {worst:e}");
    let f = fit(&frf, &FitSettings::default()).unwrap();
    for (got, want) in [(f.plant.m, p.m), (f.plant.c, p.c), (f.plant.k, p.k)] {
        assert!(rel(got, want) < 1e-6, "{got} vs {want}");
    }
    assert_eq!(f.at_bound, [false; 3]);
    let pk = peak_pick(&frf, k.k).unwrap();
    assert!(rel(pk.wn, p.wn()) < 5e-3, "wn {}", pk.wn);
    assert!(rel(pk.zeta, p.zeta()) < 0.1, "zeta {}", pk.zeta);
    // the true model reproduces the measurement
    let v = validate(&p, &sweep()).unwrap();
    assert!(v.fit_percent > 99.99, "{}", v.fit_percent);
}

#[test]
fn noisy_quantised_experiments_give_the_plant_to_1_percent() {
    let p = table_one();
    // encoder: 2e-5 m per count; noise 1e-5 m (a few counts at the sweep's 2 mm low-frequency
    // amplitude)
    let noisy_steps: Vec<Record> = steps()
        .iter()
        .enumerate()
        .map(|(i, r)| measured(r, 1e-5, 2e-5, i as u64))
        .collect();
    let k = static_stiffness(&noisy_steps, 0.3).unwrap();
    assert!(
        rel(k.k, p.k) < 1e-2 && k.std_error.unwrap() < 0.01 * p.k,
        "{k:?}"
    );
    let record = measured(&sweep(), 1e-5, 2e-5, 7);
    let frf = frequency_response(&record, &FrfSettings::default()).unwrap();
    let pk = peak_pick(&frf, k.k).unwrap();
    assert!(rel(pk.wn, p.wn()) < 5e-3, "wn {} vs {}", pk.wn, p.wn());
    assert!(
        rel(pk.zeta, p.zeta()) < 0.1,
        "zeta {} vs {}",
        pk.zeta,
        p.zeta()
    );
    let f = fit(&frf, &FitSettings::default()).unwrap();
    for (i, (got, want)) in [(f.plant.m, p.m), (f.plant.c, p.c), (f.plant.k, p.k)]
        .into_iter()
        .enumerate()
    {
        assert!(rel(got, want) < 1e-2, "{got} vs {want}");
        // the true value within 4 standard errors
        let se = f.std_errors[i].unwrap();
        assert!(
            (got - want).abs() < 4.0 * se + 1e-12,
            "{got} vs {want}, se {se}"
        );
    }
    // with k fixed from the step tests
    let fk = fit(
        &frf,
        &FitSettings {
            fixed_k: Some(k.k),
            ..FitSettings::default()
        },
    )
    .unwrap();
    assert!(rel(fk.plant.m, p.m) < 1e-2 && rel(fk.plant.c, p.c) < 1e-2);
    assert!(fk.std_errors[2].is_none());
    let v = validate(&f.plant, &record).unwrap();
    assert!(v.fit_percent > 95.0, "{}", v.fit_percent);
}

#[test]
fn the_fit_keeps_damping_nonnegative() {
    // data of a plant with negative damping (an unstable fit would follow it)
    let (m, c, k) = (1.861, -0.3, 355.6);
    let frf: Vec<FrfPoint> = (1..200)
        .map(|i| {
            let omega = 0.15 * i as f64;
            FrfPoint {
                omega,
                h: 1.0 / Complex64::new(k - m * omega * omega, c * omega),
                coherence: None,
            }
        })
        .collect();
    let f = fit(&frf, &FitSettings::default()).unwrap();
    assert!(f.plant.c.abs() <= 0.0, "c = {}", f.plant.c); // exactly on the bound
    assert_eq!(f.at_bound, [false, true, false]);
    assert!(f.std_errors[1].is_none());
    // the real part is fitted by m and k alone, exactly
    assert!(
        rel(f.plant.m, m) < 1e-9 && rel(f.plant.k, k) < 1e-9,
        "{:?}",
        f.plant
    );
}

#[test]
fn bad_records_are_errors_naming_the_sample() {
    let e = Record::new(vec![0.0, 1.0, 1.0], vec![0.0; 3], vec![0.0; 3]).unwrap_err();
    assert!(
        e.to_string()
            .contains("sample 2: time 1 s does not increase"),
        "{e}"
    );
    let e = Record::new(vec![0.0, 1.0, 2.0], vec![0.0, f64::NAN, 0.0], vec![0.0; 3]).unwrap_err();
    assert!(e.to_string().contains("sample 1: u = NaN"), "{e}");
    let e = Record::new(vec![0.0, 1.0], vec![0.0; 2], vec![0.0; 2]).unwrap_err();
    assert!(e.to_string().contains("at least 3"), "{e}");
    // a band whose peak is at its edge is refused
    let frf = frequency_response(
        &sweep(),
        &FrfSettings {
            band_hz: [0.1, 1.5],
            points: 100,
        },
    )
    .unwrap();
    let e = peak_pick(&frf, 355.6).unwrap_err();
    assert!(e.to_string().contains("band's edge"), "{e}");
}

#[test]
fn settings_out_of_bounds_are_refused_before_any_transform_or_iteration() {
    use analysis::identify::{TimeDomainSettings, time_domain_fit};
    let r = sweep();
    let frf = |band_hz: [f64; 2], points: usize| {
        frequency_response(&r, &FrfSettings { band_hz, points })
            .unwrap_err()
            .to_string()
    };
    assert!(frf([0.1, 6.0], 100_000).contains("points = 100000: must be <= 10000"));
    assert!(frf([0.1, 6.0], 2).contains("at least 3"));
    assert!(frf([f64::NAN, 6.0], 100).contains("band_hz[0]"));
    assert!(frf([6.0, 0.1], 100).contains("band_hz[1] - band_hz[0]"));
    let fit = |tolerance: f64, max_iterations: usize| {
        time_domain_fit(
            &r,
            &table_one(),
            &TimeDomainSettings {
                tolerance,
                max_iterations,
                ..TimeDomainSettings::default()
            },
        )
        .unwrap_err()
        .to_string()
    };
    assert!(fit(f64::NAN, 100).contains("tolerance"));
    assert!(fit(1e-12, usize::MAX).contains("max_iterations"));
    assert!(fit(1e-12, 0).contains("max_iterations"));
}
