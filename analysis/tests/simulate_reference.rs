//! The paper's experiments simulated, against data/reference/simulation.json (independent
//! simulations: RK4 method of steps at dt = 1e-4 cross-checked against an adaptive DDE
//! integrator to 4e-10 m) and closed forms.

mod common;

use analysis::design::{DesignInput, design};
use analysis::plant::Plant;
use analysis::simulate::{
    AbsorberSetup, SimSettings, absorber_experiment, amplitude, oscillation, primary_alone,
    sdof_experiment, simulate,
};
use common::*;

fn close(name: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{name}: got {got:.15e}, want {want:.15e}, difference {:.2e} > {tol:.1e}",
        (got - want).abs()
    );
}

#[test]
fn experiment_1_sustains_the_oscillation_at_wd() {
    let sim = reference_json("simulation.json");
    let r = &sim["experiment_1_sdof"];
    let d = design(&table_one(), &DesignInput::new(0.012, 13.823)).unwrap();
    let traj = simulate(
        &sdof_experiment(&d.closed_loop(), 5.0, 3.0, 20.0),
        &SimSettings::default(),
    )
    .unwrap();
    let (t, x) = (traj.t.clone(), traj.component(0));
    let i3 = t.iter().position(|&tt| (tt - 3.0).abs() < 1e-9).unwrap();
    // printed with 6 significant digits
    close("x(3)", x[i3], num(&r["state_at_switch_on"]["x_m"]), 5e-8);
    close(
        "v(3)",
        traj.y[i3][1],
        num(&r["state_at_switch_on"]["v_m_per_s"]),
        5e-8,
    );
    let w = &r["wd_13.823"];
    let osc = oscillation(&t, &x, 8.0, 20.0).unwrap();
    assert!(
        osc.growth_rate.abs() < 1e-8,
        "envelope growth {:e} per s",
        osc.growth_rate
    );
    close("omega", osc.omega, 13.823, 1e-6 * 13.823);
    // the peak height (parabola through the samples), not the largest sample
    close(
        "sustained amplitude",
        osc.amplitude,
        num(&w["sustained_amplitude_m"]),
        1e-10,
    );
}

#[test]
fn experiment_2_the_dr_absorber_cancels_the_primary_vibration() {
    let sim = reference_json("simulation.json");
    let r = &sim["experiment_2_absorber"]["w_13.823"];
    let w = 13.823;
    let d = design(&table_one(), &DesignInput::new(0.012, w)).unwrap();
    let primary = table_two();
    let setup = AbsorberSetup {
        force: 4.0,
        omega: w,
        t_on: Some(5.0),
        t_end: 20.0,
    };
    let traj = simulate(
        &absorber_experiment(&d.on_primary(table_two()).unwrap(), &setup),
        &SimSettings::default(),
    )
    .unwrap();
    let (t, xp, xa) = (traj.t.clone(), traj.component(0), traj.component(2));
    close(
        "primary, passive, window 4 to 5 s",
        amplitude(&t, &xp, 4.0, 5.0),
        num(&r["primary_amplitude_passive_window_4_to_5_s_m"]),
        1e-10,
    );
    close(
        "primary, DR, window 19 to 20 s",
        amplitude(&t, &xp, 19.0, 20.0),
        num(&r["primary_amplitude_with_dr_window_19_to_20_s_m"]),
        1e-10,
    );
    // the absorber's steady amplitude is F0 / ka; by 20 s the transient is down to ~ e^-2
    let xa_amp = amplitude(&t, &xa, 19.0, 20.0);
    assert!((xa_amp - num(&r["absorber_amplitude_with_dr_steady_m"])).abs() < 0.1 * xa_amp);

    // the primary alone: its steady amplitude is |F0 / (kp - mp w^2 + i cp w)|
    let alone = simulate(
        &primary_alone(&primary, 4.0, w, 20.0),
        &SimSettings::default(),
    )
    .unwrap();
    // the last peak of [15, 20] s; the free transient has decayed to ~3e-7 of it by then
    let steady = oscillation(&alone.t, &alone.component(0), 15.0, 20.0)
        .unwrap()
        .amplitude;
    close(
        "primary alone",
        steady,
        num(&r["primary_amplitude_without_absorber_steady_m"]),
        1e-6 * steady,
    );
}

