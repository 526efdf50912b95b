//! Matrix time-delay systems as users write them (`docs/theory.md` section 12): TDS-CONTROL's
//! and tdcpy's layout `{A: [A0, A1, ...], hA: [0, h1, ...], H: [H1, ...], hH: [g1, ...]}` for
//! `x'(t) + sum_k H_k x'(t - hH_k) = sum_i A_i x(t - hA_i)`, or the mechanical form
//! `M q'' + C q' + K q = -sum_j (P_j q(t - tau_j) + V_j q'(t - tau_j))`, converted once into
//! [`Tds`] with the state `x = (q, q')`.

use super::Tds;
use super::descriptor::Descriptor;
use ndarray::{Array1, Array2};
use serde::{Deserialize, Serialize};

/// The largest state dimension accepted for the first-order determinant: it costs `n^3` per
/// evaluation (200 random states with two dense delays verify a 1 x 1 region in about 20 s on
/// 2 cores, a 200-state structure with one actuator its 205 roots in `[-30, 5] x [-500, 500]`
/// in 14 s); structures through their modes go to [`MAX_DOFS`] degrees of freedom.
pub const MAX_STATES: usize = 200;

/// The most delayed terms accepted.
pub const MAX_TERMS: usize = 100;

/// The most degrees of freedom a mechanical file may have when its roots are found through its
/// undamped modes ([`SystemSpec::to_second_order`], `docs/theory.md` 12.7): one symmetric
/// eigendecomposition (`n^3`, 0.2 s at 1,000 on 2 cores) and `n` operations per evaluation.
pub const MAX_DOFS: usize = 1000;

/// A matrix given as a list of rows.
pub type Rows = Vec<Vec<f64>>;

/// One delayed feedback term of the mechanical form: the force
/// `-(position q(t - delay) + velocity q'(t - delay))`, each matrix `n x n` and optional.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Feedback {
    /// The delay in s (0 for an undelayed term).
    pub delay: f64,
    /// The position gain matrix `P_j` (N/m).
    #[serde(default)]
    pub position: Option<Rows>,
    /// The velocity gain matrix `V_j` (N s/m).
    #[serde(default)]
    pub velocity: Option<Rows>,
    /// The acceleration gain matrix `A_j` (kg): a neutral term `M^-1 A_j q''(t - h_j)`, which
    /// needs a positive delay.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration: Option<Rows>,
}

/// A system file: either the first-order layout (`A`, `hA`, optionally `H`, `hH`, and `E` for
/// a descriptor system) or the mechanical one (`M`, `C`, `K`, `feedback`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemSpec {
    /// `A_i`, each `n x n`.
    #[serde(rename = "A", default, skip_serializing_if = "Option::is_none")]
    pub a: Option<Vec<Rows>>,
    /// The delays of the `A_i` (s, `>= 0`; a 0 delay is an undelayed term).
    #[serde(rename = "hA", default, skip_serializing_if = "Option::is_none")]
    pub ha: Option<Vec<f64>>,
    /// `H_k` of a neutral system.
    #[serde(rename = "H", default, skip_serializing_if = "Option::is_none")]
    pub h: Option<Vec<Rows>>,
    /// The delays of the `H_k` (s, `> 0`).
    #[serde(rename = "hH", default, skip_serializing_if = "Option::is_none")]
    pub hh: Option<Vec<f64>>,
    /// `E` of a descriptor system `E x' = ...` (first-order layout; absent: the identity),
    /// possibly singular (`docs/theory.md` 12.9).
    #[serde(rename = "E", default, skip_serializing_if = "Option::is_none")]
    pub e: Option<Rows>,
    /// Mass matrix of the mechanical form (kg), symmetric positive definite.
    #[serde(rename = "M", default, skip_serializing_if = "Option::is_none")]
    pub m: Option<Rows>,
    /// Damping matrix (N s/m).
    #[serde(rename = "C", default, skip_serializing_if = "Option::is_none")]
    pub c: Option<Rows>,
    /// Stiffness matrix (N/m).
    #[serde(rename = "K", default, skip_serializing_if = "Option::is_none")]
    pub k: Option<Rows>,
    /// Delayed feedback terms of the mechanical form.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub feedback: Vec<Feedback>,
    /// Where an external force `f(t)` enters the mechanical form: `M q'' + ... = input f(t)`
    /// (length `n`; default none). It becomes the input vector `b = (0, M^-1 input)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input: Option<Vec<f64>>,
}

