//! The structure file (`[structure]` and `[design]`) and the validated structure it describes
//! (`docs/theory.md` section 13.1).

use crate::model::{MAX_STATES, Rows, SystemError, SystemSpec, Tds};
use crate::plant::Plant;
use ndarray::{Array1, Array2};
use serde::{Deserialize, Serialize};

/// The most coordinates a structure may have (its state has twice as many).
pub const MAX_COORDINATES: usize = MAX_STATES / 2;

/// A structure file: the mechanics and, optionally, the design asked for.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StructureFile {
    /// The mechanics, actuator, disturbance, sensor and target.
    pub structure: StructureSpec,
    /// Frequency and law (command-line flags override them).
    #[serde(default)]
    pub design: DesignSpec,
}

/// A coordinate or a combination of coordinates: `2` is coordinate 2 (0-based), `[0, -1, 1]`
/// the vector itself (e.g. a relative displacement `q2 - q1`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Coordinates {
    /// The unit vector of one coordinate.
    Index(usize),
    /// A vector of length `n`.
    Vector(Vec<f64>),
}

/// The absorber of the chain form: a mass on spring and damper hung on mass `host`; it becomes
/// the last coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AbsorberSpec {
    /// Absorber mass, kg (also `ma`).
    #[serde(alias = "ma")]
    pub m: f64,
    /// Damping between absorber and host, N s/m (also `ca`).
    #[serde(default, alias = "ca")]
    pub c: f64,
    /// Spring between absorber and host, N/m (also `ka`).
    #[serde(alias = "ka")]
    pub k: f64,
    /// The chain mass it hangs on (0-based; also `on` or `mass`).
    #[serde(alias = "on", alias = "mass")]
    pub host: usize,
}

/// `[structure]`: either the matrices `M`, `C`, `K`, or a chain `masses`, `springs`, `dampers`
/// (spring and damper `i` join mass `i` to mass `i - 1`, the first to the wall) with an
/// optional `absorber`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StructureSpec {
    /// Mass matrix, kg (symmetric positive definite).
    #[serde(rename = "M", default, skip_serializing_if = "Option::is_none")]
    pub m: Option<Rows>,
    /// Damping matrix, N s/m (symmetric positive semidefinite).
    #[serde(rename = "C", default, skip_serializing_if = "Option::is_none")]
    pub c: Option<Rows>,
    /// Stiffness matrix, N/m (symmetric positive semidefinite).
    #[serde(rename = "K", default, skip_serializing_if = "Option::is_none")]
    pub k: Option<Rows>,
    /// Chain masses, kg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub masses: Option<Vec<f64>>,
    /// Chain springs, N/m (one per mass).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub springs: Option<Vec<f64>>,
    /// Chain dampers, N s/m (one per mass; default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dampers: Option<Vec<f64>>,
    /// The absorber of the chain form.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub absorber: Option<AbsorberSpec>,
    /// The absorber written flat in `[structure]`: its mass (with `ka`, `ca` and `on`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ma: Option<f64>,
    /// Flat absorber: spring, N/m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ka: Option<f64>,
    /// Flat absorber: damping, N s/m (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ca: Option<f64>,
    /// Flat absorber: the chain mass it hangs on (0-based; also `host`).
    #[serde(default, skip_serializing_if = "Option::is_none", alias = "host")]
    pub on: Option<usize>,
    /// Where the control force enters (`b`; chain with absorber: on the absorber, its reaction
    /// on the host).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator: Option<Coordinates>,
    /// Where the harmonic disturbance enters (`d`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disturbance: Option<Coordinates>,
    /// The fed-back coordinate `y = c^T q` (chain with absorber: the absorber's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor: Option<Coordinates>,
    /// The coordinate that must stand still at `w` (chain with absorber: the host).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<usize>,
}

