//! The acceleration and distributed-delay resonators on Table I's plant against
//! data/reference/laws.json (scripts/reference_laws.py: the closed form at 40 digits, the roots
//! by grid minima and mpmath.findroot, counted by mpmath.quad), and the laws' closed forms.

mod common;

use analysis::laws::{
    BranchVerdict, Law, LawDesignStatus, LawError, LawSpec, acceleration_min_frequency, design_law,
    tune,
};
use analysis::roots::{Region, RootSettings, Status, find_roots};
use common::*;
use serde_json::Value;

fn spec(case: &Value) -> LawSpec {
    match case["law"].as_str().unwrap() {
        "acceleration" => LawSpec::Acceleration,
        _ => LawSpec::Distributed {
            window: num(&case["window"]),
        },
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

fn cases() -> Vec<Value> {
    reference_json("laws.json")["cases"]
        .as_array()
        .unwrap()
        .clone()
}

#[test]
fn tuning_and_the_chain_match_the_40_digit_reference() {
    let plant = table_one();
    for case in cases() {
        let wd = num(&case["wd"]);
        let laws = tune(&plant, spec(&case), wd, 3).unwrap();
        let name = format!("{} at {wd}", case["law"]);
        assert!(
            rel(laws[0].g, num(&case["g"])) < 1e-12,
            "{name}: g {}",
            laws[0].g
        );
        assert!(
            rel(laws[0].tau, num(&case["tau"])) < 1e-12,
            "{name}: tau {}",
            laws[0].tau
        );
        // the branches: the same gain, delays 2 pi / wd apart
        for (l, law) in laws.iter().enumerate() {
            assert_eq!(law.g.to_bits(), laws[0].g.to_bits());
            let want = num(&case["tau"]) + 2.0 * std::f64::consts::PI * l as f64 / wd;
            assert!(rel(law.tau, want) < 1e-12, "{name}: branch {l}");
        }
        if let Some(chain) = case.get("chain_abscissa") {
            let got = laws[0].chain_abscissa(&plant).unwrap();
            assert!(rel(got, num(chain)) < 1e-12, "{name}: chain {got}");
        }
    }
    let reference = reference_json("laws.json");
    let w_min = acceleration_min_frequency(&plant).unwrap();
    assert!(rel(w_min, num(&reference["min_frequency"])) < 1e-12);
}

#[test]
fn designs_are_certified_resonators_with_the_reference_roots() {
    let plant = table_one();
    let settings = RootSettings::default();
    for case in cases() {
        let wd = num(&case["wd"]);
        let name = format!("{} at {wd}", case["law"]);
        let d = design_law(&plant, spec(&case), wd, 3, &settings).unwrap();
        assert_eq!(d.status, LawDesignStatus::Verified, "{name}");
        // the smallest delay is a resonator here: branch 0
        assert_eq!(d.chosen, 0, "{name}");
        assert!(rel(d.law.tau, num(&case["tau"])) < 1e-12, "{name}");
        assert!(d.strongly_stable);
        let b = d.design();
        assert_eq!(b.verdict, BranchVerdict::Resonator);
        assert_eq!(b.status, Some(Status::Verified));
        // the designed pair on the axis to 1e-12 relative, inside its enclosure
        let pair = b.pair.unwrap();
        assert!(pair.re.abs() <= 1e-12 * wd, "{name}: Re {}", pair.re);
        assert!((pair.im - wd).abs() <= 1e-12 * wd, "{name}: Im {}", pair.im);
        assert!(pair.radius.unwrap() > 0.0 && pair.radius.unwrap() < 1e-9);
        // the reference's roots of the rectangle, to 1e-9 relative, and their number
        let q = d.law.characteristic(&plant).unwrap();
        let r = case["region"].as_array().unwrap();
        let region = Region::new(num(&r[0]), num(&r[1]), num(&r[2]), num(&r[3])).unwrap();
        let report = find_roots(&q, &region, &settings).unwrap();
        assert_eq!(report.status, Status::Verified, "{name}");
        let mirrored: usize = report
            .roots
            .iter()
            .filter(|x| !x.conjugate)
            .map(|x| if x.im > 0.0 { 2 } else { 1 } * x.multiplicity)
            .sum();
        assert_eq!(
            mirrored,
            case["count_mirrored"].as_u64().unwrap() as usize,
            "{name}"
        );
        for want in case["roots"].as_array().unwrap() {
            let w = analysis::Complex64::new(num(&want[0]), num(&want[1]));
            let nearest = report
                .roots
                .iter()
                .map(|x| (x.s() - w).norm() / w.norm().max(1.0))
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-9, "{name}: root {w} off by {nearest}");
        }
        // the decay margin is the rightmost other root of the reference (when above sigma)
        let others: Vec<f64> = case["roots"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| num(&x[0]))
            .filter(|&re| re < -1e-9)
            .collect();
        let rightmost_other = others.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        match d.decay_margin {
            Some(m) => assert!(rel(-m, rightmost_other) < 1e-9, "{name}: {m}"),
            // none above the floor: the reference's are all below it
            None => assert!(rightmost_other < b.sigma, "{name}: {rightmost_other}"),
        }
    }
}

#[test]
fn the_acceleration_law_below_its_minimum_frequency_is_not_strongly_stable() {
    let plant = table_one();
    let w_min = acceleration_min_frequency(&plant).unwrap();
    // |g| = m exactly at the minimum frequency (docs/theory.md (43))
    let at = tune(&plant, LawSpec::Acceleration, w_min, 1).unwrap()[0];
    assert!(rel(at.g, plant.m) < 1e-12, "{}", at.g);
    for (wd, strong) in [(0.99 * w_min, false), (1.01 * w_min, true)] {
        let law = tune(&plant, LawSpec::Acceleration, wd, 1).unwrap()[0];
        assert_eq!(law.strongly_stable(&plant), strong, "wd = {wd}");
    }
    let d = design_law(
        &plant,
        LawSpec::Acceleration,
        5.0,
        4,
        &RootSettings::default(),
    )
    .unwrap();
    assert_eq!(d.status, LawDesignStatus::NotStronglyStable);
    assert_eq!(d.status.name(), "not_strongly_stable");
    assert!(!d.strongly_stable);
    assert!(rel(d.min_frequency.unwrap(), w_min) < 1e-15);
    // the chain is right of the axis: ln(|g| / m) > 0
    assert!(d.chain_abscissa.unwrap() > 0.0);
    assert!(
        d.branches
            .iter()
            .all(|b| b.verdict == BranchVerdict::NotStronglyStable && b.status.is_none())
    );
}

#[test]
fn the_window_holding_whole_periods_and_bad_inputs_are_refused() {
    let plant = table_one();
    let wd = 13.823;
    let whole = LawSpec::Distributed {
        window: 2.0 * std::f64::consts::PI / wd,
    };
    assert!(matches!(
        tune(&plant, whole, wd, 1),
        Err(LawError::KernelVanishes { .. })
    ));
    let e = |spec: LawSpec, wd: f64, branches: usize| {
        tune(&plant, spec, wd, branches).unwrap_err().to_string()
    };
    assert!(e(LawSpec::Distributed { window: f64::NAN }, wd, 1).contains("window"));
    assert!(e(LawSpec::Distributed { window: 0.0 }, wd, 1).contains("window"));
    assert!(e(LawSpec::Acceleration, f64::INFINITY, 1).contains("wd"));
    assert!(e(LawSpec::Acceleration, -1.0, 1).contains("wd"));
    assert!(e(LawSpec::Acceleration, wd, 0).contains("branches"));
    assert!(e(LawSpec::Acceleration, wd, 101).contains("branches = 101: must be <= 100"));
}

#[test]
fn the_window_tends_to_the_acceleration_law() {
    // (g / T)(x'(t - tau) - x'(t - tau - T)) -> g x''(t - tau - T/2) as T -> 0: the tuned
    // gain tends to the acceleration law's, and tau + T/2 to its delay, with an O(T^2) error
    let plant = table_one();
    let wd = 16.537;
    let acc = tune(&plant, LawSpec::Acceleration, wd, 1).unwrap()[0];
    let mut previous = f64::INFINITY;
    for window in [1e-2, 1e-3, 1e-4] {
        let d: Law = tune(&plant, LawSpec::Distributed { window }, wd, 1).unwrap()[0];
        let err = rel(d.g, acc.g).max(rel(d.tau + window / 2.0, acc.tau));
        // sinc(wd T / 2) = 1 - (wd T)^2 / 24: the gain's error is that, to first order
        assert!(err < (wd * window).powi(2) / 10.0, "T = {window}: {err}");
        assert!(err < previous / 50.0);
        previous = err;
    }
}

/// The simulated experiment 1 with each law (RK4; the acceleration law's neutral delay on the
/// grid, the distributed law's delays interpolated): after the fast roots have died out the
/// oscillation grows at the real part of the root near `i wd` (designed: sustained, detuned
/// gains by 2 %: growing or decaying) and turns at its imaginary part.
#[test]
fn the_simulated_envelope_grows_at_the_pair_s_real_part() {
    use analysis::simulate::{SimSettings, oscillation, simulate};
    let plant = table_one();
    for case in cases() {
        let wd = num(&case["wd"]);
        for detune in [0.0, -0.02, 0.02] {
            let mut law = tune(&plant, spec(&case), wd, 1).unwrap()[0];
            law.g *= 1.0 + detune;
            let q = law.characteristic(&plant).unwrap();
            let region = Region::new(-5.0, 5.0, 0.5 * wd, 1.5 * wd).unwrap();
            let roots = find_roots(&q, &region, &RootSettings::default()).unwrap();
            assert_eq!(roots.status, Status::Verified);
            // the root near i wd (the distributed law at 16.537 has another at -2.59 + 10.2i)
            let r = *roots
                .roots
                .iter()
                .min_by(|a, b| {
                    let d = |x: &analysis::roots::Root| {
                        (x.s() - analysis::Complex64::new(0.0, wd)).norm()
                    };
                    d(a).total_cmp(&d(b))
                })
                .unwrap();
            let dt = law.simulation_step(1e-4);
            // switch and end on the step grid
            let (t_on, t_end) = ((1.0 / dt).round() * dt, (22.0 / dt).round() * dt);
            let settings = SimSettings {
                dt,
                stride: 1,
                ..SimSettings::default()
            };
            let traj = simulate(&law.sdof_experiment(&plant, 1.0, t_on, t_end), &settings).unwrap();
            // the other roots decay at 2.59 1/s or faster: e^{-23} of them left after 10 s
            let osc = oscillation(&traj.t, &traj.component(0), 10.0, t_end).unwrap();
            let name = format!("{} at {wd}, detuned {detune}", case["law"]);
            assert!(
                // measured: within 7e-13 per s of the root on every case
                (osc.growth_rate - r.re).abs() <= 1e-10,
                "{name}: simulated growth {:e}, root {:e}",
                osc.growth_rate,
                r.re
            );
            assert!(
                (osc.omega - r.im).abs() <= 1e-6 * r.im,
                "{name}: omega {} vs {}",
                osc.omega,
                r.im
            );
            if detune == 0.0 {
                assert!(
                    osc.growth_rate.abs() < 1e-6,
                    "{name}: {:e}",
                    osc.growth_rate
                );
            } else {
                assert!(
                    r.re.abs() > 1e-3,
                    "{name}: the detuned pair moved off the axis"
                );
            }
        }
    }
}

/// The implemented loop (zero-order hold, delays in whole samples, the accelerometer read
/// before each update, the paper's velocity filter for the distributed law): the envelope of
/// its simulated recursion grows at the eigenvalue's rate, `ln|z| / T` (two codings of one
/// loop: the signals' recursion against the transition matrix).
#[test]
fn the_sampled_loop_s_envelope_grows_at_its_eigenvalue_s_rate() {
    use analysis::laws::{LawSampling, sampled_law_pair, simulate_sampled_law};
    use analysis::sampled::VelocityEstimate;
    use analysis::simulate::oscillation;
    let plant = table_one();
    for case in cases() {
        let wd = num(&case["wd"]);
        let law = tune(&plant, spec(&case), wd, 1).unwrap()[0];
        for latency in [0, 2] {
            let sampling = LawSampling {
                period: 1e-3,
                velocity: VelocityEstimate::Filtered { cutoff_hz: 100.0 },
                latency,
            };
            let p = sampled_law_pair(&plant, &law, wd, &sampling).unwrap();
            let traj = simulate_sampled_law(&plant, &law, &sampling, 1.0, 1.0, 40.0).unwrap();
            let x: Vec<f64> = traj.y.iter().map(|y| y[0]).collect();
            let osc = oscillation(&traj.t, &x, 20.0, 40.0).unwrap();
            let name = format!("{} at {wd}, latency {latency}", case["law"]);
            // the other eigenvalues decay at 1 / s or faster here: e^-19 of them after 19 s
            assert!(
                (osc.growth_rate - p.growth_rate).abs() < 1e-6,
                "{name}: simulated {:e}, eigenvalue {:e}",
                osc.growth_rate,
                p.growth_rate
            );
            assert!((osc.omega - p.omega).abs() < 1e-5 * wd, "{name}");
            assert!(p.max_growth_rate >= p.growth_rate);
        }
    }
}

/// As the period shrinks the implemented loop tends to the designed one: the pair's growth
/// falls with `T` (exact velocity, no latency: by more than half from 1 to 0.25 ms). For the distributed law the hold and the
/// rounded delays act as the lagged continuous law `tau -> N T + T/2`, window `M T`, whose
/// root near `i wd` predicts the growth to 2e-2 relative at 1 kHz.
#[test]
fn the_sampled_loop_tends_to_the_designed_one() {
    use analysis::laws::{LawSampling, sampled_law_pair};
    use analysis::sampled::VelocityEstimate;
    let plant = table_one();
    for case in cases() {
        let wd = num(&case["wd"]);
        let law = tune(&plant, spec(&case), wd, 1).unwrap()[0];
        let growth = |period: f64| {
            let s = LawSampling {
                period,
                velocity: VelocityEstimate::Exact,
                latency: 0,
            };
            sampled_law_pair(&plant, &law, wd, &s).unwrap()
        };
        let name = format!("{} at {wd}", case["law"]);
        let (coarse, fine) = (growth(1e-3), growth(2.5e-4));
        assert!(
            fine.growth_rate.abs() < 0.5 * coarse.growth_rate.abs() + 1e-4,
            "{name}: {:e} at 1 ms, {:e} at 0.25 ms",
            coarse.growth_rate,
            fine.growth_rate
        );
        if let LawSpec::Distributed { window } = law.spec {
            let t = 1e-3;
            let mw = coarse.window_samples.unwrap() as f64 * t;
            let lagged = Law {
                spec: LawSpec::Distributed { window: mw },
                g: law.g * mw / window,
                tau: coarse.delay_samples as f64 * t + 0.5 * t,
            };
            let q = lagged.characteristic(&plant).unwrap();
            let region = Region::new(-1.0, 1.0, 0.8 * wd, 1.2 * wd).unwrap();
            let r = find_roots(&q, &region, &RootSettings::default()).unwrap();
            assert_eq!(r.roots.len(), 1);
            let predicted = r.roots[0].re;
            assert!(
                (coarse.growth_rate - predicted).abs() < 2e-2 * coarse.growth_rate.abs(),
                "{name}: sampled {:e}, lagged loop {:e}",
                coarse.growth_rate,
                predicted
            );
        }
    }
}

/// The law map is each point's design, in grid order; the acceleration law's rows switch from
/// not strongly stable to strongly stable at the minimum frequency (43).
#[test]
fn a_law_map_is_each_point_s_design_and_finds_the_minimum_frequency() {
    use analysis::laws::{LawMapGrid, MAX_LAW_MAP_POINTS, law_map};
    let plant = table_one();
    let settings = RootSettings::default();
    let w_min = acceleration_min_frequency(&plant).unwrap();
    let wd: Vec<f64> = (1..=24).map(|i| 1.5 * f64::from(i)).collect();
    let grid = LawMapGrid {
        distributed: false,
        wd: wd.clone(),
        windows: vec![],
        branches: 2,
    };
    let rows = law_map(&plant, &grid, &settings).unwrap();
    assert_eq!(rows.len(), wd.len());
    for (r, &w) in rows.iter().zip(&wd) {
        assert_eq!(r.wd.to_bits(), w.to_bits());
        assert_eq!(r.strongly_stable, Some(w > w_min), "wd = {w}");
        if w < w_min {
            assert_eq!(r.status.to_string(), "not_strongly_stable");
        }
        let d = design_law(&plant, LawSpec::Acceleration, w, 2, &settings).unwrap();
        assert_eq!(r.status.to_string(), d.status.name());
        assert_eq!(r.tau.map(f64::to_bits), Some(d.law.tau.to_bits()));
    }
    // the distributed law: window inner; a window of whole periods is an invalid row
    let whole = 2.0 * std::f64::consts::PI / 13.823;
    let grid = LawMapGrid {
        distributed: true,
        wd: vec![13.823, 16.537],
        windows: vec![0.05, whole],
        branches: 2,
    };
    let rows = law_map(&plant, &grid, &settings).unwrap();
    let order: Vec<(f64, f64)> = rows.iter().map(|r| (r.wd, r.window.unwrap())).collect();
    assert_eq!(
        order,
        vec![
            (13.823, 0.05),
            (13.823, whole),
            (16.537, 0.05),
            (16.537, whole)
        ]
    );
    assert_eq!(rows[0].status.to_string(), "verified");
    assert!(
        rows[1]
            .status
            .to_string()
            .starts_with("invalid: the distributed law cannot act")
    );
    assert!(rows[1].g.is_none());
    // sizes and empty axes before any point
    let big = LawMapGrid {
        distributed: true,
        wd: vec![13.823; 1001],
        windows: vec![0.05; 1000],
        branches: 1,
    };
    let e = law_map(&plant, &big, &settings).unwrap_err().to_string();
    assert!(e.contains(&MAX_LAW_MAP_POINTS.to_string()), "{e}");
    let empty = LawMapGrid {
        distributed: true,
        wd: vec![13.823],
        windows: vec![],
        branches: 1,
    };
    let e = law_map(&plant, &empty, &settings).unwrap_err().to_string();
    assert!(e.contains("window"), "{e}");
}

/// First-order sensitivities against re-solved roots: each parameter raised by 1e-6 of its
/// value moves the certified root by the predicted amount, to 1e-3 of it (second order).
#[test]
fn law_sensitivities_agree_with_re_solved_roots() {
    use analysis::laws::{LawParameter, law_sensitivities, root_near_pair};
    let plant = table_one();
    let settings = RootSettings::default();
    for case in cases() {
        let wd = num(&case["wd"]);
        let law = tune(&plant, spec(&case), wd, 1).unwrap()[0];
        let s0 = root_near_pair(&plant, &law, wd, &settings)
            .unwrap()
            .unwrap()
            .s();
        let sens = law_sensitivities(&plant, &law, s0).unwrap();
        assert_eq!(sens.len(), LawParameter::of(&law).len());
        for x in &sens {
            let h = 1e-6;
            let (mut p, mut l) = (plant, law);
            match x.parameter {
                LawParameter::M => p.m *= 1.0 + h,
                LawParameter::C => p.c *= 1.0 + h,
                LawParameter::K => p.k *= 1.0 + h,
                LawParameter::G => l.g *= 1.0 + h,
                LawParameter::Tau => l.tau *= 1.0 + h,
                LawParameter::Window => {
                    if let LawSpec::Distributed { window } = l.spec {
                        l.spec = LawSpec::Distributed {
                            window: window * (1.0 + h),
                        }
                    }
                }
            }
            let s1 = root_near_pair(&p, &l, wd, &settings).unwrap().unwrap().s();
            let moved = (s1 - s0) / (h * x.value);
            let predicted = analysis::Complex64::new(x.derivative[0], x.derivative[1]);
            let name = format!("{} at {wd}: {}", case["law"], x.parameter.name());
            assert!(
                (moved - predicted).norm() <= 1e-3 * predicted.norm() + 1e-9,
                "{name}: re-solved {moved}, predicted {predicted}"
            );
            assert!((x.growth_per_percent - 0.01 * x.value * x.derivative[0]).abs() < 1e-15);
        }
    }
}

/// Monte Carlo: without errors every sample is the nominal design; with small errors the
/// growth stays within the first-order bound `sum |d Re s / d p| p e` (plus 10 % for the
/// second order), and the same seed gives the same study.
#[test]
fn law_monte_carlo_follows_the_first_order_bound() {
    use analysis::laws::{LawMonteCarloSettings, law_monte_carlo, law_sensitivities};
    let plant = table_one();
    for case in cases() {
        let wd = num(&case["wd"]);
        let law = tune(&plant, spec(&case), wd, 1).unwrap()[0];
        let settings = |percent: f64| LawMonteCarloSettings {
            samples: 64,
            percent,
            seed: 7,
            roots: RootSettings::default(),
        };
        let none = law_monte_carlo(&plant, &law, wd, &settings(0.0)).unwrap();
        assert_eq!((none.failed, none.not_strongly_stable), (0, 0));
        let g = none.growth_rate.unwrap();
        assert!(g.max.abs() < 1e-12 && g.min.abs() < 1e-12, "{g:?}");
        let percent = 0.1;
        let mc = law_monte_carlo(&plant, &law, wd, &settings(percent)).unwrap();
        assert_eq!(mc.failed, 0);
        let bound: f64 = law_sensitivities(&plant, &law, analysis::Complex64::new(0.0, wd))
            .unwrap()
            .iter()
            .map(|x| x.growth_per_percent.abs() * percent)
            .sum();
        let g = mc.growth_rate.unwrap();
        let name = format!("{} at {wd}", case["law"]);
        assert!(
            g.max <= 1.1 * bound && g.min >= -1.1 * bound,
            "{name}: {g:?}, bound {bound}"
        );
        // errors of 0.1 % move the pair by a good part of the bound, both ways
        assert!(
            g.max > 0.05 * bound && g.min < -0.05 * bound,
            "{name}: {g:?}, bound {bound}"
        );
        assert!(mc.probability_of_growth > 0.0 && mc.probability_of_growth < 1.0);
        let again = law_monte_carlo(&plant, &law, wd, &settings(percent)).unwrap();
        assert_eq!(mc, again);
    }
    let law = tune(&plant, LawSpec::Acceleration, 13.823, 1).unwrap()[0];
    let e = law_monte_carlo(
        &plant,
        &law,
        13.823,
        &LawMonteCarloSettings {
            samples: 2_000_000,
            percent: 1.0,
            seed: 1,
            roots: RootSettings::default(),
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("samples = 2000000: must be <= 1000000"), "{e}");
}

/// Experiment 2 with each law on the absorber (tuned on the absorber at the forcing
/// frequency, acting on its own row as the paper's law does in (11)): the coupled loop's
/// certified rightmost roots are left of the axis, and once the transients have died out the
/// simulated primary is at rest (measured 1.4e-15 m from 3.8e-3 m) while the absorber carries
/// the force, `|xa| = F / ka` (the primary's equation with `xp = 0`).
#[test]
fn each_law_on_the_absorber_holds_the_primary_still() {
    use analysis::model::Structure;
    use analysis::roots::{Determinant, roots_above};
    use analysis::simulate::{SimSettings, amplitude, simulate};
    let (absorber, primary) = (
        table_one(),
        analysis::plant::Plant::new(2.793, 4.325, 763.8).unwrap(),
    );
    let (wd, force) = (16.537, 4.0);
    for spec in [LawSpec::Acceleration, LawSpec::Distributed { window: 0.05 }] {
        let law = tune(&absorber, spec, wd, 1).unwrap()[0];
        let structure = Structure::Absorber { primary, absorber };
        let det = Determinant::new(&law.tds_on(&structure));
        let sigma_min = det
            .strong_abscissa_bound()
            .map_or(-20.0, |c| (0.5 * c).max(-20.0));
        let start = sigma_min.max(-1.0);
        let r = roots_above(&det, start, sigma_min, &RootSettings::default(), |x| {
            x.len() >= 2
        })
        .unwrap();
        assert_eq!(r.report.status, Status::Verified);
        // measured: -0.227 (acceleration), -0.323 (distributed) per s
        let abscissa = r.abscissa.unwrap();
        assert!(abscissa < -0.2, "{spec:?}: coupled abscissa {abscissa}");
        let dt = law.simulation_step(1e-4);
        let grid = |t: f64| (t / dt).round() * dt;
        let (t_on, t_end) = (grid(5.0), grid(200.0));
        let settings = SimSettings {
            dt,
            stride: 10,
            ..SimSettings::default()
        };
        let phases = law.absorber_experiment(&primary, &absorber, force, wd, t_on, t_end);
        let traj = simulate(&phases, &settings).unwrap();
        let (xp, xa) = (traj.component(0), traj.component(2));
        let before = amplitude(&traj.t, &xp, 3.0, 5.0);
        let after = amplitude(&traj.t, &xp, t_end - 3.0, t_end);
        assert!(
            after < 1e-9 * before,
            "{spec:?}: primary {before} -> {after}"
        );
        let carried = amplitude(&traj.t, &xa, t_end - 3.0, t_end);
        let want = force / absorber.k;
        assert!(
            (carried - want).abs() < 1e-5 * want,
            "{spec:?}: absorber {carried}"
        );
    }
}
