//! The scenario's `realism` block: how far the twin is from the ideal arm of the paper's
//! transfer functions, and how wrong the controller's nominal model is.
//!
//! A named profile gives every value; the block's other fields override the profile's one by
//! one. `ideal` is the twin as the paper's analysis sees it (no delay, an ideal current source,
//! Coulomb friction, rigid gears, rounding encoders, noiseless sensors, the nominal model equal
//! to the truth); `realistic` is the YR-UPJ3 as it plausibly is (values and sources in
//! `robot/README.md`).

use serde::{Deserialize, Serialize};

use crate::twin::{NoiseParams, Quantization};

/// A named set of realism values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Profile {
    /// The paper's ideal arm: today's twin, bit-identical.
    #[default]
    Ideal,
    /// A real arm: delay, amplifier lag, static friction, truncating encoders, model error.
    Realistic,
}

impl std::fmt::Display for Profile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Profile::Ideal => "ideal",
            Profile::Realistic => "realistic",
        })
    }
}

/// A name that is not a realism profile.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("'{0}' is not a realism profile (ideal, realistic)")]
pub struct UnknownProfile(pub String);

impl std::str::FromStr for Profile {
    type Err = UnknownProfile;
    fn from_str(s: &str) -> Result<Self, UnknownProfile> {
        match s {
            "ideal" => Ok(Profile::Ideal),
            "realistic" => Ok(Profile::Realistic),
            _ => Err(UnknownProfile(s.to_string())),
        }
    }
}

/// How the encoders count (`"nearest"` or `"truncate"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EncoderSpec {
    /// Round to the nearest count (`"nearest"`).
    Nearest,
    /// Round down to the count below (floor), as a real counter does (`"truncate"`).
    Truncate,
}

impl From<EncoderSpec> for Quantization {
    fn from(e: EncoderSpec) -> Self {
        match e {
            EncoderSpec::Nearest => Quantization::Nearest,
            EncoderSpec::Truncate => Quantization::Truncate,
        }
    }
}

/// One value for every joint, or one per joint (URDF order).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same value for every joint (a number).
    All(f64),
    /// One value per joint, URDF order (an array).
    Each(Vec<f64>),
}

impl PerJoint {
    /// The values for `n` joints, or why not (the field at `path`).
    fn values(&self, n: usize, path: String) -> Result<Vec<f64>, crate::field::FieldError> {
        match self {
            PerJoint::All(x) => Ok(vec![*x; n]),
            PerJoint::Each(v) if v.len() == n => Ok(v.clone()),
            PerJoint::Each(v) => Err(crate::field::FieldError::new(
                path,
                format!("{} values for {n} joints", v.len()),
            )),
        }
    }
}

/// Joint flexibility: the gears' torsional stiffness and damping per joint (URDF order), link
/// side. A stiffness of 0 leaves a joint rigid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlexibilitySpec {
    /// Gear stiffness per joint (N m/rad; 0: rigid).
    pub stiffness_n_m_per_rad: Vec<f64>,
    /// Gear damping per joint (N m s/rad).
    pub damping_n_m_s_per_rad: Vec<f64>,
}

/// Relative errors of the controller's nominal model: nominal = value · (1 + error), applied
/// on top of the scenario's own nominal values (`control.gains.jn`, `control.hold.jn`,
/// `nominal.*`). E.g. `"inertia": 0.1` makes every nominal inertia 10 % too large.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelErrorSpec {
    /// Nominal inertia Jn, per joint.
    #[serde(default)]
    pub inertia: Option<PerJoint>,
    /// Nominal torque constant Ktn, per joint.
    #[serde(default)]
    pub torque_constant: Option<PerJoint>,
    /// The friction the RTOB compensates, per joint.
    #[serde(default)]
    pub friction: Option<PerJoint>,
    /// The link masses of the nominal gravity model, per moving link (links 1..=n).
    #[serde(default)]
    pub mass: Option<PerJoint>,
}

/// The encoders' noise (`realism.encoder_noise`): Gaussian, of standard deviation
/// `level_counts`, white at the sample rate or, with `cutoff_hz`, low-passed by a first order
/// (see [`crate::twin::noise`]). Each field given overrides only itself; an absent one is the
/// profile's.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EncoderNoiseSpec {
    /// Standard deviation in encoder counts, per joint (0: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level_counts: Option<PerJoint>,
    /// Cutoff of the first-order low-pass (Hz, at most the Nyquist frequency 1/(2 ts));
    /// absent: white.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cutoff_hz: Option<f64>,
}

