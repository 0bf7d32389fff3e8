//! Compliant contact between a collider of the environment and the colliders it meets: where
//! the engine's narrow phase found them touching, the depth and its rate at the bodies'
//! current poses, and the force of a [`ContactLaw`] there.
//!
//! The engine's contact solver is off for these pairs (their solver groups do not meet), but its
//! narrow phase still tracks their contact manifolds, each point as a pair of points fixed on
//! the two shapes. The manifolds are from the start of the last step (the narrow phase runs
//! before the solver); the pass re-reads each tracked point at the poses the step ended with,
//! so that the force of the coming step is the law at the current state: an explicit
//! (symplectic Euler) step of the contact, the same as the twin's other springs. Nothing closes
//! a gap faster than the prediction distance per step (1 mm in 0.1 ms is 10 m/s), so a pair
//! that touches now had a manifold at the last step's start.

use nalgebra::{Point3, Vector3};
use rapier3d_f64::prelude::*;

use super::law::ContactLaw;
use crate::twin::convert;

/// One compliant contact of the environment's collider with another collider at the current
/// state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// The collider the environment's collider touches (an arm collider in the twin).
    pub other: ColliderHandle,
    /// Where the force acts (m, world): the depth-weighted centre of the pair's penetrating
    /// points, midway between the two surfaces.
    pub point: Point3<f64>,
    /// The contact normal (unit, world), pointing from the environment's collider into the
    /// other one: the direction the normal force pushes the other body.
    pub normal: Vector3<f64>,
    /// The deepest penetration of the pair (m, > 0).
    pub depth_m: f64,
    /// Its rate (m/s, > 0 closing).
    pub depth_rate_m_per_s: f64,
    /// The normal force (N, ≥ 0).
    pub normal_n: f64,
    /// The whole force on the other collider's body (N, world): normal and friction. The
    /// environment's body feels its negative at the same point.
    pub force: Vector3<f64>,
}

/// The world pose of collider `co`: its body's pose after the last step composed with its
/// position on the body (the collider's own pose is the same once a step has run, and before
/// the first one it is not yet set). In the engine's own types: the contact pass works in them
/// and converts only what it hands out.
fn collider_pose(world: &PhysicsWorld, co: &Collider) -> Pose {
    match (co.parent(), co.position_wrt_parent()) {
        (Some(b), Some(rel)) => *world.bodies[b].position() * *rel,
        _ => *co.position(),
    }
}

/// The velocity (m/s, world) of the point `p` (m, world) fixed to collider `co`'s body (zero
/// for a collider without one).
fn point_velocity(world: &PhysicsWorld, co: &Collider, p: &Point3<f64>) -> Vector3<f64> {
    co.parent().map_or(Vector3::zeros(), |b| {
        convert::to_na_vector(world.bodies[b].velocity_at_point(convert::vector(&p.coords)))
    })
}

/// The closest tracked point of the environment's collider `env` to another collider at the
/// current state, touching or not (within the narrow phase's prediction distance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nearest {
    /// The other collider.
    pub other: ColliderHandle,
    /// The point midway between the two surfaces (m, world).
    pub point: Point3<f64>,
    /// The normal from the environment's collider into the other one (unit, world).
    pub normal: Vector3<f64>,
    /// The gap (m; < 0 inside).
    pub gap_m: f64,
    /// The speed at which the gap closes (m/s, > 0 approaching).
    pub closing_m_per_s: f64,
}

/// Whether `env` is the pair's first collider, and the other collider.
fn sides(pair: &ContactPair, env: ColliderHandle) -> (bool, ColliderHandle) {
    if pair.collider1 == env {
        (true, pair.collider2)
    } else {
        (false, pair.collider1)
    }
}

/// The environment's collider and its world pose, found once per pass.
struct EnvSide<'a> {
    collider: &'a Collider,
    pose: Pose,
}

