//! Frequency-domain analysis: the PASF response (analytic and measured from the discrete
//! filter), the interference of eq. (7), and the complementary sensitivity functions of
//! the controls. Plain functions returning serde-serializable structs, for the CLI and for
//! figure generation.

pub mod bode;
pub mod interference;
pub mod pasf_response;
pub mod sensitivity;
pub mod stability;

pub use bode::Bode;
pub use pasf_response::{PasfAnalysis, PasfPoint, PasfResponse, pasf_analytic, pasf_response};
pub use sensitivity::{
    SensitivityParams, SensitivityResponse, complementary_sensitivity, loop_transfer,
    sensitivity_response,
};
pub use stability::{Margins, margins, max_stable_g};
