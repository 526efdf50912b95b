//! The sampled-data loop: its eigenvalues against its own simulation, and against the
//! continuous roots as T -> 0.

mod common;

use analysis::design::{DesignInput, design};
use analysis::sampled::{SampledLoop, VelocityEstimate, sampled_pair, simulate_sampled};
use analysis::simulate::oscillation;
use common::*;

#[test]
fn eigenvalues_predict_the_sampled_simulation() {
    let d = design(&table_one(), &DesignInput::new(0.012, 13.823)).unwrap();
    for v in [
        VelocityEstimate::Exact,
        VelocityEstimate::Difference,
        VelocityEstimate::Filtered { cutoff_hz: 50.0 },
    ] {
        let lp = SampledLoop::for_design(&d, 1e-3, v).unwrap();
        let pair = sampled_pair(&d, &lp).unwrap();
        let traj = simulate_sampled(&d, &lp, 5.0, 3.0, 40.0).unwrap();
        let x: Vec<f64> = traj.y.iter().map(|y| y[0]).collect();
        let osc = oscillation(&traj.t, &x, 10.0, 40.0).unwrap();
        assert!((osc.growth_rate - pair.growth_rate).abs() <= 1e-3 * pair.growth_rate.abs() + 1e-6);
        assert!((osc.omega - pair.omega).abs() <= 1e-4 * pair.omega);
    }
}

#[test]
fn as_the_period_shrinks_the_pair_returns_to_the_axis() {
    // with the exact velocity the ZOH alone detunes the loop, by a delay of about T/2: the
    // growth rate is first order in T and the frequency tends to wd
    let d = design(&table_one(), &DesignInput::new(0.012, 13.823)).unwrap();
    let rates: Vec<(f64, f64, f64)> = [4e-4, 2e-4, 1e-4, 5e-5, 2.5e-5]
        .iter()
        .map(|&t| {
            let lp = SampledLoop::for_design(&d, t, VelocityEstimate::Exact).unwrap();
            let p = sampled_pair(&d, &lp).unwrap();
            (t, p.growth_rate, p.omega)
        })
        .collect();
    for w in rates.windows(2) {
        let ratio = w[1].1 / w[0].1;
        assert!(
            ratio > 0.4 && ratio < 0.6,
            "halving T: sigma {} -> {}",
            w[0].1,
            w[1].1
        );
    }
    let (t, sigma, omega) = rates[rates.len() - 1];
    assert!(sigma.abs() < 0.05 * t, "sigma {sigma} at T = {t}");
    assert!(
        (omega - 13.823).abs() < 10.0 * t,
        "omega {omega} at T = {t}"
    );
}

#[test]
fn compensated_gains_sustain_the_implemented_oscillation() {
    use analysis::sampled::compensate;
    // the paper's settings: fs = 1 kHz, fc = 100 Hz
    for wd in [13.823, 16.537] {
        let d = design(&table_one(), &DesignInput::new(0.012, wd)).unwrap();
        let lp = SampledLoop::for_design(&d, 1e-3, VelocityEstimate::Filtered { cutoff_hz: 100.0 })
            .unwrap();
        let c = compensate(&d, &lp).unwrap();
        assert!(c.converged, "{c:?}");
        assert!(
            c.before.growth_rate.abs() > 1e-2,
            "uncompensated {:e}",
            c.before.growth_rate
        );
        assert!(
            c.after.growth_rate.abs() < 1e-6,
            "compensated {:e}",
            c.after.growth_rate
        );
        assert!((c.after.omega - wd).abs() < 1e-6 * wd);
        // every other eigenvalue stays inside the unit circle
        assert!(c.after.max_growth_rate < 1e-6);
        // and the sampled simulation agrees: sustained at wd
        let dc = analysis::design::Design {
            g1: c.g1,
            g2: c.g2,
            ..d.clone()
        };
        let traj = simulate_sampled(&dc, &lp, 5.0, 3.0, 40.0).unwrap();
        let x: Vec<f64> = traj.y.iter().map(|y| y[0]).collect();
        let osc = oscillation(&traj.t, &x, 10.0, 40.0).unwrap();
        assert!(
            osc.growth_rate.abs() < 1e-6,
            "simulated {:e}",
            osc.growth_rate
        );
    }
}

