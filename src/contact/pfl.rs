//! ISO/TS 15066 power and force limiting (Annex A's two-body model) on the twin's own model.
//!
//! The arm and the body region meet as two masses through the region's spring k: the robot's
//! effective mass at the contact point along the approach direction u,
//! `m_R = 1 / (uᵀ J M⁻¹ Jᵀ u)` (M the joint-space mass matrix with the armature, J the point's
//! Jacobian), and the region's effective mass m_H, with the reduced mass
//! `μ = (1/m_R + 1/m_H)⁻¹`. A transient contact at relative speed v then peaks at
//! `F = v √(μ k)`, and the permissible relative speed is `v_max = F_transient / √(μ k)`.
//!
//! [`PowerForceLimiting`] evaluates this every tick the body region is near the arm (within the
//! narrow phase's prediction distance, 1 mm) and closing, and keeps the worst ratio of speed to
//! v_max; it also reports the run's first contact as an impact: its speed, m_R, the predicted
//! and the measured peak and its duration.

use nalgebra::{DVector, Matrix3xX, Point3, Vector3};
use rapier3d_f64::prelude::*;
use serde::Serialize;

use super::compliant;
use super::region::RegionFigures;
use crate::robot::model::NominalModel;
use crate::twin::Twin;

/// The linear-velocity Jacobian of the world point `point` fixed to link `link` (0 = base) at
/// the twin's current state: column j is `a_j × (p − o_j)` for the joints before the link (world
/// axis a_j through o_j), zero for the others (m/rad).
fn point_jacobian(twin: &Twin, link: usize, point: &Point3<f64>) -> Matrix3xX<f64> {
    let n = twin.dof();
    let mut j = Matrix3xX::zeros(n);
    for k in 0..link.min(n) {
        let (axis, origin) = twin.joint_axis(k);
        j.set_column(k, &axis.cross(&(point - origin)));
    }
    j
}

/// The worst approach of a run against ISO/TS 15066's permissible speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PflWorst {
    /// When (s).
    pub time_s: f64,
    /// The arm's link the region approached.
    pub link: String,
    /// The relative speed along the approach direction (m/s).
    pub speed_m_per_s: f64,
    /// The robot's effective mass there along it (kg).
    pub robot_mass_kg: f64,
    /// The permissible relative speed `F_transient / √(μ k)` (m/s).
    pub v_max_m_per_s: f64,
    /// `speed / v_max` (> 1: faster than ISO/TS 15066 permits).
    pub ratio: f64,
}

/// The first contact of the run, as an impact.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImpactReport {
    /// When the contact began (s).
    pub time_s: f64,
    /// The arm's link it was on.
    pub link: String,
    /// The closing speed at first touch (m/s).
    pub speed_m_per_s: f64,
    /// The robot's effective mass at the point along the normal (kg, from the twin's model).
    pub robot_mass_kg: f64,
    /// The body region's effective mass and spring constant (kg, N/m).
    pub region_mass_kg: f64,
    /// The body region's spring constant k (N/m).
    pub stiffness_n_per_m: f64,
    /// ISO/TS 15066's peak `v √(μ k)` (N).
    pub predicted_peak_n: f64,
    /// The transient limit the peak is held to (N) and the permissible speed it gives,
    /// `F_transient / √(μ k)` (m/s).
    pub limit_n: f64,
    /// The permissible speed (m/s).
    pub v_max_m_per_s: f64,
    /// The largest force of the contact, true and as the monitor's sensor read it while it
    /// lasted (N).
    pub peak_n: f64,
    /// The largest force as the monitor's sensor read it (N).
    pub sensed_peak_n: f64,
    /// How long the first contact lasted (s; to the run's end if it did not end).
    pub duration_s: f64,
    /// Whether the contact ended before the run did.
    pub ended: bool,
}

/// The state of the first contact.
#[derive(Debug, Clone, Copy, PartialEq)]
enum First {
    Waiting,
    In,
    Done,
}

/// Power and force limiting over a run.
#[derive(Debug, Clone)]
pub struct PowerForceLimiting {
    /// The truth's mass model: the URDF's links with the twin's link-side armature.
    model: NominalModel,
    region: RegionFigures,
    transient_n: f64,
    worst: Option<PflWorst>,
    first: First,
    impact: Option<ImpactReport>,
}

impl PowerForceLimiting {
    /// For a body region of `region` with the transient limit `transient_n` (N), on the arm
    /// whose truth's mass model is `model`.
    pub fn new(model: NominalModel, region: RegionFigures, transient_n: f64) -> Self {
        Self {
            model,
            region,
            transient_n,
            worst: None,
            first: First::Waiting,
            impact: None,
        }
    }

    /// The robot's effective mass (kg) at the world point `point` of link `link` (0 = base)
    /// along the unit direction `u`, at the twin's current state: `1 / (uᵀ J M⁻¹ Jᵀ u)`.
    /// Infinite where no joint moves the point along `u`.
    pub fn effective_mass(
        &self,
        twin: &Twin,
        link: usize,
        point: &Point3<f64>,
        u: &Vector3<f64>,
    ) -> f64 {
        let ju = point_jacobian(twin, link, point).transpose() * u;
        let m = self.model.mass_matrix(&twin.state().position);
        match m.cholesky() {
            Some(c) => {
                let inv = ju.dot(&c.solve(&ju));
                if inv > 0.0 { 1.0 / inv } else { f64::INFINITY }
            }
            None => f64::NAN,
        }
    }

