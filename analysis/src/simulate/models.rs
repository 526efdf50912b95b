//! The paper's models as phases: the SDOF closed loop (1)+(10) and the 2-DOF absorber
//! (SPEC.md section 5).

use super::{Phase, Signal};
use crate::design::Design;
use crate::plant::Plant;
use crate::quasipoly::Quasipolynomial;
use ndarray::{Array1, Array2, array};

/// Experiment 1: the plant from rest under a constant force `step_force` on `[0, t_on)`; at
/// `t_on` the force is removed and the DR law of `design` switched on, its delay line holding the
/// real trajectory. State `(x, v)`.
pub fn sdof_experiment(design: &Design, step_force: f64, t_on: f64, t_end: f64) -> Vec<Phase> {
    let Plant { m, c, k } = design.plant;
    let b = array![0.0, 1.0 / m];
    vec![
        Phase {
            until: t_on,
            a0: array![[0.0, 1.0], [-k / m, -c / m]],
            delayed: Vec::new(),
            b: b.clone(),
            input: Signal::Constant { value: step_force },
        },
        Phase {
            until: t_end,
            a0: array![[0.0, 1.0], [-k / m, -(c + design.kd) / m]],
            delayed: vec![(
                design.h,
                array![[0.0, 0.0], [-design.g1 / m, -design.g2 / m]],
            )],
            b,
            input: Signal::Zero,
        },
    ]
}

/// Experiment 2's mechanics: a primary `(mp, cp, kp)` carrying the absorber `(ma, ca, ka)`
/// (the plant of `design`), driven by `F(t) = force sin(omega t)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AbsorberSetup {
    /// The primary structure (Table II).
    pub primary: Plant,
    /// Force amplitude, N.
    pub force: f64,
    /// Forcing frequency, rad/s.
    pub omega: f64,
    /// Switch-on time of the DR law, s (`None`: passive absorber throughout).
    pub t_on: Option<f64>,
    /// End of the experiment, s.
    pub t_end: f64,
}

/// Experiment 2: state `(xp, vp, xa, va)`,
/// `mp xp'' + cp xp' + kp xp + ka (xp - xa) = F(t)`, `ma xa'' + ca xa' - ka (xp - xa) = u(t)`,
/// `u = 0` before `t_on`, then the DR law of `design` on `xa`.
pub fn absorber_experiment(design: &Design, setup: &AbsorberSetup) -> Vec<Phase> {
    let Plant {
        m: mp,
        c: cp,
        k: kp,
    } = setup.primary;
    let Plant {
        m: ma,
        c: ca,
        k: ka,
    } = design.plant;
    let passive = |kd: f64| -> Array2<f64> {
        array![
            [0.0, 1.0, 0.0, 0.0],
            [-(kp + ka) / mp, -cp / mp, ka / mp, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [ka / ma, 0.0, -ka / ma, -(ca + kd) / ma]
        ]
    };
    let b: Array1<f64> = array![0.0, 1.0 / mp, 0.0, 0.0];
    let input = Signal::Sine {
        amplitude: setup.force,
        omega: setup.omega,
    };
    let mut phases = vec![Phase {
        until: setup.t_on.unwrap_or(setup.t_end),
        a0: passive(0.0),
        delayed: Vec::new(),
        b: b.clone(),
        input,
    }];
    if setup.t_on.is_some() {
        let mut lag = Array2::zeros((4, 4));
        lag[[3, 2]] = -design.g1 / ma;
        lag[[3, 3]] = -design.g2 / ma;
        phases.push(Phase {
            until: setup.t_end,
            a0: passive(design.kd),
            delayed: vec![(design.h, lag)],
            b,
            input,
        });
    }
    phases
}

/// The primary alone (no absorber attached) under `F(t) = force sin(omega t)`: state `(x, v)`.
pub fn primary_alone(primary: &Plant, force: f64, omega: f64, t_end: f64) -> Vec<Phase> {
    let Plant { m, c, k } = *primary;
    vec![Phase {
        until: t_end,
        a0: array![[0.0, 1.0], [-k / m, -c / m]],
        delayed: Vec::new(),
        b: array![0.0, 1.0 / m],
        input: Signal::Sine {
            amplitude: force,
            omega,
        },
    }]
}

/// The coupled loop's characteristic quasipolynomial (SPEC.md section 5) for `design` on
/// `primary`: see [`coupled_quasipolynomial`].
pub fn absorber_quasipolynomial(design: &Design, primary: &Plant) -> Quasipolynomial {
    coupled_quasipolynomial(primary, &design.plant, &design.law())
        .expect("finite coefficients of a validated design")
}

/// The coupled loop's characteristic quasipolynomial (SPEC.md section 5):
/// `(mp s^2 + cp s + kp + ka)(ma s^2 + (ca + kd) s + ka + (g1 + g2 s) e^{-h s}) - ka^2`
/// for the absorber `(ma, ca, ka)` with the DR law `law` on the primary `(mp, cp, kp)`.
pub fn coupled_quasipolynomial(
    primary: &Plant,
    absorber: &Plant,
    law: &crate::plant::DrLaw,
) -> Result<Quasipolynomial, crate::quasipoly::QuasipolyError> {
    let Plant {
        m: mp,
        c: cp,
        k: kp,
    } = *primary;
    let Plant {
        m: ma,
        c: ca,
        k: ka,
    } = *absorber;
    let p = [kp + ka, cp, mp];
    let a = [ka, ca + law.kd, ma];
    let g = [law.g1, law.g2];
    let mul = |x: &[f64], y: &[f64]| {
        let mut out = vec![0.0; x.len() + y.len() - 1];
        for (i, xi) in x.iter().enumerate() {
            for (j, yj) in y.iter().enumerate() {
                out[i + j] += xi * yj;
            }
        }
        out
    };
    let mut free = mul(&p, &a);
    free[0] -= ka * ka;
    Quasipolynomial::new(vec![0.0, law.h], vec![free, mul(&p, &g)])
}
