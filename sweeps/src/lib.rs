//! Sweep jobs of drtk.
//!
//! A sweep is a parameter study: a spec file (TOML, examples under `sweeps/`, see [`spec`])
//! names the analysis to run per point ([`analyses`]) and the axes to vary. This crate expands
//! a spec into work items with stable ids and partitions them into chunks and shards
//! ([`plan`]), runs a shard's chunks in parallel with rayon, writing each chunk atomically so
//! that an interrupted run resumes where it stopped ([`run`]), merges the chunks into one table
//! with a sidecar ([`merge`]), and writes Slurm job-array scripts ([`slurm`]). Slurm is the
//! distribution mechanism and a shared file system carries the results: no scheduler or
//! protocol of its own. Results are the same bytes whatever the shard count, thread count or
//! interruptions, because a chunk is computed sequentially from the spec alone.

pub mod analyses;
pub mod axis;
pub mod cell;
mod checked;
pub mod family;
pub mod integrity;
pub mod layout;
pub mod merge;
pub mod plan;
pub mod point;
pub mod run;
pub mod slurm;
pub mod spec;
pub mod write;
