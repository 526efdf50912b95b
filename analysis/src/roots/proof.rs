//! Re-proving a saved root result from its input, without the finder (`docs/theory.md` 16.6):
//! the count on the verification region's contour, every enclosure, and that the enclosures
//! are disjoint and inside the counted region, so that together they hold every root there.

use super::argument::{count_roots, count_roots_fine};
use super::function::Characteristic;
use super::geometry::Rect;
use super::problem::Region;
use crate::record::{RecordStatus, Verdict};
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// One claimed entry of a result: every one of its `multiplicity` roots lies within `radius`
/// of `centre`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Claim {
    /// The reported centre.
    pub centre: Complex64,
    /// The reported enclosure radius.
    pub radius: f64,
    /// The roots it holds.
    pub multiplicity: usize,
}

/// What a re-proof found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Proof {
    /// Whether every claim and the completeness were proved.
    pub proved: bool,
    /// The roots (with multiplicity) counted in the verification region, if the count was
    /// certified.
    pub counted: Option<usize>,
    /// The roots the claims hold there, their conjugates included for a real function.
    pub claimed: usize,
    /// What failed, one line each (empty when proved).
    pub failures: Vec<String>,
}

/// The fields of a saved `roots` result (the JSON of `drtk roots --json`, `drtk.roots`) that a
/// re-proof reads; the others are ignored.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct SavedResult {
    /// The status the result claims.
    pub status: RecordStatus,
    /// The region asked for.
    pub region: Region,
    /// The region the count was taken on (whole, not mirrored).
    pub verification_region: Region,
    /// The entries.
    pub roots: Vec<SavedRoot>,
    /// The input file's SHA-256, where there was a file.
    #[serde(default)]
    pub input_sha256: Option<String>,
}

/// One saved entry.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct SavedRoot {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
    /// Multiplicity.
    pub multiplicity: usize,
    /// Enclosure radius (`null` where none was proved).
    pub radius: Option<f64>,
}

/// At most this many entries in a saved result.
pub const MAX_SAVED_ROOTS: usize = 100_000;

/// At most this multiplicity per entry.
pub const MAX_MULTIPLICITY: usize = 1000;

/// A saved result that cannot be read as one (the field and the bound).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SavedError {
    /// Too many entries.
    #[error("roots: {0} entries, at most {MAX_SAVED_ROOTS}")]
    TooMany(usize),
    /// A number that is not finite, or a multiplicity out of range.
    #[error("{0}")]
    Field(String),
}

impl SavedResult {
    /// Checks sizes and numbers before any work: at most [`MAX_SAVED_ROOTS`] entries, finite
    /// regions and entries, multiplicities in `[1, MAX_MULTIPLICITY]` (radii may be anything:
    /// the proof judges them).
    pub fn validate(&self) -> Result<(), SavedError> {
        if self.roots.len() > MAX_SAVED_ROOTS {
            return Err(SavedError::TooMany(self.roots.len()));
        }
        for (name, r) in [
            ("region", &self.region),
            ("verification_region", &self.verification_region),
        ] {
            if ![r.re_min, r.re_max, r.im_min, r.im_max]
                .iter()
                .all(|x| x.is_finite())
            {
                return Err(SavedError::Field(format!(
                    "{name}: every bound must be finite"
                )));
            }
        }
        for (i, r) in self.roots.iter().enumerate() {
            if !(r.re.is_finite() && r.im.is_finite()) {
                return Err(SavedError::Field(format!(
                    "roots[{i}]: re and im must be finite"
                )));
            }
            if !(1..=MAX_MULTIPLICITY).contains(&r.multiplicity) {
                return Err(SavedError::Field(format!(
                    "roots[{i}].multiplicity: {} must be in [1, {MAX_MULTIPLICITY}]",
                    r.multiplicity
                )));
            }
        }
        Ok(())
    }
}

/// Re-proves a saved result for the real function `f` it was computed from ([`prove`] on its
/// verification region and entries; a region starting at the real axis has its mirror images
/// added), and fails it if it does not claim `verified`.
pub fn prove_saved<F: Characteristic + ?Sized>(
    f: &F,
    saved: &SavedResult,
) -> Result<Proof, SavedError> {
    saved.validate()?;
    let claims: Vec<Claim> = saved
        .roots
        .iter()
        .map(|r| Claim {
            centre: Complex64::new(r.re, r.im),
            // a root saved without an enclosure fails as an enclosure of no size
            radius: r.radius.unwrap_or(f64::NAN),
            multiplicity: r.multiplicity,
        })
        .collect();
    let conjugates = saved.region.im_min.abs() < f64::MIN_POSITIVE;
    let mut proof = prove(f, &saved.verification_region, &claims, true, conjugates);
    if !saved.status.is(Verdict::Verified) {
        proof.failures.insert(
            0,
            format!("the result claims `{}`, not `verified`", saved.status),
        );
        proof.proved = false;
    }
    if let Some(gap) = f.proof_gap() {
        proof.failures.push(gap);
        proof.proved = false;
    }
    Ok(proof)
}

