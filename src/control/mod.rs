//! Discrete-time control blocks of the paper (Muramatsu & Katsura 2020, Sections II-III):
//! numbers in, currents out. Nothing here knows the twin, rapier or the robot model: nominal
//! gravity and friction come in as numbers.
//!
//! - [`filter`]: Tustin low-pass, pseudo-derivative, impedance filter Hv⁻¹.
//! - [`pasf`], [`pasf_high`]: the first-order PASF (eq. 4-6) and the m-th order PASF.
//! - [`dob`], [`rtob`]: DOB-based acceleration control and the reaction torque observer.
//! - [`law`]: Table II as data, one evaluator for all nine controls.
//! - [`objectives`]: Table I, the objectives of each control type and their names.
//! - [`joint`]: the per-joint pipeline [`JointControl`] a simulator calls every tick.
//!
//! Sign convention (eq. 38): f̂ is the reaction torque, positive when it opposes positive
//! motion. Units: SI, joint space, link side.

pub mod dob;
pub mod error;
pub mod filter;
pub mod joint;
pub mod law;
pub mod objectives;
pub mod params;
pub mod pasf;
pub mod pasf_high;
pub mod rtob;
pub mod separator;
pub mod types;

pub use dob::Dob;
pub use error::ControlError;
pub use filter::{ImpedanceFilter, ImpedanceOut, LowPass, PseudoDerivative};
pub use joint::{Commands, JointControl, JointInput, JointTick};
pub use params::{Gains, JointParams, NominalJoint, PasfParams, Startup};
pub use pasf::Pasf;
pub use pasf_high::PasfHigh;
pub use rtob::Rtob;
pub use separator::{SeparationFilter, Separator};
pub use types::ControlType;