/// The sampled map's verdict (`evaluate_sampled`: the pair from the factored polynomial) against
/// the loop matrix's eigenvalues, on the paper's design and on random admissible points.
#[test]
fn the_sampled_map_point_agrees_with_the_loop_matrix() {
    use analysis::design::VirtualDamping;
    use analysis::plant::Plant;
    use analysis::sampled::{SampledSpec, VelocityEstimate, evaluate_sampled, sampled_pair};
    use rand::{Rng, SeedableRng};
    let plant = Plant::new(1.861, 2.495, 355.6).unwrap();
    let spec = SampledSpec {
        fs: 1000.0,
        velocity: VelocityEstimate::Filtered { cutoff_hz: 100.0 },
        latency: 0,
    };
    let paper = design(&plant, &DesignInput::new(0.012, 13.823)).unwrap();
    let p = evaluate_sampled(&paper, &spec);
    assert_eq!(p.sampled_status.to_string(), "ok");
    // the documented -2.8e-2 per s of the first design at 1 kHz with the 100 Hz filter
    let g = p.sampled_growth_rate.unwrap();
    assert!((g + 2.8e-2).abs() < 1e-3, "{g}");
    assert!(!p.sampled_is_dr && p.compensable);
    assert_eq!(p.sampled_outside_count, Some(0));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(19);
    for _ in 0..40 {
        let h = f64::from(rng.random_range(4..=12)) * 1e-3;
        let wd = rng.random_range(4.0..40.0);
        let zeta_bar: f64 = rng.random_range(0.5..1.5);
        let kd = 2.0 * (zeta_bar - plant.zeta()) * plant.m * plant.wn();
        let input = DesignInput {
            h,
            wd,
            virtual_damping: VirtualDamping::Given(kd),
            allow_outside_theorem: true,
        };
        let Ok(d) = design(&plant, &input) else {
            continue;
        };
        for latency in [0, 1] {
            let spec = SampledSpec { latency, ..spec };
            let p = evaluate_sampled(&d, &spec);
            assert_eq!(p.sampled_status.to_string(), "ok");
            let lp = analysis::sampled::SampledLoop {
                latency,
                ..analysis::sampled::SampledLoop::for_design(&d, 1e-3, spec.velocity).unwrap()
            };
            let eig = sampled_pair(&d, &lp).unwrap();
            let g = p.sampled_growth_rate.unwrap();
            // the eigenvalues' rounding (the loop matrix is far from normal): |z| to a few 1e-10,
            // ln|z| / T to 3e-7 per s at 1 kHz (measured up to 1.1e-7)
            assert!(
                (g - eig.growth_rate).abs() < 3e-7,
                "h {h} wd {wd}: {g} vs {}",
                eig.growth_rate
            );
            assert!((p.sampled_frequency.unwrap() - eig.omega).abs() < 1e-7);
            // the largest growth of all eigenvalues is the pair's or the others'
            let all = g.max(p.sampled_decay_margin.unwrap());
            assert!(
                (all - eig.max_growth_rate).abs() < 3e-7,
                "{all} vs {}",
                eig.max_growth_rate
            );
            assert_eq!(
                p.sampled_outside_count == Some(0),
                p.sampled_decay_margin.unwrap() <= 0.0
            );
        }
    }
}

/// The latency limit of the second design at 1 kHz (companion roots, `sampled_limits`) is where
/// the loop matrix of the compensated loop, an independent computation, loses stability.
#[test]
fn the_latency_limit_is_where_the_compensated_loop_matrix_turns_unstable() {
    use analysis::plant::Plant;
    use analysis::sampled::{SampledLoop, VelocityEstimate, compensate, sampled_limits};
    let plant = Plant::new(1.861, 2.495, 355.6).unwrap();
    let d = design(&plant, &DesignInput::new(0.012, 16.537)).unwrap();
    let v = VelocityEstimate::Filtered { cutoff_hz: 100.0 };
    let lim = sampled_limits(&d, v, 1000.0, 20);
    assert_eq!(lim.min_samples, Some(1));
    let max = lim.max_latency.unwrap();
    assert!(max > 12 && max < lim.max_latency_searched, "{max}");
    for (latency, stable) in [(max, true), (max + 1, false)] {
        let lp = SampledLoop {
            latency,
            ..SampledLoop::for_design(&d, 1e-3, v).unwrap()
        };
        let c = compensate(&d, &lp).unwrap();
        // compensated, and every other eigenvalue of its loop matrix inside the circle (the
        // pair's own growth is below 1e-10 per s on the polynomial; from the eigenvalues of a
        // loop matrix of dimension 116 it carries ~1e-7 per s of rounding)
        let compensated = analysis::design::Design {
            g1: c.g1,
            g2: c.g2,
            ..d.clone()
        };
        let mut z = loop_eigenvalues(&compensated, &lp);
        for target in [c.after.z, c.after.z.conj()] {
            remove_nearest(&mut z, target);
        }
        let top = z
            .iter()
            .map(|e| e.norm().ln() * 1e3)
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(
            c.converged && top < 0.0,
            stable,
            "latency {latency}: converged {}, others' max growth {top}",
            c.converged
        );
    }
}

