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
        let q = plant.closed_loop(&d.law()).unwrap();
        let region = Region::new(-5.0, 5.0, 0.5 * d.wd, 1.5 * d.wd).unwrap();
        let roots = find_roots(&q, &region, &RootSettings::default()).unwrap();
        prop_assert_eq!(&roots.status, &Status::Verified);
        prop_assert_eq!(roots.roots.len(), 1);
        let r = roots.roots[0];
        let t_end = 20.0;
        let traj = simulate(&sdof_experiment(&d, 1.0, 1.0, t_end), &SimSettings::default()).unwrap();
        let osc = oscillation(&traj.t, &traj.component(0), 8.0, t_end).unwrap();
        // a fitted rate over a 12 s window; the other roots are at least ~1/h to the left
        prop_assert!((osc.growth_rate - r.re).abs() <= 1e-6 + 1e-4 * r.re.abs(),
            "simulated growth {:e}, root {:e}", osc.growth_rate, r.re);
        prop_assert!((osc.omega - r.im).abs() <= 1e-6 * r.im, "omega {} vs {}", osc.omega, r.im);
    }
}