impl<'a> EnvSide<'a> {
    fn of(world: &'a PhysicsWorld, env: ColliderHandle) -> Option<Self> {
        let collider = world.colliders.get(env)?;
        Some(Self {
            collider,
            pose: collider_pose(world, collider),
        })
    }
}

/// Calls `f(world point midway (m), normal from env into the other, signed gap (m))`, in the
/// engine's types, for every tracked
/// point of the contact pair `pair` of `env`, at the bodies' current poses, and returns the
/// other collider; `None` (and no call) for a pair without tracked points.
fn for_each_point<'a>(
    world: &'a PhysicsWorld,
    pair: &ContactPair,
    env_first: bool,
    env: &EnvSide,
    mut f: impl FnMut(Vector, Vector, f64),
) -> Option<&'a Collider> {
    if pair.manifolds().iter().all(|m| m.points.is_empty()) {
        return None;
    }
    let other = world.colliders.get(if env_first {
        pair.collider2
    } else {
        pair.collider1
    })?;
    let other_pose = collider_pose(world, other);
    let (pose1, pose2) = if env_first {
        (env.pose, other_pose)
    } else {
        (other_pose, env.pose)
    };
    for m in pair.manifolds() {
        let w1 = m.subshape_pos1().map_or(pose1, |s| pose1 * *s);
        let w2 = m.subshape_pos2().map_or(pose2, |s| pose2 * *s);
        // The manifold's normal points from shape 1 to shape 2.
        let n = w1.rotation * m.local_n1;
        let normal = if env_first { n } else { -n };
        for pt in &m.points {
            let p1 = w1 * pt.local_p1;
            let p2 = w2 * pt.local_p2;
            f((p1 + p2) * 0.5, normal, (p2 - p1).dot(n));
        }
    }
    Some(other)
}

/// The velocity of collider `other`'s body relative to collider `env`'s at `point` (m/s,
/// world).
fn relative_velocity(
    world: &PhysicsWorld,
    env: &Collider,
    other: &Collider,
    point: &Point3<f64>,
) -> Vector3<f64> {
    point_velocity(world, other, point) - point_velocity(world, env, point)
}

/// The contact of `law` between the environment's collider `env` and `other` (handle `handle`)
/// penetrating by `depth` (m) at `point` along `normal` (from `env` into `other`), at the
/// bodies' current velocities; `light_mass_kg` and `dt` (s) round the friction
/// ([`ContactLaw::friction`]).
#[allow(clippy::too_many_arguments)]
fn law_contact(
    world: &PhysicsWorld,
    env: &Collider,
    other: &Collider,
    handle: ColliderHandle,
    point: Point3<f64>,
    normal: Vector3<f64>,
    depth: f64,
    law: &ContactLaw,
    light_mass_kg: f64,
    dt: f64,
) -> ContactPoint {
    let v = relative_velocity(world, env, other, &point);
    let closing = -v.dot(&normal);
    let normal_n = law.normal(depth, closing);
    let slip = v + normal * closing;
    let min_slip = law.friction * normal_n * dt / light_mass_kg;
    let force = normal * normal_n + law.friction(normal_n, &slip, min_slip);
    ContactPoint {
        other: handle,
        point,
        normal,
        depth_m: depth,
        depth_rate_m_per_s: closing,
        normal_n,
        force,
    }
}

/// The closest tracked point of `env` to any collider it has a contact pair with.
pub fn nearest_of(world: &PhysicsWorld, env: ColliderHandle) -> Option<Nearest> {
    let mut best: Option<Nearest> = None;
    let side = EnvSide::of(world, env)?;
    for pair in world.narrow_phase.contact_pairs_with(env) {
        let (env_first, other) = sides(pair, env);
        let mut closest: Option<(Vector, Vector, f64)> = None;
        let other_co = for_each_point(world, pair, env_first, &side, |p, n, gap| {
            if closest.is_none_or(|c| gap < c.2) {
                closest = Some((p, n, gap));
            }
        });
        if let (Some((point, normal, gap)), Some(other_co)) = (closest, other_co)
            && best.is_none_or(|b| gap < b.gap_m)
        {
            let point = Point3::from(convert::to_na_vector(point));
            let normal = convert::to_na_vector(normal);
            let v = relative_velocity(world, side.collider, other_co, &point);
            best = Some(Nearest {
                other,
                point,
                normal,
                gap_m: gap,
                closing_m_per_s: -v.dot(&normal),
            });
        }
    }
    best
}