/// The drives' current-sensor noise (`realism.current_noise`): as [`EncoderNoiseSpec`], its
/// level in amperes. The drive's current loop regulates the sensed current, so the motor's
/// current carries the noise (see [`crate::twin::actuator`]).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentNoiseSpec {
    /// Standard deviation in amperes (motor side), per joint (0: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level_a: Option<PerJoint>,
    /// Cutoff of the first-order low-pass (Hz, at most the Nyquist frequency 1/(2 ts));
    /// absent: white.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cutoff_hz: Option<f64>,
}

/// The `realism` block: a profile and any values that differ from it.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RealismSpec {
    /// `"ideal"` (default) or `"realistic"`: the values every absent field takes.
    #[serde(default)]
    pub profile: Profile,
    /// Computation and I/O delay (ticks): the current computed at tick k acts from k + d.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay_ticks: Option<usize>,
    /// The current amplifier's bandwidth (Hz), a first-order lag before the saturation; 0: an
    /// ideal current source.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplifier_bandwidth_hz: Option<f64>,
    /// Breakaway torque over Coulomb friction, Fs/Fc (≥ 1; 1: no static peak).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub breakaway_ratio: Option<f64>,
    /// Stribeck velocity (rad/s): the speed over which the static peak fades.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stribeck_velocity_rad_per_s: Option<f64>,
    /// How the encoders count.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder: Option<EncoderSpec>,
    /// Encoder counts per motor revolution, every joint; absent: the robot files' (`motors.json`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder_counts: Option<u32>,
    /// Flexible gears; absent: the profile's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flexibility: Option<FlexibilitySpec>,
    /// Errors of the controller's nominal model; each field given overrides only that error,
    /// the others stay the profile's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_error: Option<ModelErrorSpec>,
    /// The seed of the sensors' noise (one stream per sensor per joint); default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// The encoders' noise; absent: the profile's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder_noise: Option<EncoderNoiseSpec>,
    /// The current sensors' noise; absent: the profile's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_noise: Option<CurrentNoiseSpec>,
}

impl RealismSpec {
    /// The block of a bare profile (what `--realism` puts in place of a scenario's block).
    pub fn profile(profile: Profile) -> Self {
        Self {
            profile,
            ..Self::default()
        }
    }
}

/// Realism values for an `n`-joint arm, resolved and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Realism {
    /// The profile the values start from.
    pub profile: Profile,
    /// Computation and I/O delay (ticks).
    pub delay_ticks: usize,
    /// `None`: an ideal current source.
    pub amplifier_bandwidth_hz: Option<f64>,
    /// Breakaway torque over Coulomb friction, Fs/Fc (1: no static peak).
    pub breakaway_ratio: f64,
    /// Stribeck velocity (rad/s).
    pub stribeck_velocity: f64,
    /// How the encoders count.
    pub quantization: Quantization,
    /// Encoder counts per motor revolution for every joint; `None`: the robot files'.
    pub encoder_counts: Option<u32>,
    /// Per joint: (stiffness N m/rad, damping N m s/rad), `None` where rigid.
    pub flexibility: Vec<Option<(f64, f64)>>,
    /// Relative errors per joint (inertia, torque constant, friction) and per moving link (mass).
    pub inertia_error: Vec<f64>,
    /// Relative error of the nominal torque constant Ktn, per joint.
    pub torque_constant_error: Vec<f64>,
    /// Relative error of the friction the RTOB compensates, per joint.
    pub friction_error: Vec<f64>,
    /// Relative error of the nominal link masses, per moving link.
    pub mass_error: Vec<f64>,
    /// The seed of the sensors' noise streams.
    pub noise_seed: u64,
    /// Per joint: the encoder's noise (level in counts), `None` where exact.
    pub encoder_noise: Vec<Option<NoiseParams>>,
    /// Per joint: the current sensor's noise (level in A), `None` where exact.
    pub current_noise: Vec<Option<NoiseParams>>,
}

