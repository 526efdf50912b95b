//! The sampled-data loop: its eigenvalues against its own simulation, and against the
//! continuous roots as T -> 0.

mod common;

use analysis::design::{DesignInput, design};
use analysis::simulate::{
    SampledLoop, VelocityEstimate, oscillation, sampled_pair, simulate_sampled,
};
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
    use analysis::simulate::compensate;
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