/// What is wrong with a system file, naming the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SystemError {
    /// Neither layout, or parts of both.
    #[error(
        "a system needs either A and hA (with optional H and hH) or M, C and K (with optional feedback), not {0}"
    )]
    Layout(&'static str),
    /// A matrix is not square or not of the system's size.
    #[error("{field}: expected a {n} x {n} matrix, got {got}")]
    Shape {
        /// The field, e.g. `A[2]`.
        field: String,
        /// The system's dimension.
        n: usize,
        /// What was given.
        got: String,
    },
    /// A list of matrices and its list of delays differ in length.
    #[error("{matrices} has {m} matrices but {delays} has {d} delays")]
    Lengths {
        /// `A` or `H`.
        matrices: &'static str,
        /// Its length.
        m: usize,
        /// `hA` or `hH`.
        delays: &'static str,
        /// Its length.
        d: usize,
    },
    /// A number is NaN, infinite or out of its bound.
    #[error("{field} = {value}: {bound}")]
    Value {
        /// The field.
        field: String,
        /// The value given.
        value: f64,
        /// The bound it breaks.
        bound: &'static str,
    },
    /// Too large to compute with.
    #[error("{what} = {got} is above the limit {limit}")]
    TooLarge {
        /// States or terms.
        what: &'static str,
        /// Given.
        got: usize,
        /// The limit.
        limit: usize,
    },
    /// No state at all (empty matrices).
    #[error("{field} is empty: a system needs at least one state")]
    Empty {
        /// `A[0]` or `M`.
        field: &'static str,
    },
    /// The mass matrix cannot be inverted (not positive definite).
    #[error("M is not symmetric positive definite")]
    Mass,
    /// A mechanical file too large for the first-order determinant that the modal form
    /// (`docs/theory.md` 12.7) cannot take.
    #[error(
        "states = {states} is above the limit {limit} of the first-order determinant, and the modal form does not apply: {why}"
    )]
    NotModal {
        /// `2 n`.
        states: usize,
        /// [`MAX_STATES`].
        limit: usize,
        /// Why the modal form does not apply.
        why: String,
    },
    /// A descriptor system (`E` not the identity) where a state-space form is needed.
    #[error(
        "E is not the identity: a descriptor system has no state-space form (drtk roots --tds and drtk stability --tds take it)"
    )]
    NotStateSpace,
    /// A descriptor system whose determinant does not give a characteristic function.
    #[error("det(s E - A(s)): {0}")]
    Determinant(String),
    /// An input-output system's `E` and `H` outside what its norm can bound.
    #[error("E and H: {0}")]
    Pencil(String),
}

/// The `n x n` matrix `rows`, finite with `|x|` 0 or in `[1e-100, 1e100]`, or the error naming
/// `field`.
pub(crate) fn matrix(field: &str, rows: &Rows, n: usize) -> Result<Array2<f64>, SystemError> {
    let shape = || {
        let widths: Vec<String> = rows.iter().map(|r| r.len().to_string()).collect();
        format!("{} rows of lengths [{}]", rows.len(), widths.join(", "))
    };
    if rows.len() != n || rows.iter().any(|r| r.len() != n) {
        return Err(SystemError::Shape {
            field: field.to_string(),
            n,
            got: shape(),
        });
    }
    for (i, r) in rows.iter().enumerate() {
        for (j, &x) in r.iter().enumerate() {
            // subnormal and vanishing entries carry no information but make every product
            // of the roots' bounds underflow: the range is symmetric, as for the largest
            if !x.is_finite() || x.abs() > 1e100 || (x != 0.0 && x.abs() < 1e-100) {
                return Err(SystemError::Value {
                    field: format!("{field}[{i}][{j}]"),
                    value: x,
                    bound: "must be finite, 0 or 1e-100 <= |x| <= 1e100",
                });
            }
        }
    }
    Ok(Array2::from_shape_fn((n, n), |(i, j)| rows[i][j]))
}

