//! Saved results read back for figures: a CSV file as named columns.

use analysis::record::RecordStatus;
use anyhow::{Context, anyhow, bail};
use std::path::{Path, PathBuf};

/// A CSV file as named columns of numbers (non-numeric cells are NaN) and of text.
pub struct Table {
    /// The file.
    pub path: PathBuf,
    /// Column names in order.
    pub names: Vec<String>,
    /// Rows of raw cells.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// Reads a CSV file with a header; errors name the file (and the line).
    pub fn read(path: &Path) -> anyhow::Result<Self> {
        let mut r = csv::Reader::from_path(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let names: Vec<String> = r
            .headers()
            .with_context(|| format!("{}: no header line", path.display()))?
            .iter()
            .map(String::from)
            .collect();
        let mut rows = Vec::new();
        for (i, rec) in r.records().enumerate() {
            let rec =
                rec.with_context(|| format!("{}, line {}: malformed", path.display(), i + 2))?;
            rows.push(rec.iter().map(String::from).collect());
        }
        if rows.is_empty() {
            bail!("{}: no data rows", path.display());
        }
        Ok(Self {
            path: path.to_path_buf(),
            names,
            rows,
        })
    }

    fn index(&self, name: &str) -> anyhow::Result<usize> {
        self.names.iter().position(|n| n == name).ok_or_else(|| {
            anyhow!(
                "{}: no column '{name}' (columns: {})",
                self.path.display(),
                self.names.join(", ")
            )
        })
    }

    /// Whether the table has every one of `names`.
    pub fn has(&self, names: &[&str]) -> bool {
        names.iter().all(|n| self.names.iter().any(|m| m == n))
    }

    /// A numeric column (empty cells NaN); a cell that is not a number is an error naming the
    /// line.
    pub fn col(&self, name: &str) -> anyhow::Result<Vec<f64>> {
        self.parsed(name, |s| {
            if s.is_empty() {
                return Ok(f64::NAN);
            }
            s.parse::<f64>()
                .map_err(|_| format!("{name} = '{s}' is not a number"))
        })
    }

    /// A status column, each cell read as the record's typed status.
    pub fn statuses(&self, name: &str) -> anyhow::Result<Vec<RecordStatus>> {
        self.parsed(name, |s| {
            s.parse::<RecordStatus>()
                .map_err(|e| format!("{name}: {e}"))
        })
    }

    /// Column `name`, each trimmed cell through `parse`; an error names the file, the line
    /// and the column.
    fn parsed<T>(
        &self,
        name: &str,
        parse: impl Fn(&str) -> Result<T, String>,
    ) -> anyhow::Result<Vec<T>> {
        let j = self.index(name)?;
        self.rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let s = r.get(j).map_or("", |s| s.trim());
                parse(s).map_err(|e| anyhow!("{}, line {}: {e}", self.path.display(), i + 2))
            })
            .collect()
    }

    /// A text column.
    pub fn text(&self, name: &str) -> anyhow::Result<Vec<String>> {
        let j = self.index(name)?;
        Ok(self
            .rows
            .iter()
            .map(|r| r.get(j).cloned().unwrap_or_default())
            .collect())
    }
}
