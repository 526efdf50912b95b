//! Figures from saved results: every figure is built from files the other commands and sweeps
//! write (CSV, JSON), never from a new computation.
//!
//! | figure                     | from                                                    |
//! |----------------------------|---------------------------------------------------------|
//! | `gamma`                    | `gamma.csv` (`drtk boundary --csv`, `drtk paper`), `design.json` for the designs |
//! | `experiment1`              | `experiment1_wd<wd>.csv` (`drtk paper`, `drtk simulate`) |
//! | `experiment2_w<w>`         | `experiment2_w<w>_{primary_alone,passive,dr}.csv`        |
//! | `sensitivity`              | `sensitivity.csv` (`drtk sensitivity --out`)             |
//! | `monte_carlo`              | `monte_carlo.csv`                                        |
//! | `sampled`                  | `sampled.csv`                                            |
//! | `admissible_<stem>`        | an admissible map: `drtk map` CSV or a sweep's `results.csv` |
//! | `frf`                      | `frf.csv` (`drtk identify --out`)                        |
//! | `root_map`                 | `zero_levels.csv` and `roots.json` (`drtk roots --out`)   |

mod catalogue;
pub mod data;
pub mod figure;
pub mod render;
pub mod scale;
pub mod style;
mod table;

pub use table::Table;

pub use catalogue::{discover, paper_figures, structure_figures};