fn delay(field: String, x: f64, positive: bool) -> Result<f64, SystemError> {
    let ok = x.is_finite() && x <= 1e6 && if positive { x > 0.0 } else { x >= 0.0 };
    if ok {
        Ok(x)
    } else {
        Err(SystemError::Value {
            field,
            value: x,
            bound: if positive {
                "a delay must be finite, 0 < h <= 1e6"
            } else {
                "a delay must be finite, 0 <= h <= 1e6"
            },
        })
    }
}

/// Adds `(delay, matrix)` to a list of delayed terms, merging equal delays.
fn push_term(terms: &mut Vec<(f64, Array2<f64>)>, h: f64, a: Array2<f64>) {
    // the same delay written twice is the same number: exact comparison is the intent
    #[allow(clippy::float_cmp)]
    match terms.iter_mut().find(|(d, _)| *d == h) {
        Some((_, m)) => *m += &a,
        None => terms.push((h, a)),
    }
}

impl SystemSpec {
    /// The validated system: square matrices of one size, finite entries, delays `>= 0`
    /// (`> 0` for the neutral terms), at most [`MAX_STATES`] states and [`MAX_TERMS`] terms.
    /// Undelayed `A_i` are summed into
    /// `A0`; equal delays are merged; terms keep the file's order otherwise. The result has no
    /// input (`b = 0`).
    pub fn to_tds(&self) -> Result<Tds, SystemError> {
        if self.to_descriptor()?.is_some() {
            return Err(SystemError::NotStateSpace);
        }
        self.state_space()
    }

    /// The descriptor system of a file with an `E` other than the identity (validated as
    /// [`to_tds`](Self::to_tds) validates the rest, and by [`Descriptor::validate`]); `None`
    /// without `E` or with `E = I`.
    pub fn to_descriptor(&self) -> Result<Option<Descriptor>, SystemError> {
        let Some(rows) = &self.e else {
            return Ok(None);
        };
        if self.is_mechanical() {
            return Err(SystemError::Layout(
                "E with M, C, K (E belongs to the A form)",
            ));
        }
        let terms = self.state_space()?;
        let n = terms.dimension();
        let e = matrix("E", rows, n)?;
        if e == Array2::<f64>::eye(n) {
            return Ok(None);
        }
        let d = Descriptor { e, terms };
        d.validate()?;
        Ok(Some(d))
    }

    /// The state-space form of either layout, `E` aside.
    fn state_space(&self) -> Result<Tds, SystemError> {
        let first_order = self.a.is_some() || self.ha.is_some();
        let mechanical = self.m.is_some() || self.c.is_some() || self.k.is_some();
        match (first_order, mechanical) {
            (true, false) => self.first_order(),
            (false, true) => self.mechanical(),
            (true, true) => Err(SystemError::Layout("both")),
            (false, false) => Err(SystemError::Layout("neither")),
        }
    }