/// At 8 and 16 kHz, where the expanded polynomial's companion eigenvalues had lost the roots
/// near `z = 1`, the enclosed roots (9.6) against the loop matrix's eigenvalues (dimension
/// `2 N + 2 + latency`, up to 387), an independent computation: the same count outside the
/// circle, the same largest growth among the other roots, and compensable.
#[test]
fn at_8_and_16_khz_the_enclosed_roots_agree_with_the_loop_matrix() {
    use analysis::plant::Plant;
    use analysis::sampled::{SampledLoop, SampledSpec, VelocityEstimate, evaluate_sampled};
    let plant = Plant::new(1.861, 2.495, 355.6).unwrap();
    for wd in [13.823, 16.537] {
        let d = design(&plant, &DesignInput::new(0.012, wd)).unwrap();
        for fs in [8000.0, 16000.0] {
            for latency in [0, 1] {
                let velocity = VelocityEstimate::Filtered { cutoff_hz: 100.0 };
                let p = evaluate_sampled(
                    &d,
                    &SampledSpec {
                        fs,
                        velocity,
                        latency,
                    },
                );
                assert_eq!(p.sampled_status.to_string(), "ok", "{wd} {fs} {latency}");
                assert!(p.compensable && p.sampled_outside_count == Some(0));
                let lp = SampledLoop {
                    latency,
                    ..SampledLoop::for_design(&d, 1.0 / fs, velocity).unwrap()
                };
                let mut z = loop_eigenvalues(&d, &lp);
                let g = p.sampled_growth_rate.unwrap();
                let pair = num_complex::Complex64::from_polar(
                    (g / fs).exp(),
                    p.sampled_frequency.unwrap() / fs,
                );
                for target in [pair, pair.conj()] {
                    // the pair itself: |z| to the eigenvalues' rounding, ~1e-10
                    let e = remove_nearest(&mut z, target);
                    assert!((e - target).norm() < 1e-8, "{wd} {fs}: {e} vs {target}");
                }
                let top = z
                    .iter()
                    .map(|e| e.norm().ln() * fs)
                    .fold(f64::NEG_INFINITY, f64::max);
                let margin = p.sampled_decay_margin.unwrap();
                assert!(top < 0.0, "{wd} {fs}: {top}");
                // ln|z| / T from eigenvalues with ~1e-10 error in |z|
                assert!(
                    (top - margin).abs() < 1e-9 * fs,
                    "{wd} {fs} {latency}: {top} vs {margin}"
                );
            }
        }
    }
}

/// Every eigenvalue of the sampled loop's transition matrix (faer, dense): an independent
/// computation of the roots the polynomial methods find.
fn loop_eigenvalues(d: &analysis::design::Design, lp: &SampledLoop) -> Vec<num_complex::Complex64> {
    let m = analysis::sampled::transition_matrix(d, lp);
    let n = m.nrows();
    let fm = faer::Mat::<f64>::from_fn(n, n, |i, j| m[[i, j]]);
    fm.eigenvalues()
        .unwrap()
        .iter()
        .map(|e| num_complex::Complex64::new(e.re, e.im))
        .collect()
}

/// Removes and returns the value of `z` nearest `target`.
fn remove_nearest(
    z: &mut Vec<num_complex::Complex64>,
    target: num_complex::Complex64,
) -> num_complex::Complex64 {
    let i = (0..z.len())
        .min_by(|&a, &b| (z[a] - target).norm().total_cmp(&(z[b] - target).norm()))
        .unwrap();
    z.swap_remove(i)
}
