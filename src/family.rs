//! Systems with named parameters for `drtk chart` and `drtk margin`: a quasipolynomial or
//! matrix-system file (`roots --qp` / `--tds` files) whose placeholders `{name}` (written as the
//! `structure` sweep writes them, `{-name}` for the negated value) and delays `tau[k]` (the
//! k-th entry of the file's delay list: `delays`, `hA`, or the `feedback` terms' delays) are
//! set at each point, or whose delays are all scaled together.

use analysis::absorption::{DesignSpec, MdofStructure};
use analysis::chart::Family;
use analysis::model::SystemSpec;
use analysis::quasipoly::{Layout, QuasipolySpec, Quasipolynomial};
use analysis::roots::{Determinant, MatrixSystem};
use anyhow::{Context, bail};
use std::path::Path;

/// What a parameter sets.
#[derive(Debug, Clone, PartialEq)]
pub enum Binding {
    /// The placeholder `{name}` in the file's text.
    Placeholder(String),
    /// The file's delay number `k` (its delay list, from 0).
    Delay(usize),
    /// Every delay, multiplied by the value.
    ScaleAll,
}

impl Binding {
    /// `tau[k]` is a delay by index, anything else a placeholder name.
    pub fn parse(name: &str) -> anyhow::Result<Self> {
        if let Some(rest) = name.strip_prefix("tau[") {
            let Some(k) = rest.strip_suffix(']').and_then(|k| k.parse::<usize>().ok()) else {
                bail!("'{name}': a delay by index is tau[K] with K a whole number");
            };
            return Ok(Self::Delay(k));
        }
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            bail!("'{name}': a parameter is a placeholder name (letters, digits, _) or tau[K]");
        }
        Ok(Self::Placeholder(name.to_string()))
    }
}

/// The two kinds of file.
#[derive(Debug, Clone)]
enum Base {
    /// The parsed file (no placeholder in it).
    Qp(QuasipolySpec),
    Tds(Box<SystemSpec>),
    /// Text with placeholders, parsed at every point.
    Text {
        text: String,
        json: bool,
        qp: bool,
    },
}

/// A file with its parameters.
#[derive(Debug, Clone)]
pub struct Template {
    origin: String,
    base: Base,
    layout: Layout,
    fixed: Vec<(String, f64)>,
    params: Vec<Binding>,
}

/// `"{name}"` (a JSON string that is only a placeholder, as a user may write to keep the
/// template valid JSON) as the bare `{name}`, so that the value is substituted as a number.
fn unquote_placeholders(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find("\"{") {
        out.push_str(&rest[..i]);
        let body = &rest[i + 2..];
        let name = body.strip_prefix('-').unwrap_or(body);
        let end = name
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(name.len());
        let length = body.len() - name.len() + end;
        if end > 0 && body[length..].starts_with("}\"") {
            out.push('{');
            out.push_str(&body[..length]);
            out.push('}');
            rest = &body[length + 2..];
        } else {
            out.push('"');
            rest = &rest[i + 1..];
        }
    }
    out.push_str(rest);
    out
}

impl Template {
    /// Reads `path` (`qp`: a quasipolynomial file, else a system file) with parameters
    /// `params` (their values given at each point, in order) and fixed placeholder values.
    pub fn read(
        path: &Path,
        qp: bool,
        layout: Layout,
        params: Vec<Binding>,
        fixed: Vec<(String, f64)>,
    ) -> anyhow::Result<Self> {
        let json = crate::io::is_json(path)?;
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let origin = path.display().to_string();
        let templated =
            params.iter().any(|b| matches!(b, Binding::Placeholder(_))) || !fixed.is_empty();
        let base = if templated {
            let text = if json {
                unquote_placeholders(&text)
            } else {
                text
            };
            Base::Text { text, json, qp }
        } else if qp {
            Base::Qp(crate::io::parse_text(&origin, &text, json)?)
        } else {
            Base::Tds(Box::new(crate::io::parse_text(&origin, &text, json)?))
        };
        for b in &params {
            if let Binding::Placeholder(name) = b
                && let Base::Text { text, .. } = &base
                && !text.contains(&format!("{{{name}}}"))
                && !text.contains(&format!("{{-{name}}}"))
            {
                bail!("{origin}: no placeholder {{{name}}} in the file");
            }
        }
        Ok(Self {
            origin,
            base,
            layout,
            fixed,
            params,
        })
    }

