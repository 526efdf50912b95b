//! First-order root sensitivities against re-solved perturbed roots.

use analysis::design::{DesignInput, design};
use analysis::plant::Plant;
use analysis::roots::RootSettings;
use analysis::sensitivity::{perturbed_root, root_sensitivities};
use proptest::prelude::*;
use std::f64::consts::SQRT_2;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Central differences of re-solved roots (relative step 1e-5) agree with the analytic
    /// derivative to 1e-5 relative (of the derivative's size), for every parameter; and a step
    /// along the derivative moves Re s* with the predicted sign.
    #[test]
    fn derivatives_agree_with_re_solved_roots(
        m in 0.5f64..5.0, zeta in 0.0f64..0.4, wn in 5.0f64..30.0, hf in 0.1f64..0.9, wf in 0.05f64..0.9,
    ) {
        let plant = Plant::new(m, 2.0 * zeta * m * wn, m * wn * wn).unwrap();
        let h = hf / ((SQRT_2 + 1.0).powi(2) * wn);
        let w_hat = design(&plant, &DesignInput::new(h, 1e-9)).unwrap().w_hat;
        let d = design(&plant, &DesignInput::new(h, wf * w_hat)).unwrap();
        let settings = RootSettings::default();
        for s in root_sensitivities(&d) {
            prop_assume!(s.value.abs() > 0.0); // kd = 0 for a well-damped plant
            let step = 1e-5 * s.value.abs();
            let up = perturbed_root(&d, &s.parameter, s.value + step, &settings).unwrap().unwrap();
            let down = perturbed_root(&d, &s.parameter, s.value - step, &settings).unwrap().unwrap();
            let fd = (up - down) / (2.0 * step);
            let size = s.d_re.hypot(s.d_im);
            prop_assert!((fd.re - s.d_re).abs() <= 1e-5 * size, "{}: d Re {} vs fd {}", s.parameter, s.d_re, fd.re);
            prop_assert!((fd.im - s.d_im).abs() <= 1e-5 * size, "{}: d Im {} vs fd {}", s.parameter, s.d_im, fd.im);
            // a 1e-4 relative error along the sign of d Re moves the root to the right
            let dir = s.d_re.signum();
            prop_assume!(s.d_re.abs() * 1e-4 * s.value.abs() > 1e-12 * d.wd);
            let moved = perturbed_root(&d, &s.parameter, s.value * (1.0 + dir * 1e-4 * s.value.signum()), &settings)
                .unwrap()
                .unwrap();
            prop_assert!(moved.re > 0.0, "{}: Re s* = {:e} after a step along the derivative", s.parameter, moved.re);
        }
    }
}

fn paper_design() -> analysis::design::Design {
    design(
        &Plant::new(1.861, 2.495, 355.6).unwrap(),
        &DesignInput::new(0.012, 13.823),
    )
    .unwrap()
}

#[test]
fn monte_carlo_is_the_same_for_any_thread_count_and_follows_the_derivatives() {
    use analysis::sensitivity::{ErrorDistribution, MonteCarloSettings, monte_carlo};
    let d = paper_design();
    let settings = MonteCarloSettings {
        samples: 2000,
        seed: 7,
        errors: vec![
            ("m".into(), ErrorDistribution::Normal { percent: 1.0 }),
            ("k".into(), ErrorDistribution::Uniform { percent: 2.0 }),
            ("g2".into(), ErrorDistribution::Normal { percent: 0.5 }),
        ],
        roots: RootSettings::default(),
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let a = one.install(|| monte_carlo(&d, &settings)).unwrap();
    let b = monte_carlo(&d, &settings).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.failed, 0);
    // to first order Re s* = sum_p (d Re/dp) delta_p: its standard deviation from the
    // sensitivities (uniform: sd = a / sqrt 3) bounds the sample's spread
    let s = root_sensitivities(&d);
    let per = |name: &str| {
        s.iter()
            .find(|r| r.parameter == name)
            .unwrap()
            .d_re_per_percent
    };
    let sd =
        (per("m").powi(2) + (per("k") * 2.0 / 3f64.sqrt()).powi(2) + (per("g2") * 0.5).powi(2))
            .sqrt();
    let g = a.growth_rate.unwrap();
    assert!(g.mean.abs() < 0.1 * sd, "mean {} vs sd {sd}", g.mean);
    // the 5-95 % range of a near-normal sample is about 3.3 sd
    let range = g.p95 - g.p05;
    assert!(
        range > 2.5 * sd && range < 4.0 * sd,
        "range {range} vs sd {sd}"
    );
    assert!(a.probability_of_growth > 0.3 && a.probability_of_growth < 0.7);
}

#[test]
fn unknown_parameters_are_errors() {
    use analysis::sensitivity::{ErrorDistribution, MonteCarloSettings, monte_carlo};
    let settings = MonteCarloSettings {
        samples: 1,
        seed: 1,
        errors: vec![("mass".into(), ErrorDistribution::Uniform { percent: 1.0 })],
        roots: RootSettings::default(),
    };
    let err = monte_carlo(&paper_design(), &settings).unwrap_err();
    assert!(err.to_string().contains("unknown parameter 'mass'"));
}
