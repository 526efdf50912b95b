//! Expansion of a spec into work items with stable ids, chunks and shards.
//!
//! Point `id` is its index in the expansion order (grid: the last axis innermost; zip: in
//! step), a function of the spec alone, so the same point has the same id on every machine.
//! Chunk `c` holds ids `[c B, (c + 1) B)` for the spec's chunk size `B`; shard `k` of `n` owns
//! the chunks with `c mod n = k`: disjoint, covering, and balanced to one chunk. A chunk's
//! results do not depend on the shard count, which is what makes merged output identical for
//! any partition.

use crate::point::{Point, slot};
use crate::spec::{Mode, Spec};

/// A shard `k` of `n` (0-based `k < n`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `0 <= k < n`.
    pub k: usize,
    /// The number of shards, >= 1.
    pub n: usize,
}

/// Why a shard is invalid.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// Not of the form `k/n` with `0 <= k < n`.
    #[error("shard '{0}': expected k/n with 0 <= k < n (e.g. 0/4)")]
    Syntax(String),
}

impl Shard {
    /// The whole sweep as one shard.
    pub const ALL: Shard = Shard { k: 0, n: 1 };

    /// A shard, checked.
    pub fn new(k: usize, n: usize) -> Result<Self, ShardError> {
        if n == 0 || k >= n {
            return Err(ShardError::Syntax(format!("{k}/{n}")));
        }
        Ok(Self { k, n })
    }

    /// Parses `k/n`.
    pub fn parse(text: &str) -> Result<Self, ShardError> {
        let bad = || ShardError::Syntax(text.into());
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let k = k.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Self::new(k, n).map_err(|_| bad())
    }

    /// The shard of a Slurm array task, from `SLURM_ARRAY_TASK_ID`, `SLURM_ARRAY_TASK_COUNT`
    /// and `SLURM_ARRAY_TASK_MIN` (`k = id - min`, `n = count`), if they are set.
    pub fn from_slurm(env: impl Fn(&str) -> Option<String>) -> Result<Option<Self>, ShardError> {
        let (Some(id), Some(count)) = (env("SLURM_ARRAY_TASK_ID"), env("SLURM_ARRAY_TASK_COUNT"))
        else {
            return Ok(None);
        };
        let min = env("SLURM_ARRAY_TASK_MIN").unwrap_or_else(|| "0".into());
        let text = format!("{id}-{min}/{count}");
        let bad = || ShardError::Syntax(text.clone());
        let id: usize = id.trim().parse().map_err(|_| bad())?;
        let min: usize = min.trim().parse().map_err(|_| bad())?;
        let n: usize = count.trim().parse().map_err(|_| bad())?;
        let k = id.checked_sub(min).ok_or_else(bad)?;
        Self::new(k, n).map(Some).map_err(|_| bad())
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// The expanded sweep.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The parameters that are set, in column order: the fixed ones (alphabetical), then the
    /// axes (outermost first).
    pub names: Vec<String>,
    fixed: Vec<(usize, f64)>,
    axes: Vec<(usize, Vec<f64>)>,
    mode: Mode,
    len: usize,
    chunk_size: usize,
}

impl Plan {
    /// The plan of a validated spec.
    pub fn new(spec: &Spec) -> Self {
        let index = |name: &str| slot(name).expect("validated name");
        let fixed: Vec<(usize, f64)> = spec.fixed.iter().map(|(n, v)| (index(n), *v)).collect();
        let axes: Vec<(usize, Vec<f64>)> = spec
            .axes
            .iter()
            .map(|a| (index(&a.name), a.axis.values()))
            .collect();
        let names = spec
            .fixed
            .keys()
            .cloned()
            .chain(spec.axes.iter().map(|a| a.name.clone()))
            .collect();
        Self {
            names,
            fixed,
            axes,
            mode: spec.mode,
            len: spec.len(),
            chunk_size: spec.output.chunk_size,
        }
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The parameters of point `id` (`id < len`).
    pub fn params(&self, id: usize) -> Point {
        let mut p = Point::default();
        for &(i, v) in &self.fixed {
            p.set_slot(i, v);
        }
        match self.mode {
            Mode::Zip => {
                for (i, values) in &self.axes {
                    p.set_slot(*i, values[id]);
                }
            }
            Mode::Grid => {
                let mut rest = id;
                for (i, values) in self.axes.iter().rev() {
                    p.set_slot(*i, values[rest % values.len()]);
                    rest /= values.len();
                }
            }
        }
        p
    }

    /// The values of the set parameters of point `id`, in [`Plan::names`] order.
    pub fn values(&self, id: usize) -> Vec<f64> {
        let p = self.params(id);
        self.fixed
            .iter()
            .map(|&(i, _)| i)
            .chain(self.axes.iter().map(|(i, _)| *i))
            .map(|i| p.slot_value(i).expect("set"))
            .collect()
    }

    /// The number of chunks.
    pub fn chunks(&self) -> usize {
        self.len.div_ceil(self.chunk_size)
    }

    /// The ids of chunk `c`.
    pub fn chunk_ids(&self, c: usize) -> std::ops::Range<usize> {
        let start = c * self.chunk_size;
        start..(start + self.chunk_size).min(self.len)
    }

    /// The chunks of a shard, in order.
    pub fn shard_chunks(&self, shard: Shard) -> Vec<usize> {
        (shard.k..self.chunks()).step_by(shard.n).collect()
    }
}
