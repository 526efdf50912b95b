//! The coupled loop of experiment 2 (`docs/theory.md` (12)).

use crate::plant::{DrLaw, Plant};
use crate::quasipoly::{QuasipolyError, Quasipolynomial};

/// The coupled loop's characteristic quasipolynomial (`docs/theory.md` (12)):
/// `(mp s^2 + cp s + kp + ka)(ma s^2 + (ca + kd) s + ka + (g1 + g2 s) e^{-h s}) - ka^2`
/// for the absorber `(ma, ca, ka)` with the DR law `law` on the primary `(mp, cp, kp)`.
pub fn coupled_quasipolynomial(
    primary: &Plant,
    absorber: &Plant,
    law: &DrLaw,
) -> Result<Quasipolynomial, QuasipolyError> {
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