/// The feedback law of a structure design.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LawKind {
    /// `u = g y(t - tau)`: gain and delay from the design, every branch.
    #[default]
    Position,
    /// The paper's law `u = -(g1 y(t - h) + g2 y'(t - h)) - kd y'(t)` with `h` and `kd` given.
    PositionVelocity,
    /// The distributed-delay law `u = (g / T)(y'(t - tau) - y'(t - tau - T))` with the window
    /// `T` given: gain and delay from the design, every branch (`docs/theory.md` section 14).
    Distributed,
    /// The acceleration law `u = g y''(t - tau)` (a neutral loop): gain and delay from the
    /// design, every branch.
    Acceleration,
}

/// `[design]`: what to absorb and with which law.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// The disturbance's frequency, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub w: Option<f64>,
    /// The law (default `position`).
    #[serde(default)]
    pub law: LawKind,
    /// The delay of the position-velocity law, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub h: Option<f64>,
    /// The virtual damping of the position-velocity law, N s/m (chain with absorber: default
    /// the paper's `max(0, (1 - 2 zeta) m wn)` of the absorber; else 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kd: Option<f64>,
    /// Delay branches per sign of the gain for the position and distributed laws (default 5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub branches: Option<usize>,
    /// The distributed law's averaging window, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<f64>,
    /// The disturbance's amplitude, N (default 1), for the residual amplitudes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<f64>,
}

impl DesignSpec {
    /// The law this table asks for on `st`, each of `law`, `h`, `kd` and `branches` overriding
    /// the table's value where given: the position law with `branches` per sign (default
    /// [`DEFAULT_BRANCHES`](super::DEFAULT_BRANCHES); `h` and `kd` play no part), or the
    /// position-velocity law with its delay `h` (required) and `kd` (default: for a chain's
    /// absorber the paper's minimal `max(0, (1 - 2 zeta) m wn)`, else 0).
    pub fn law_choice(
        &self,
        st: &MdofStructure,
        law: Option<LawKind>,
        h: Option<f64>,
        kd: Option<f64>,
        branches: Option<usize>,
    ) -> Result<super::LawChoice, StructureError> {
        use super::LawChoice;
        Ok(match law.unwrap_or(self.law) {
            LawKind::Position => LawChoice::Position {
                branches: branches
                    .or(self.branches)
                    .unwrap_or(super::DEFAULT_BRANCHES),
            },
            LawKind::PositionVelocity => {
                let h = h.or(self.h).ok_or(StructureError::Missing(
                    "h ([design] h or --h): the position-velocity law needs its delay",
                ))?;
                let minimal = st
                    .absorber
                    .map_or(0.0, |(p, _)| ((p.k * p.m).sqrt() - p.c).max(0.0));
                LawChoice::PositionVelocity {
                    h,
                    kd: kd.or(self.kd).unwrap_or(minimal),
                }
            }
            LawKind::Acceleration => LawChoice::Acceleration {
                branches: branches
                    .or(self.branches)
                    .unwrap_or(super::DEFAULT_BRANCHES),
            },
            LawKind::Distributed => LawChoice::Distributed {
                branches: branches
                    .or(self.branches)
                    .unwrap_or(super::DEFAULT_BRANCHES),
                window: self.window.ok_or(StructureError::Missing(
                    "window ([design] window or --window): the distributed law needs its averaging window",
                ))?,
            },
        })
    }
}

