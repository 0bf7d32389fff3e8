//! The robot as its files describe it: a URDF (kinematics, inertials, limits, friction, gear
//! ratios in `<transmission>`) plus `motors.json` beside it (torque constants, rotor inertias,
//! current limits, encoder resolution) and `postures.json` (named initial postures).
//!
//! This is data, not physics: the twin ([`crate::twin`]) copies it into its true parameters and
//! the nominal model ([`crate::robot::model`]) into the controller's beliefs. Neither shares a
//! struct with the other.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use serde::Deserialize;

/// A problem with a robot description; every message names the file and the element.
#[derive(Debug, thiserror::Error)]
pub enum DescriptionError {
    /// The file could not be read.
    #[error("{file}: cannot read: {reason}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        reason: String,
    },
    /// The XML or JSON is malformed.
    #[error("{file}: malformed: {reason}")]
    Malformed {
        /// The file.
        file: PathBuf,
        /// The parser's message.
        reason: String,
    },
    /// An element is valid URDF but not something the twin supports, or is inconsistent.
    #[error("{file}: {element}: {reason}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// The element (e.g. `joint joint_1_s`).
        element: String,
        /// What is wrong with it.
        reason: String,
    },
}

/// A posture name the robot files do not define.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown posture '{name}' (known: {})", known.join(", "))]
pub struct UnknownPosture {
    /// The name asked for.
    pub name: String,
    /// The postures the robot files define.
    pub known: Vec<String>,
}

/// A collision or visual primitive, in its link's frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// Full edge lengths (m).
    Box {
        /// Edge lengths along x, y, z (m).
        size: Vector3<f64>,
    },
    /// Axis along local z; radius and full length (m).
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length (m).
        length: f64,
    },
    /// Axis along local z; radius and length of the cylindrical part (m).
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length of the cylindrical part (m).
        length: f64,
    },
    /// Radius (m).
    Sphere {
        /// Radius (m).
        radius: f64,
    },
}

/// A primitive placed in its link's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// Pose of the primitive in the link frame.
    pub origin: Isometry3<f64>,
    /// The primitive.
    pub geometry: Geometry,
    /// RGBA colour in 0..1 (visuals only; grey when the URDF names none).
    pub rgba: [f64; 4],
}

/// One rigid link of the serial chain.
#[derive(Debug, Clone)]
pub struct LinkDescription {
    /// URDF link name.
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, expressed in the link frame (kg m²).
    pub inertia: Matrix3<f64>,
    /// Collision primitives (what the physics engine collides).
    pub collisions: Vec<Shape>,
    /// Visual primitives (what the recording draws).
    pub visuals: Vec<Shape>,
}

/// The motor and gear of one joint (from `<transmission>` and `motors.json`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorData {
    /// Gear ratio Gr (motor turns per link turn).
    pub gear_ratio: f64,
    /// Torque constant Kt at the motor (N m/A).
    pub torque_constant: f64,
    /// Rotor inertia at the motor (kg m²).
    pub rotor_inertia: f64,
    /// Current limit (A).
    pub current_limit: f64,
    /// Encoder counts per motor revolution.
    pub encoder_counts: u32,
    /// The gear's torsional stiffness (N m/rad) and damping (N m s/rad), link side, where the
    /// robot files give them (the `realistic` profile's flexible joints).
    pub gear_stiffness: Option<f64>,
    /// The gear's torsional damping (N m s/rad), link side.
    pub gear_damping: Option<f64>,
}

impl MotorData {
    /// Rotor inertia reflected to the link side through the gear, Gr²·J_rotor (kg m²).
    pub fn armature(&self) -> f64 {
        self.gear_ratio * self.gear_ratio * self.rotor_inertia
    }

    /// Peak link-side torque Gr·Kt·I_max (N m).
    pub fn peak_torque(&self) -> f64 {
        self.gear_ratio * self.torque_constant * self.current_limit
    }

    /// Link-side angle of one encoder count, 2π/(counts·Gr) (rad).
    pub fn encoder_resolution(&self) -> f64 {
        std::f64::consts::TAU / (self.encoder_counts as f64 * self.gear_ratio)
    }
}

