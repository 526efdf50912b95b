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
            let up = perturbed_root(&d, s.parameter, s.value + step, &settings).unwrap().unwrap();
            let down = perturbed_root(&d, s.parameter, s.value - step, &settings).unwrap().unwrap();
            let fd = (up - down) / (2.0 * step);
            let size = s.d_re.hypot(s.d_im);
            prop_assert!((fd.re - s.d_re).abs() <= 1e-5 * size, "{}: d Re {} vs fd {}", s.parameter, s.d_re, fd.re);
            prop_assert!((fd.im - s.d_im).abs() <= 1e-5 * size, "{}: d Im {} vs fd {}", s.parameter, s.d_im, fd.im);
            // a 1e-4 relative error along the sign of d Re moves the root to the right
            let dir = s.d_re.signum();
            prop_assume!(s.d_re.abs() * 1e-4 * s.value.abs() > 1e-12 * d.wd);
            let moved = perturbed_root(&d, s.parameter, s.value * (1.0 + dir * 1e-4 * s.value.signum()), &settings)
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
    let mut settings = MonteCarloSettings::new(
        2000,
        vec![
            (
                "m".parse().unwrap(),
                ErrorDistribution::Normal { percent: 1.0 },
            ),
            (
                "k".parse().unwrap(),
                ErrorDistribution::Uniform { percent: 2.0 },
            ),
            (
                "g2".parse().unwrap(),
                ErrorDistribution::Normal { percent: 0.5 },
            ),
        ],
    );
    settings.seed = 7;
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
            .find(|r| r.parameter.name() == name)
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
    use analysis::parameter::Parameter;
    use analysis::sensitivity::{ErrorDistribution, MonteCarloSettings, monte_carlo};
    let err = "mass".parse::<Parameter>().unwrap_err();
    assert!(err.to_string().contains("unknown parameter 'mass'"));
    // a design input is a parameter, but not one of the loop's: it cannot be in error
    let settings = MonteCarloSettings::new(
        1,
        vec![(Parameter::Wd, ErrorDistribution::Uniform { percent: 1.0 })],
    );
    let err = monte_carlo(&paper_design(), &settings).unwrap_err();
    assert!(
        err.to_string()
            .contains("'wd' is not one of the closed loop's"),
        "{err}"
    );
    let twice = MonteCarloSettings::new(
        1,
        vec![
            (
                "m".parse().unwrap(),
                ErrorDistribution::Uniform { percent: 1.0 },
            ),
            (
                "m".parse().unwrap(),
                ErrorDistribution::Normal { percent: 1.0 },
            ),
        ],
    );
    let err = monte_carlo(&paper_design(), &twice).unwrap_err();
    assert!(err.to_string().contains("'m' is listed twice"), "{err}");
    // sizes and values are the library's limits, checked before a sample is drawn
    let m_error = |percent| vec![("m".parse().unwrap(), ErrorDistribution::Uniform { percent })];
    let huge = MonteCarloSettings::new(1_000_000_000, m_error(1.0));
    let err = monte_carlo(&paper_design(), &huge).unwrap_err().to_string();
    assert!(
        err.contains("samples = 1000000000") && err.contains("<= 1000000"),
        "{err}"
    );
    // the worst case's counts too: each start and iteration re-solves the root
    let mut wc = analysis::sensitivity::WorstCaseSettings::new(vec![("m".parse().unwrap(), 1.0)]);
    wc.starts = 1_000_000_000;
    let err = analysis::sensitivity::worst_case(&paper_design(), &wc)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("starts = 1000000000") && err.contains("<= 1000"),
        "{err}"
    );
    let inf = MonteCarloSettings::new(10, m_error(f64::INFINITY));
    let err = monte_carlo(&paper_design(), &inf).unwrap_err().to_string();
    assert!(err.contains("percent = inf"), "{err}");
}

fn paper_primary() -> Plant {
    Plant::new(2.793, 4.325, 763.8).unwrap()
}

