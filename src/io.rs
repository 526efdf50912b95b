//! Input files: quasipolynomials in JSON or TOML, `{"delays": [...], "coefs": [[...], ...]}`, and
//! the hash that ties a saved result to the file it came from.

use analysis::quasipoly::{Layout, QuasipolySpec, Quasipolynomial};
use anyhow::{Context, bail};
use std::path::Path;

/// File formats, from the extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Json,
    Toml,
}

fn format_of(path: &Path) -> anyhow::Result<Format> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("json") => Ok(Format::Json),
        Some(e) if e.eq_ignore_ascii_case("toml") => Ok(Format::Toml),
        _ => bail!(
            "{}: unknown file type (expected .json or .toml)",
            path.display()
        ),
    }
}

/// Whether `path` is a JSON file (else TOML), by its extension.
pub fn is_json(path: &Path) -> anyhow::Result<bool> {
    Ok(format_of(path)? == Format::Json)
}

/// Reads a quasipolynomial, its rows in the given layout (`Layout::Qpmr` for QPmR input).
pub fn read_quasipolynomial(path: &Path, layout: Layout) -> anyhow::Result<Quasipolynomial> {
    let format = format_of(path)?;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read quasipolynomial file {}", path.display()))?;
    let spec: QuasipolySpec = match format {
        Format::Json => serde_json::from_str(&text)
            .with_context(|| format!("{}: not a quasipolynomial", path.display()))?,
        Format::Toml => toml::from_str(&text)
            .with_context(|| format!("{}: not a quasipolynomial", path.display()))?,
    };
    spec.to_quasipolynomial(layout)
        .with_context(|| format!("{}: invalid quasipolynomial", path.display()))
}

/// Reads a matrix time-delay system (`docs/theory.md` section 12), JSON or TOML by extension,
/// validated. An input-output file is refused: what it feeds into the state is not a system
/// file's `input`, and dropping it would simulate another system.
pub fn read_system(path: &Path) -> anyhow::Result<analysis::model::Tds> {
    let (format, text) = read_text(path)?;
    parse_system(path, format, &text)?
        .to_tds()
        .with_context(|| format!("{}: invalid system", path.display()))
}

fn read_text(path: &Path) -> anyhow::Result<(Format, String)> {
    let format = format_of(path)?;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read system file {}", path.display()))?;
    Ok((format, text))
}

fn parse_system(
    path: &Path,
    format: Format,
    text: &str,
) -> anyhow::Result<analysis::model::SystemSpec> {
    match format {
        Format::Json => serde_json::from_str(text)
            .with_context(|| format!("{}: not a system file", path.display())),
        Format::Toml => crate::config::parse_toml(path.display(), text),
    }
}

/// Reads a system file as written (JSON or TOML by extension), not yet validated, for its
/// roots: an input-output file (`drtk hinf`'s, with `B`, `C`, `D`) gives its state equation.
pub fn read_system_spec(path: &Path) -> anyhow::Result<analysis::model::SystemSpec> {
    let (format, text) = read_text(path)?;
    parse_system(path, format, &text).or_else(|err| {
        let io: Option<analysis::hinf::IoSpec> = match format {
            Format::Json => serde_json::from_str(&text).ok(),
            Format::Toml => crate::config::parse_toml(path.display(), &text).ok(),
        };
        // the system file's own error unless the file is an input-output system
        io.filter(|io| !io.a.is_empty())
            .map(|io| io.state_equation())
            .ok_or(err)
    })
}

/// The characteristic function of a system file by the path that fits it
/// ([`analysis::roots::MatrixSystem`]).
pub fn read_matrix_system(path: &Path) -> anyhow::Result<analysis::roots::MatrixSystem> {
    analysis::roots::MatrixSystem::from_spec(&read_system_spec(path)?)
        .with_context(|| format!("{}: invalid system", path.display()))
}

/// Writes a quasipolynomial in drtk's ascending layout, as JSON or TOML by extension.
pub fn write_quasipolynomial(path: &Path, q: &Quasipolynomial) -> anyhow::Result<()> {
    let spec = q.to_spec();
    let text = match format_of(path)? {
        Format::Json => serde_json::to_string_pretty(&spec)? + "\n",
        Format::Toml => toml::to_string(&spec)?,
    };
    crate::output::write_file(path, text.as_bytes())
}

/// Reads a structure file (`docs/theory.md` section 13.1), JSON or TOML by extension: the
/// validated structure and the file's `[design]` table.
pub fn read_structure(
    path: &Path,
) -> anyhow::Result<(
    analysis::absorption::MdofStructure,
    analysis::absorption::DesignSpec,
)> {
    let format = format_of(path)?;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read structure file {}", path.display()))?;
    parse_structure(path.display(), &text, format == Format::Json)
}

/// Parses and validates the text of a structure file (`json`: JSON, else TOML); `origin`
/// names it in errors.
pub fn parse_structure(
    origin: impl std::fmt::Display,
    text: &str,
    json: bool,
) -> anyhow::Result<(
    analysis::absorption::MdofStructure,
    analysis::absorption::DesignSpec,
)> {
    let file: analysis::absorption::StructureFile = if json {
        serde_json::from_str(text).with_context(|| format!("{origin}: not a structure file"))?
    } else {
        crate::config::parse_toml(&origin, text)?
    };
    let structure = file
        .structure
        .build()
        .with_context(|| format!("{origin}: invalid structure"))?;
    Ok((structure, file.design))
}

/// The SHA-256 of a file's bytes, as lowercase hex.
pub fn file_sha256(path: &Path) -> anyhow::Result<String> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(sweeps::integrity::sha256_hex(&bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_json_and_toml_exactly() {
        let q = Quasipolynomial::new(
            vec![0.0, 0.012],
            vec![
                vec![191.080_064_481_461_6, 13.823_171_288_870_784, 1.0],
                vec![31.545_385_253_198_823, -13.633_492_274_905_626],
            ],
        )
        .unwrap();
        let dir = std::env::temp_dir().join(format!("drtk-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for name in ["q.json", "q.toml"] {
            let path = dir.join(name);
            write_quasipolynomial(&path, &q).unwrap();
            assert_eq!(read_quasipolynomial(&path, Layout::Ascending).unwrap(), q);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unknown_extension_and_missing_file_are_errors() {
        assert!(read_quasipolynomial(Path::new("q.txt"), Layout::Ascending).is_err());
        let err =
            read_quasipolynomial(Path::new("/nonexistent/q.json"), Layout::Ascending).unwrap_err();
        assert!(format!("{err:#}").contains("/nonexistent/q.json"));
    }
}