/// What is wrong with a structure, naming the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StructureError {
    /// Neither form, or parts of both.
    #[error(
        "[structure] needs either M, C and K or masses and springs (with optional dampers and absorber), not {0}"
    )]
    Layout(&'static str),
    /// A matrix or vector of the wrong size, or a bad entry.
    #[error(transparent)]
    Matrix(#[from] SystemError),
    /// A vector of the wrong length.
    #[error("{field}: expected {n} entries, got {got}")]
    Length {
        /// The field.
        field: String,
        /// The number of coordinates.
        n: usize,
        /// Entries given.
        got: usize,
    },
    /// A number out of its bound.
    #[error("{field} = {value}: {bound}")]
    Value {
        /// The field.
        field: String,
        /// The value.
        value: f64,
        /// The bound.
        bound: &'static str,
    },
    /// A coordinate index out of range.
    #[error("{field} = {index}: the structure has coordinates 0 to {last}")]
    Index {
        /// The field.
        field: &'static str,
        /// The index given.
        index: usize,
        /// The largest index.
        last: usize,
    },
    /// A matrix that is not symmetric or not (semi)definite.
    #[error("{field} is not symmetric positive {what}")]
    Definite {
        /// `M`, `C` or `K`.
        field: &'static str,
        /// `definite` or `semidefinite`.
        what: &'static str,
    },
    /// A required field is missing.
    #[error("missing {0}")]
    Missing(&'static str),
    /// Too many coordinates.
    #[error("{n} coordinates are above the limit {MAX_COORDINATES}")]
    TooLarge {
        /// Coordinates given.
        n: usize,
    },
}

/// A validated structure: `M q'' + C q' + K q = actuator u + disturbance f`, `y = sensor^T q`,
/// and the coordinate `target` to be held still.
#[derive(Debug, Clone, PartialEq)]
pub struct MdofStructure {
    /// `M`, symmetric positive definite.
    pub mass: Array2<f64>,
    /// `C`, symmetric positive semidefinite.
    pub damping: Array2<f64>,
    /// `K`, symmetric positive semidefinite.
    pub stiffness: Array2<f64>,
    /// `b`.
    pub actuator: Array1<f64>,
    /// `d`.
    pub disturbance: Array1<f64>,
    /// `c`.
    pub sensor: Array1<f64>,
    /// The index `t` of the target coordinate.
    pub target: usize,
    /// The absorber of the chain form and its coordinate, when there is one.
    pub absorber: Option<(Plant, usize)>,
    /// The coordinate the absorber hangs on (chain form).
    pub host: Option<usize>,
}

fn finite_in(field: String, x: f64, positive: bool) -> Result<f64, StructureError> {
    let ok = x.is_finite() && x.abs() <= 1e100 && if positive { x > 0.0 } else { x >= 0.0 };
    if ok {
        Ok(x)
    } else {
        Err(StructureError::Value {
            field,
            value: x,
            bound: if positive {
                "must be finite, 0 < x <= 1e100"
            } else {
                "must be finite, 0 <= x <= 1e100"
            },
        })
    }
}

fn vector(field: &'static str, c: &Coordinates, n: usize) -> Result<Array1<f64>, StructureError> {
    let v = match c {
        Coordinates::Index(i) if *i < n => Array1::from_shape_fn(n, |j| f64::from(j == *i)),
        Coordinates::Index(i) => {
            return Err(StructureError::Index {
                field,
                index: *i,
                last: n - 1,
            });
        }
        Coordinates::Vector(v) if v.len() != n => {
            return Err(StructureError::Length {
                field: field.into(),
                n,
                got: v.len(),
            });
        }
        Coordinates::Vector(v) => {
            for (i, &x) in v.iter().enumerate() {
                if !x.is_finite() || x.abs() > 1e100 {
                    return Err(StructureError::Value {
                        field: format!("{field}[{i}]"),
                        value: x,
                        bound: "must be finite, |x| <= 1e100",
                    });
                }
            }
            Array1::from(v.clone())
        }
    };
    if v.iter().all(|&x| x == 0.0) {
        return Err(StructureError::Value {
            field: field.into(),
            value: 0.0,
            bound: "must not be the zero vector",
        });
    }
    Ok(v)
}

/// Symmetric to `1e-12` of the largest entry, with every eigenvalue `>= -1e-12 * max|eig|`
/// (`> 1e-14 * max|eig|` when `definite`).
fn check_definite(
    field: &'static str,
    a: &Array2<f64>,
    definite: bool,
) -> Result<(), StructureError> {
    let n = a.nrows();
    let err = StructureError::Definite {
        field,
        what: if definite { "definite" } else { "semidefinite" },
    };
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for i in 0..n {
        for j in 0..i {
            if (a[[i, j]] - a[[j, i]]).abs() > 1e-12 * scale {
                return Err(err);
            }
        }
    }
    if scale == 0.0 {
        return if definite { Err(err) } else { Ok(()) };
    }
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (a[[i, j]] + a[[j, i]]));
    let eig = m
        .self_adjoint_eigenvalues(faer::Side::Lower)
        .map_err(|_| err.clone())?;
    let top = eig.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let low = eig.iter().fold(f64::INFINITY, |m, &x| m.min(x));
    let ok = if definite {
        low > 1e-14 * top
    } else {
        low >= -1e-12 * top
    };
    if ok { Ok(()) } else { Err(err) }
}

impl StructureSpec {
    /// The validated structure: one form, sizes, finite entries, `M` symmetric positive
    /// definite and `C`, `K` symmetric positive semidefinite, indices in range, nonzero
    /// actuator, disturbance and sensor.
    pub fn build(&self) -> Result<MdofStructure, StructureError> {
        let flat = self.ma.is_some() || self.ka.is_some() || self.ca.is_some() || self.on.is_some();
        if flat {
            if self.absorber.is_some() {
                return Err(StructureError::Layout(
                    "an absorber table and flat ma, ka, ca, on together",
                ));
            }
            let (Some(m), Some(k), Some(host)) = (self.ma, self.ka, self.on) else {
                return Err(StructureError::Missing(
                    "[structure] ma, ka and on (the absorber's mass, spring and host mass)",
                ));
            };
            let spec = Self {
                absorber: Some(AbsorberSpec {
                    m,
                    c: self.ca.unwrap_or(0.0),
                    k,
                    host,
                }),
                ma: None,
                ka: None,
                ca: None,
                on: None,
                ..self.clone()
            };
            return spec.build();
        }
        let matrices = self.m.is_some() || self.c.is_some() || self.k.is_some();
        let chain = self.masses.is_some()
            || self.springs.is_some()
            || self.dampers.is_some()
            || self.absorber.is_some();
        let (mass, damping, stiffness, absorber) = match (matrices, chain) {
            (true, false) => self.matrices()?,
            (false, true) => self.chain()?,
            (true, true) => return Err(StructureError::Layout("both")),
            (false, false) => return Err(StructureError::Layout("neither")),
        };
        let n = mass.nrows();
        check_definite("M", &mass, true)?;
        check_definite("C", &damping, false)?;
        check_definite("K", &stiffness, false)?;
        let actuator = match (&self.actuator, &self.absorber) {
            (Some(c), _) => vector("actuator", c, n)?,
            (None, Some(a)) => {
                let mut b = Array1::zeros(n);
                b[n - 1] = 1.0;
                b[a.host] = -1.0;
                b
            }
            (None, None) => return Err(StructureError::Missing("[structure] actuator")),
        };
        let sensor = match (&self.sensor, &self.absorber) {
            (Some(c), _) => vector("sensor", c, n)?,
            (None, Some(_)) => vector("sensor", &Coordinates::Index(n - 1), n)?,
            (None, None) => return Err(StructureError::Missing("[structure] sensor")),
        };
        let disturbance = match &self.disturbance {
            Some(c) => vector("disturbance", c, n)?,
            None => return Err(StructureError::Missing("[structure] disturbance")),
        };
        let target = match (self.target, &self.absorber) {
            (Some(t), _) if t < n => t,
            (Some(t), _) => {
                return Err(StructureError::Index {
                    field: "target",
                    index: t,
                    last: n - 1,
                });
            }
            (None, Some(a)) => a.host,
            (None, None) => return Err(StructureError::Missing("[structure] target")),
        };
        Ok(MdofStructure {
            mass,
            damping,
            stiffness,
            actuator,
            disturbance,
            sensor,
            target,
            absorber,
            host: self.absorber.map(|a| a.host),
        })
    }

    #[allow(clippy::type_complexity)]
    fn matrices(
        &self,
    ) -> Result<
        (
            Array2<f64>,
            Array2<f64>,
            Array2<f64>,
            Option<(Plant, usize)>,
        ),
        StructureError,
    > {
        let (Some(m), Some(c), Some(k)) = (&self.m, &self.c, &self.k) else {
            return Err(StructureError::Layout("M, C and K incomplete"));
        };
        let n = m.len();
        if n == 0 || n > MAX_COORDINATES {
            return Err(StructureError::TooLarge { n });
        }
        let get = |f: &str, r: &Rows| crate::model::system_matrix(f, r, n);
        Ok((get("M", m)?, get("C", c)?, get("K", k)?, None))
    }

    #[allow(clippy::type_complexity)]
    fn chain(
        &self,
    ) -> Result<
        (
            Array2<f64>,
            Array2<f64>,
            Array2<f64>,
            Option<(Plant, usize)>,
        ),
        StructureError,
    > {
        let (Some(masses), Some(springs)) = (&self.masses, &self.springs) else {
            return Err(StructureError::Layout("a chain without masses or springs"));
        };
        let n = masses.len();
        let total = n + usize::from(self.absorber.is_some());
        if n == 0 || total > MAX_COORDINATES {
            return Err(StructureError::TooLarge { n: total });
        }
        let dampers = self.dampers.clone().unwrap_or_else(|| vec![0.0; n]);
        for (field, v) in [("springs", springs), ("dampers", &dampers)] {
            if v.len() != n {
                return Err(StructureError::Length {
                    field: field.into(),
                    n,
                    got: v.len(),
                });
            }
        }
        let mut mass = Array2::zeros((total, total));
        let mut damping = Array2::zeros((total, total));
        let mut stiffness = Array2::zeros((total, total));
        // element i joins coordinate i to i - 1 (the wall for i = 0)
        let join = |a: &mut Array2<f64>, i: usize, j: Option<usize>, x: f64| {
            a[[i, i]] += x;
            if let Some(j) = j {
                a[[j, j]] += x;
                a[[i, j]] -= x;
                a[[j, i]] -= x;
            }
        };
        for i in 0..n {
            mass[[i, i]] = finite_in(format!("masses[{i}]"), masses[i], true)?;
            let k = finite_in(format!("springs[{i}]"), springs[i], false)?;
            let c = finite_in(format!("dampers[{i}]"), dampers[i], false)?;
            join(&mut stiffness, i, i.checked_sub(1), k);
            join(&mut damping, i, i.checked_sub(1), c);
        }
        let absorber = match self.absorber {
            None => None,
            Some(a) => {
                if a.host >= n {
                    return Err(StructureError::Index {
                        field: "absorber.host",
                        index: a.host,
                        last: n - 1,
                    });
                }
                let p = Plant {
                    m: finite_in("absorber.m".into(), a.m, true)?,
                    c: finite_in("absorber.c".into(), a.c, false)?,
                    k: finite_in("absorber.k".into(), a.k, true)?,
                };
                mass[[n, n]] = p.m;
                join(&mut stiffness, n, Some(a.host), p.k);
                join(&mut damping, n, Some(a.host), p.c);
                Some((p, n))
            }
        };
        Ok((mass, damping, stiffness, absorber))
    }
}

impl MdofStructure {
    /// The number of coordinates `n`.
    pub fn coordinates(&self) -> usize {
        self.mass.nrows()
    }

    /// The mechanical system `M q'' + C q' + K q = -sum_j (P_j q(t - tau_j) + V_j q'(t -
    /// tau_j)) + d f` with the given feedback terms, as a validated [`Tds`] (state `(q, q')`,
    /// input `b = (0, M^-1 d)`).
    pub fn tds(&self, feedback: Vec<crate::model::Feedback>) -> Result<Tds, SystemError> {
        let rows = |a: &Array2<f64>| -> Rows { a.outer_iter().map(|r| r.to_vec()).collect() };
        SystemSpec {
            m: Some(rows(&self.mass)),
            c: Some(rows(&self.damping)),
            k: Some(rows(&self.stiffness)),
            feedback,
            input: Some(self.disturbance.to_vec()),
            ..SystemSpec::default()
        }
        .to_tds()
    }

    /// The rank-one matrix `x b c^T` (a feedback gain matrix of the law `u = x y`).
    pub fn loop_matrix(&self, x: f64) -> Rows {
        let n = self.coordinates();
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| x * self.actuator[i] * self.sensor[j])
                    .collect()
            })
            .collect()
    }
}
