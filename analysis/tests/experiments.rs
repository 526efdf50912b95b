//! The paper's scenarios as one pipeline (`simulate::run_experiment`, `sampled::sampled_experiment`):
//! their columns against independent recomputations (the law on the stored samples, the forcing
//! in closed form, the sampled model's own trajectory) and their typed refusals.

use analysis::design::{Design, DesignInput, design};
use analysis::plant::Plant;
use analysis::sampled::{SampledLoop, VelocityEstimate, sampled_experiment, simulate_sampled};
use analysis::simulate::{
    Experiment, Scenario, SimSettings, SimulateError, run_experiment, summary_window,
};

fn paper_design() -> Design {
    design(
        &Plant::new(1.861, 2.495, 355.6).unwrap(),
        &DesignInput::new(0.012, 13.823),
    )
    .unwrap()
}

fn table_ii() -> Plant {
    Plant::new(2.793, 4.325, 763.8).unwrap()
}

fn experiment(scenario: Scenario, t_end: f64) -> Experiment {
    Experiment {
        scenario,
        force: if scenario == Scenario::Sdof { 5.0 } else { 4.0 },
        t_on: if scenario == Scenario::Sdof { 3.0 } else { 1.0 },
        t_end,
        primary: Some(table_ii()),
    }
}

#[test]
fn the_control_column_is_the_law_on_the_samples_h_earlier() {
    let d = paper_design();
    let settings = SimSettings::default();
    let lag = (d.h / (settings.dt * settings.stride as f64)).round() as usize;
    assert_eq!(lag, 12, "dt 1e-4 and stride 10: h is 12 rows");
    for scenario in [Scenario::Sdof, Scenario::Absorber] {
        let run = run_experiment(&d, &experiment(scenario, 4.0), &settings).unwrap();
        assert_eq!(run.columns, scenario.columns());
        let (x, v, u) = if scenario == Scenario::Sdof {
            (1, 2, 4)
        } else {
            (3, 4, 6)
        };
        let t_on = experiment(scenario, 4.0).t_on;
        let mut checked = 0;
        for (i, r) in run.rows.iter().enumerate() {
            let law = if r[0] < t_on - 1e-12 {
                0.0
            } else {
                let old = &run.rows[i - lag];
                -d.g1 * old[x] - d.g2 * old[v] - d.kd * r[v]
            };
            assert!(
                (r[u] - law).abs() <= 1e-12 * law.abs().max(1e-300),
                "{scenario} t = {}: {} {} {:?} {:?}",
                r[0],
                r[u],
                law,
                &run.rows[i - 1],
                r
            );
            checked += usize::from(law != 0.0);
        }
        assert!(checked > 1000, "{scenario}: {checked} rows with the law on");
    }
}

#[test]
fn forcing_columns_are_the_step_and_the_sine() {
    let d = paper_design();
    let settings = SimSettings::default();
    let sdof = run_experiment(&d, &experiment(Scenario::Sdof, 4.0), &settings).unwrap();
    for r in &sdof.rows {
        assert_eq!(
            r[3].to_bits(),
            if r[0] < 3.0 { 5.0f64 } else { 0.0 }.to_bits()
        );
    }
    let passive = run_experiment(&d, &experiment(Scenario::Passive, 2.0), &settings).unwrap();
    for r in &passive.rows {
        assert!((r[5] - 4.0 * (13.823 * r[0]).sin()).abs() <= 1e-15);
        assert_eq!(r[6].to_bits(), 0.0f64.to_bits());
    }
    let primary = run_experiment(&d, &experiment(Scenario::Primary, 2.0), &settings).unwrap();
    assert_eq!(primary.columns, ["t", "x", "v", "f"]);
    assert_eq!(primary.rows[0].len(), 4);
    // the window: the last 40 %, after the switch-on
    assert_eq!(
        sdof.window.map(f64::to_bits),
        [3.0f64, 4.0].map(f64::to_bits)
    );
    assert_eq!(
        summary_window(false, 1.0, 10.0).map(f64::to_bits),
        [6.0f64, 10.0].map(f64::to_bits)
    );
}

