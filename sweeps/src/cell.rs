//! What a sweep point writes: its result cells and status, formatted only when written, numbers
//! in the shortest form that reads back exactly.

/// What one point gives: its result cells and its `status` (the root finder's status for the
/// analyses that certify roots, `ok` otherwise; a failed point records `failed` instead).
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// One cell per result column.
    pub values: Vec<Cell>,
    /// The record's `status`.
    pub status: String,
}

/// One result cell; formatted only when written, without allocating for numbers.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number, written in the shortest form that reads back exactly.
    Number(f64),
    /// A number or nothing (an empty cell).
    Maybe(Option<f64>),
    /// A count.
    Count(usize),
    /// A flag, `true` or `false`.
    Flag(bool),
    /// Text.
    Text(String),
}

impl Cell {
    /// Whether a number cell is finite (text and empty cells are).
    pub fn is_finite(&self) -> bool {
        match self {
            Cell::Number(x) | Cell::Maybe(Some(x)) => x.is_finite(),
            _ => true,
        }
    }

    /// Writes the cell as one CSV field.
    pub fn write<W: std::io::Write>(&self, w: &mut csv::Writer<W>) -> csv::Result<()> {
        match self {
            Cell::Number(x) | Cell::Maybe(Some(x)) => write_number(w, *x),
            Cell::Maybe(None) => w.write_field(""),
            Cell::Count(n) => w.write_field(n.to_string()),
            Cell::Flag(b) => w.write_field(if *b { "true" } else { "false" }),
            Cell::Text(t) => w.write_field(t),
        }
    }
}

impl Outcome {
    /// The cells of an analysis without a root certificate of its own: status `ok`.
    pub fn ok(values: Vec<Cell>) -> Self {
        Self {
            values,
            status: "ok".into(),
        }
    }
}

/// A number cell.
pub fn number(x: f64) -> Cell {
    Cell::Number(x)
}

/// A number-or-empty cell.
pub fn maybe(x: Option<f64>) -> Cell {
    Cell::Maybe(x)
}

/// A flag cell.
pub fn flag(b: bool) -> Cell {
    Cell::Flag(b)
}

/// A count cell.
pub fn count(n: usize) -> Cell {
    Cell::Count(n)
}

/// Writes a number as a CSV field: the shortest representation that reads back exactly.
pub fn write_number<W: std::io::Write>(w: &mut csv::Writer<W>, x: f64) -> csv::Result<()> {
    if x.is_finite() {
        w.write_field(ryu::Buffer::new().format_finite(x))
    } else {
        w.write_field(format!("{x}"))
    }
}