/// One revolute joint of the serial chain; `links[i]` is its parent and `links[i + 1]` its child.
#[derive(Debug, Clone)]
pub struct JointDescription {
    /// URDF joint name.
    pub name: String,
    /// Pose of the joint frame in the parent link frame (URDF `<origin>`).
    pub origin: Isometry3<f64>,
    /// Rotation axis in the joint frame (unit).
    pub axis: Unit<Vector3<f64>>,
    /// Lower and upper position limits (rad).
    pub lower: f64,
    /// Upper position limit (rad).
    pub upper: f64,
    /// Velocity limit (rad/s).
    pub velocity_limit: f64,
    /// URDF effort limit (N m); informational, the motor limits the torque.
    pub effort: f64,
    /// Viscous friction b (N m s/rad), URDF `<dynamics damping>`.
    pub viscous_friction: f64,
    /// Coulomb friction Fc (N m), URDF `<dynamics friction>`.
    pub coulomb_friction: f64,
    /// The joint's motor and gear.
    pub motor: MotorData,
}

/// A frame rigidly attached to a link (the `tool0` frame, a flange).
#[derive(Debug, Clone)]
pub struct FrameDescription {
    /// Frame name (e.g. `tool0`).
    pub name: String,
    /// Index into [`RobotDescription::links`] of the link carrying the frame.
    pub link: usize,
    /// Pose of the frame in that link's frame.
    pub origin: Isometry3<f64>,
}

/// A serial six-axis arm as read from its files.
#[derive(Debug, Clone)]
pub struct RobotDescription {
    /// The URDF `<robot name>`.
    pub name: String,
    /// Path of the URDF file.
    pub urdf_path: PathBuf,
    /// The URDF text, verbatim (recorded for Foxglove).
    pub urdf_text: String,
    /// Links from the base (`links[0]`, fixed to the world) to the last moving link.
    pub links: Vec<LinkDescription>,
    /// Joints in chain order; `joints[i]` moves `links[i + 1]` relative to `links[i]`.
    pub joints: Vec<JointDescription>,
    /// Frames on fixed joints (mass-less links) such as `tool0`.
    pub frames: Vec<FrameDescription>,
    /// Named initial postures (rad), from `postures.json`.
    pub postures: BTreeMap<String, Vec<f64>>,
}

