//! The one owner of the forces on rapier bodies: a per-body wrench accumulator.
//!
//! Rapier keeps a body's user force and torque from step to step until they are reset, and a
//! body pushed by two parties (a link driven by its motors and grasped by the operator) loses
//! whatever the first one added when the second resets it. So nobody touches rapier's user
//! forces directly: the motors, the operator's grasp and palm pad and the wall's hinge spring
//! add their wrenches here, and the twin sets every body's user force and torque from them once
//! per step, just before the physics step, and clears them ([`BodyWrenches::apply`]).
//!
//! A wrench is kept as the force (N) at the body's centre of mass and the torque (N m) about
//! it, both in world axes: a force `f` at a world point `p` is `f` at the centre of mass plus
//! the moment `(p - com) × f` (what rapier's `add_force_at_point` does).
//!
//! Deterministic and allocation-free: bodies keep their slot in the order they first received a
//! wrench (the arm's links first, in link order), a body is found by a linear scan of the few
//! slots, and the sums are taken in the order the wrenches were added.

use nalgebra::{Point3, Vector3};
use rapier3d_f64::prelude::*;

/// The wrench on one body for the coming step.
#[derive(Debug, Clone, Copy)]
struct Slot {
    body: RigidBodyHandle,
    /// Force at the centre of mass (N, world).
    force: Vector,
    /// Torque about the centre of mass (N m, world).
    torque: Vector,
}

/// Per-body wrenches (force at the centre of mass and torque about it, world axes) to apply in
/// the coming physics step.
#[derive(Debug, Clone, Default)]
pub struct BodyWrenches {
    /// One slot per body that ever received a wrench; a slot is zeroed, not removed, after each
    /// step, so that [`BodyWrenches::apply`] also clears what it set on the step before.
    slots: Vec<Slot>,
}

impl BodyWrenches {
    /// No wrench on any body.
    pub fn new() -> Self {
        Self::default()
    }

    /// No wrench on any body, with room for `bodies` bodies before the first allocation.
    pub fn with_capacity(bodies: usize) -> Self {
        Self {
            slots: Vec::with_capacity(bodies),
        }
    }

    /// Index of `body`'s slot, made on first use.
    fn slot(&mut self, body: RigidBodyHandle) -> usize {
        match self.slots.iter().position(|s| s.body == body) {
            Some(i) => i,
            None => {
                self.slots.push(Slot {
                    body,
                    force: Vector::ZERO,
                    torque: Vector::ZERO,
                });
                self.slots.len() - 1
            }
        }
    }

    /// Gives `body` a slot now (e.g. at construction, so that the step never allocates and the
    /// order of the slots is fixed); returns its index for [`BodyWrenches::add_torque_at`].
    pub fn register(&mut self, body: RigidBodyHandle) -> usize {
        self.slot(body)
    }

    /// Adds the force `force` (N, world) at `body`'s centre of mass.
    pub fn add_force(&mut self, body: RigidBodyHandle, force: &Vector3<f64>) {
        let i = self.slot(body);
        self.slots[i].force += Vector::new(force.x, force.y, force.z);
    }

    /// Adds the torque `torque` (N m, world) on `body`.
    pub fn add_torque(&mut self, body: RigidBodyHandle, torque: &Vector3<f64>) {
        let i = self.slot(body);
        self.add_torque_at(i, Vector::new(torque.x, torque.y, torque.z));
    }

    /// Adds the torque `torque` (N m, world, rapier's vector) to slot `i` (from
    /// [`BodyWrenches::register`]).
    pub fn add_torque_at(&mut self, i: usize, torque: Vector) {
        self.slots[i].torque += torque;
    }

    /// Adds the force `force` (N, world) acting at the world point `point` (m) of `body`: the
    /// force at its centre of mass and the moment `(point - com) × force`. `bodies` gives the
    /// body's centre of mass now (at the start of the coming step).
    pub fn add_force_at_point(
        &mut self,
        bodies: &RigidBodySet,
        body: RigidBodyHandle,
        force: &Vector3<f64>,
        point: &Point3<f64>,
    ) {
        let f = Vector::new(force.x, force.y, force.z);
        let p = Vector::new(point.x, point.y, point.z);
        let moment = (p - bodies[body].center_of_mass()).cross(f);
        let i = self.slot(body);
        self.slots[i].force += f;
        self.slots[i].torque += moment;
    }

    /// The wrench queued on `body`: force (N) at its centre of mass and torque (N m), world.
    pub fn wrench(&self, body: RigidBodyHandle) -> (Vector3<f64>, Vector3<f64>) {
        self.slots
            .iter()
            .find(|s| s.body == body)
            .map(|s| {
                (
                    Vector3::new(s.force.x, s.force.y, s.force.z),
                    Vector3::new(s.torque.x, s.torque.y, s.torque.z),
                )
            })
            .unwrap_or((Vector3::zeros(), Vector3::zeros()))
    }

    /// Sets each body's rapier user force and torque to its wrench (zero for a body that had
    /// one on an earlier step but none now), without waking it, and clears the wrenches for the
    /// next step. Bodies no longer in `bodies` are skipped.
    pub fn apply(&mut self, bodies: &mut RigidBodySet) {
        for s in &mut self.slots {
            if bodies.contains(s.body) {
                let rb = &mut bodies[s.body];
                rb.reset_forces(false);
                rb.reset_torques(false);
                rb.add_force(s.force, false);
                rb.add_torque(s.torque, false);
            }
            s.force = Vector::ZERO;
            s.torque = Vector::ZERO;
        }
    }
}