#[test]
fn the_sampled_run_is_the_sampled_model_as_columns() {
    let d = paper_design();
    let lp =
        SampledLoop::for_design(&d, 1e-3, VelocityEstimate::Filtered { cutoff_hz: 100.0 }).unwrap();
    let e = experiment(Scenario::Sdof, 6.0);
    let run = sampled_experiment(&d, &lp, &e).unwrap();
    let traj = simulate_sampled(&d, &lp, e.force, e.t_on, e.t_end).unwrap();
    assert_eq!(run.columns, ["t", "x", "v", "u"]);
    assert_eq!(run.rows.len(), traj.t.len());
    for (r, (t, y)) in run.rows.iter().zip(traj.t.iter().zip(&traj.y)) {
        assert_eq!(
            [r[0], r[1], r[2], r[3]].map(f64::to_bits),
            [*t, y[0], y[1], y[2]].map(f64::to_bits)
        );
    }
    // the oscillation after the switch-on turns at the sampled loop's designed pair
    let o = run.oscillation.expect("an oscillation");
    let pair = analysis::sampled::sampled_pair(&d, &lp).unwrap();
    assert!(
        (o.omega - pair.omega).abs() < 1e-3,
        "{} {}",
        o.omega,
        pair.omega
    );
    assert!(matches!(
        sampled_experiment(&d, &lp, &experiment(Scenario::Absorber, 6.0)),
        Err(SimulateError::NotSampled {
            scenario: "absorber"
        })
    ));
}

#[test]
fn refusals_are_typed_and_name_the_setting() {
    let d = paper_design();
    let bad_stride = SimSettings {
        stride: 7,
        ..SimSettings::default()
    };
    let e = run_experiment(&d, &experiment(Scenario::Sdof, 4.0), &bad_stride).unwrap_err();
    assert!(
        matches!(e, SimulateError::ControlOffGrid { name: "stride", .. }),
        "{e}"
    );
    assert!(e.to_string().starts_with("stride = 7: "), "{e}");
    let no_primary = Experiment {
        primary: None,
        ..experiment(Scenario::Absorber, 4.0)
    };
    assert!(matches!(
        run_experiment(&d, &no_primary, &SimSettings::default()),
        Err(SimulateError::MissingPrimary {
            scenario: "absorber"
        })
    ));
    let huge = Experiment {
        force: f64::INFINITY,
        ..experiment(Scenario::Sdof, 4.0)
    };
    assert!(matches!(
        run_experiment(&d, &huge, &SimSettings::default()),
        Err(SimulateError::Parameter(_))
    ));
    // names round-trip, unknown ones are refused with the list
    for s in Scenario::ALL {
        assert_eq!(s.name().parse::<Scenario>().unwrap(), s);
    }
    assert!(
        "nope"
            .parse::<Scenario>()
            .unwrap_err()
            .contains("sdof, absorber, passive, primary")
    );
}

#[test]
fn the_other_laws_sustain_the_designed_oscillation_in_their_runs() {
    use analysis::laws::{LawSpec, design_law};
    use analysis::roots::RootSettings;
    let plant = Plant::new(1.861, 2.495, 355.6).unwrap();
    for spec in [LawSpec::Acceleration, LawSpec::Distributed { window: 0.01 }] {
        let d = design_law(&plant, spec, 13.823, 5, &RootSettings::default()).unwrap();
        let run = d
            .law
            .run_experiment(
                &plant,
                13.823,
                &experiment(Scenario::Sdof, 12.0),
                &SimSettings::default(),
            )
            .unwrap();
        assert_eq!(run.columns, ["t", "x", "v", "f"]);
        let o = run.oscillation.expect("an oscillation");
        // the designed pair on the axis: no growth, the designed frequency (section 14)
        assert!(
            o.growth_rate.abs() < 1e-3,
            "{spec:?}: growth {}",
            o.growth_rate
        );
        assert!((o.omega - 13.823).abs() < 1e-3, "{spec:?}: {}", o.omega);
        let passive = d.law.run_experiment(
            &plant,
            13.823,
            &experiment(Scenario::Passive, 2.0),
            &SimSettings::default(),
        );
        assert!(matches!(
            passive,
            Err(SimulateError::NoLaw {
                scenario: "passive"
            })
        ));
    }
}
