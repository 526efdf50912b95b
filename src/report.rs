//! Plain-text tables and number formatting for people.

/// `x` with `digits` significant digits, fixed notation for moderate magnitudes.
pub fn sig(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-4..9).contains(&mag) {
        return format!("{:.*e}", digits.saturating_sub(1), x);
    }
    let decimals = (digits as i32 - 1 - mag).max(0) as usize;
    format!("{x:.decimals$}")
}

/// A table with a header row, printed with aligned columns.
pub struct Table {
    header: Vec<String>,
    right: Vec<bool>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with the given column headings, all left-aligned.
    pub fn new(header: &[&str]) -> Self {
        Self {
            header: header.iter().map(|s| s.to_string()).collect(),
            right: vec![false; header.len()],
            rows: Vec::new(),
        }
    }

    /// Right-aligns the given columns (numbers).
    pub fn right(mut self, columns: &[usize]) -> Self {
        for &j in columns {
            self.right[j] = true;
        }
        self
    }

    /// Appends a row (as many cells as headings).
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    /// The table as text, columns separated by two spaces.
    pub fn render(&self) -> String {
        let n = self.header.len();
        let width: Vec<usize> = (0..n)
            .map(|j| {
                self.rows
                    .iter()
                    .map(|r| r[j].chars().count())
                    .chain([self.header[j].chars().count()])
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let line = |cells: &[String]| {
            let mut out = String::new();
            for (j, cell) in cells.iter().enumerate() {
                let pad = width[j] - cell.chars().count();
                if j > 0 {
                    out.push_str("  ");
                }
                if self.right[j] {
                    out.push_str(&" ".repeat(pad));
                    out.push_str(cell);
                } else {
                    out.push_str(cell);
                    out.push_str(&" ".repeat(pad));
                }
            }
            out.trim_end().to_string() + "\n"
        };
        let mut out = line(&self.header);
        out.push_str(&line(
            &width.iter().map(|w| "-".repeat(*w)).collect::<Vec<_>>(),
        ));
        for r in &self.rows {
            out.push_str(&line(r));
        }
        out
    }
}

/// The columns of a receptance row ([`receptance_cells`]), after any the caller puts first.
pub const RECEPTANCE_COLUMNS: [&str; 6] = [
    "mass",
    "DR on: peak (m/N)",
    "at (rad/s)",
    "DR off: peak (m/N)",
    "at (rad/s)",
    "status on/off",
];

/// A receptance's cells (`drtk paper` and `design --structure`): the mass, each peak (`inf`
/// when the loop is unstable) and its frequency (`-` without one), the two statuses.
pub fn receptance_cells(r: &analysis::hinf::Receptance) -> Vec<String> {
    let cells = |p: &analysis::hinf::Peak| {
        (
            if p.norm.is_finite() {
                sig(p.norm, 6)
            } else {
                "inf".into()
            },
            p.frequency.map_or_else(|| "-".into(), |w| sig(w, 6)),
        )
    };
    let (on, on_w) = cells(&r.law_on);
    let (off, off_w) = cells(&r.law_off);
    vec![
        r.mass.clone(),
        on,
        on_w,
        off,
        off_w,
        format!("{}/{}", r.law_on.status.name(), r.law_off.status.name()),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(sig(58.705_961_956_203, 8), "58.705962");
        assert_eq!(sig(-0.012_411_976, 4), "-0.01241");
        assert_eq!(sig(1.0, 3), "1.00");
        assert_eq!(sig(3.4e-6, 2), "3.4e-6");
    }
}