#[test]
fn without_errors_every_sample_is_the_nominal_design() {
    use analysis::sensitivity::{
        AbsorberForcing, ErrorDistribution, MonteCarloSettings, monte_carlo,
    };
    let d = paper_design();
    let mut settings = MonteCarloSettings::new(
        50,
        vec![(
            "k".parse().unwrap(),
            ErrorDistribution::Normal { percent: 0.0 },
        )],
    );
    settings.absorber = Some(AbsorberForcing {
        primary: paper_primary(),
        force: 4.0,
        omega: d.wd,
    });
    let mc = monte_carlo(&d, &settings).unwrap();
    assert_eq!(mc.failed, 0);
    let g = mc.growth_rate.unwrap();
    assert!(g.min.abs() < 1e-12 && g.max.abs() < 1e-12, "{g:?}");
    // the paper's decay margin, -288 1/s (`docs/theory.md` section 6), is the nominal design's
    let dm = mc.nominal_decay_margin.unwrap();
    assert!((dm + 288.0).abs() < 1.0, "{dm}");
    assert!((mc.decay_margin.unwrap().p50 - dm).abs() < 1e-9);
    // the tuned absorber leaves no steady vibration of the primary: A(i wd) = 0
    let alone = mc.primary_alone_amplitude.unwrap();
    assert!(mc.residual_amplitude.unwrap().max < 1e-12 * alone);
    assert_eq!(mc.probability_coupled_stable, Some(1.0));
}

/// The residual amplitude of the frequency response is the steady state that a time simulation
/// of the coupled loop reaches (a mistuned absorber: 1 % mass error, kd 2 % low).
#[test]
fn residual_amplitude_is_the_simulated_steady_state() {
    use analysis::design::Design;
    use analysis::parameter::Parameter;
    use analysis::sensitivity::{AbsorberForcing, with_errors};
    use analysis::simulate::{
        AbsorberSetup, Method, SimSettings, absorber_experiment, amplitude, simulate,
    };
    let d = paper_design();
    let (plant, law) = with_errors(&d, [(Parameter::M, 1.0), (Parameter::Kd, -2.0)]);
    let forcing = AbsorberForcing {
        primary: paper_primary(),
        force: 4.0,
        omega: d.wd,
    };
    let predicted = forcing.residual_amplitude(&plant, &law);
    let true_loop = Design {
        plant,
        g1: law.g1,
        g2: law.g2,
        kd: law.kd,
        ..d.clone()
    };
    let setup = AbsorberSetup {
        force: 4.0,
        omega: d.wd,
        t_on: Some(0.0),
        t_end: 500.0,
    };
    let settings = SimSettings {
        dt: 1e-3,
        stride: 1,
        method: Method::Exponential,
    };
    let traj = simulate(
        &absorber_experiment(&true_loop.on_primary(paper_primary()).unwrap(), &setup),
        &settings,
    )
    .unwrap();
    // this mistuned loop's slowest free motion decays at about -0.05 1/s (measured from the
    // simulated transient): e^-24 of it is left after 480 s
    let simulated = amplitude(&traj.t, &traj.component(0), 480.0, 500.0);
    assert!(predicted > 1e-5, "{predicted}");
    assert!(
        (simulated - predicted).abs() < 1e-5 * predicted,
        "simulated {simulated:e}, predicted {predicted:e}"
    );
}

