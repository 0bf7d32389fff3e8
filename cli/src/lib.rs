//! patwin's tools around the [`patwin`] library: the `patwin` command line ([`cli`]), the figures
//! of recordings and sweeps ([`plot`], [`figures`]), the sweep runner and its Slurm shards
//! ([`sweep`]) and the live Foxglove server ([`live`]).
//!
//! They live in their own crate so that the library a control engineer links against holds the
//! robot, the twin, the controllers, the scenarios, the step loop, recording and the summary,
//! and none of the command line's dependencies (clap, indicatif, plotters, anyhow, the WebSocket
//! server).

pub mod cli;
pub mod figures;
pub mod live;
pub mod plot;
pub mod sweep;