/// The `realistic` profile's values (sources in `robot/README.md`, "Realism").
pub mod realistic {
    /// One tick: the controller writes its output at the next sample.
    pub const DELAY_TICKS: usize = 1;
    /// The middle of a servo amplifier's 1-3 kHz current-loop bandwidth.
    pub const AMPLIFIER_BANDWIDTH_HZ: f64 = 2000.0;
    /// robot.md's 1.2-1.5 x Coulomb.
    pub const BREAKAWAY_RATIO: f64 = 1.3;
    /// robot.md's 0.01-0.05 rad/s.
    pub const STRIBECK_VELOCITY: f64 = 0.02;
    /// Identification errors of the nominal model: inertia, torque constant, friction, mass.
    pub const INERTIA_ERROR: f64 = 0.10;
    /// Torque constant: 2 % (nominal Ktn too large).
    pub const TORQUE_CONSTANT_ERROR: f64 = 0.02;
    /// Friction: 10 % too small.
    pub const FRICTION_ERROR: f64 = -0.10;
    /// Link masses: 5 % too large.
    pub const MASS_ERROR: f64 = 0.05;
    /// Encoder noise, counts RMS: the last count of an interpolating 17-bit motor encoder
    /// flickers by about ±1 count at rest, taken as ±2σ (ours). White.
    pub const ENCODER_NOISE_COUNTS: f64 = 0.5;
    /// Current-sensor noise, as a fraction of the drive's full scale (its current limit): 0.2 %
    /// RMS, about 4 LSB of a 12-bit ADC over ±full scale, inside the 0.1-0.5 % typical of
    /// shunt and Hall sensing (ours). White: the sensor's bandwidth is far above 5 kHz.
    pub const CURRENT_NOISE_FULL_SCALE: f64 = 0.002;
}