    fn first_order(&self) -> Result<Tds, SystemError> {
        if self.input.is_some() {
            return Err(SystemError::Layout(
                "input with A (input belongs to the M, C, K form)",
            ));
        }
        if !self.feedback.is_empty() {
            return Err(SystemError::Layout(
                "feedback with A (feedback belongs to the M, C, K form)",
            ));
        }
        let (Some(a), Some(ha)) = (&self.a, &self.ha) else {
            return Err(SystemError::Layout("A without hA or hA without A"));
        };
        let (h, hh) = (
            self.h.clone().unwrap_or_default(),
            self.hh.clone().unwrap_or_default(),
        );
        if a.len() != ha.len() {
            return Err(SystemError::Lengths {
                matrices: "A",
                m: a.len(),
                delays: "hA",
                d: ha.len(),
            });
        }
        if h.len() != hh.len() {
            return Err(SystemError::Lengths {
                matrices: "H",
                m: h.len(),
                delays: "hH",
                d: hh.len(),
            });
        }
        if a.is_empty() {
            return Err(SystemError::Layout("an empty A"));
        }
        // the delay-free A_i (hA_i = 0) merge into A0: what is limited is the delayed terms
        let delayed = ha.iter().filter(|&&d| d != 0.0).count() + h.len();
        if delayed > MAX_TERMS {
            return Err(SystemError::TooLarge {
                what: "delayed terms (A_i with hA_i != 0, and H_k)",
                got: delayed,
                limit: MAX_TERMS,
            });
        }
        let n = a[0].len();
        if n == 0 {
            return Err(SystemError::Empty { field: "A[0]" });
        }
        if n > MAX_STATES {
            return Err(SystemError::TooLarge {
                what: "states",
                got: n,
                limit: MAX_STATES,
            });
        }
        let mut a0 = Array2::zeros((n, n));
        let mut delayed = Vec::new();
        for (i, (m, &d)) in a.iter().zip(ha).enumerate() {
            let m = matrix(&format!("A[{i}]"), m, n)?;
            let d = delay(format!("hA[{i}]"), d, false)?;
            if d == 0.0 {
                a0 += &m;
            } else {
                push_term(&mut delayed, d, m);
            }
        }
        let mut neutral = Vec::new();
        for (k, (m, &d)) in h.iter().zip(&hh).enumerate() {
            let m = matrix(&format!("H[{k}]"), m, n)?;
            let d = delay(format!("hH[{k}]"), d, true)?;
            push_term(&mut neutral, d, m);
        }
        Ok(Tds {
            a0,
            delayed,
            neutral,
            b: Array1::zeros(n),
        })
    }

    fn mechanical(&self) -> Result<Tds, SystemError> {
        let sys = self.to_second_order()?;
        let n = sys.dofs();
        if 2 * n > MAX_STATES {
            return Err(SystemError::TooLarge {
                what: "states",
                got: 2 * n,
                limit: MAX_STATES,
            });
        }
        let mass = MassSolver::new(&sys.m).ok_or(SystemError::Mass)?;
        // x = (q, q'): x' = [[0, I], [-M^-1 K, -M^-1 C]] x + delayed [[0, 0], [-M^-1 P, -M^-1 V]]
        let block = |p: Option<&Array2<f64>>, v: Option<&Array2<f64>>, identity: bool| {
            let mut out = Array2::zeros((2 * n, 2 * n));
            for i in 0..n {
                if identity {
                    out[[i, n + i]] = 1.0;
                }
            }
            if let Some(p) = p {
                let mp = mass.solve(p);
                out.slice_mut(ndarray::s![n.., ..n]).assign(&(-mp));
            }
            if let Some(v) = v {
                let mv = mass.solve(v);
                out.slice_mut(ndarray::s![n.., n..]).assign(&(-mv));
            }
            out
        };
        let mut a0 = block(Some(&sys.k), Some(&sys.c), true);
        let mut delayed = Vec::new();
        let mut neutral = Vec::new();
        for f in &sys.feedback {
            let term = block(f.position.as_ref(), f.velocity.as_ref(), false);
            if f.delay == 0.0 {
                a0 += &term;
            } else {
                push_term(&mut delayed, f.delay, term);
            }
            if let Some(a) = &f.acceleration {
                // M q'' + ... = -A q''(t - h): q'' + M^-1 A q''(t - h) = ..., TDS-CONTROL's
                // x' + H x'(t - h) with H = [[0, 0], [0, M^-1 A]] (h > 0: to_second_order)
                let mut h = Array2::zeros((2 * n, 2 * n));
                h.slice_mut(ndarray::s![n.., n..]).assign(&mass.solve(a));
                push_term(&mut neutral, f.delay, h);
            }
        }
        let mut b = Array1::zeros(2 * n);
        if let Some(input) = &self.input {
            if input.len() != n {
                return Err(SystemError::Shape {
                    field: "input".into(),
                    n,
                    got: format!("a vector of length {}", input.len()),
                });
            }
            let f = Array2::from_shape_fn((n, 1), |(i, _)| input[i]);
            for (i, &x) in input.iter().enumerate() {
                if !x.is_finite() || x.abs() > 1e100 {
                    return Err(SystemError::Value {
                        field: format!("input[{i}]"),
                        value: x,
                        bound: "must be finite, |x| <= 1e100",
                    });
                }
            }
            let mf = mass.solve(&f);
            for i in 0..n {
                b[n + i] = mf[[i, 0]];
            }
        }
        Ok(Tds {
            a0,
            delayed,
            neutral,
            b,
        })
    }
}

