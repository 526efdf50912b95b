//! The table of `drtk paper`: the paper's printed numbers (`data/reference/paper_numbers.toml`),
//! drtk's values by id, and the rule by which a value agrees with a printed one.

use crate::config::Config;
use analysis::design::Design;
use analysis::roots::DecayMargin;
use anyhow::{Context, anyhow};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The paper's printed numbers, `data/reference/paper_numbers.toml`.
pub(super) const PAPER_NUMBERS: &str = include_str!("../../../data/reference/paper_numbers.toml");

/// One row of `paper_numbers.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Reference {
    id: String,
    quantity: String,
    unit: String,
    paper: Option<String>,
    recomputed: Option<String>,
    paper_rel_tol: Option<f64>,
    recomputed_rel_tol: Option<f64>,
}

#[derive(Debug, Deserialize)]
struct References {
    row: Vec<Reference>,
}

/// One reproduced number, as written to `design.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Key of the quantity (as in `data/reference/paper_numbers.toml`).
    pub id: String,
    /// What it is.
    pub quantity: String,
    /// Unit.
    pub unit: String,
    /// The paper's printed value, if it prints one.
    pub paper: Option<String>,
    /// The recomputed value of `docs/theory.md` section 6, if listed.
    pub recomputed: Option<String>,
    /// drtk's value, full precision.
    pub computed: f64,
    /// `(computed - paper) / |paper|`.
    pub rel_diff_paper: Option<f64>,
    /// `(computed - recomputed) / |recomputed|`.
    pub rel_diff_recomputed: Option<f64>,
    /// Whether `computed` agrees with the paper within its printed rounding (or its stated
    /// relative tolerance).
    pub agrees_with_paper: Option<bool>,
    /// Whether `computed` agrees with the recomputed value within its printed rounding.
    pub agrees_with_recomputed: Option<bool>,
}

/// Half a unit of the last printed digit of a decimal string: "58.70" -> 0.005.
pub(super) fn half_unit(printed: &str) -> f64 {
    let decimals = printed.split_once('.').map_or(0, |(_, f)| f.len());
    0.5 * 10f64.powi(-(decimals as i32))
}

/// Whether `x` rounds to `printed`, allowing for the binary representation of both.
pub(super) fn agrees(x: f64, printed: &str, rel_tol: Option<f64>) -> anyhow::Result<bool> {
    let v: f64 = printed
        .parse()
        .map_err(|_| anyhow!("paper_numbers.toml: '{printed}' is not a number"))?;
    let slack = 1e-12 * v.abs().max(1.0);
    Ok(match rel_tol {
        Some(tol) => (x - v).abs() <= tol * v.abs() + slack,
        None => (x - v).abs() <= half_unit(printed) + slack,
    })
}

/// The values of every quantity, by id.
pub(super) fn computed_values(
    config: &Config,
    designs: &[Design],
    margins: &[DecayMargin],
    rounded_pair_re: f64,
) -> anyhow::Result<BTreeMap<String, f64>> {
    let [d1, d2] = designs else {
        return Err(anyhow!(
            "the paper has two designs: [design] wd must list two frequencies"
        ));
    };
    let primary = config
        .primary
        .ok_or_else(|| anyhow!("missing [primary] (Table II) in the parameter file"))?;
    primary.validate().context("[primary]")?;
    let p = d1.plant;
    let mut v = BTreeMap::new();
    let mut put = |k: &str, x: f64| {
        v.insert(k.to_string(), x);
    };
    put("m", p.m);
    put("c", p.c);
    put("k", p.k);
    put("wn", d1.wn);
    put("zeta", d1.zeta);
    put("kd", d1.kd);
    put("a", d1.a);
    put("d", d1.d);
    put("h_bound_1", d1.h_bounds[0]);
    put("h_bound_2", d1.h_bounds[1]);
    put("h", d1.h);
    put("w_hat", d1.w_hat);
    for (tag, d) in [("wd1", d1), ("wd2", d2)] {
        put(&format!("{tag}_b1"), d.b1);
        put(&format!("{tag}_b2"), d.b2);
        put(&format!("{tag}_g1"), d.g1);
        put(&format!("{tag}_g2"), d.g2);
    }
    put("b2_0", d1.boundary_b2_ends[0]);
    put("b2_w_hat", d1.boundary_b2_ends[1]);
    put("mp", primary.m);
    put("cp", primary.c);
    put("kp", primary.k);
    put("wp", primary.wn());
    put("zeta_p", primary.zeta());
    for (tag, m) in ["wd1", "wd2"].iter().zip(margins) {
        let next = m
            .others
            .first()
            .ok_or_else(|| anyhow!("{tag}: no root besides the designed pair"))?;
        put(&format!("{tag}_decay_margin"), next.re);
        put(&format!("{tag}_next_root_im"), next.im);
    }
    put("rounded_gains_root_re", rounded_pair_re);
    Ok(v)
}

/// The table's rows: every row of `paper_numbers.toml` with drtk's value from `values` (by id),
/// the relative differences and whether they agree.
pub(super) fn rows(values: &BTreeMap<String, f64>) -> anyhow::Result<Vec<Row>> {
    let refs: References =
        toml::from_str(PAPER_NUMBERS).context("built-in data/reference/paper_numbers.toml")?;
    let mut table = Vec::with_capacity(refs.row.len());
    for r in refs.row {
        let computed = *values
            .get(&r.id)
            .ok_or_else(|| anyhow!("no computed value for '{}'", r.id))?;
        let paper_value = r.paper.as_deref().map(str::parse::<f64>).transpose()?;
        let recomputed_value = r.recomputed.as_deref().map(str::parse::<f64>).transpose()?;
        table.push(Row {
            rel_diff_paper: paper_value.map(|p| (computed - p) / p.abs()),
            rel_diff_recomputed: recomputed_value.map(|p| (computed - p) / p.abs()),
            agrees_with_paper: r
                .paper
                .as_deref()
                .map(|p| agrees(computed, p, r.paper_rel_tol))
                .transpose()?,
            agrees_with_recomputed: r
                .recomputed
                .as_deref()
                .map(|p| agrees(computed, p, r.recomputed_rel_tol))
                .transpose()?,
            id: r.id,
            quantity: r.quantity,
            unit: r.unit,
            paper: r.paper,
            recomputed: r.recomputed,
            computed,
        });
    }
    Ok(table)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_rule() {
        assert!((half_unit("58.70") - 0.005).abs() < 1e-18);
        assert!((half_unit("1") - 0.5).abs() < 1e-18);
        assert!(agrees(139.997_930_9, "139.998", None).unwrap());
        assert!(!agrees(139.997_4, "139.998", None).unwrap());
        assert!(agrees(234.1905, "234.22", Some(2e-4)).unwrap());
        assert!(!agrees(234.1905, "234.22", None).unwrap());
    }
}
