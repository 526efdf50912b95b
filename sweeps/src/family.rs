//! Systems with named parameters: a quasipolynomial or matrix-system file (`roots --qp` /
//! `--tds` files) whose placeholders `{name}` (`{-name}` for the negated value) and delays
//! `tau[k]` (the k-th entry of the file's delay list: `delays`, `hA`, or the `feedback` terms'
//! delays) are set at each point, or whose delays are all scaled together: the families of
//! `drtk chart`, `drtk margin` and the `chart` sweep (`docs/theory.md` section 15.1).

use analysis::chart::{Axis, Family};
use analysis::model::SystemSpec;
use analysis::quasipoly::{Layout, QuasipolySpec, Quasipolynomial};
use analysis::roots::MatrixSystem;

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
    pub fn parse(name: &str) -> Result<Self, String> {
        if let Some(rest) = name.strip_prefix("tau[") {
            let Some(k) = rest.strip_suffix(']').and_then(|k| k.parse::<usize>().ok()) else {
                return Err(format!(
                    "'{name}': a delay by index is tau[K] with K a whole number"
                ));
            };
            return Ok(Self::Delay(k));
        }
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(format!(
                "'{name}': a parameter is a placeholder name (letters, digits, _) or tau[K]"
            ));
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
pub fn unquote_placeholders(text: &str) -> String {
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
    /// The file `origin` with text `text` (`json`: JSON, else TOML; `qp`: a quasipolynomial
    /// file, else a system file) with parameters `params` (their values given at each point,
    /// in order) and fixed placeholder values.
    pub fn from_text(
        origin: &str,
        text: &str,
        json: bool,
        qp: bool,
        layout: Layout,
        params: Vec<Binding>,
        fixed: Vec<(String, f64)>,
    ) -> Result<Self, String> {
        let origin = origin.to_string();
        let templated =
            params.iter().any(|b| matches!(b, Binding::Placeholder(_))) || !fixed.is_empty();
        let base = if templated {
            let text = if json {
                unquote_placeholders(text)
            } else {
                text.to_string()
            };
            Base::Text { text, json, qp }
        } else if qp {
            Base::Qp(parse_text(&origin, text, json)?)
        } else {
            Base::Tds(Box::new(parse_text(&origin, text, json)?))
        };
        for b in &params {
            if let Binding::Placeholder(name) = b
                && let Base::Text { text, .. } = &base
                && !text.contains(&format!("{{{name}}}"))
                && !text.contains(&format!("{{-{name}}}"))
            {
                return Err(format!("{origin}: no placeholder {{{name}}} in the file"));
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
        substitute_values(text, &values)
            .map_err(|e| format!("{}: {e}: give every placeholder a value", self.origin))
    }

    fn quasipolynomial(&self, p: &[f64]) -> Result<Quasipolynomial, String> {
        let mut spec: QuasipolySpec = match &self.base {
            Base::Qp(spec) => spec.clone(),
            Base::Text { text, json, .. } => {
                parse_text(&self.origin, &self.text_at(text, p)?, *json)?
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
                parse_text(&self.origin, &self.text_at(text, p)?, *json)?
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

    /// Whether the file gives a valid system at the parameter values `p` (its placeholders
    /// all set, its delays in range): the instance is built and dropped.
    pub fn check(&self, p: &[f64]) -> Result<(), String> {
        if self.is_qp() {
            self.quasipolynomial(p).map(drop)
        } else {
            self.determinant(p).map(drop)
        }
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

/// A chart's axis `NAME=LO:HI` (`flag` names it in errors): the parameter and its range.
pub fn parse_axis(flag: &str, text: &str) -> Result<(Binding, Axis), String> {
    let usage = || format!("{flag} '{text}': expected NAME=LO:HI, e.g. tau[1]=0:5 or g=-2:3");
    let (name, range) = text.split_once('=').ok_or_else(usage)?;
    let (lo, hi) = range.split_once(':').ok_or_else(usage)?;
    let num = |s: &str| -> Result<f64, String> {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(usage)
    };
    let axis = Axis {
        name: name.trim().to_string(),
        lo: num(lo)?,
        hi: num(hi)?,
    };
    axis.validate().map_err(|e| format!("{flag}: {e}"))?;
    Ok((Binding::parse(name.trim())?, axis))
}

/// Parses the text of a file (`json`: JSON, else TOML) into `T`; one-line errors naming
/// `origin`, a TOML error with its line ("ORIGIN line N: reason").
pub fn parse_text<T: serde::de::DeserializeOwned>(
    origin: &str,
    text: &str,
    json: bool,
) -> Result<T, String> {
    if json {
        serde_json::from_str(text).map_err(|e| format!("{origin}: not a valid file: {e}"))
    } else {
        parse_toml(origin, text)
    }
}

/// Parses TOML text into `T` with one-line errors, the cause first: "ORIGIN line N: reason".
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    origin: impl std::fmt::Display,
    text: &str,
) -> Result<T, String> {
    toml::from_str(text).map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        let reason = e.message().trim().replace('\n', " ");
        match line {
            Some(l) => format!("{origin} line {l}: {reason}"),
            None => format!("{origin}: {reason}"),
        }
    })
}

/// An input-output file with placeholders (`drtk hinf`'s input): an [`IoSpec`] file, or a
/// `roots --tds` file observed at the states `output` (optionally without its feedback, the
/// passive structure), built at each point's values.
///
/// [`IoSpec`]: analysis::hinf::IoSpec
#[derive(Debug, Clone)]
pub struct IoTemplate {
    path: String,
    text: String,
    json: bool,
    output: Option<Vec<usize>>,
    passive: bool,
}

impl IoTemplate {
    /// The file `path` with its `text` (JSON placeholders written as strings are unquoted).
    pub fn from_text(
        path: &str,
        text: &str,
        json: bool,
        output: Option<Vec<usize>>,
        passive: bool,
    ) -> Self {
        Self {
            path: path.into(),
            text: if json {
                unquote_placeholders(text)
            } else {
                text.into()
            },
            json,
            output,
            passive,
        }
    }

    /// The system with the placeholders set to `values`.
    pub fn system(&self, values: &[(&str, f64)]) -> Result<analysis::hinf::IoSystem, String> {
        let text =
            substitute_values(&self.text, values).map_err(|e| format!("{}: {e}", self.path))?;
        match &self.output {
            None => {
                let spec: analysis::hinf::IoSpec = parse_text(&self.path, &text, self.json)?;
                spec.to_system().map_err(|e| format!("{}: {e}", self.path))
            }
            Some(outputs) => {
                let mut spec: SystemSpec = parse_text(&self.path, &text, self.json)?;
                if self.passive {
                    spec.feedback.clear();
                }
                let tds = spec.to_tds().map_err(|e| format!("{}: {e}", self.path))?;
                analysis::hinf::IoSystem::from_tds(&tds, outputs)
                    .map_err(|e| format!("{}: {e}", self.path))
            }
        }
    }
}

/// The text with each `{name}` (or `{-name}`, negated) of `values` replaced; an unknown name is
/// an error listing the known ones.
pub fn substitute_values(text: &str, values: &[(&str, f64)]) -> Result<String, String> {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find('{') {
        out.push_str(&rest[..i]);
        let after = &rest[i + 1..];
        // `{-name}` is the negated value
        let negate = after.starts_with('-');
        let body = if negate { &after[1..] } else { after };
        let name_end = body
            .find(|ch: char| !(ch.is_ascii_alphanumeric() || ch == '_'))
            .unwrap_or(body.len());
        let name = &body[..name_end];
        match (
            values.iter().find(|(n, _)| *n == name),
            body[name_end..].starts_with('}'),
        ) {
            (Some((_, v)), true) => {
                let v = if negate { -v } else { *v };
                out.push_str(&format!("{v:?}"));
                rest = &body[name_end + 1..];
            }
            (None, true) if !name.is_empty() => {
                let known: Vec<&str> = values.iter().map(|(n, _)| *n).collect();
                return Err(format!(
                    "unknown placeholder {{{name}}} (known: {})",
                    known.join(", ")
                ));
            }
            _ => {
                out.push('{');
                rest = after;
            }
        }
    }
    out.push_str(rest);
    Ok(out)
}