/// Appends to `out` the compliant contacts of the environment's collider `env` at the current
/// state: one per contact pair of `env` that penetrates, with the force of `law`.
/// `light_mass_kg` is the lighter of the two bodies as far as the caller knows it (kg): the
/// friction's rounding widens so that an explicit step of it stays monotone on that mass
/// ([`ContactLaw::friction`]).
pub fn contacts_of(
    world: &PhysicsWorld,
    env: ColliderHandle,
    law: &ContactLaw,
    light_mass_kg: f64,
    out: &mut Vec<ContactPoint>,
) {
    let dt = world.integration_parameters.dt;
    let Some(side) = EnvSide::of(world, env) else {
        return;
    };
    for pair in world.narrow_phase.contact_pairs_with(env) {
        let (env_first, other) = sides(pair, env);
        let mut deepest = 0.0;
        let mut normal = Vector::ZERO;
        let (mut weighted, mut weight) = (Vector::ZERO, 0.0);
        let other_co = for_each_point(world, pair, env_first, &side, |p, n, gap| {
            let depth = -gap;
            if depth > 0.0 {
                weighted += p * depth;
                weight += depth;
                if depth > deepest {
                    deepest = depth;
                    normal = n;
                }
            }
        });
        let Some(other_co) = other_co.filter(|_| weight > 0.0) else {
            continue;
        };
        let point = Point3::from(convert::to_na_vector(weighted / weight));
        out.push(law_contact(
            world,
            side.collider,
            other_co,
            other,
            point,
            convert::to_na_vector(normal),
            deepest,
            law,
            light_mass_kg,
            dt,
        ));
    }
}

/// Appends to `out` the compliant contacts of `env` with the colliders `others` where the
/// bodies are before the first step, when the narrow phase has not run yet: each penetrating
/// pair's deepest point from a direct shape query (one point per pair; its force as
/// [`contacts_of`] would give it). Bodies built pressed together (the preloaded wall on the
/// probe) then carry their force from the first step.
pub fn initial_contacts_of(
    world: &PhysicsWorld,
    env: ColliderHandle,
    others: impl IntoIterator<Item = ColliderHandle>,
    law: &ContactLaw,
    light_mass_kg: f64,
    out: &mut Vec<ContactPoint>,
) {
    let dt = world.integration_parameters.dt;
    let Some(e) = world.colliders.get(env) else {
        return;
    };
    let pe = collider_pose(world, e);
    for handle in others {
        let Some(o) = world.colliders.get(handle) else {
            continue;
        };
        if !o.is_enabled() || !o.collision_groups().test(e.collision_groups()) {
            continue;
        }
        let po = collider_pose(world, o);
        let Ok(Some(c)) = rapier3d_f64::parry::query::contact(&pe, e.shape(), &po, o.shape(), 0.0)
        else {
            continue;
        };
        if c.dist >= 0.0 {
            continue;
        }
        // parry's normal1 points from env's shape outwards, into the other one.
        let normal = convert::to_na_vector(c.normal1);
        let (p1, p2) = (
            convert::to_na_vector(c.point1),
            convert::to_na_vector(c.point2),
        );
        let point = Point3::from((p1 + p2) * 0.5);
        out.push(law_contact(
            world,
            e,
            o,
            handle,
            point,
            normal,
            -c.dist,
            law,
            light_mass_kg,
            dt,
        ));
    }
}
