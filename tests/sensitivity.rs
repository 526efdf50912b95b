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
            let up = perturbed_root(&d, &s.parameter, s.value + step, &settings).unwrap().unwrap();
            let down = perturbed_root(&d, &s.parameter, s.value - step, &settings).unwrap().unwrap();
            let fd = (up - down) / (2.0 * step);
            let size = s.d_re.hypot(s.d_im);
            prop_assert!((fd.re - s.d_re).abs() <= 1e-5 * size, "{}: d Re {} vs fd {}", s.parameter, s.d_re, fd.re);
            prop_assert!((fd.im - s.d_im).abs() <= 1e-5 * size, "{}: d Im {} vs fd {}", s.parameter, s.d_im, fd.im);
            // a 1e-4 relative error along the sign of d Re moves the root to the right
            let dir = s.d_re.signum();
            prop_assume!(s.d_re.abs() * 1e-4 * s.value.abs() > 1e-12 * d.wd);
            let moved = perturbed_root(&d, &s.parameter, s.value * (1.0 + dir * 1e-4 * s.value.signum()), &settings)
                .unwrap()
                .unwrap();
            prop_assert!(moved.re > 0.0, "{}: Re s* = {:e} after a step along the derivative", s.parameter, moved.re);
        }
    }
}
