//! Identification from records made as a 1 kHz rig makes them: the force held constant over
//! each sample (the DAC's zero-order hold), the displacement sampled. The records here are
//! generated independently of the estimator: RK4 with 50 substeps per sample on the held
//! force (no matrix exponential), for a plant other than the paper's (m 2.6, c 3.3, k 540).

use analysis::identify::{
    FitSettings, FrfSettings, InputHold, Record, TimeDomainSettings, TimeDomainStatus, fit,
    frequency_response, frequency_response_of, measured, time_domain_fit, time_domain_fit_of,
};
use analysis::plant::Plant;
use analysis::simulate::Signal;

fn unseen() -> Plant {
    Plant::new(2.6, 3.3, 540.0).unwrap()
}

/// The plant driven by the samples of `input`, each held for one period, from `(x0, v0)`.
fn held_record(p: &Plant, input: Signal, period: f64, t_end: f64, x0: f64, v0: f64) -> Record {
    let n = (t_end / period).round() as usize;
    let sub = 50;
    let h = period / sub as f64;
    let f = |x: f64, v: f64, u: f64| (v, (u - p.c * v - p.k * x) / p.m);
    let (mut x, mut v) = (x0, v0);
    let (mut t, mut us, mut xs) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..=n {
        let tk = k as f64 * period;
        let u = input.at(tk);
        t.push(tk);
        us.push(u);
        xs.push(x);
        for _ in 0..sub {
            let (k1x, k1v) = f(x, v, u);
            let (k2x, k2v) = f(x + 0.5 * h * k1x, v + 0.5 * h * k1v, u);
            let (k3x, k3v) = f(x + 0.5 * h * k2x, v + 0.5 * h * k2v, u);
            let (k4x, k4v) = f(x + h * k3x, v + h * k3v, u);
            x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
            v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
    }
    Record::new(t, us, xs).unwrap()
}

fn chirp() -> Signal {
    Signal::Chirp {
        amplitude: 0.772,
        f0_hz: 0.1,
        f1_hz: 6.0,
        duration: 90.0,
        ramp: 2.0,
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b
}

/// The frequency-domain fit of a record, the start of the time-domain fit.
fn frequency_fit(r: &Record) -> Plant {
    let frf = frequency_response(
        r,
        &FrfSettings {
            band_hz: [0.1, 6.0],
            points: 400,
        },
    )
    .unwrap();
    fit(&frf, &FitSettings::default()).unwrap().plant
}

#[test]
fn exact_zero_order_hold_records_give_the_plant_to_1e_4() {
    let p = unseen();
    let r = held_record(&p, chirp(), 1e-3, 120.0, 0.0, 0.0);
    let start = frequency_fit(&r);
    // the frequency-domain estimate treats the held samples as a continuous force: its
    // damping carries the hold's lag (the issue measured 0.74 % low)
    assert!(rel(start.c, p.c) > 1e-3, "c {} (start)", start.c);
    let f = time_domain_fit(&r, &start, &TimeDomainSettings::default()).unwrap();
    assert_eq!(f.status, TimeDomainStatus::Converged);
    for (got, want) in [(f.plant.m, p.m), (f.plant.c, p.c), (f.plant.k, p.k)] {
        assert!(rel(got, want) < 1e-4, "{got} vs {want}");
    }
    // RK4 at 50 substeps is exact to ~1e-12 relative: so is the estimate
    assert!(rel(f.plant.c, p.c) < 1e-8, "c {} vs {}", f.plant.c, p.c);
    // assuming a linear interpolation of the force instead makes the model measurably wrong
    // (6e-6 in c here: the output error absorbs most of the half-sample lag)
    let wrong = time_domain_fit(
        &r,
        &start,
        &TimeDomainSettings {
            hold: InputHold::Foh,
            ..TimeDomainSettings::default()
        },
    )
    .unwrap();
    assert!(rel(wrong.plant.c, p.c) > 1e-6, "c {}", wrong.plant.c);
}

#[test]
fn a_record_that_ends_mid_sweep_and_starts_moving_is_fitted_exactly() {
    let p = unseen();
    // 50 s of the 90 s sweep, from x0 = 1 mm, v0 = -5 mm/s
    let r = held_record(&p, chirp(), 1e-3, 50.0, 1e-3, -5e-3);
    let start = Plant::new(p.m * 1.05, p.c * 0.9, p.k * 1.03).unwrap();
    let f = time_domain_fit(&r, &start, &TimeDomainSettings::default()).unwrap();
    for (got, want) in [(f.plant.m, p.m), (f.plant.c, p.c), (f.plant.k, p.k)] {
        assert!(rel(got, want) < 2e-3, "{got} vs {want}");
    }
    assert!((f.initial_state[0] - 1e-3).abs() < 1e-9);
    assert!((f.initial_state[1] + 5e-3).abs() < 1e-7);
}

#[test]
fn noisy_quantised_records_give_the_plant_to_1_5_percent() {
    let p = unseen();
    let exact = held_record(&p, chirp(), 1e-3, 120.0, 0.0, 0.0);
    let r = measured(&exact, 1e-5, 1e-5, 7);
    let start = frequency_fit(&r);
    let f = time_domain_fit(&r, &start, &TimeDomainSettings::default()).unwrap();
    for (got, want, se) in [
        (f.plant.m, p.m, f.std_errors[0]),
        (f.plant.c, p.c, f.std_errors[1]),
        (f.plant.k, p.k, f.std_errors[2]),
    ] {
        assert!(rel(got, want) < 0.015, "{got} vs {want}");
        // the standard error is of the size of the actual error (within a factor 10)
        assert!(
            (got - want).abs() < 10.0 * se + 1e-12,
            "{got} vs {want}, se {se}"
        );
    }
    // the residuals are the measurement errors: 1e-5 noise plus the encoder's uniform 1e-5
    let expected = (1e-10f64 + 1e-10 / 12.0).sqrt();
    assert!(
        (f.residual_rms / expected - 1.0).abs() < 0.05,
        "{}",
        f.residual_rms
    );
}

/// Several records of one plant: a full sweep at rest and one cut mid-sweep that starts moving
/// (exact), fitted jointly with an initial state each; then three noisy copies, whose coherence
/// drops below 1 where the response is small and whose joint fit has smaller standard errors
/// than one record's (by about `1 / sqrt 3`).
#[test]
fn several_records_are_fitted_jointly_with_their_own_initial_states() {
    let p = unseen();
    let full = held_record(&p, chirp(), 1e-3, 120.0, 0.0, 0.0);
    let cut = held_record(&p, chirp(), 1e-3, 40.0, 2e-3, 1e-2);
    let start = frequency_fit(&full);
    let f =
        time_domain_fit_of(&[full.clone(), cut], &start, &TimeDomainSettings::default()).unwrap();
    assert_eq!(f.records.len(), 2);
    for (got, want) in [(f.plant.m, p.m), (f.plant.c, p.c), (f.plant.k, p.k)] {
        assert!(rel(got, want) < 1e-8, "{got} vs {want}");
    }
    assert!((f.records[1].initial_state[0] - 2e-3).abs() < 1e-10);
    assert!((f.records[1].initial_state[1] - 1e-2).abs() < 1e-8);
    assert!(
        f.records.iter().all(|r| r.fit_percent > 99.9999),
        "{:?}",
        f.records
    );

    let noisy: Vec<Record> = (0..3).map(|i| measured(&full, 1e-5, 0.0, 40 + i)).collect();
    let settings = FrfSettings {
        band_hz: [0.1, 6.0],
        points: 300,
    };
    let frf = frequency_response_of(&noisy, &settings).unwrap();
    let coherence: Vec<f64> = frf.iter().map(|p| p.coherence.unwrap()).collect();
    // near the resonance (|H| large against the noise) the records agree; at 6 Hz, where the
    // response is ~30 times smaller, they agree less
    let near = frf
        .iter()
        .zip(&coherence)
        .min_by(|a, b| {
            (a.0.omega - p.wn())
                .abs()
                .total_cmp(&(b.0.omega - p.wn()).abs())
        })
        .unwrap();
    assert!(*near.1 > 0.9999, "{}", near.1);
    assert!(coherence.iter().all(|c| (0.0..=1.0).contains(c)));
    assert!(coherence[coherence.len() - 1] < *near.1);
    assert!(
        frequency_response(&noisy[0], &settings).unwrap()[0]
            .coherence
            .is_none()
    );
    let one = time_domain_fit(&noisy[0], &start, &TimeDomainSettings::default()).unwrap();
    let all = time_domain_fit_of(&noisy, &start, &TimeDomainSettings::default()).unwrap();
    for i in 0..3 {
        let ratio = all.std_errors[i] / one.std_errors[i];
        assert!((ratio - 1.0 / 3f64.sqrt()).abs() < 0.1, "{i}: {ratio}");
    }
    for (got, want) in [(all.plant.m, p.m), (all.plant.c, p.c), (all.plant.k, p.k)] {
        assert!(rel(got, want) < 0.01, "{got} vs {want}");
    }
}

/// The pipeline (`identify`) on independently generated step and sweep records: the steps'
/// static `k` (a step held for 30 s settles to `F / k` but for its transient's tail,
/// `e^{-c t / 2m}` = 1.6e-6 at the window's start, 21 s), the time-domain fit under the
/// hold as the identified plant (to 1e-8), validated from rest on every record, and its
/// typed refusals.
#[test]
fn the_pipeline_identifies_the_plant_from_steps_and_a_held_sweep() {
    use analysis::identify::{IdentifyError, IdentifySettings, identify};
    let p = unseen();
    let steps: Vec<Record> = [1.0, 2.0]
        .map(|f| held_record(&p, Signal::Constant { value: f }, 1e-3, 30.0, 0.0, 0.0))
        .to_vec();
    let sweep = held_record(&p, chirp(), 1e-3, 120.0, 0.0, 0.0);
    let settings = IdentifySettings {
        frf: FrfSettings {
            band_hz: [0.1, 6.0],
            points: 400,
        },
        settle: 0.3,
        fix_k: false,
        hold: InputHold::Zoh,
    };
    let id = identify(&steps, std::slice::from_ref(&sweep), &settings).unwrap();
    let k = id.stiffness.expect("steps given").k;
    assert!(rel(k, p.k) < 1e-7, "static k {k}");
    let s = id.sweep.expect("a sweep given");
    let (td, worst) = s.time_domain.expect("a held force");
    assert_eq!(td.status, TimeDomainStatus::Converged);
    assert_eq!(s.plant, td.plant);
    for (got, want) in [(s.plant.m, p.m), (s.plant.c, p.c), (s.plant.k, p.k)] {
        assert!(rel(got, want) < 1e-8, "{got} vs {want}");
    }
    assert!(worst > 99.99, "time-domain validation {worst} %");
    assert_eq!(s.step_validation.len(), 2);
    assert!(
        s.step_validation.iter().all(|&v| v > 99.99),
        "{:?}",
        s.step_validation
    );
    // the frequency-domain steps are those of their own routines
    let frf = frequency_response(&sweep, &settings.frf).unwrap();
    assert_eq!(s.frf, frf);
    assert_eq!(s.fit, fit(&frf, &FitSettings::default()).unwrap());
    // refusals
    let none = identify(&[], &[], &settings).unwrap_err();
    assert!(matches!(none, IdentifyError::TooFew { .. }), "{none}");
    let fixed = IdentifySettings {
        fix_k: true,
        ..settings
    };
    let e = identify(&[], std::slice::from_ref(&sweep), &fixed).unwrap_err();
    assert!(e.to_string().contains("step records for a fixed k"), "{e}");
}
