//! The zero-level curves of a root map lie on Re q = 0 and Im q = 0 (closed forms).

use analysis::quasipoly::Quasipolynomial;
use analysis::roots::{Region, zero_levels};

#[test]
fn zero_levels_of_s2_plus_1_are_the_hyperbola_and_the_axes() {
    // q(x + iy) = x^2 - y^2 + 1 + 2 i x y
    let q = Quasipolynomial::new(vec![0.0], vec![vec![1.0, 0.0, 1.0]]).unwrap();
    let region = Region::new(-2.0, 2.0, -2.0, 2.0).unwrap();
    let step = 0.01;
    let z = zero_levels(&q, &region, step).unwrap();
    assert!(
        z.re.len() > 500 && z.im.len() > 500,
        "{} {}",
        z.re.len(),
        z.im.len()
    );
    // linear interpolation on a smooth level set: within step^2 of it (relative to |grad|)
    for s in &z.re {
        for (x, y) in [(s[0], s[1]), (s[2], s[3])] {
            let f = x * x - y * y + 1.0;
            let grad = 2.0 * x.hypot(y);
            assert!(
                f.abs() <= 2.0 * step * step + 1e-12 * grad,
                "Re q = {f} at ({x}, {y})"
            );
        }
    }
    for s in &z.im {
        for (x, y) in [(s[0], s[1]), (s[2], s[3])] {
            // on an axis: x = 0 or y = 0 to rounding
            assert!(
                x.abs().min(y.abs()) < 1e-9,
                "Im q = 0 segment at ({x}, {y})"
            );
        }
    }
    // the hyperbola x^2 - y^2 = -1 crosses x = 0 at y = +-1: the roots +-i
    assert!(
        z.re.iter()
            .any(|s| s[0].abs() < step && (s[1].abs() - 1.0).abs() < step)
    );
}
