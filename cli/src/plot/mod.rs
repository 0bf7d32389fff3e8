//! PNG figures: of a recording (`patwin plot`, [`recording`]), of a sweep's results
//! (`patwin sweep plot`, [`sweep`]) and the drawing layer shared with the paper's analysis
//! figures (`patwin figures`, [`crate::figures`]).
//!
//! Rendering uses plotters' bitmap backend with a bundled font (no system fonts needed);
//! long series are decimated with min/max envelopes per pixel column ([`envelope`]).

pub mod axis;
pub mod envelope;
pub mod recording;
pub mod render;
pub mod sweep;

pub use recording::{
    CONTACT_SIZE, JOINT_SIZE, PlotError, PlotReport, TASK_SIZE, default_out_dir, plot_recording,
};