/// The mechanical form kept in second order (`docs/theory.md` 12.7): `Q(s) = M s^2 + C s + K
/// + sum_j e^{-s tau_j} (P_j + s V_j + s^2 A_j)`, whose zeros are the roots of the first-order
/// system [`SystemSpec::to_tds`] builds.
#[derive(Debug, Clone, PartialEq)]
pub struct SecondOrderSystem {
    /// Mass (symmetric positive definite), damping and stiffness, `n x n`.
    pub m: Array2<f64>,
    /// Damping.
    pub c: Array2<f64>,
    /// Stiffness.
    pub k: Array2<f64>,
    /// The feedback terms, in the file's order.
    pub feedback: Vec<DelayedForce>,
}

/// One feedback term of [`SecondOrderSystem`]; absent matrices are zero.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayedForce {
    /// `tau_j` (s, `>= 0`).
    pub delay: f64,
    /// `P_j`.
    pub position: Option<Array2<f64>>,
    /// `V_j`.
    pub velocity: Option<Array2<f64>>,
    /// `A_j` (a neutral term).
    pub acceleration: Option<Array2<f64>>,
}

impl SecondOrderSystem {
    /// Degrees of freedom (the first-order state has twice as many).
    pub fn dofs(&self) -> usize {
        self.m.nrows()
    }
}

impl SystemSpec {
    /// Whether the file is in the mechanical form (`M`, `C`, `K`).
    pub fn is_mechanical(&self) -> bool {
        self.m.is_some() || self.c.is_some() || self.k.is_some()
    }