    /// Sets the file's delay list (`primary`) at `p`: `tau[k]` parameters set their entry, a
    /// scale multiplies it and the neutral delays `secondary`.
    fn set_delays(
        &self,
        primary: &mut [f64],
        secondary: &mut [f64],
        p: &[f64],
    ) -> Result<(), String> {
        for (b, &v) in self.params.iter().zip(p) {
            match b {
                Binding::Delay(k) => {
                    let n = primary.len();
                    *primary.get_mut(*k).ok_or_else(|| {
                        format!(
                            "tau[{k}]: the file has {n} delays (tau[0] to tau[{}])",
                            n.saturating_sub(1)
                        )
                    })? = v;
                }
                Binding::ScaleAll => primary
                    .iter_mut()
                    .chain(secondary.iter_mut())
                    .for_each(|d| *d *= v),
                Binding::Placeholder(_) => {}
            }
        }
        Ok(())
    }

    fn text_at(&self, text: &str, p: &[f64]) -> Result<String, String> {
        let mut values: Vec<(&str, f64)> =
            self.fixed.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        for (b, &v) in self.params.iter().zip(p) {
            if let Binding::Placeholder(name) = b {
                values.push((name.as_str(), v));
            }
        }
        sweeps::analyses::substitute_values(text, &values).map_err(|e| {
            format!(
                "{}: {e}: give every placeholder a value (--x, --y, --delay or --set NAME=VALUE)",
                self.origin
            )
        })
    }

    fn quasipolynomial(&self, p: &[f64]) -> Result<Quasipolynomial, String> {
        let mut spec: QuasipolySpec = match &self.base {
            Base::Qp(spec) => spec.clone(),
            Base::Text { text, json, .. } => {
                crate::io::parse_text(&self.origin, &self.text_at(text, p)?, *json)
                    .map_err(|e| format!("{e:#}"))?
            }
            Base::Tds(_) => return Err("not a quasipolynomial file".into()),
        };
        self.set_delays(&mut spec.delays, &mut [], p)?;
        spec.to_quasipolynomial(self.layout)
            .map_err(|e| e.to_string())
    }

    fn determinant(&self, p: &[f64]) -> Result<MatrixSystem, String> {
        let mut spec: SystemSpec = match &self.base {
            Base::Tds(spec) => (**spec).clone(),
            Base::Text { text, json, .. } => {
                crate::io::parse_text(&self.origin, &self.text_at(text, p)?, *json)
                    .map_err(|e| format!("{e:#}"))?
            }
            Base::Qp(_) => return Err("not a system file".into()),
        };
        if spec.ha.is_some() {
            let mut hh = spec.hh.take().unwrap_or_default();
            if let Some(ha) = spec.ha.as_mut() {
                self.set_delays(ha, &mut hh, p)?;
            }
            spec.hh = (!hh.is_empty()).then_some(hh);
        } else {
            let mut delays: Vec<f64> = spec.feedback.iter().map(|f| f.delay).collect();
            self.set_delays(&mut delays, &mut [], p)?;
            for (f, d) in spec.feedback.iter_mut().zip(delays) {
                f.delay = d;
            }
        }
        MatrixSystem::from_spec(&spec).map_err(|e| e.to_string())
    }

    /// The file's delay number `k` (as written, before any parameter is set).
    pub fn delay(&self, k: usize) -> Result<f64, String> {
        let list: Vec<f64> = match &self.base {
            Base::Qp(spec) => spec.delays.clone(),
            Base::Tds(spec) => match &spec.ha {
                Some(ha) => ha.clone(),
                None => spec.feedback.iter().map(|f| f.delay).collect(),
            },
            Base::Text { .. } => {
                return Err("a file with placeholders: give the nominal as tau[K]=VALUE".into());
            }
        };
        list.get(k)
            .copied()
            .ok_or_else(|| format!("tau[{k}]: the file has {} delays", list.len()))
    }

    /// Whether the file is a quasipolynomial.
    pub fn is_qp(&self) -> bool {
        match &self.base {
            Base::Qp(_) => true,
            Base::Tds(_) => false,
            Base::Text { qp, .. } => *qp,
        }
    }
}

/// A quasipolynomial file as a family.
pub struct QpFamily<'a>(pub &'a Template);

impl Family for QpFamily<'_> {
    type System = Quasipolynomial;
    fn at(&self, p: &[f64]) -> Result<Quasipolynomial, String> {
        self.0.quasipolynomial(p)
    }
}

/// A system file as a family (its characteristic function by the path that fits it: a
/// structure through its undamped modes, else the determinant).
pub struct TdsFamily<'a>(pub &'a Template);

impl Family for TdsFamily<'_> {
    type System = MatrixSystem;
    fn at(&self, p: &[f64]) -> Result<MatrixSystem, String> {
        self.0.determinant(p)
    }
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
    match Binding::parse(name.trim())? {
        Binding::Placeholder(n) => Ok((n, v)),
        _ => bail!("--set '{text}': only placeholders are set (delays by index go in the file)"),
    }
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
            unquote_placeholders(&text)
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
        let text = sweeps::analyses::substitute_values(&self.text, values).map_err(|e| {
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
