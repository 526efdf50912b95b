//! The exponential scheme (`docs/theory.md` (19)): exact propagation of the undelayed part over
//! a step, the delayed states and the input as cubic Hermite interpolants.

use super::{
    History, Phase, SimulateError, Trajectory, finite_sample, ring_buffers, ring_len, steps_in,
};
use crate::linalg::expm;
use ndarray::Array2;

/// The `Exponential` scheme on validated phases (`ends[i]`: the step at which phase `i` ends),
/// for a state of dimension `N` known at compile time (so the small products unroll).
///
/// Over a step, `y(t_k + s) = e^{A0 s} y_k + int_0^s e^{A0 (s - r)} g(t_k + r) dr` with
/// `g = sum_j A_j y(t - tau_j) + b f`, and `g` on the step is the cubic
/// `c0 + c1 r + c2 r^2 + c3 r^3` through its values and derivatives at both ends. So
/// `y_{k+1} = E0 y_k + sum_i i! E_{i+1} c_i`, with `E_0 = e^{A0 dt}` and
/// `E_{i+1} = int_0^dt e^{A0 (dt - r)} r^i / i! dr` the top blocks of the exponential of
/// `[[A0, I, 0, 0, 0], [0, 0, I, 0, 0], [0, 0, 0, I, 0], [0, 0, 0, 0, I], [0; 5]] dt`.
pub(super) fn exponential<const N: usize>(
    phases: &[Phase],
    history: History,
    ends: &[usize],
    total: usize,
    dt: f64,
    stride: usize,
) -> Result<Trajectory, SimulateError> {
    type Mat<const N: usize> = [[f64; N]; N]; // column-major: m[c][r]
    let ring = ring_len(phases, dt).expect("bounded by simulate_from");
    let (slots, mut y, mut fl, mut fr) = ring_buffers(ring, N);
    let get = |v: &[f64], k: usize| -> [f64; N] {
        let i = slots.at(k);
        std::array::from_fn(|c| v[i + c])
    };
    let put = |v: &mut [f64], k: usize, x: &[f64; N]| {
        let i = slots.at(k);
        v[i..i + N].copy_from_slice(x);
    };
    let mul = |m: &Mat<N>, x: &[f64; N], acc: &mut [f64; N]| {
        for c in 0..N {
            for r in 0..N {
                acc[r] += m[c][r] * x[c];
            }
        }
    };
    let samples = total / stride + 2;
    let mut out = Trajectory {
        t: Vec::with_capacity(samples),
        y: Vec::with_capacity(samples),
        dt,
    };
    let y0 = history(0.0).0;
    y[..N].copy_from_slice(&y0);
    out.t.push(0.0);
    out.y.push(y0);
    let mut k = 0usize;
    let inv_dt = 1.0 / dt;
    for (phase, &end) in phases.iter().zip(ends) {
        // E0..E4 from one exponential of the augmented matrix
        let big = 5 * N;
        let mut m = Array2::<f64>::zeros((big, big));
        for r in 0..N {
            for c in 0..N {
                m[[r, c]] = phase.a0[[r, c]] * dt;
            }
            for blk in 0..4 {
                m[[blk * N + r, (blk + 1) * N + r]] = dt;
            }
        }
        let e = expm(&m);
        let block = |i: usize, factor: f64| -> Mat<N> {
            std::array::from_fn(|c| std::array::from_fn(|r| factor * e[[r, i * N + c]]))
        };
        // the cubic's coefficients c2, c3 enter as 2! E3 c2 and 3! E4 c3
        let (e0, e1, e2, e3, e4) = (
            block(0, 1.0),
            block(1, 1.0),
            block(2, 1.0),
            block(3, 2.0),
            block(4, 6.0),
        );
        let columns = |a: &Array2<f64>| -> Mat<N> {
            std::array::from_fn(|c| std::array::from_fn(|r| a[[r, c]]))
        };
        let a0 = columns(&phase.a0);
        let lags: Vec<(usize, Mat<N>)> = phase
            .delayed
            .iter()
            .map(|(tau, a)| (steps_in(*tau, dt).expect("checked"), columns(a)))
            .collect();
        let b: [f64; N] = std::array::from_fn(|r| phase.b[r]);
        // g and g' at `node` from f, f' there; the delayed values from the interval after the
        // delayed node (right derivative) or before it (left derivative)
        let g_at = |y: &[f64],
                    fl: &[f64],
                    fr: &[f64],
                    node: usize,
                    from_right: bool,
                    (f, df): (f64, f64)| {
            let mut g: [f64; N] = std::array::from_fn(|r| b[r] * f);
            let mut dg: [f64; N] = std::array::from_fn(|r| b[r] * df);
            for (lag, a) in &lags {
                let lag = *lag;
                let (yd, d) = if node < lag || (node == lag && !from_right) {
                    // the history, up to t = 0 from the left
                    let (hy, hd) = history((node as f64 - lag as f64) * dt);
                    (
                        std::array::from_fn(|c| hy[c]),
                        std::array::from_fn(|c| hd[c]),
                    )
                } else {
                    (
                        get(y, node - lag),
                        get(if from_right { fr } else { fl }, node - lag),
                    )
                };
                mul(a, &yd, &mut g);
                mul(a, &d, &mut dg);
            }
            (g, dg)
        };
        let input = |node: usize| {
            let t = node as f64 * dt;
            (phase.input.at(t), phase.input.derivative_at(t))
        };
        // the derivative from the right at the phase's first node (a switch)
        let mut f_here = input(k);
        {
            let (mut d, _) = g_at(&y, &fl, &fr, k, true, f_here);
            mul(&a0, &get(&y, k), &mut d);
            put(&mut fr, k, &d);
            if k == 0 {
                put(&mut fl, 0, &d);
            }
        }
        while k < end {
            if k % 65_536 == 0 && crate::interrupt::requested() {
                return Err(SimulateError::Interrupted);
            }
            let f_next = input(k + 1);
            let (g0, dg0) = g_at(&y, &fl, &fr, k, true, f_here);
            let (g1, dg1) = g_at(&y, &fl, &fr, k + 1, false, f_next);
            let c2: [f64; N] = std::array::from_fn(|r| {
                (3.0 * (g1[r] - g0[r]) * inv_dt - 2.0 * dg0[r] - dg1[r]) * inv_dt
            });
            let c3: [f64; N] = std::array::from_fn(|r| {
                (2.0 * (g0[r] - g1[r]) * inv_dt + dg0[r] + dg1[r]) * inv_dt * inv_dt
            });
            let mut next = [0.0; N];
            mul(&e0, &get(&y, k), &mut next);
            mul(&e1, &g0, &mut next);
            mul(&e2, &dg0, &mut next);
            mul(&e3, &c2, &mut next);
            mul(&e4, &c3, &mut next);
            put(&mut y, k + 1, &next);
            // y' at the new node = A0 y + g (both sides, until a switch overrides)
            let mut d = g1;
            mul(&a0, &next, &mut d);
            put(&mut fl, k + 1, &d);
            put(&mut fr, k + 1, &d);
            f_here = f_next;
            k += 1;
            if k % stride == 0 || k == total {
                finite_sample(k as f64 * dt, &next)?;
                out.t.push(k as f64 * dt);
                out.y.push(next.to_vec());
            }
        }
    }
    Ok(out)
}