impl RealismSpec {
    /// The values for an arm whose robot files give the gears `robot_gears` (per joint,
    /// `(stiffness, damping)` or `None`: the `realistic` profile's flexible joints unless the
    /// block gives its own `flexibility`) and the drives' current limits `current_limits_a`
    /// (per joint, A: the full scale of the `realistic` current sensors); an error names the
    /// field (under `realism.`).
    pub fn resolve(
        &self,
        robot_gears: &[Option<(f64, f64)>],
        current_limits_a: &[f64],
    ) -> Result<Realism, crate::field::FieldError> {
        let n = robot_gears.len();
        let field =
            |f: &str, reason: String| crate::field::FieldError::new(format!("realism.{f}"), reason);
        let real = self.profile == Profile::Realistic;
        let pick = |x: Option<f64>, realistic: f64, ideal: f64| {
            x.unwrap_or(if real { realistic } else { ideal })
        };
        let delay_ticks = self
            .delay_ticks
            .unwrap_or(if real { realistic::DELAY_TICKS } else { 0 });
        if delay_ticks > 100 {
            return Err(field(
                "delay_ticks",
                format!("{delay_ticks} ticks must be at most 100"),
            ));
        }
        let bw = pick(
            self.amplifier_bandwidth_hz,
            realistic::AMPLIFIER_BANDWIDTH_HZ,
            0.0,
        );
        if !(bw >= 0.0 && bw.is_finite()) {
            return Err(field(
                "amplifier_bandwidth_hz",
                format!("{bw} Hz must be >= 0 (0: an ideal current source)"),
            ));
        }
        let breakaway_ratio = pick(self.breakaway_ratio, realistic::BREAKAWAY_RATIO, 1.0);
        if !(1.0..=10.0).contains(&breakaway_ratio) {
            return Err(field(
                "breakaway_ratio",
                format!("{breakaway_ratio} must be in [1, 10] (breakaway over Coulomb)"),
            ));
        }
        let stribeck_velocity = pick(
            self.stribeck_velocity_rad_per_s,
            realistic::STRIBECK_VELOCITY,
            0.0,
        );
        if !(stribeck_velocity >= 0.0 && stribeck_velocity.is_finite())
            || (breakaway_ratio > 1.0 && stribeck_velocity <= 0.0)
        {
            return Err(field(
                "stribeck_velocity_rad_per_s",
                format!(
                    "{stribeck_velocity} rad/s must be > 0 with a breakaway ratio above 1 \
                     (>= 0 otherwise)"
                ),
            ));
        }
        let quantization = self
            .encoder
            .unwrap_or(if real {
                EncoderSpec::Truncate
            } else {
                EncoderSpec::Nearest
            })
            .into();
        if self.encoder_counts == Some(0) {
            return Err(field(
                "encoder_counts",
                "0 counts per revolution: must be >= 1".into(),
            ));
        }
        let flexibility = match &self.flexibility {
            None if real => robot_gears.to_vec(),
            None => vec![None; n],
            Some(f) => {
                for (name, v) in [
                    ("stiffness_n_m_per_rad", &f.stiffness_n_m_per_rad),
                    ("damping_n_m_s_per_rad", &f.damping_n_m_s_per_rad),
                ] {
                    if v.len() != n {
                        return Err(field(
                            &format!("flexibility.{name}"),
                            format!("{} values for {n} joints", v.len()),
                        ));
                    }
                    if let Some((i, x)) = v
                        .iter()
                        .enumerate()
                        .find(|(_, x)| !(**x >= 0.0 && x.is_finite()))
                    {
                        return Err(field(
                            &format!("flexibility.{name}[{i}]"),
                            format!("{x} must be >= 0"),
                        ));
                    }
                }
                f.stiffness_n_m_per_rad
                    .iter()
                    .zip(&f.damping_n_m_s_per_rad)
                    .map(|(&k, &c)| (k > 0.0).then_some((k, c)))
                    .collect()
            }
        };
        let empty = ModelErrorSpec::default();
        let me = self.model_error.as_ref().unwrap_or(&empty);
        let errors = |name: &str, x: &Option<PerJoint>, realistic: f64| {
            let v = match x {
                Some(p) => p.values(n, format!("realism.model_error.{name}"))?,
                // A field overrides only itself: the profile's other errors stay.
                None if real => vec![realistic; n],
                None => vec![0.0; n],
            };
            match v
                .iter()
                .enumerate()
                .find(|(_, e)| !(**e > -1.0 && **e <= 10.0))
            {
                Some((i, e)) => Err(field(
                    &format!("model_error.{name}[{i}]"),
                    format!("{e} must be a relative error in (-1, 10]"),
                )),
                None => Ok(v),
            }
        };
        // Sensor noise: a level per joint (the block's, else the profile's), a cutoff for all.
        let noise = |name: &str,
                     unit: &str,
                     level: Option<&PerJoint>,
                     cutoff_hz: Option<f64>,
                     realistic: &dyn Fn(usize) -> f64|
         -> Result<Vec<Option<NoiseParams>>, crate::field::FieldError> {
            let levels = match level {
                Some(p) => p.values(n, format!("realism.{name}.{unit}"))?,
                None if real => (0..n).map(realistic).collect(),
                None => vec![0.0; n],
            };
            let params = |level| NoiseParams { level, cutoff_hz };
            if let Some((i, p)) = (levels.iter().map(|&l| params(l)).enumerate())
                .find(|(_, p)| p.check_level().is_err())
            {
                let reason = p.check_level().unwrap_err();
                return Err(field(&format!("{name}.{unit}[{i}]"), reason));
            }
            if let Some(f) = cutoff_hz
                && !(f > 0.0 && f.is_finite())
            {
                // The Nyquist bound needs ts: the twin checks it (`NoiseParams::check_cutoff`).
                return Err(field(
                    &format!("{name}.cutoff_hz"),
                    format!("{f} Hz must be > 0 (absent: white noise)"),
                ));
            }
            Ok(levels
                .into_iter()
                .map(|l| (l > 0.0).then(|| params(l)))
                .collect())
        };
        if current_limits_a.len() != n {
            return Err(field(
                "current_noise",
                format!("{} current limits for {n} joints", current_limits_a.len()),
            ));
        }
        let enc = self.encoder_noise.clone().unwrap_or_default();
        let cur = self.current_noise.clone().unwrap_or_default();
        let encoder_noise = noise(
            "encoder_noise",
            "level_counts",
            enc.level_counts.as_ref(),
            enc.cutoff_hz,
            &|_| realistic::ENCODER_NOISE_COUNTS,
        )?;
        let current_noise = noise(
            "current_noise",
            "level_a",
            cur.level_a.as_ref(),
            cur.cutoff_hz,
            &|j| realistic::CURRENT_NOISE_FULL_SCALE * current_limits_a[j],
        )?;
        Ok(Realism {
            profile: self.profile,
            delay_ticks,
            amplifier_bandwidth_hz: (bw > 0.0).then_some(bw),
            breakaway_ratio,
            stribeck_velocity,
            quantization,
            encoder_counts: self.encoder_counts,
            flexibility,
            inertia_error: errors("inertia", &me.inertia, realistic::INERTIA_ERROR)?,
            torque_constant_error: errors(
                "torque_constant",
                &me.torque_constant,
                realistic::TORQUE_CONSTANT_ERROR,
            )?,
            friction_error: errors("friction", &me.friction, realistic::FRICTION_ERROR)?,
            mass_error: errors("mass", &me.mass, realistic::MASS_ERROR)?,
            noise_seed: self.seed.unwrap_or(0),
            encoder_noise,
            current_noise,
        })
    }
}