#[test]
fn coupled_loop_roots_match_the_reference_and_the_simulated_decay() {
    let sim = reference_json("simulation.json");
    let r = &sim["experiment_2_absorber"]["w_13.823"];
    let d = design(&table_one(), &DesignInput::new(0.012, 13.823)).unwrap();
    let primary = table_two();
    let q = d.on_primary(primary).unwrap().characteristic().unwrap();
    let region = analysis::roots::Region::new(-1.0, 1.0, 0.0, 40.0).unwrap();
    let report = analysis::roots::find_roots(&q, &region, &Default::default()).unwrap();
    assert_eq!(report.status, analysis::roots::Status::Verified);
    let found: Vec<_> = report.roots.iter().filter(|x| !x.conjugate).collect();
    assert_eq!(found.len(), 2, "{found:?}");
    for (root, want) in found
        .iter()
        .zip(r["coupled_closed_loop_rightmost_roots"].as_array().unwrap())
    {
        close("Re", root.re, num(&want[0]), 1e-10);
        close("Im", root.im, num(&want[1]), 1e-10);
    }
    // the primary's residual oscillation after the switch decays at the rightmost root's rate
    let setup = AbsorberSetup {
        force: 4.0,
        omega: 13.823,
        t_on: Some(5.0),
        t_end: 20.0,
    };
    let traj = simulate(
        &absorber_experiment(&d.on_primary(table_two()).unwrap(), &setup),
        &SimSettings::default(),
    )
    .unwrap();
    let osc = oscillation(&traj.t, &traj.component(0), 12.0, 20.0).unwrap();
    // the second root (-0.64) has decayed by e^-4 relative at 12 s: a 1e-2 agreement
    close("decay rate", osc.growth_rate, found[0].re, 1e-2);
    close("frequency", osc.omega, found[0].im, 1e-2 * found[0].im);
}

#[test]
fn exponential_scheme_at_larger_steps_keeps_the_reference_accuracy() {
    use analysis::simulate::Method;
    let sim = reference_json("simulation.json");
    let r = &sim["experiment_2_absorber"]["w_13.823"];
    let d = design(&table_one(), &DesignInput::new(0.012, 13.823)).unwrap();
    let setup = AbsorberSetup {
        force: 4.0,
        omega: 13.823,
        t_on: Some(5.0),
        t_end: 20.0,
    };
    for dt in [1e-4, 5e-4, 1e-3] {
        let settings = SimSettings {
            dt,
            stride: (1e-3 / dt).round() as usize,
            method: Method::Exponential,
        };
        let traj = simulate(
            &absorber_experiment(&d.on_primary(table_two()).unwrap(), &setup),
            &settings,
        )
        .unwrap();
        let (t, xp) = (traj.t.clone(), traj.component(0));
        let passive = amplitude(&t, &xp, 4.0, 5.0);
        let dr = amplitude(&t, &xp, 19.0, 20.0);
        // measured: 7e-14 and 1.5e-13 m at dt = 1e-3; the references agree with each other to
        // 4e-10 m, so that is the bound asserted
        close(
            "passive window",
            passive,
            num(&r["primary_amplitude_passive_window_4_to_5_s_m"]),
            4e-10,
        );
        close(
            "DR window",
            dr,
            num(&r["primary_amplitude_with_dr_window_19_to_20_s_m"]),
            4e-10,
        );
    }
}

/// The Table II primary of experiment 2.
fn table_two() -> Plant {
    Plant::new(2.793, 4.325, 763.8).unwrap()
}

#[test]
fn inputs_that_would_give_nan_or_exhaust_memory_are_refused() {
    use analysis::simulate::{Phase, Signal, SimSettings, simulate};
    let plant = Plant::new(1.861, 2.495, 355.6).unwrap();
    let d = design(&plant, &DesignInput::new(0.012, 13.823)).unwrap();
    // an infinite step force would be a NaN trajectory
    let phases = analysis::simulate::sdof_experiment(&d.closed_loop(), f64::INFINITY, 3.0, 4.0);
    let e = simulate(&phases, &SimSettings::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("force = inf"), "{e}");
    // a 1e6 s delay at dt = 1e-4 would need 1e10 steps of history (16 TB in three buffers)
    let tds = analysis::model::Tds {
        a0: ndarray::array![[-1.0]],
        delayed: vec![(1e6, ndarray::array![[0.5]])],
        neutral: Vec::new(),
        b: ndarray::array![0.0],
    };
    let e = simulate(
        &[Phase::of(tds, 1.0, Signal::Zero)],
        &SimSettings::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("history values") && e.contains("50000000"),
        "{e}"
    );
}

#[test]
fn an_overflowing_solution_stops_at_the_first_non_finite_sample() {
    use analysis::simulate::{Method, Phase, Signal, SimulateError, simulate_from};
    // y' = y + 0.5 y(t - 1) grows like e^{r t}, r = 1 + 0.5 e^{-r} = 1.157 (its real root);
    // from y = 1e300 it passes the largest double (1.8e308) near t = ln(1.8e8) / r = 16.4 s,
    // long before the 1e8 steps asked for
    let tds = analysis::model::Tds {
        a0: ndarray::array![[1.0]],
        delayed: vec![(1.0, ndarray::array![[0.5]])],
        neutral: Vec::new(),
        b: ndarray::array![0.0],
    };
    let history = |_t: f64| (vec![1e300], vec![0.0]);
    for method in [Method::Rk4, Method::Exponential] {
        let settings = SimSettings {
            dt: 1e-3,
            stride: 10,
            method,
        };
        let e = simulate_from(
            &[Phase::of(tds.clone(), 1e5, Signal::Zero)],
            &history,
            &settings,
        )
        .unwrap_err();
        match e {
            SimulateError::Diverged { state, value, t } => {
                assert_eq!(state, 1);
                assert!(!value.is_finite());
                assert!((14.0..19.0).contains(&t), "{method:?}: t = {t}");
            }
            other => panic!("{method:?}: {other}"),
        }
    }
}

