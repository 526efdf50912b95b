//! Systems with named parameters for `drtk chart` and `drtk margin`: the files of
//! [`sweeps::family`] read from disk, and structure files whose closed loop is charted in the
//! DR law's parameters.

use analysis::absorption::{DesignSpec, MdofStructure};
use analysis::chart::Family;
use analysis::quasipoly::Layout;
use analysis::roots::Determinant;
use anyhow::{Context, bail};
use std::path::Path;
pub use sweeps::family::{Binding, QpFamily, TdsFamily, Template};

/// Reads `path` (`qp`: a quasipolynomial file, else a system file) as a [`Template`] with
/// parameters `params` (their values given at each point, in order) and fixed placeholder
/// values.
pub fn read_template(
    path: &Path,
    qp: bool,
    layout: Layout,
    params: Vec<Binding>,
    fixed: Vec<(String, f64)>,
) -> anyhow::Result<Template> {
    let json = crate::io::is_json(path)?;
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Template::from_text(
        &path.display().to_string(),
        &text,
        json,
        qp,
        layout,
        params,
        fixed,
    )
    .map_err(anyhow::Error::msg)
}

/// A parameter's name as a [`Binding`].
pub fn binding(name: &str) -> anyhow::Result<Binding> {
    Binding::parse(name).map_err(anyhow::Error::msg)
}

/// `NAME=VALUE` of `--set`.
pub fn parse_setting(text: &str) -> anyhow::Result<(String, f64)> {
    let Some((name, value)) = text.split_once('=') else {
        bail!("--set '{text}': expected NAME=VALUE");
    };
    let v: f64 = value
        .trim()
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .with_context(|| format!("--set '{text}': '{value}' is not a finite number"))?;
    match binding(name.trim())? {
        Binding::Placeholder(n) => Ok((n, v)),
        _ => bail!("--set '{text}': only placeholders are set (delays by index go in the file)"),
    }
}

/// What a file of `drtk margin` or `drtk optimise` is, by its fields.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// A quasipolynomial (it has `coefs`).
    Quasipolynomial,
    /// A structure file (a `structure` table).
    Structure,
    /// A matrix system.
    System,
}

/// The kind of the file at `path`.
pub fn file_kind(path: &std::path::Path) -> anyhow::Result<FileKind> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(if text.contains("coefs") {
        FileKind::Quasipolynomial
    } else if text.contains("[structure]") || text.contains("\"structure\"") {
        FileKind::Structure
    } else {
        FileKind::System
    })
}

/// A structure file (`drtk design --structure`) whose closed loop is charted in the DR law's
/// parameters -- `g` and `tau` (the position, acceleration and distributed laws; `window` for
/// the distributed one), `g1`, `g2`, `kd` and `h` (the position-velocity law) -- or in
/// placeholders of the file (`{m2}`); the law is the file's `[design] law`. A law parameter
/// not on an axis comes from `--set`, else from the file's `[design]` table (`h`, `kd`,
/// `window`); `g` and `tau` have no default.
#[derive(Debug, Clone)]
pub struct StructureTemplate {
    origin: String,
    text: String,
    json: bool,
    names: Vec<String>,
    fixed: Vec<(String, f64)>,
    /// The structure, parsed once when no axis is a placeholder (a chart in the law's
    /// parameters alone), else at every point.
    parsed: Option<(MdofStructure, DesignSpec)>,
}

/// The names that set the law rather than a placeholder.
const LAW_PARAMETERS: [&str; 7] = ["g", "tau", "g1", "g2", "kd", "h", "window"];

impl StructureTemplate {
    /// Reads `path` with the axes `names` (in order) and fixed values; checks that every
    /// name is a law parameter or a placeholder of the file.
    pub fn read(
        path: &Path,
        names: Vec<String>,
        fixed: Vec<(String, f64)>,
    ) -> anyhow::Result<Self> {
        let json = crate::io::is_json(path)?;
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let text = if json {
            sweeps::family::unquote_placeholders(&text)
        } else {
            text
        };
        let origin = path.display().to_string();
        for name in &names {
            if !LAW_PARAMETERS.contains(&name.as_str())
                && !text.contains(&format!("{{{name}}}"))
                && !text.contains(&format!("{{-{name}}}"))
            {
                bail!(
                    "{origin}: '{name}' is neither a law parameter ({}) nor a placeholder of the file",
                    LAW_PARAMETERS.join(", ")
                );
            }
        }
        let mut template = Self {
            origin,
            text,
            json,
            names,
            fixed,
            parsed: None,
        };
        if template
            .names
            .iter()
            .all(|n| LAW_PARAMETERS.contains(&n.as_str()))
        {
            // a file that does not parse is reported at the first point, as with placeholders
            template.parsed = template.structure(&template.values(&[])).ok();
        }
        Ok(template)
    }

    /// The fixed values and the axes' values `p`.
    fn values<'a>(&'a self, p: &[f64]) -> Vec<(&'a str, f64)> {
        let mut values: Vec<(&str, f64)> =
            self.fixed.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        values.extend(self.names.iter().map(String::as_str).zip(p.iter().copied()));
        values
    }

    /// The structure and its `[design]` table with the placeholders set from `values`.
    fn structure(&self, values: &[(&str, f64)]) -> Result<(MdofStructure, DesignSpec), String> {
        let text = sweeps::family::substitute_values(&self.text, values).map_err(|e| {
            format!(
                "{}: {e}: give every placeholder a value (--x, --y or --set NAME=VALUE)",
                self.origin
            )
        })?;
        crate::io::parse_structure(&self.origin, &text, self.json).map_err(|e| format!("{e:#}"))
    }

    /// The closed loop at the axes' values `p`.
    fn system(&self, p: &[f64]) -> Result<Determinant, String> {
        let values = self.values(p);
        let parsed;
        let (st, design) = match &self.parsed {
            Some(s) => s,
            None => {
                parsed = self.structure(&values)?;
                &parsed
            }
        };
        let get = |name: &str| values.iter().rev().find(|(n, _)| *n == name).map(|v| v.1);
        let need = |name: &str| {
            get(name).ok_or_else(|| {
                format!(
                    "the {:?} law needs '{name}': give it as an axis or with --set {name}=VALUE",
                    design.law
                )
            })
        };
        use analysis::absorption::LawKind;
        let mut branch = analysis::absorption::Branch::blank(0.0, 0);
        match design.law {
            LawKind::PositionVelocity => {
                branch.g1 = Some(need("g1")?);
                branch.g2 = Some(need("g2")?);
                branch.kd = Some(get("kd").or(design.kd).unwrap_or(0.0));
                branch.tau = get("h")
                    .or(design.h)
                    .ok_or("the position-velocity law needs 'h'")?;
            }
            law => {
                branch.g = Some(need("g")?);
                branch.tau = need("tau")?;
                branch.acceleration = law == LawKind::Acceleration;
                if law == LawKind::Distributed {
                    branch.window = Some(
                        get("window")
                            .or(design.window)
                            .ok_or("the distributed law needs 'window'")?,
                    );
                }
            }
        }
        let tds = st.tds(branch.terms(st)).map_err(|e| e.to_string())?;
        Ok(Determinant::new(&tds))
    }
}

/// A structure template as a family of closed loops.
pub struct StructureFamily<'a>(pub &'a StructureTemplate);

impl Family for StructureFamily<'_> {
    type System = Determinant;
    fn at(&self, p: &[f64]) -> Result<Determinant, String> {
        self.0.system(p)
    }
}
