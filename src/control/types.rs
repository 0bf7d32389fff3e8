//! The nine control types: three conventional controls and the six P/A controls.

use super::error::ControlError;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A control type, named in lowercase as in scenarios and on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum ControlType {
    /// Conventional position control `a = Ki(θcmd - θ) + Kd(vcmd - v)`.
    Position,
    /// Conventional force control `a = Kf(fcmd - f̂)`.
    Force,
    /// Conventional impedance control in admittance form.
    Impedance,
    /// Periodic velocity, aperiodic force.
    Pvaf,
    /// Periodic force, aperiodic velocity.
    Pfav,
    /// Periodic velocity, aperiodic impedance.
    Pvai,
    /// Periodic impedance, aperiodic velocity.
    Piav,
    /// Periodic force, aperiodic impedance.
    Pfai,
    /// Periodic impedance, aperiodic force.
    Piaf,
}

impl ControlType {
    /// All nine, conventional first.
    pub const ALL: [ControlType; 9] = [
        ControlType::Position,
        ControlType::Force,
        ControlType::Impedance,
        ControlType::Pvaf,
        ControlType::Pfav,
        ControlType::Pvai,
        ControlType::Piav,
        ControlType::Pfai,
        ControlType::Piaf,
    ];

    /// The six P/A controls, in the paper's order (Table II, Fig. 7 (a)-(f)): the last six of
    /// [`ControlType::ALL`].
    pub const PA: [ControlType; 6] = {
        let mut pa = [ControlType::Pvaf; 6];
        let mut i = 0;
        while i < 6 {
            pa[i] = Self::ALL[3 + i];
            i += 1;
        }
        pa
    };

    /// The lowercase name.
    pub fn name(self) -> &'static str {
        match self {
            ControlType::Position => "position",
            ControlType::Force => "force",
            ControlType::Impedance => "impedance",
            ControlType::Pvaf => "pvaf",
            ControlType::Pfav => "pfav",
            ControlType::Pvai => "pvai",
            ControlType::Piav => "piav",
            ControlType::Pfai => "pfai",
            ControlType::Piaf => "piaf",
        }
    }

    /// True for the six P/A controls.
    pub fn is_pa(self) -> bool {
        !matches!(
            self,
            ControlType::Position | ControlType::Force | ControlType::Impedance
        )
    }

    /// The conventional control of the same family that runs during start-up (Section IV-A,
    /// control.md): PVAF, PVAI -> position; PFAV, PFAI, PIAF -> force; PIAV -> impedance.
    /// A conventional type is its own start-up control.
    pub fn startup(self) -> ControlType {
        match self {
            ControlType::Pvaf | ControlType::Pvai => ControlType::Position,
            ControlType::Pfav | ControlType::Pfai | ControlType::Piaf => ControlType::Force,
            ControlType::Piav => ControlType::Impedance,
            conventional => conventional,
        }
    }
}

impl fmt::Display for ControlType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ControlType {
    type Err = ControlError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ControlType::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| ControlError::UnknownControlType {
                param: "control.type".into(),
                name: s.to_string(),
            })
    }
}

impl TryFrom<String> for ControlType {
    /// The reason alone: the deserializer names the field.
    type Error = String;

    fn try_from(s: String) -> Result<Self, Self::Error> {
        s.parse().map_err(|e: ControlError| e.reason())
    }
}

impl From<ControlType> for String {
    fn from(c: ControlType) -> String {
        c.name().to_string()
    }
}
