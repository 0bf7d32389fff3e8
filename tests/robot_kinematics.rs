//! Nominal model kinematics: FK against tool positions computed by hand from the link lengths,
//! the geometric Jacobian against finite differences of FK, IK round trips, and the collision
//! shapes (non-adjacent links apart at the named postures).

use std::path::Path;

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use patwin::robot::description::Geometry;
use patwin::robot::{IkError, NominalModel, RobotDescription};

fn load() -> RobotDescription {
    RobotDescription::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf"))
        .expect("the shipped URDF loads")
}

fn deg(d: [f64; 6]) -> Vec<f64> {
    d.iter().map(|x| x.to_radians()).collect()
}

fn assert_close(a: &Vector3<f64>, b: &Vector3<f64>, tol: f64, what: &str) {
    assert!((a - b).norm() < tol, "{what}: {a:?} vs {b:?}");
}

// Lengths (m): L axis above the S origin, upper arm, forearm to the wrist centre, flange.
const L1: f64 = 0.205;
const L2: f64 = 0.27;
const L3: f64 = 0.09;
const LF: f64 = 0.063;

#[test]
fn fk_zero_posture_by_hand() {
    let m = NominalModel::new(&load()).unwrap();
    let t = m.tool_pose(&[0.0; 6]);
    // Upper arm up, forearm and flange along +x: (0.09 + 0.063, 0, 0.205 + 0.27).
    assert_close(
        &t.translation.vector,
        &Vector3::new(0.153, 0.0, 0.475),
        1e-12,
        "tool0",
    );
    // tool0 (ROS-Industrial): z out of the flange (+x world), x up.
    assert_close(&(t.rotation * Vector3::z()), &Vector3::x(), 1e-12, "tool z");
    assert_close(&(t.rotation * Vector3::x()), &Vector3::z(), 1e-12, "tool x");
    // Link origins: S and L at the base / shoulder, U at the elbow, R, B, T at the wrist centre.
    let poses = m.link_poses(&[0.0; 6]);
    let want = [
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 0.205],
        [0.0, 0.0, 0.475],
        [0.09, 0.0, 0.475],
        [0.09, 0.0, 0.475],
        [0.09, 0.0, 0.475],
    ];
    assert_eq!(poses.len(), 7);
    for (p, w) in poses.iter().zip(want) {
        assert_close(
            &p.translation.vector,
            &Vector3::from(w),
            1e-12,
            "link origin",
        );
    }
}

#[test]
fn fk_posture_a_by_hand() {
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    let t = m.tool_pose(d.posture("a").unwrap());
    // B = -90 deg about -y turns the flange straight down: (0.09, 0, 0.475 - 0.063).
    assert_close(
        &t.translation.vector,
        &Vector3::new(0.09, 0.0, 0.412),
        1e-12,
        "tool0",
    );
    assert_close(
        &(t.rotation * Vector3::z()),
        &-Vector3::z(),
        1e-12,
        "tool points down",
    );
}

