//! Sweeps: many runs of one scenario over axes of its fields, on every core
//! ([`run_sweep`]), split into shards for a cluster's job array ([`Shard`]) and merged again
//! ([`collect()`]).
//!
//! A case is a scenario: the base scenario's JSON with the sweep's `set` fields and one value
//! of every axis written into it, built and run like `patwin run` without a recording. Cases
//! share nothing: each builds its own twin, so their rows do not depend on the order they ran
//! in, the number of jobs, or the machine's shard.

pub mod collect;
pub mod journal;
pub mod path;
pub mod row;
pub mod runner;
pub mod spec;

pub use collect::{Collected, collect};
pub use path::FieldPath;
pub use row::{CaseEnding, ObjectiveCell, Row};
pub use runner::{Manifest, Record, Shard, SweepOptions, SweepReport, run_sweep};
pub use spec::{Axis, AxisKind, Case, Sweep, SweepError, SweepSpec};
