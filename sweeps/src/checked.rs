//! A spec checked against its analysis: the structure (`spec.rs`) and then the analysis's own
//! parameters and settings (`analyses.rs`). It sits above both, so neither imports the other.

use crate::analyses::{Analysis, AnalysisError};
use crate::spec::{Spec, SpecError, invalid_at};

impl Spec {
    /// Parses and validates a spec, its analysis's parameters and settings included; `origin`
    /// names the file in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Self, SpecError> {
        let (spec, settings_span) = Spec::parse_structure(text, origin)?;
        if let Err(why) = Analysis::new(&spec) {
            let span = match why {
                AnalysisError::Settings(_) => settings_span,
                _ => 0..0,
            };
            return Err(invalid_at(text, origin, span, why.field(), why.to_string()));
        }
        Ok(spec)
    }

    /// Reads and parses a spec file.
    pub fn load(path: &std::path::Path) -> Result<Self, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|e| SpecError::Syntax {
            origin: path.display().to_string(),
            message: format!("cannot read the spec: {e}"),
        })?;
        Self::parse(&text, &path.display().to_string())
    }
}