    /// The mechanical form as written, validated as [`SystemSpec::to_tds`] validates it but
    /// with up to [`MAX_DOFS`] degrees of freedom (no first-order matrices are formed).
    pub fn to_second_order(&self) -> Result<SecondOrderSystem, SystemError> {
        if self.a.is_some() || self.ha.is_some() {
            return Err(SystemError::Layout("both"));
        }
        if self.h.is_some() || self.hh.is_some() {
            return Err(SystemError::Layout("H or hH with M, C, K"));
        }
        let (Some(m), Some(c), Some(k)) = (&self.m, &self.c, &self.k) else {
            return Err(SystemError::Layout("M, C and K incomplete"));
        };
        if self.feedback.len() > MAX_TERMS {
            return Err(SystemError::TooLarge {
                what: "feedback terms",
                got: self.feedback.len(),
                limit: MAX_TERMS,
            });
        }
        let n = m.len();
        if n == 0 {
            return Err(SystemError::Empty { field: "M" });
        }
        if n > MAX_DOFS {
            return Err(SystemError::TooLarge {
                what: "degrees of freedom (rows of M)",
                got: n,
                limit: MAX_DOFS,
            });
        }
        let (m, c, k) = (matrix("M", m, n)?, matrix("C", c, n)?, matrix("K", k, n)?);
        MassSolver::new(&m).ok_or(SystemError::Mass)?;
        let mut feedback = Vec::with_capacity(self.feedback.len());
        for (j, f) in self.feedback.iter().enumerate() {
            let read = |name: &str, r: &Option<Rows>| {
                r.as_ref()
                    .map(|r| matrix(&format!("feedback[{j}].{name}"), r, n))
                    .transpose()
            };
            let force = DelayedForce {
                delay: delay(format!("feedback[{j}].delay"), f.delay, false)?,
                position: read("position", &f.position)?,
                velocity: read("velocity", &f.velocity)?,
                acceleration: read("acceleration", &f.acceleration)?,
            };
            if force.acceleration.is_some() && force.delay == 0.0 {
                return Err(SystemError::Value {
                    field: format!("feedback[{j}].delay"),
                    value: 0.0,
                    bound: "an acceleration term needs a delay > 0 (undelayed, it is mass)",
                });
            }
            feedback.push(force);
        }
        Ok(SecondOrderSystem { m, c, k, feedback })
    }
}

/// `M^{-1} X` for the mass matrix: a division per row when `M` is diagonal (exact, as the
/// scalar models divide by `m`), else a Cholesky solve (faer).
enum MassSolver {
    Diagonal(Vec<f64>),
    Cholesky(faer::linalg::solvers::Llt<f64>),
}

impl MassSolver {
    /// `None` unless `M` is symmetric (to `1e-12` of its largest entry) positive definite.
    fn new(m: &Array2<f64>) -> Option<Self> {
        let n = m.nrows();
        let scale = m.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let mut diagonal = true;
        for i in 0..n {
            for j in 0..i {
                if (m[[i, j]] - m[[j, i]]).abs() > 1e-12 * scale {
                    return None;
                }
                diagonal &= m[[i, j]] == 0.0 && m[[j, i]] == 0.0;
            }
        }
        if diagonal {
            let d: Vec<f64> = (0..n).map(|i| m[[i, i]]).collect();
            return d.iter().all(|&x| x > 0.0).then_some(Self::Diagonal(d));
        }
        let fm = faer::Mat::<f64>::from_fn(n, n, |i, j| m[[i, j]]);
        fm.llt(faer::Side::Lower).ok().map(Self::Cholesky)
    }