#[test]
fn worst_case_bounds_every_sample_of_the_box_and_matches_first_order() {
    use analysis::sensitivity::{
        ErrorDistribution, MonteCarloSettings, WorstCaseSettings, monte_carlo, worst_case,
    };
    let d = paper_design();
    let box_ = [("m", 0.3), ("k", 0.3), ("h", 0.2), ("g2", 0.2)];
    let wc = worst_case(
        &d,
        &WorstCaseSettings::new(box_.iter().map(|(n, w)| (n.parse().unwrap(), *w)).collect()),
    )
    .unwrap();
    assert_eq!((wc.vertices, wc.failed_vertices), (16, 0));
    let g = &wc.growth;
    // a small box: the response is almost linear, the worst point a vertex, and its value the
    // first-order estimate to a few parts in a thousand
    assert!(g.at_vertex, "{g:?}");
    assert!(
        (g.value - g.linear_estimate).abs() < 5e-3 * g.linear_estimate,
        "{g:?}"
    );
    // the worst vertex errs in the direction of each derivative
    let s = root_sensitivities(&d);
    for (name, e) in &g.errors {
        let r = s.iter().find(|r| r.parameter == *name).unwrap();
        assert!(e * r.d_re_per_percent > 0.0, "{name}");
    }
    assert!(!g.response.as_ref().unwrap().stable);
    // no sample drawn inside the box is worse
    let mut mc = MonteCarloSettings::new(
        3000,
        box_.iter()
            .map(|(n, w)| {
                (
                    n.parse().unwrap(),
                    ErrorDistribution::Uniform { percent: *w },
                )
            })
            .collect(),
    );
    mc.seed = 3;
    let r = monte_carlo(&d, &mc).unwrap();
    let growth = r.growth_rate.unwrap();
    assert!(
        growth.max <= g.value && growth.max > 0.5 * g.value,
        "{growth:?} vs {}",
        g.value
    );
    let shift = r
        .sample
        .iter()
        .filter_map(|s| s.response.as_ref())
        .map(|x| (x.frequency - d.wd).abs())
        .fold(0.0, f64::max);
    assert!(
        shift <= wc.frequency_shift.value,
        "{shift} vs {:?}",
        wc.frequency_shift
    );
}

/// The implementation's growth rate is explained by its lags (ZOH T/2, difference T/2, filter
/// phase): the lagged continuous loop and the sampled loop's eigenvalues agree, better as T -> 0.
#[test]
fn implementation_growth_is_explained_by_equivalent_delays() {
    use analysis::sampled::VelocityEstimate;
    use analysis::sensitivity::implementation::{ImplementationGrid, implementation_effects};
    let d = paper_design();
    let grid = ImplementationGrid {
        sample_rates_hz: vec![500.0, 1000.0, 4000.0],
        velocity: vec![
            VelocityEstimate::Difference,
            VelocityEstimate::Filtered { cutoff_hz: 100.0 },
        ],
        latencies: vec![0, 1],
        compensate: false,
    };
    let rows = implementation_effects(&d, &grid).unwrap();
    assert_eq!(rows.len(), 12);
    let mut previous: Option<f64> = None;
    for r in &rows {
        assert_eq!(r.status.to_string(), "ok");
        let (exact, lagged) = (r.growth_rate.unwrap(), r.predicted_growth_rate.unwrap());
        assert!(exact < -5e-4, "{r:?}"); // every estimate here damps the oscillation
        let rel = (lagged - exact).abs() / exact.abs();
        assert!(rel < 0.08, "{r:?}: relative {rel}");
        if r.velocity == "difference" && r.latency == 0 {
            if let Some(p) = previous {
                assert!(
                    rel < p,
                    "agreement does not improve with fs: {rel} after {p}"
                );
            }
            previous = Some(rel);
        }
        // the lags: T/2 on every channel (plus latency), T/2 more on velocity
        let t = 1.0 / r.fs_hz;
        assert!((r.delay_position.unwrap() - (0.5 + r.latency as f64) * t).abs() < 1e-15);
    }
    // a rate that does not divide h = 0.012 s is a row with its reason, not a failure
    let odd = implementation_effects(
        &d,
        &ImplementationGrid {
            sample_rates_hz: vec![700.0],
            ..grid.clone()
        },
    )
    .unwrap();
    assert!(
        odd.iter()
            .all(|r| r.status.to_string().contains("not a whole number of steps")),
        "{odd:?}"
    );
    // sizes and rates are refused before any loop is built
    let refused = |g: ImplementationGrid| implementation_effects(&d, &g).unwrap_err().to_string();
    let e = refused(ImplementationGrid {
        sample_rates_hz: (1..=2600).map(f64::from).collect(),
        ..grid.clone()
    });
    assert!(e.contains("10400") && e.contains("10000"), "{e}");
    let e = refused(ImplementationGrid {
        sample_rates_hz: vec![f64::NAN],
        ..grid.clone()
    });
    assert!(e.contains("fs"), "{e}");
    let e = refused(ImplementationGrid {
        latencies: vec![usize::MAX],
        ..grid
    });
    assert!(e.contains("latency"), "{e}");
}