/// Name of the tool frame every description must have.
pub const TOOL_FRAME: &str = "tool0";

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MotorsFile {
    #[serde(default, rename = "$comment")]
    _comment: Option<serde_json::Value>,
    motors: BTreeMap<String, MotorEntry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MotorEntry {
    torque_constant: f64,
    rotor_inertia: f64,
    current_limit: f64,
    encoder_counts: u32,
    #[serde(default)]
    gear_stiffness_n_m_per_rad: Option<f64>,
    #[serde(default)]
    gear_damping_n_m_s_per_rad: Option<f64>,
    #[serde(default, rename = "$comment")]
    _comment: Option<serde_json::Value>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PosturesFile {
    #[serde(default, rename = "$comment")]
    _comment: Option<serde_json::Value>,
    /// Angle unit of the postures: "deg" or "rad".
    unit: String,
    postures: BTreeMap<String, Vec<f64>>,
}

impl RobotDescription {
    /// What is valid but inconsistent, one line per joint: a URDF effort limit below the
    /// motor's peak link torque by more than the rounding of a stated value (0.5 %; the twin
    /// limits the torque by the motor current, not by the URDF's effort, so such a URDF
    /// understates what the arm can push).
    pub fn warnings(&self) -> Vec<String> {
        self.joints
            .iter()
            .filter(|j| j.effort > 0.0 && j.effort < 0.995 * j.motor.peak_torque())
            .map(|j| {
                format!(
                    "{}: the URDF's effort limit {} N m is below the motor's peak link torque \
                     {:.2} N m (Gr Kt Imax): the twin limits the torque by the current",
                    j.name,
                    j.effort,
                    j.motor.peak_torque()
                )
            })
            .collect()
    }

    /// Joints of `q` (rad, URDF order) outside their limits, one line each.
    pub fn posture_warnings(&self, q: &[f64]) -> Vec<String> {
        self.joints
            .iter()
            .zip(q)
            .filter(|(j, q)| !(**q >= j.lower && **q <= j.upper))
            .map(|(j, q)| {
                format!(
                    "{} = {q} rad ({:.1} deg) is outside its limits [{:.1}, {:.1}] deg",
                    j.name,
                    q.to_degrees(),
                    j.lower.to_degrees(),
                    j.upper.to_degrees()
                )
            })
            .collect()
    }
    /// Reads `urdf_path` and `motors.json` / `postures.json` from the same directory.
    pub fn load(urdf_path: impl AsRef<Path>) -> Result<Self, DescriptionError> {
        let urdf_path = urdf_path.as_ref();
        let dir = urdf_path.parent().unwrap_or(Path::new("."));
        let text = read(urdf_path)?;
        let motors = read(&dir.join("motors.json"))?;
        let postures_path = dir.join("postures.json");
        let postures = if postures_path.exists() {
            Some(read(&postures_path)?)
        } else {
            None
        };
        Self::from_strings(
            urdf_path,
            &text,
            (&dir.join("motors.json"), &motors),
            postures.as_deref().map(|p| (postures_path.as_path(), p)),
        )
    }

    /// Builds a description from file contents (paths are used in error messages only).
    pub fn from_strings(
        urdf_path: &Path,
        urdf_text: &str,
        motors: (&Path, &str),
        postures: Option<(&Path, &str)>,
    ) -> Result<Self, DescriptionError> {
        let file = urdf_path.to_path_buf();
        let invalid = |element: String, reason: String| DescriptionError::Invalid {
            file: file.clone(),
            element,
            reason,
        };
        // roxmltree gives the line and column of an XML error; urdf-rs then reads the content.
        let doc =
            roxmltree::Document::parse(urdf_text).map_err(|e| DescriptionError::Malformed {
                file: file.clone(),
                reason: e.to_string(),
            })?;
        let urdf =
            urdf_rs::read_from_string(urdf_text).map_err(|e| DescriptionError::Malformed {
                file: file.clone(),
                reason: one_line(&e.to_string()),
            })?;

        // Walk the chain from the root link.
        let link_index = |name: &str| urdf.links.iter().position(|l| l.name == name);
        for j in &urdf.joints {
            for (role, name) in [("parent", &j.parent.link), ("child", &j.child.link)] {
                if link_index(name).is_none() {
                    return Err(invalid(
                        format!("joint '{}'", j.name),
                        format!("{role} link '{name}' does not exist"),
                    ));
                }
            }
        }
        let roots: Vec<_> = urdf
            .links
            .iter()
            .filter(|l| !urdf.joints.iter().any(|j| j.child.link == l.name))
            .collect();
        if roots.len() != 1 {
            let names: Vec<_> = roots.iter().map(|l| l.name.as_str()).collect();
            return Err(invalid(
                "robot".into(),
                format!("expected one root link, found {names:?}"),
            ));
        }
        let gear_ratios = read_transmissions(&doc, &file)?;
        let motor_file: MotorsFile =
            serde_json::from_str(motors.1).map_err(|e| DescriptionError::Malformed {
                file: motors.0.to_path_buf(),
                reason: e.to_string(),
            })?;

        let mut links = vec![link_description(
            &urdf.links[link_index(&roots[0].name).unwrap()],
        )];
        let mut joints = Vec::new();
        let mut frames = Vec::new();
        let mut current = roots[0].name.clone();
        // Pose of the current frame-chain tip relative to the last moving link (for fixed frames).
        loop {
            let children: Vec<_> = urdf
                .joints
                .iter()
                .filter(|j| j.parent.link == current)
                .collect();
            let moving: Vec<_> = children
                .iter()
                .filter(|j| !matches!(j.joint_type, urdf_rs::JointType::Fixed))
                .collect();
            // Fixed joints to mass-less links are frames (tool0, flange).
            for j in children
                .iter()
                .filter(|j| matches!(j.joint_type, urdf_rs::JointType::Fixed))
            {
                collect_frames(
                    &urdf,
                    j,
                    links.len() - 1,
                    Isometry3::identity(),
                    &mut frames,
                )
                .map_err(|e| e.in_file(&file))?;
            }
            match moving.len() {
                0 => break,
                1 => {}
                _ => {
                    return Err(invalid(
                        format!("link '{current}'"),
                        "the chain branches: patwin supports one serial chain to tool0".into(),
                    ));
                }
            }
            let j = moving[0];
            let element = format!("joint '{}'", j.name);
            if !matches!(j.joint_type, urdf_rs::JointType::Revolute) {
                return Err(invalid(
                    element,
                    format!(
                        "type {:?} is not supported: the arm has revolute joints only",
                        j.joint_type
                    )
                    .to_lowercase(),
                ));
            }
            let axis = Vector3::from(j.axis.xyz.0);
            if axis.norm() < 1e-9 {
                return Err(invalid(element, "axis is zero".into()));
            }
            if !(j.limit.lower < j.limit.upper) || !(j.limit.velocity > 0.0) {
                return Err(invalid(
                    element,
                    "<limit> needs lower < upper and velocity > 0".into(),
                ));
            }
            let dynamics = j.dynamics.clone().unwrap_or(urdf_rs::Dynamics {
                damping: 0.0,
                friction: 0.0,
            });
            if dynamics.damping < 0.0 || dynamics.friction < 0.0 {
                return Err(invalid(
                    element,
                    "<dynamics> damping and friction must be >= 0".into(),
                ));
            }
            let gear_ratio = *gear_ratios.get(&j.name).ok_or_else(|| {
                invalid(
                    element.clone(),
                    "no <transmission> with a <mechanicalReduction> for this joint".into(),
                )
            })?;
            let m = motor_file
                .motors
                .get(&j.name)
                .ok_or_else(|| DescriptionError::Invalid {
                    file: motors.0.to_path_buf(),
                    element: format!("motors.{}", j.name),
                    reason: "missing: every joint needs a motor".into(),
                })?;
            let motor = MotorData {
                gear_ratio,
                torque_constant: m.torque_constant,
                rotor_inertia: m.rotor_inertia,
                current_limit: m.current_limit,
                encoder_counts: m.encoder_counts,
                gear_stiffness: m.gear_stiffness_n_m_per_rad,
                gear_damping: m.gear_damping_n_m_s_per_rad,
            };
            if !(motor.torque_constant > 0.0
                && motor.rotor_inertia >= 0.0
                && motor.current_limit > 0.0
                && motor.encoder_counts > 0)
            {
                return Err(DescriptionError::Invalid {
                    file: motors.0.to_path_buf(),
                    element: format!("motors.{}", j.name),
                    reason: "torque_constant, current_limit and encoder_counts must be > 0, rotor_inertia >= 0".into(),
                });
            }
            let gear_ok = motor
                .gear_stiffness
                .is_none_or(|k| k > 0.0 && k.is_finite())
                && motor.gear_damping.is_none_or(|c| c >= 0.0 && c.is_finite())
                && (motor.gear_damping.is_none() || motor.gear_stiffness.is_some());
            if !gear_ok {
                return Err(DescriptionError::Invalid {
                    file: motors.0.to_path_buf(),
                    element: format!("motors.{}", j.name),
                    reason: "gear_stiffness_n_m_per_rad must be > 0 and gear_damping_n_m_s_per_rad >= 0 (damping only with a stiffness)".into(),
                });
            }
            let child = &urdf.links[link_index(&j.child.link).unwrap()];
            let link = link_description(child);
            check_inertial(&link).map_err(|e| e.in_file(&file))?;
            joints.push(JointDescription {
                name: j.name.clone(),
                origin: pose(&j.origin),
                axis: Unit::new_normalize(axis),
                lower: j.limit.lower,
                upper: j.limit.upper,
                velocity_limit: j.limit.velocity,
                effort: j.limit.effort,
                viscous_friction: dynamics.damping,
                coulomb_friction: dynamics.friction,
                motor,
            });
            links.push(link);
            current = child.name.clone();
        }
        if joints.is_empty() {
            return Err(invalid("robot".into(), "no revolute joint".into()));
        }
        if let Some(extra) = motor_file
            .motors
            .keys()
            .find(|k| !joints.iter().any(|j| &j.name == *k))
        {
            return Err(DescriptionError::Invalid {
                file: motors.0.to_path_buf(),
                element: format!("motors.{extra}"),
                reason: "no revolute joint of that name in the URDF".into(),
            });
        }
        if !frames.iter().any(|f| f.name == TOOL_FRAME) {
            return Err(invalid(
                format!("link '{TOOL_FRAME}'"),
                "missing: the chain must end in a tool0 frame (fixed joint to a mass-less link)"
                    .into(),
            ));
        }
        let postures = match postures {
            Some((path, text)) => parse_postures(path, text, joints.len())?,
            None => BTreeMap::new(),
        };
        Ok(Self {
            name: urdf.name.clone(),
            urdf_path: file,
            urdf_text: urdf_text.to_string(),
            links,
            joints,
            frames,
            postures,
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The `tool0` frame.
    pub fn tool(&self) -> &FrameDescription {
        self.frames
            .iter()
            .find(|f| f.name == TOOL_FRAME)
            .expect("checked at load")
    }

    /// A named posture (rad), or an error listing the known names.
    pub fn posture(&self, name: &str) -> Result<&[f64], UnknownPosture> {
        self.postures
            .get(name)
            .map(|v| v.as_slice())
            .ok_or_else(|| UnknownPosture {
                name: name.to_string(),
                known: self.postures.keys().cloned().collect(),
            })
    }
}

fn read(path: &Path) -> Result<String, DescriptionError> {
    std::fs::read_to_string(path).map_err(|e| DescriptionError::Io {
        file: path.to_path_buf(),
        reason: e.to_string(),
    })
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Pose of a URDF `<origin xyz rpy>` (fixed-axis roll, pitch, yaw).
pub(crate) fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, yw] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, pi, yw),
    )
}

fn shape(origin: &urdf_rs::Pose, geometry: &urdf_rs::Geometry, rgba: [f64; 4]) -> Option<Shape> {
    let geometry = match geometry {
        urdf_rs::Geometry::Box { size } => Geometry::Box {
            size: Vector3::from(size.0),
        },
        urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Geometry::Capsule {
            radius: *radius,
            length: *length,
        },
        urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere { radius: *radius },
        urdf_rs::Geometry::Mesh { .. } => return None,
    };
    Some(Shape {
        origin: pose(origin),
        geometry,
        rgba,
    })
}

fn link_description(l: &urdf_rs::Link) -> LinkDescription {
    let i = &l.inertial.inertia;
    let frame = pose(&l.inertial.origin);
    let local = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let r = frame.rotation.to_rotation_matrix();
    LinkDescription {
        name: l.name.clone(),
        mass: l.inertial.mass.value,
        com: frame.translation.vector,
        inertia: r.matrix() * local * r.matrix().transpose(),
        collisions: l
            .collision
            .iter()
            .filter_map(|c| shape(&c.origin, &c.geometry, [0.5, 0.5, 0.5, 1.0]))
            .collect(),
        visuals: l
            .visual
            .iter()
            .filter_map(|v| {
                let rgba = v
                    .material
                    .as_ref()
                    .and_then(|m| m.color.as_ref())
                    .map(|c| c.rgba.0)
                    .unwrap_or([0.6, 0.6, 0.6, 1.0]);
                shape(&v.origin, &v.geometry, rgba)
            })
            .collect(),
    }
}

/// A problem with one element of the URDF, before the file is named
/// ([`ElementError::in_file`]).
#[derive(Debug)]
struct ElementError {
    /// The element (`joint 'joint_1_s'`, `link 'link_2_l' <inertial>`).
    element: String,
    reason: String,
}

impl ElementError {
    fn new(element: String, reason: impl Into<String>) -> Self {
        Self {
            element,
            reason: reason.into(),
        }
    }

    fn in_file(self, file: &Path) -> DescriptionError {
        DescriptionError::Invalid {
            file: file.to_path_buf(),
            element: self.element,
            reason: self.reason,
        }
    }
}

/// The `<inertial>` of a moving link: a positive mass and a physical inertia tensor.
fn check_inertial(link: &LinkDescription) -> Result<(), ElementError> {
    let problem =
        |reason: String| ElementError::new(format!("link '{}' <inertial>", link.name), reason);
    if !(link.mass > 0.0) {
        return Err(problem(format!(
            "mass {} kg: a moving link needs a positive mass (is <inertial> missing?)",
            link.mass
        )));
    }
    let eig = link.inertia.symmetric_eigenvalues();
    if eig.iter().any(|&e| !(e > 0.0)) {
        return Err(problem("inertia must be positive definite".into()));
    }
    let (a, b, c) = (eig[0], eig[1], eig[2]);
    if a + b < c * (1.0 - 1e-9) || b + c < a * (1.0 - 1e-9) || a + c < b * (1.0 - 1e-9) {
        return Err(problem(
            "principal moments violate the triangle inequality".into(),
        ));
    }
    Ok(())
}

/// Frames hanging off `j` (a fixed joint) and any fixed joints below it.
fn collect_frames(
    urdf: &urdf_rs::Robot,
    j: &urdf_rs::Joint,
    link: usize,
    parent: Isometry3<f64>,
    out: &mut Vec<FrameDescription>,
) -> Result<(), ElementError> {
    let origin = parent * pose(&j.origin);
    // Every link behind a fixed joint, at any depth, must be a mass-less frame.
    let child = urdf.links.iter().find(|l| l.name == j.child.link);
    if child.is_some_and(|c| c.inertial.mass.value != 0.0) {
        return Err(ElementError::new(
            format!("joint '{}'", j.name),
            "a fixed joint may only carry a mass-less frame link (merge its mass into the parent)",
        ));
    }
    out.push(FrameDescription {
        name: j.child.link.clone(),
        link,
        origin,
    });
    for k in urdf.joints.iter().filter(|k| k.parent.link == j.child.link) {
        if !matches!(k.joint_type, urdf_rs::JointType::Fixed) {
            return Err(ElementError::new(
                format!("joint '{}'", k.name),
                "a moving joint below a fixed frame is not supported",
            ));
        }
        collect_frames(urdf, k, link, origin, out)?;
    }
    Ok(())
}

/// Gear ratios by joint name from standard `<transmission>` elements.
fn read_transmissions(
    doc: &roxmltree::Document,
    file: &Path,
) -> Result<BTreeMap<String, f64>, DescriptionError> {
    let mut out = BTreeMap::new();
    for t in doc
        .root_element()
        .children()
        .filter(|n| n.has_tag_name("transmission"))
    {
        let tname = t.attribute("name").unwrap_or("?");
        let joint = t.children().find(|n| n.has_tag_name("joint"));
        let reduction = t
            .descendants()
            .find(|n| n.has_tag_name("mechanicalReduction"))
            .and_then(|n| n.text());
        let (Some(joint), Some(reduction)) = (joint, reduction) else {
            continue;
        };
        let Some(jname) = joint.attribute("name") else {
            continue;
        };
        let gr: f64 = reduction
            .trim()
            .parse()
            .map_err(|_| DescriptionError::Invalid {
                file: file.to_path_buf(),
                element: format!("transmission '{tname}' <mechanicalReduction>"),
                reason: format!("'{}' is not a number", reduction.trim()),
            })?;
        if !(gr > 0.0) {
            return Err(DescriptionError::Invalid {
                file: file.to_path_buf(),
                element: format!("transmission '{tname}' <mechanicalReduction>"),
                reason: "must be > 0".into(),
            });
        }
        out.insert(jname.to_string(), gr);
    }
    Ok(out)
}

fn parse_postures(
    path: &Path,
    text: &str,
    dof: usize,
) -> Result<BTreeMap<String, Vec<f64>>, DescriptionError> {
    let file: PosturesFile =
        serde_json::from_str(text).map_err(|e| DescriptionError::Malformed {
            file: path.to_path_buf(),
            reason: e.to_string(),
        })?;
    let scale = match file.unit.as_str() {
        "deg" => std::f64::consts::PI / 180.0,
        "rad" => 1.0,
        other => {
            return Err(DescriptionError::Invalid {
                file: path.to_path_buf(),
                element: "unit".into(),
                reason: format!("'{other}' is not deg or rad"),
            });
        }
    };
    let mut out = BTreeMap::new();
    for (name, q) in file.postures {
        if q.len() != dof {
            return Err(DescriptionError::Invalid {
                file: path.to_path_buf(),
                element: format!("postures.{name}"),
                reason: format!("{} angles for {dof} joints", q.len()),
            });
        }
        out.insert(name, q.into_iter().map(|a| a * scale).collect());
    }
    Ok(out)
}
