//! The URDF reader and the controller's nominal robot model (its beliefs about the arm).

pub mod description;
pub mod model;

pub use description::{DescriptionError, RobotDescription, UnknownPosture};
pub use model::{IkError, IkOptions, ModelError, ModelJoint, NominalLink, NominalModel};