    fn solve(&self, x: &Array2<f64>) -> Array2<f64> {
        match self {
            Self::Diagonal(d) => Array2::from_shape_fn(x.dim(), |(i, j)| x[[i, j]] / d[i]),
            Self::Cholesky(llt) => {
                use faer::linalg::solvers::Solve;
                let (r, c) = x.dim();
                let b = faer::Mat::<f64>::from_fn(r, c, |i, j| x[[i, j]]);
                let y = llt.solve(&b);
                Array2::from_shape_fn((r, c), |(i, j)| y[(i, j)])
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)]
mod tests {
    use super::*;

    fn spec(text: &str) -> SystemSpec {
        serde_json::from_str(text).unwrap()
    }

    #[test]
    fn merges_undelayed_and_equal_delays() {
        let t = spec(r#"{"A": [[[1]], [[2]], [[3]], [[4]]], "hA": [0, 1, 0, 1]}"#)
            .to_tds()
            .unwrap();
        assert_eq!(t.a0[[0, 0]], 4.0);
        assert_eq!(t.delayed, vec![(1.0, Array2::from_elem((1, 1), 6.0))]);
    }

    #[test]
    fn names_the_bad_field() {
        let e = spec(r#"{"A": [[[1, 0], [0, 1]], [[1, 0]]], "hA": [0, 1]}"#)
            .to_tds()
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "A[1]: expected a 2 x 2 matrix, got 1 rows of lengths [2]"
        );
        let e = spec(r#"{"A": [[[1]]], "hA": [-1]}"#).to_tds().unwrap_err();
        assert!(e.to_string().starts_with("hA[0] = -1"), "{e}");
        let e = spec(r#"{"A": [[[1]]], "hA": [0], "H": [[[0.5]]], "hH": [0]}"#)
            .to_tds()
            .unwrap_err();
        assert!(e.to_string().starts_with("hH[0] = 0"), "{e}");
    }

    /// `MAX_TERMS` delayed terms besides `A0` are accepted (the documented maximum), one more
    /// is refused naming the delayed terms.
    #[test]
    fn the_delayed_terms_are_counted_without_a0() {
        let terms = |k: usize| SystemSpec {
            a: Some(vec![vec![vec![-5.0]]; k + 1]),
            ha: Some((0..=k).map(|i| 0.01 * i as f64).collect()),
            ..SystemSpec::default()
        };
        assert!(terms(MAX_TERMS).to_tds().is_ok());
        let e = terms(MAX_TERMS + 1).to_tds().unwrap_err().to_string();
        assert!(
            e.starts_with("delayed terms (A_i with hA_i != 0, and H_k) = 101"),
            "{e}"
        );
    }

    /// Dense delayed terms on every row are accepted up to `MAX_STATES` (200 random states with
    /// two dense delays verify a 1 x 1 region in about 20 s), and so is a structure of
    /// `MAX_STATES` states with one delayed actuator row.
    #[test]
    fn dense_delayed_terms_are_accepted_up_to_the_state_limit() {
        let dense = |n: usize| SystemSpec {
            a: Some(vec![vec![vec![0.5; n]; n], vec![vec![0.1; n]; n]]),
            ha: Some(vec![0.0, 1.0]),
            ..SystemSpec::default()
        };
        assert_eq!(dense(MAX_STATES).to_tds().unwrap().dimension(), MAX_STATES);
        assert!(dense(MAX_STATES + 1).to_tds().is_err());
        let n = MAX_STATES / 2;
        let diagonal = |x: f64| -> Rows {
            (0..n)
                .map(|i| (0..n).map(|j| if i == j { x } else { 0.0 }).collect())
                .collect()
        };
        let mut p = vec![vec![0.0; n]; n];
        p[n - 1][n - 1] = 3.0;
        let structure = SystemSpec {
            m: Some(diagonal(1.0)),
            c: Some(diagonal(0.1)),
            k: Some(diagonal(4.0)),
            feedback: vec![Feedback {
                delay: 0.1,
                position: Some(p),
                velocity: None,
                acceleration: None,
            }],
            ..SystemSpec::default()
        };
        assert_eq!(structure.to_tds().unwrap().dimension(), MAX_STATES);
    }

    #[test]
    fn mechanical_form_is_the_state_space_form() {
        // 2 q'' + 3 q' + 5 q = -(7 q(t - 0.1) + 11 q'(t - 0.1))
        let t = spec(
            r#"{"M": [[2]], "C": [[3]], "K": [[5]],
                "feedback": [{"delay": 0.1, "position": [[7]], "velocity": [[11]]}]}"#,
        )
        .to_tds()
        .unwrap();
        assert_eq!(t.a0, ndarray::array![[0.0, 1.0], [-2.5, -1.5]]);
        assert_eq!(
            t.delayed,
            vec![(0.1, ndarray::array![[0.0, 0.0], [-3.5, -5.5]])]
        );
        let e = spec(r#"{"M": [[-1]], "C": [[0]], "K": [[1]]}"#)
            .to_tds()
            .unwrap_err();
        assert_eq!(e, SystemError::Mass);
    }
}
