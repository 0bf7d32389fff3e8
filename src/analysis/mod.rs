//! Frequency-domain analysis: the PASF response (analytic and measured from the discrete
//! filter), the interference of eq. (7), the complementary sensitivity functions of the
//! controls (with the twin's flexible gears where it has them), the stability margins and T
//! measured on the twin itself ([`twin_response`]).
//! Plain functions returning serde-serializable structs, for the CLI and for figure
//! generation.

pub mod bode;
pub mod gear;
pub mod interference;
pub mod pasf_response;
pub mod sensitivity;
pub mod stability;
pub mod twin_response;

pub use bode::Bode;
pub use pasf_response::{PasfAnalysis, PasfPoint, PasfResponse, pasf_analytic, pasf_response};
pub use sensitivity::{
    Gear, SensitivityParams, SensitivityResponse, complementary_sensitivity, loop_transfer,
    sensitivity_response,
};
pub use stability::{Margins, margins, max_stable_g};
