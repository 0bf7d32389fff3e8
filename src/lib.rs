//! patwin: a digital twin of the six-axis MOTOMAN YR-UPJ3 arm for the periodic/aperiodic (P/A)
//! motion control of Muramatsu & Katsura (IEEE TIE 67(9), 2020).
//!
//! Data flows one way through a 10 kHz tick: [`twin`] (the truth: rapier multibody, motors,
//! encoders) -> [`control`] (pure discrete-time blocks, fed with the beliefs of [`robot`]) ->
//! back to the twin's motors; [`contact`] supplies the environment and [`record`] consumes the tick.
//! [`sim`] runs the loop and grades it; [`scenario`] builds everything from a scenario file.
//!
//! The command line, the figures, the sweep runner and the live view are in the `patwin-cli`
//! crate (`cli/`), which builds the `patwin` binary.

#![warn(missing_docs)]

pub mod analysis;
pub mod contact;
pub mod control;
pub mod field;
pub mod output;
pub mod record;
pub mod robot;
pub mod scenario;
pub mod sim;
pub mod twin;
pub mod verify;