/// A neutral loop through its jumps, by the method of steps by hand: `y'(t) = 2 y'(t - 1)`
/// (`H = -2`) from the history `y = t^2 / 2`: `y' = 2 (t - 1)` on `[0, 1]` (a jump from 0 to
/// -2 at 0), `y' = 4 t - 8` on `[1, 2]` (the jump carried to 1), so `y(1) = -1`, `y(2) = -3`.
/// Piecewise quadratic: RK4 with the Hermite slopes is exact to rounding.
#[test]
fn a_neutral_loop_carries_its_derivative_jumps_exactly() {
    use analysis::simulate::{Phase, Signal, simulate_from};
    use ndarray::array;
    let p = Phase {
        until: 2.0,
        a0: array![[0.0]],
        delayed: vec![],
        neutral: vec![(1.0, array![[-2.0]])],
        b: array![0.0],
        input: Signal::Zero,
    };
    let settings = SimSettings {
        dt: 0.01,
        stride: 100,
        ..SimSettings::default()
    };
    let traj = simulate_from(
        std::slice::from_ref(&p),
        &|t| (vec![t * t / 2.0], vec![t]),
        &settings,
    )
    .unwrap();
    assert_eq!(traj.t.len(), 3);
    assert!((traj.y[1][0] + 1.0).abs() < 1e-12, "{:?}", traj.y);
    assert!((traj.y[2][0] + 3.0).abs() < 1e-12, "{:?}", traj.y);
    // the exponential scheme does not take it
    let exp = SimSettings {
        method: analysis::simulate::Method::Exponential,
        ..settings
    };
    let e = simulate_from(&[p], &|t| (vec![t * t / 2.0], vec![t]), &exp).unwrap_err();
    assert!(e.to_string().contains("rk4"), "{e}");
}

/// Exponential solutions `y = e^{lambda t}` (history and all): a retarded loop whose delay is
/// not a whole number of steps, and a neutral one, follow them to the scheme's order.
#[test]
fn delays_off_the_grid_and_neutral_terms_follow_exponential_solutions() {
    use analysis::simulate::{Phase, Signal, simulate_from};
    use ndarray::array;
    // y' = -y(t - 0.3): lambda = -e^{-0.3 lambda}, the real root by Newton
    let mut lambda: f64 = -1.0;
    for _ in 0..50 {
        let f = lambda + (-0.3 * lambda).exp();
        let df = 1.0 - 0.3 * (-0.3 * lambda).exp();
        lambda -= f / df;
    }
    let retarded = Phase {
        until: 4.2,
        a0: array![[0.0]],
        delayed: vec![(0.3, array![[-1.0]])],
        neutral: vec![],
        b: array![0.0],
        input: Signal::Zero,
    };
    // dt = 0.007: the delay is 42.857 steps, interpolated
    let settings = SimSettings {
        dt: 0.007,
        stride: 600,
        ..SimSettings::default()
    };
    let history = move |t: f64| (vec![(lambda * t).exp()], vec![lambda * (lambda * t).exp()]);
    let traj = simulate_from(&[retarded], &history, &settings).unwrap();
    let want = (lambda * 4.2).exp();
    let err = (traj.y.last().unwrap()[0] - want).abs() / want;
    assert!(err < 1e-9, "retarded off the grid: relative error {err:e}");
    // y' + 0.3 y'(t - 1) = a y with y = e^{-t}: a = -1 - 0.3 e
    let a = -1.0 - 0.3 * std::f64::consts::E;
    let neutral = Phase {
        until: 5.0,
        a0: array![[a]],
        delayed: vec![],
        neutral: vec![(1.0, array![[0.3]])],
        b: array![0.0],
        input: Signal::Zero,
    };
    let settings = SimSettings {
        dt: 1e-3,
        stride: 1000,
        ..SimSettings::default()
    };
    let history = |t: f64| (vec![(-t).exp()], vec![-(-t).exp()]);
    let traj = simulate_from(&[neutral], &history, &settings).unwrap();
    let err = (traj.y.last().unwrap()[0] - (-5.0f64).exp()).abs() / (-5.0f64).exp();
    assert!(err < 1e-9, "neutral: relative error {err:e}");
}