    /// The joint velocities (rad/s) after an impulse at the world point `point` of link
    /// `link` that gives the point the velocity `velocity` (m/s, world): the least-energy
    /// change of the twin's current joint velocities that does it, `Δq̇ = M⁻¹ Jᵀ Λ Δv` with
    /// `Λ⁻¹ = J M⁻¹ Jᵀ` (in the least-squares sense where fewer than three joints move the
    /// point). `None` where the mass matrix is not positive definite or no joint moves the
    /// point.
    pub fn launch_velocities(
        &self,
        twin: &Twin,
        link: usize,
        point: &Point3<f64>,
        velocity: &Vector3<f64>,
    ) -> Option<Vec<f64>> {
        let j = point_jacobian(twin, link, point);
        let m = self.model.mass_matrix(&twin.state().position);
        let minv_jt = m.cholesky()?.solve(&j.transpose());
        let lambda_inv = &j * &minv_jt;
        let qd = DVector::from_column_slice(&twin.state().velocity);
        let dv = velocity - &j * &qd;
        let svd = lambda_inv.svd(true, true);
        let top = svd.singular_values.max();
        if !(top > 0.0) {
            return None;
        }
        let f = svd.solve(&dv, top * 1e-9).ok()?;
        let out = qd + minv_jt * f;
        Some(out.iter().copied().collect())
    }

    /// `√(μ k)` for a robot mass `m_r` (kg): the peak force per unit speed (N s/m).
    fn impedance(&self, m_r: f64) -> f64 {
        let m_h = self.region.mass_kg;
        let mu = if m_r.is_finite() {
            m_r * m_h / (m_r + m_h)
        } else {
            m_h
        };
        (mu * self.region.stiffness_n_per_m).sqrt()
    }

    /// One tick after the step: the region's collider `palm` near the arm (`link_of` maps an
    /// arm collider to its link and an index into `names`, the names of the places a contact
    /// can be on), the operator's force true and sensed (N), and whether it touches.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        twin: &Twin,
        palm: ColliderHandle,
        link_of: impl Fn(ColliderHandle) -> Option<(usize, u16)>,
        names: &[String],
        force_n: f64,
        sensed_n: f64,
        touching: bool,
    ) {
        let t = twin.time();
        match self.first {
            First::In => {
                let r = self.impact.as_mut().expect("an impact in progress");
                r.peak_n = r.peak_n.max(force_n);
                r.sensed_peak_n = r.sensed_peak_n.max(sensed_n);
                r.duration_s = t - r.time_s;
                if !touching {
                    r.ended = true;
                    self.first = First::Done;
                }
            }
            First::Done | First::Waiting => {}
        }
        let Some(near) = compliant::nearest_of(twin.world(), palm) else {
            return;
        };
        let Some((link, name)) = link_of(near.other) else {
            return;
        };
        let first_touch = self.first == First::Waiting && touching;
        // μ ≤ m_H, so the ratio is at most this: a tick that cannot beat the worst so far
        // needs no mass matrix (the result is the same; a steady press costs nothing here).
        let bound = near.closing_m_per_s
            * (self.region.mass_kg * self.region.stiffness_n_per_m).sqrt()
            / self.transient_n;
        let could_be_worst =
            near.closing_m_per_s > 0.0 && self.worst.as_ref().is_none_or(|w| bound > w.ratio);
        if !could_be_worst && !first_touch {
            return;
        }
        let m_r = self.effective_mass(twin, link, &near.point, &near.normal);
        let z = self.impedance(m_r);
        if near.closing_m_per_s > 0.0 {
            let v_max = self.transient_n / z;
            let ratio = near.closing_m_per_s / v_max;
            if self.worst.as_ref().is_none_or(|w| ratio > w.ratio) {
                self.worst = Some(PflWorst {
                    time_s: t,
                    link: names[name as usize].clone(),
                    speed_m_per_s: near.closing_m_per_s,
                    robot_mass_kg: m_r,
                    v_max_m_per_s: v_max,
                    ratio,
                });
            }
        }
        if first_touch {
            let v = near.closing_m_per_s.max(0.0);
            self.impact = Some(ImpactReport {
                time_s: t,
                link: names[name as usize].clone(),
                speed_m_per_s: v,
                robot_mass_kg: m_r,
                region_mass_kg: self.region.mass_kg,
                stiffness_n_per_m: self.region.stiffness_n_per_m,
                predicted_peak_n: v * z,
                limit_n: self.transient_n,
                v_max_m_per_s: self.transient_n / z,
                peak_n: force_n,
                sensed_peak_n: sensed_n,
                duration_s: 0.0,
                ended: false,
            });
            self.first = First::In;
        }
    }

    /// The worst approach so far.
    pub fn worst(&self) -> Option<&PflWorst> {
        self.worst.as_ref()
    }

    /// The first contact so far.
    pub fn impact(&self) -> Option<&ImpactReport> {
        self.impact.as_ref()
    }
}
