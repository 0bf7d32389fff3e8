//! The safety monitor: contact-force limits per body and the protective stop.
//!
//! ISO/TS 15066 sets two limits per body region: one for transient contact (a brief impact the
//! body can recoil from) and a lower one for quasi-static contact (a clamp or a sustained
//! press). The monitor classifies each contact by its age: a contact is transient for its first
//! `quasi_static_s` (0.5 s) and quasi-static from then on, until the body lifts off. It reads the
//! force through its sensor ([`super::sensor::ForceSensor`]), not the engine's per-tick value.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::region::BodyRegion;

/// A contact-force limit (ISO/TS 15066 style: a transient and a quasi-static threshold).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceLimit {
    /// The limit of a transient contact (N): trip above it at any time.
    pub transient_n: f64,
    /// The limit of a quasi-static contact (N): trip above it once the contact is older than
    /// `quasi_static_s`.
    pub quasi_static_n: f64,
    /// How long a contact counts as transient (s).
    pub quasi_static_s: f64,
}

impl ForceLimit {
    /// ISO/TS 15066 hand and fingers: 280 N transient, 140 N quasi-static (transient for the
    /// first 0.5 s of a contact).
    pub const ISO_HAND: ForceLimit = ForceLimit {
        transient_n: 280.0,
        quasi_static_n: 140.0,
        quasi_static_s: 0.5,
    };
}

/// A protective stop: what tripped, when, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trip {
    /// Body whose limit tripped ("wall" or "operator").
    pub body: String,
    /// Simulation time of the trip (s).
    pub time_s: f64,
    /// Force at the trip (N).
    pub force_n: f64,
    /// The limit that was exceeded.
    pub reason: String,
}

/// The operator's limit in a scenario (`safety.operator`): absent, the operator's body
/// region's ISO/TS 15066 limits; `null`, no monitor; an object, that limit.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum OperatorLimit {
    /// Absent: the ISO/TS 15066 limits of the operator's body region (default).
    #[default]
    BodyRegion,
    /// `null`: no monitor of the operator.
    Off,
    /// An object: that limit.
    Limit(ForceLimit),
}

impl OperatorLimit {
    /// The limit for an operator of body region `region`.
    pub fn resolve(self, region: BodyRegion) -> Option<ForceLimit> {
        match self {
            Self::BodyRegion => Some(region.limit()),
            Self::Off => None,
            Self::Limit(l) => Some(l),
        }
    }
}

impl Serialize for OperatorLimit {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::BodyRegion => s.serialize_str("body_region"),
            Self::Off => s.serialize_none(),
            Self::Limit(l) => l.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for OperatorLimit {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Repr {
            Limit(ForceLimit),
            Word(String),
        }
        match Option::<Repr>::deserialize(d)? {
            None => Ok(Self::Off),
            Some(Repr::Limit(l)) => Ok(Self::Limit(l)),
            Some(Repr::Word(w)) if w == "body_region" => Ok(Self::BodyRegion),
            Some(Repr::Word(w)) => Err(serde::de::Error::custom(format!(
                "'{w}': expected a limit {{transient_n, quasi_static_n, quasi_static_s}}, \
                 \"body_region\" or null"
            ))),
        }
    }
}

/// Watches one body's contact force against its limit.
#[derive(Debug, Clone)]
pub struct Monitor {
    body: String,
    limit: ForceLimit,
    /// When the current contact began (s); `None` without contact.
    contact_since: Option<f64>,
}

impl Monitor {
    /// A monitor of `body` with `limit`.
    pub fn new(body: &str, limit: ForceLimit) -> Self {
        Self {
            body: body.to_string(),
            limit,
            contact_since: None,
        }
    }

    /// Checks the sensed force `force_n` (N) at time `t` (s), `touching` saying whether the
    /// body is in contact; returns a trip when the limit of the contact's regime is exceeded.
    pub fn check(&mut self, t: f64, force_n: f64, touching: bool) -> Option<Trip> {
        let trip = |reason: String| Trip {
            body: self.body.clone(),
            time_s: t,
            force_n,
            reason,
        };
        if force_n > self.limit.transient_n {
            return Some(trip(format!(
                "above the transient limit {} N",
                self.limit.transient_n
            )));
        }
        if !touching {
            self.contact_since = None;
            return None;
        }
        let since = *self.contact_since.get_or_insert(t);
        if t - since > self.limit.quasi_static_s && force_n > self.limit.quasi_static_n {
            return Some(trip(format!(
                "above the quasi-static limit {} N in a contact older than {} s",
                self.limit.quasi_static_n, self.limit.quasi_static_s
            )));
        }
        None
    }
}
