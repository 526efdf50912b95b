//! Simulation against roots: the simulated envelope grows at the rate of the rightmost root.

use analysis::design::{DesignInput, design};
use analysis::plant::Plant;
use analysis::roots::{Region, RootSettings, Status, find_roots};
use analysis::simulate::{SimSettings, oscillation, sdof_experiment, simulate};
use proptest::prelude::*;
use std::f64::consts::SQRT_2;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Random admissible designs, with the gains detuned by up to 2 %: after the fast roots have
    /// died out, the oscillation grows (or decays) at the real part of the root near i wd and
    /// turns at its imaginary part; undetuned, it is sustained.
    #[test]
    fn envelope_follows_the_rightmost_root(
        m in 0.5f64..5.0, zeta in 0.0f64..0.4, wn in 5.0f64..30.0, hf in 0.3f64..0.9,
        wf in 0.05f64..0.4, detune in -0.02f64..0.02,
    ) {
        let plant = Plant::new(m, 2.0 * zeta * m * wn, m * wn * wn).unwrap();
        // h a fraction of bound (8), on the 1e-4 s step grid
        let h = (hf / ((SQRT_2 + 1.0).powi(2) * wn) / 1e-4).round() * 1e-4;
        prop_assume!(h >= 1e-3);
        let w_hat = design(&plant, &DesignInput::new(h, 1e-9)).unwrap().w_hat;
        let mut d = design(&plant, &DesignInput::new(h, wf * w_hat)).unwrap();
        d.g1 *= 1.0 + detune;
        d.g2 *= 1.0 + detune;
        let q = d.closed_loop().characteristic().unwrap();
        let region = Region::new(-5.0, 5.0, 0.5 * d.wd, 1.5 * d.wd).unwrap();
        let roots = find_roots(&q, &region, &RootSettings::default()).unwrap();
        prop_assert_eq!(&roots.status, &Status::Verified);
        prop_assert_eq!(roots.roots.len(), 1);
        let r = roots.roots[0];
        let t_end = 20.0;
        let traj = simulate(&sdof_experiment(&d.closed_loop(), 1.0, 1.0, t_end), &SimSettings::default()).unwrap();
        let osc = oscillation(&traj.t, &traj.component(0), 8.0, t_end).unwrap();
        // a fitted rate over a 12 s window; the other roots are at least ~1/h to the left
        prop_assert!((osc.growth_rate - r.re).abs() <= 1e-6 + 1e-4 * r.re.abs(),
            "simulated growth {:e}, root {:e}", osc.growth_rate, r.re);
        prop_assert!((osc.omega - r.im).abs() <= 1e-6 * r.im, "omega {} vs {}", osc.omega, r.im);
    }
}

/// Simpson's rule on uniformly spaced samples (an even number of intervals).
fn simpson(f: &[analysis::Complex64], dx: f64) -> analysis::Complex64 {
    let n = f.len() - 1;
    assert!(n % 2 == 0);
    let mut acc = f[0] + f[n];
    for (i, v) in f.iter().enumerate().take(n).skip(1) {
        acc += v * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    acc * dx / 3.0
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    /// An exact design sustains its oscillation: growth ~0, frequency wd, and the amplitude the
    /// residue of the Laplace-transformed solution at the designed root predicts from the state
    /// and the history at the switch: `x -> 2 Re(R e^{i wd (t - t0)})`, `R = N(i wd) / Delta'(i wd)`,
    /// `N(s) = m (s x0 + v0) + (c + kd) x0 + g2 e^{-s h} x0 - g1 J(s) - g2 K(s)`, with
    /// `J, K = int_{-h}^0 (x, v)(t0 + u) e^{-s (u + h)} du`.
    #[test]
    fn exact_designs_sustain_the_residue_amplitude(
        m in 0.5f64..5.0, zeta in 0.0f64..0.4, wn in 5.0f64..30.0, hf in 0.3f64..0.9, wf in 0.05f64..0.4,
    ) {
        use analysis::Complex64;
        let plant = Plant::new(m, 2.0 * zeta * m * wn, m * wn * wn).unwrap();
        let h = (hf / ((SQRT_2 + 1.0).powi(2) * wn) / 1e-4).round() * 1e-4;
        prop_assume!(h >= 1e-3);
        let w_hat = design(&plant, &DesignInput::new(h, 1e-9)).unwrap().w_hat;
        let d = design(&plant, &DesignInput::new(h, wf * w_hat)).unwrap();
        let (t0, t_end) = (1.0, 16.0);
        let settings = SimSettings { dt: 1e-4, stride: 1, ..SimSettings::default() };
        let traj = simulate(&sdof_experiment(&d.closed_loop(), 1.0, t0, t_end), &settings).unwrap();
        let osc = oscillation(&traj.t, &traj.component(0), 6.0, t_end).unwrap();
        prop_assert!(osc.growth_rate.abs() < 1e-6, "growth {:e}", osc.growth_rate);
        prop_assert!((osc.omega - d.wd).abs() < 1e-6 * d.wd, "omega {} vs {}", osc.omega, d.wd);
        // the residue
        let k0 = (t0 / 1e-4).round() as usize;
        let lag = (h / 1e-4).round() as usize;
        prop_assume!(lag % 2 == 0);
        let s = Complex64::new(0.0, d.wd);
        // u = i dt - h on the history segment, so e^{-s (u + h)} = e^{-s i dt}
        let weight = |i: usize| (-s * (1e-4 * i as f64)).exp();
        let seg = |c: usize| -> Vec<Complex64> {
            (0..=lag).map(|i| weight(i) * traj.y[k0 - lag + i][c]).collect()
        };
        let (jx, kv) = (simpson(&seg(0), 1e-4), simpson(&seg(1), 1e-4));
        let (x0, v0) = (traj.y[k0][0], traj.y[k0][1]);
        let Plant { m, c, k: _ } = plant;
        let e = (-s * h).exp();
        let num = m * (s * x0 + v0) + (c + d.kd) * x0 + d.g2 * e * x0 - d.g1 * jx - d.g2 * kv;
        let dq = 2.0 * m * s + (c + d.kd) + (d.g2 - h * (d.g1 + d.g2 * s)) * e;
        let predicted = 2.0 * (num / dq).norm();
        // RK4's amplitude error and the parabola through three samples at a peak both scale as
        // (wd dt)^4: 1e-6 for slow designs, more for the fast ones (wd dt = 0.05 at wd = 500)
        let tol = 1e-6 + 2.0 * (d.wd * 1e-4).powi(4);
        prop_assert!((osc.amplitude - predicted).abs() <= tol * predicted,
            "amplitude {} vs residue {} (tolerance {:e})", osc.amplitude, predicted, tol);
    }
}
