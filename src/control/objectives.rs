//! Table I of the paper: the objectives of each control type (its periodic and aperiodic part,
//! or the one objective of a conventional control) and their names. The verdict (`sim`) and the
//! scenario checks (`scenario`) both name objectives this way.

use serde::Serialize;

use super::ControlType;

/// Which quantity an objective is about (Table I).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// Graded in position (the command's integral), as the paper does.
    Velocity,
    /// Graded in force (reaction torque).
    Force,
    /// Graded as the virtual impedance between angle and reaction torque.
    Impedance,
}

impl Kind {
    /// The word for it in an objective's name.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Velocity => "position",
            Kind::Force => "force",
            Kind::Impedance => "impedance",
        }
    }
}

/// Periodic, aperiodic, or the whole signal (conventional controls).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Part {
    /// The periodic part (PASF).
    Periodic,
    /// The aperiodic part (PASF).
    Aperiodic,
    /// The whole signal (conventional controls).
    Whole,
}

impl Part {
    /// The word for it in an objective's name.
    pub fn name(self) -> &'static str {
        match self {
            Part::Periodic => "periodic",
            Part::Aperiodic => "aperiodic",
            Part::Whole => "whole",
        }
    }
}

/// Table I: the objectives (periodic, aperiodic) of a control type; for a conventional
/// control both are its one objective.
pub fn kinds(c: ControlType) -> (Kind, Kind) {
    use Kind::{Force as F, Impedance as I, Velocity as V};
    match c {
        ControlType::Position => (V, V),
        ControlType::Force => (F, F),
        ControlType::Impedance => (I, I),
        ControlType::Pvaf => (V, F),
        ControlType::Pfav => (F, V),
        ControlType::Pvai => (V, I),
        ControlType::Piav => (I, V),
        ControlType::Pfai => (F, I),
        ControlType::Piaf => (I, F),
    }
}

/// The names of the objectives `control` grades on `joints` (without window suffixes), as an
/// objective's name begins (`joint_1_s periodic position`).
pub fn objective_names(control: ControlType, joints: &[String]) -> Vec<String> {
    let (kp, ka) = kinds(control);
    let parts: &[(Part, Kind)] = if control.is_pa() {
        &[(Part::Periodic, kp), (Part::Aperiodic, ka)]
    } else {
        &[(Part::Whole, kp)]
    };
    joints
        .iter()
        .flat_map(|j| {
            parts
                .iter()
                .map(move |(p, k)| format!("{j} {} {}", p.name(), k.name()))
        })
        .collect()
}