/// Re-proves `claims` for `f` on `region` (the verification region of the result, whole: not
/// mirrored). For a function real on the real axis (`real`; every input of `drtk roots`), a
/// claim below the axis that mirrors a claim above it is proved by the symmetry `f(conj s) =
/// conj f(s)`, and with `conjugates` the mirror image of each claim off the axis that has none
/// among the claims is added (a result on a region starting at the real axis lists the upper
/// half).
pub fn prove<F: Characteristic + ?Sized>(
    f: &F,
    region: &Region,
    claims: &[Claim],
    real: bool,
    conjugates: bool,
) -> Proof {
    let mut failures = Vec::new();
    let mirror = |c: &Claim| Claim {
        centre: c.centre.conj(),
        ..*c
    };
    // claims proved by the symmetry: below the axis with their exact mirror listed
    let mut by_symmetry: Vec<bool> = claims
        .iter()
        .map(|c| real && c.centre.im < 0.0 && claims.contains(&mirror(c)))
        .collect();
    let mut all: Vec<Claim> = claims.to_vec();
    if real && conjugates {
        for c in claims {
            let image = c.centre.conj();
            let on_axis = c.centre.im.abs() <= c.radius;
            let listed = claims
                .iter()
                .any(|d| (d.centre - image).norm() <= d.radius + c.radius);
            if !on_axis && !listed {
                all.push(mirror(c));
                by_symmetry.push(true);
            }
        }
    }
    for (i, c) in all.iter().enumerate() {
        if !(c.radius > 0.0 && c.radius.is_finite() && c.multiplicity > 0) {
            failures.push(format!(
                "root {i} at {}: radius {} and multiplicity {} do not make an enclosure",
                c.centre, c.radius, c.multiplicity
            ));
            continue;
        }
        // inside the counted region, so that the count covers it
        let inside = c.centre.re - c.radius > region.re_min
            && c.centre.re + c.radius < region.re_max
            && c.centre.im - c.radius > region.im_min
            && c.centre.im + c.radius < region.im_max;
        if !inside {
            failures.push(format!(
                "root {i} at {}: its enclosure (radius {:e}) leaves the verification region",
                c.centre, c.radius
            ));
        }
        if by_symmetry[i] {
            continue;
        }
        if let Err(e) = enclosure_holds(f, c) {
            failures.push(format!("root {i} at {}: {e}", c.centre));
        }
    }
    // disjoint enclosures: no root is counted twice
    let discs: Vec<(Complex64, f64)> = all.iter().map(|c| (c.centre, c.radius)).collect();
    for (a, b) in overlapping_pairs(&discs) {
        failures.push(format!(
            "the enclosures of the roots at {} and {} overlap",
            all[a].centre, all[b].centre
        ));
    }
    let claimed: usize = all.iter().map(|c| c.multiplicity).sum();
    let rect = Rect {
        re_min: region.re_min,
        re_max: region.re_max,
        im_min: region.im_min,
        im_max: region.im_max,
    };
    let counted = match count_roots(f, &rect, false, true) {
        Ok(c) => Some(c.roots),
        Err(e) => {
            failures.push(format!(
                "the count on the verification region's contour could not be certified (near {})",
                e.at
            ));
            None
        }
    };
    if let Some(n) = counted {
        if n != claimed {
            failures.push(format!(
                "the contour counts {n} roots, the enclosures hold {claimed}: the list is not complete"
            ));
        }
    }
    Proof {
        proved: failures.is_empty(),
        counted,
        claimed,
        failures,
    }
}

/// Whether the disc of `claim` provably holds exactly its multiplicity of roots: a simple
/// root by the function's own enclosure around the centre (Rouche's theorem or the bordered
/// function, theory 12.4, 12.5), proved no larger than the claim; a cluster by the count on the
/// square inscribed in the disc.
fn enclosure_holds<F: Characteristic + ?Sized>(f: &F, claim: &Claim) -> Result<(), String> {
    if claim.multiplicity == 1 {
        if let Some(rho) = f.enclosure(claim.centre) {
            if rho <= claim.radius {
                return Ok(());
            }
        }
    }
    let half = claim.radius / std::f64::consts::SQRT_2;
    let square = Rect {
        re_min: claim.centre.re - half,
        re_max: claim.centre.re + half,
        im_min: claim.centre.im - half,
        im_max: claim.centre.im + half,
    };
    match count_roots_fine(f, &square) {
        Ok(c) if c.roots == claim.multiplicity => Ok(()),
        Ok(c) => Err(format!(
            "its enclosure holds {} roots, not {}",
            c.roots, claim.multiplicity
        )),
        Err(_) => Err(format!(
            "no enclosure of radius {:e} could be proved",
            claim.radius
        )),
    }
}

/// The pairs of discs `(centre, radius)` that overlap (closed discs), by a sweep along the
/// real part sorted by the discs' left ends.
pub(crate) fn overlapping_pairs(discs: &[(Complex64, f64)]) -> Vec<(usize, usize)> {
    let left = |i: usize| discs[i].0.re - discs[i].1;
    let mut order: Vec<usize> = (0..discs.len()).collect();
    order.sort_by(|&a, &b| left(a).total_cmp(&left(b)));
    let mut pairs = Vec::new();
    for (k, &a) in order.iter().enumerate() {
        for &b in &order[k + 1..] {
            if left(b) > discs[a].0.re + discs[a].1 {
                break;
            }
            if (discs[a].0 - discs[b].0).norm() <= discs[a].1 + discs[b].1 {
                pairs.push((a, b));
            }
        }
    }
    pairs
}