#[test]
fn fk_other_postures_by_hand() {
    let m = NominalModel::new(&load()).unwrap();
    // S = 90 deg swings the zero-posture tool from +x to +y.
    let p = m.tool_position(&deg([90.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
    assert_close(&p.coords, &Vector3::new(0.0, 0.153, 0.475), 1e-12, "S 90");
    // L = 90 deg: upper arm forward along +x, forearm (perpendicular to it) points down.
    let p = m.tool_position(&deg([0.0, 90.0, 0.0, 0.0, 0.0, 0.0]));
    assert_close(
        &p.coords,
        &Vector3::new(L2, 0.0, L1 - L3 - LF),
        1e-12,
        "L 90",
    );
    // U = 90 deg raises the forearm to vertical.
    let p = m.tool_position(&deg([0.0, 0.0, 90.0, 0.0, 0.0, 0.0]));
    assert_close(
        &p.coords,
        &Vector3::new(0.0, 0.0, L1 + L2 + L3 + LF),
        1e-12,
        "U 90",
    );
    // R only spins the flange about the forearm axis: no translation.
    let p = m.tool_position(&deg([0.0, 0.0, 0.0, 70.0, 0.0, 0.0]));
    assert_close(
        &p.coords,
        &Vector3::new(L3 + LF, 0.0, L1 + L2),
        1e-12,
        "R 70",
    );
    // Posture (b) = (0, 45, 20, 0, -60, 0): the upper arm leans 45 deg forward, the forearm is
    // 45 - 20 = 25 deg below horizontal (U = +20 raises it), the flange 25 + 60 = 85 deg below
    // horizontal (B = -60 tips it down).
    //   x = 0.27 sin 45 + 0.09 cos 25 + 0.063 cos 85
    //     = 0.1909188 + 0.0815677 + 0.0054908 = 0.2779773
    //   z = 0.205 + 0.27 cos 45 - 0.09 sin 25 - 0.063 sin 85
    //     = 0.205 + 0.1909188 - 0.0380356 - 0.0627603 = 0.2951229
    let (s45, c45) = 45f64.to_radians().sin_cos();
    let (s25, c25) = 25f64.to_radians().sin_cos();
    let (s85, c85) = 85f64.to_radians().sin_cos();
    let want = Vector3::new(
        L2 * s45 + L3 * c25 + LF * c85,
        0.0,
        L1 + L2 * c45 - L3 * s25 - LF * s85,
    );
    // = (0.2779773, 0, 0.2951229)
    assert_close(
        &want,
        &Vector3::new(0.2779773, 0.0, 0.2951229),
        1e-7,
        "hand numbers",
    );
    let p = m.tool_position(&deg([0.0, 45.0, 20.0, 0.0, -60.0, 0.0]));
    assert_close(&p.coords, &want, 1e-12, "posture b");
    // Orientation at (a) does not depend on T about the tool axis: tool z stays down.
    let t = m.tool_pose(&deg([0.0, 0.0, 0.0, 0.0, -90.0, 33.0]));
    assert_close(
        &(t.rotation * Vector3::z()),
        &-Vector3::z(),
        1e-12,
        "T spin",
    );
}

fn check_jacobian(m: &NominalModel, q: &[f64]) {
    let jac = m.jacobian(q);
    assert_eq!(jac.ncols(), 6);
    let h = 1e-6;
    for i in 0..6 {
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[i] += h;
        qm[i] -= h;
        let (tp, tm) = (m.tool_pose(&qp), m.tool_pose(&qm));
        let lin = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
        let ang = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
        let jl = jac.fixed_view::<3, 1>(0, i).into_owned();
        let ja = jac.fixed_view::<3, 1>(3, i).into_owned();
        assert_close(&jl, &lin, 1e-8, &format!("linear column {i} at {q:?}"));
        assert_close(&ja, &ang, 1e-8, &format!("angular column {i} at {q:?}"));
    }
}

#[test]
fn jacobian_matches_finite_differences() {
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    for name in ["zero", "a", "b", "c"] {
        check_jacobian(&m, d.posture(name).unwrap());
    }
    check_jacobian(&m, &[0.3, -0.4, 0.7, 1.1, -0.9, 2.0]);
    check_jacobian(&m, &[-1.2, 0.9, 1.9, -2.5, 1.3, -0.4]);
}

#[test]
fn ik_position_round_trip_with_joints_1_to_3() {
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    let seed = d.posture("b").unwrap().to_vec();
    let start = m.tool_position(&seed);
    for offset in [
        Vector3::new(0.02, -0.03, 0.01),
        Vector3::new(-0.05, 0.05, 0.04),
        Vector3::new(0.0, 0.0, -0.05),
    ] {
        let target = start + offset;
        let q = m
            .inverse_kinematics_position(&seed, &target, &[0, 1, 2])
            .unwrap();
        let reached = m.tool_position(&q);
        assert!(
            (reached - target).norm() < 1e-9,
            "{:e}",
            (reached - target).norm()
        );
        assert_eq!(&q[3..], &seed[3..], "joints 4-6 stay at the seed");
    }
}

#[test]
fn ik_position_single_joint_arc() {
    // Joint 1 alone can reach a point on its circle: the tool at (a) rotated by 0.3 rad.
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    let seed = d.posture("a").unwrap().to_vec();
    let r = 0.09;
    let target = Point3::new(r * 0.3f64.cos(), r * 0.3f64.sin(), 0.412);
    let q = m.inverse_kinematics_position(&seed, &target, &[0]).unwrap();
    assert!((q[0] - 0.3).abs() < 1e-8, "{}", q[0]);
    assert!((m.tool_position(&q) - target).norm() < 1e-9);
    // A point off the circle is unreachable with joint 1 alone.
    let err = m
        .inverse_kinematics_position(&seed, &Point3::new(0.2, 0.0, 0.412), &[0])
        .unwrap_err();
    assert!(matches!(err, IkError::NotConverged { residual, .. } if residual > 0.1));
}

#[test]
fn ik_rejects_unreachable_and_bad_input() {
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    let seed = d.posture("b").unwrap().to_vec();
    let far = Point3::new(1.0, 0.0, 0.3);
    assert!(matches!(
        m.inverse_kinematics_position(&seed, &far, &[0, 1, 2]),
        Err(IkError::NotConverged { .. })
    ));
    assert!(matches!(
        m.inverse_kinematics_position(&seed[..5], &far, &[0]),
        Err(IkError::BadInput(_))
    ));
    assert!(matches!(
        m.inverse_kinematics_position(&seed, &far, &[7]),
        Err(IkError::BadInput(_))
    ));
}

#[test]
fn ik_pose_round_trip() {
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    let q_true = vec![0.2, 0.5, -0.1, 0.3, -0.9, 0.4];
    let target: Isometry3<f64> = m.tool_pose(&q_true);
    let seed = d.posture("b").unwrap().to_vec();
    let q = m
        .inverse_kinematics_pose(&seed, &target, &[0, 1, 2, 3, 4, 5])
        .unwrap();
    let got = m.tool_pose(&q);
    assert!((got.translation.vector - target.translation.vector).norm() < 1e-9);
    assert!((got.rotation * target.rotation.inverse()).angle() < 1e-9);
}

// ------------------------------------------------------------------------------------------
// Collision shapes: adjacent links may overlap (the twin disables those pairs), non-adjacent
// links must be apart at the zero posture and at (a), (b), (c).

fn parry_pose(iso: &Isometry3<f64>) -> rapier3d_f64::parry::math::Pose {
    let t = iso.translation.vector;
    let r = iso.rotation;
    rapier3d_f64::parry::math::Pose::from_parts(
        rapier3d_f64::parry::math::Vector::new(t.x, t.y, t.z),
        rapier3d_f64::parry::math::Rotation::from_xyzw(r.i, r.j, r.k, r.w),
    )
}

fn parry_shape(g: &Geometry) -> (Box<dyn rapier3d_f64::parry::shape::Shape>, Isometry3<f64>) {
    use rapier3d_f64::parry::math::Vector as V;
    use rapier3d_f64::parry::shape::{Ball, Capsule, Cuboid, Cylinder};
    // parry's cylinders and capsules run along y, URDF's along z: rotate y onto z.
    let y_to_z = Isometry3::from_parts(
        Default::default(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
    );
    match *g {
        Geometry::Box { size } => (
            Box::new(Cuboid::new(V::new(
                size.x / 2.0,
                size.y / 2.0,
                size.z / 2.0,
            ))),
            Isometry3::identity(),
        ),
        Geometry::Cylinder { radius, length } => {
            (Box::new(Cylinder::new(length / 2.0, radius)), y_to_z)
        }
        Geometry::Capsule { radius, length } => {
            (Box::new(Capsule::new_y(length / 2.0, radius)), y_to_z)
        }
        Geometry::Sphere { radius } => (Box::new(Ball::new(radius)), Isometry3::identity()),
    }
}

/// Smallest distance between the collision shapes of links `a` and `b` at `q` (m; <= 0 when
/// they touch).
fn link_distance(d: &RobotDescription, m: &NominalModel, q: &[f64], a: usize, b: usize) -> f64 {
    let poses = m.link_poses(q);
    let mut best = f64::INFINITY;
    for sa in &d.links[a].collisions {
        let (ga, fa) = parry_shape(&sa.geometry);
        let pa = parry_pose(&(poses[a] * sa.origin * fa));
        for sb in &d.links[b].collisions {
            let (gb, fb) = parry_shape(&sb.geometry);
            let pb = parry_pose(&(poses[b] * sb.origin * fb));
            let dist = rapier3d_f64::parry::query::distance(&pa, ga.as_ref(), &pb, gb.as_ref())
                .unwrap()
                .distance;
            best = best.min(dist);
        }
    }
    best
}

#[test]
fn non_adjacent_links_apart_at_named_postures() {
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    let n = d.links.len();
    for name in ["zero", "a", "b", "c"] {
        let q = d.posture(name).unwrap();
        for a in 0..n {
            for b in a + 2..n {
                let dist = link_distance(&d, &m, q, a, b);
                assert!(
                    dist > 1e-3,
                    "posture {name}: {} and {} are {dist:.4} m apart",
                    d.links[a].name,
                    d.links[b].name
                );
            }
        }
    }
}

#[test]
fn single_joint_sweeps_are_collision_free_except_the_b_fold() {
    // From the zero posture, each joint alone through its whole range keeps non-adjacent links
    // apart, except B beyond about +-110 deg, where the flange (0.063 m) folds back onto the
    // 0.09 m forearm: the check must see that fold (a sanity check of the check itself).
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    let n = d.links.len();
    let min_distance = |q: &[f64]| {
        let mut best = f64::INFINITY;
        for a in 0..n {
            for b in a + 2..n {
                best = best.min(link_distance(&d, &m, q, a, b));
            }
        }
        best
    };
    for (j, jd) in d.joints.iter().enumerate() {
        let (lo, hi) = if j == 4 {
            (-110f64.to_radians(), 110f64.to_radians())
        } else {
            (jd.lower, jd.upper)
        };
        for k in 0..=40 {
            let mut q = vec![0.0; 6];
            q[j] = lo + (hi - lo) * k as f64 / 40.0;
            let dist = min_distance(&q);
            assert!(
                dist > 1e-3,
                "{} at {:.1} deg: {dist}",
                jd.name,
                q[j].to_degrees()
            );
        }
    }
    let folded = deg([0.0, 0.0, 0.0, 0.0, 130.0, 0.0]);
    assert!(
        link_distance(&d, &m, &folded, 3, 6) <= 0.0,
        "B = 130 deg folds the flange onto the forearm"
    );
}
