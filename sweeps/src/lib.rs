//! Sweep jobs of drtk.
//!
//! A sweep is a parameter study: a spec file (TOML, examples under `sweeps/`) names the analysis
//! to run per point and the axes to vary. This crate expands a spec into work items with stable
//! ids, partitions them into shards (one per Slurm array task, or one for a laptop), runs a
//! shard's items in parallel, writes results in chunks that survive interruption, and merges the
//! shards' records into one table. It calls into `analysis` for the mathematics and does no
//! formatting for people: the `drtk` binary does that.
//!
//! Now it holds the axis definitions that the command line and later the spec files share.

pub mod axis;
