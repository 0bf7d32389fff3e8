//! Nominal model dynamics: RNEA gravity against hand-derived values and against virtual work,
//! the mass matrix (symmetric positive definite, = column-wise RNEA + armature, = the kinetic
//! energy of the links computed from FK), the energy balance d/dt(T + V) = qd·τ, the joint
//! inertias against the paper's Jn, and the allocation-free gravity path.

use std::path::Path;

use nalgebra::{DVector, Vector3};
use patwin::robot::{NominalModel, RobotDescription};

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;

const G: f64 = 9.81;

fn load() -> RobotDescription {
    RobotDescription::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf"))
        .expect("the shipped URDF loads")
}

/// A model with only link `keep` (1-based link index) carrying mass.
fn only_link(d: &RobotDescription, keep: usize) -> NominalModel {
    let mut m = NominalModel::new(d).unwrap();
    for i in 1..=m.dof() {
        if i != keep {
            m.set_link_mass(i, 0.0);
        }
    }
    m
}

fn states() -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    vec![
        (
            vec![0.3, -0.4, 0.7, 1.1, -0.9, 2.0],
            vec![0.5, -1.2, 0.8, 2.0, -1.5, 3.0],
            vec![1.0, 2.0, -3.0, 4.0, -5.0, 6.0],
        ),
        (
            vec![-1.2, 0.9, 1.9, -2.5, 1.3, -0.4],
            vec![-0.7, 0.4, -1.1, 0.3, 2.2, -0.9],
            vec![-2.0, 0.5, 1.5, -1.0, 3.0, 0.2],
        ),
    ]
}

#[test]
fn gravity_of_the_upper_arm_alone_by_hand() {
    // Only link_2_l loaded: mass m, centre of mass c = (0, 0, 0.11) m on the upper arm.
    // Leaning it by L = θ about +y puts the COM at x = c_z sin θ; gravity then pulls it further
    // forward (positive L), so the holding torque is τ2 = -m g c_z sin θ; the other joints feel
    // nothing (joint 1 is vertical, the rest carry no mass).
    let d = load();
    let (m2, cz) = (d.links[2].mass, d.links[2].com.z);
    assert_eq!((m2, cz), (2.12, 0.11));
    let m = only_link(&d, 2);
    let tau0 = m.gravity_torques(&[0.0; 6]);
    for t in &tau0 {
        assert!(t.abs() < 1e-12, "{tau0:?}");
    }
    let th = 30f64.to_radians();
    let tau = m.gravity_torques(&[0.0, th, 0.0, 0.0, 0.0, 0.0]);
    let want = -2.12 * G * 0.11 * 0.5; // = -1.143846 N m
    assert!((tau[1] - want).abs() < 1e-12, "{} vs {want}", tau[1]);
    assert!((want + 1.143846).abs() < 1e-6);
    for (i, t) in tau.iter().enumerate() {
        if i != 1 {
            assert!(t.abs() < 1e-12, "joint {i}: {t}");
        }
    }
    // The answer does not depend on joint 1 (rotating about the vertical axis).
    let tau = m.gravity_torques(&[1.0, th, 0.0, 0.0, 0.0, 0.0]);
    assert!((tau[1] - want).abs() < 1e-12);
}

#[test]
fn gravity_of_the_forearm_alone_by_hand() {
    // Only link_3_u loaded: m = 0.82 kg at c = (0.015, 0, 0) m from the U axis. At the zero
    // posture that is 0.015 m in front of both the L and the U axis. L (+y): holding torque
    // -m g 0.015 (gravity pulls forward, positive L). U (-y): gravity pulls the forearm down
    // (negative U), the holding torque is +m g 0.015.
    let d = load();
    assert_eq!((d.links[3].mass, d.links[3].com.x), (0.82, 0.015));
    let m = only_link(&d, 3);
    let tau = m.gravity_torques(&[0.0; 6]);
    let mg = 0.82 * G * 0.015; // = 0.120663 N m
    assert!((tau[1] + mg).abs() < 1e-12, "{tau:?}");
    assert!((tau[2] - mg).abs() < 1e-12, "{tau:?}");
    // With L = 90 deg the forearm hangs straight down: its COM is 0.015 m below the U axis and
    // 0.27 m in front of the L axis: τ3 = 0, τ2 = -m g 0.27.
    let tau = m.gravity_torques(&[0.0, 90f64.to_radians(), 0.0, 0.0, 0.0, 0.0]);
    assert!(tau[2].abs() < 1e-12, "{tau:?}");
    assert!((tau[1] + 0.82 * G * 0.27).abs() < 1e-12, "{tau:?}");
}

#[test]
fn gravity_torques_are_the_gradient_of_potential_energy() {
    // Virtual work: g(q) = ∂V/∂q with V = Σ m g z_com (FK only).
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    let mut qs: Vec<Vec<f64>> = ["zero", "a", "b", "c"]
        .iter()
        .map(|n| d.posture(n).unwrap().to_vec())
        .collect();
    qs.extend(states().into_iter().map(|s| s.0));
    for q in qs {
        let g = m.gravity_torques(&q);
        for i in 0..6 {
            let h = 1e-6;
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[i] += h;
            qm[i] -= h;
            let dv = (m.potential_energy(&qp) - m.potential_energy(&qm)) / (2.0 * h);
            assert!(
                (g[i] - dv).abs() < 1e-7,
                "joint {i} at {q:?}: {} vs {dv}",
                g[i]
            );
        }
        // rnea(q, 0, 0) is the same thing.
        let r = m.rnea(&q, &[0.0; 6], &[0.0; 6]);
        for (a, b) in r.iter().zip(&g) {
            assert!((a - b).abs() < 1e-12);
        }
    }
}

#[test]
fn mass_matrix_is_spd_and_column_wise_rnea_plus_armature() {
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    for (q, _, _) in states() {
        let mm = m.mass_matrix(&q);
        assert_eq!(mm.shape(), (6, 6));
        assert!((&mm - mm.transpose()).amax() < 1e-12, "symmetric");
        assert!(mm.clone().cholesky().is_some(), "positive definite");
        let g = m.gravity_torques(&q);
        for i in 0..6 {
            let mut e = [0.0; 6];
            e[i] = 1.0;
            let col = m.rnea(&q, &[0.0; 6], &e);
            for r in 0..6 {
                let want = col[r] - g[r] + if r == i { m.armature(i) } else { 0.0 };
                assert!((mm[(r, i)] - want).abs() < 1e-12, "M[{r},{i}]");
            }
        }
    }
}

#[test]
fn mass_matrix_matches_the_kinetic_energy_of_the_links() {
    // T = Σ ½ m |v_c|² + ½ ωᵀ I ω (from FK by finite differences along q + t·qd) + ½ Σ armature qd².
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    for (q, qd, _) in states() {
        let h = 1e-6;
        let at = |t: f64| -> Vec<f64> { q.iter().zip(&qd).map(|(a, b)| a + b * t).collect() };
        let (pp, pm) = (m.link_poses(&at(h)), m.link_poses(&at(-h)));
        let mut t_links = 0.0;
        for (i, l) in d.links.iter().enumerate().skip(1) {
            let c = |p: &nalgebra::Isometry3<f64>| p * nalgebra::Point3::from(l.com);
            let v = (c(&pp[i]) - c(&pm[i])) / (2.0 * h);
            let w = (pp[i].rotation * pm[i].rotation.inverse()).scaled_axis() / (2.0 * h);
            let r = m.link_poses(&q)[i].rotation.to_rotation_matrix();
            let i_world = r.matrix() * l.inertia * r.matrix().transpose();
            t_links += 0.5 * l.mass * v.norm_squared() + 0.5 * w.dot(&(i_world * w));
        }
        let t_arm: f64 = (0..6).map(|i| 0.5 * m.armature(i) * qd[i] * qd[i]).sum();
        let t_model = m.kinetic_energy(&q, &qd);
        assert!(
            (t_links + t_arm - t_model).abs() < 1e-7 * t_model.max(1.0),
            "{} vs {t_model}",
            t_links + t_arm
        );
    }
}

#[test]
fn energy_balance_power_equals_qd_dot_tau() {
    // d/dt (T + V) = qdᵀ τ with τ = RNEA(q, qd, qdd) + armature·qdd, along q(t) = q + qd t + ½ qdd t².
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    for (q, qd, qdd) in states() {
        let energy = |t: f64| {
            let qt: Vec<f64> = (0..6)
                .map(|i| q[i] + qd[i] * t + 0.5 * qdd[i] * t * t)
                .collect();
            let vt: Vec<f64> = (0..6).map(|i| qd[i] + qdd[i] * t).collect();
            m.kinetic_energy(&qt, &vt) + m.potential_energy(&qt)
        };
        let h = 1e-5;
        let de = (energy(h) - energy(-h)) / (2.0 * h);
        let tau = m.rnea(&q, &qd, &qdd);
        let power: f64 = (0..6)
            .map(|i| qd[i] * (tau[i] + m.armature(i) * qdd[i]))
            .sum();
        assert!(
            (de - power).abs() < 1e-6 * power.abs().max(1.0),
            "{de} vs {power}"
        );
        // And M qdd + h(q, qd) = τ: RNEA is consistent with the mass matrix.
        let h0 = m.rnea(&q, &qd, &[0.0; 6]);
        let mq = m.mass_matrix(&q) * DVector::from_column_slice(&qdd);
        for i in 0..6 {
            let want = tau[i] + m.armature(i) * qdd[i];
            assert!((mq[i] + h0[i] - want).abs() < 1e-10);
        }
    }
}

/// Joint inertias (mass-matrix diagonal, links + armature) recorded in robot/README.md.
///
/// By hand at (b) = (0, 45, 20, 0, -60, 0) deg: S = R = T = 0, so every link turns only about
/// y; upper arm u at 45 deg from vertical, forearm f 25 deg and flange g 85 deg below
/// horizontal (u·f = sin 20 = 0.34202, u·g = sin(-40) = -0.64279, f·g = cos 60 = 0.5).
/// Joint 2 (L): Σ Iyy + m d², d = distance of the COM from the L axis (armature 0.504):
///   link 2: 0.0116777 + 2.12·0.11²                                         = 0.0373297
///   link 3: 0.000656  + 0.82·(0.27² + 0.015² + 2·0.27·0.015·0.34202)       = 0.0628902
///   link 4: 0.0001295 + 0.56·(0.27² + 0.065² + 2·0.27·0.065·0.34202)       = 0.0500422
///   link 5: 3.872e-5  + 0.16·(0.27² + 0.09² + 0.012² + 2·0.27·0.09·0.34202
///                            - 2·0.27·0.012·0.64279 + 2·0.09·0.012·0.5)    = 0.0151877
///   link 6: 2.5655e-5 + 0.14·(0.27² + 0.09² + 0.054² + 2·0.27·0.09·0.34202
///                            - 2·0.27·0.054·0.64279 + 2·0.09·0.054·0.5)    = 0.0121573
///   sum 0.1776071 + 0.504 = 0.68161 (with R = T = 0 a function of U and B, not of L).
/// Joint 3 (U): a function of the wrist (R, B, T) only, which (b) did not change: 0.01095.
/// Joint 1 (S): Σ Ixx sin²φ + Izz cos²φ + m x², φ = the link's pitch below its zero pose
/// (45, 25, 25, 85, 85 deg for links 2-6), x = the COM's distance from the S axis
/// (0.27 sin 45 = 0.1909188 to the elbow, then 0.09 cos 25 to the wrist centre):
///   link 1: 0.00338 (COM on the axis)                                      = 0.0033800
///   link 2: 0.0116777·0.5 + 0.001272·0.5 + 2.12·(0.11 sin 45)²             = 0.0193009
///   link 3: 0.000662833 + 0.82·(0.1909188 + 0.015 cos 25)²                 = 0.0349599
///   link 4: 0.000175 sin²25 + 0.0001295 cos²25 + 0.56·(0.1909188 + 0.065 cos 25)² = 0.0350897
///   link 5: 5.26933e-5 + 0.16·(0.2724865 + 0.012 cos 85)²                  = 0.0120239
///   link 6: 4.375e-5 sin²85 + 2.5655e-5 cos²85 + 0.14·(0.2724865 + 0.054 cos 85)² = 0.0108006
///   sum 0.1155550 + armature 1.29024 = 1.40580.
const ACHIEVED: [(&str, usize, f64, f64); 5] = [
    // posture, joint index, achieved (kg m²), paper's Jn (kg m²)
    ("a", 0, 1.30076, 1.28),
    ("b", 1, 0.68161, 0.86),
    ("c", 1, 0.66584, 0.86),
    ("b", 2, 0.01095, 0.008),
    ("c", 2, 0.01069, 0.008),
];

#[test]
fn joint_inertias_within_2x_of_the_papers_jn() {
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    for (posture, j, documented, jn) in ACHIEVED {
        let diag = m.mass_matrix_diagonal(d.posture(posture).unwrap());
        let got = diag[j];
        assert!(
            (got - documented).abs() < 1e-5,
            "joint {} in ({posture}): {got:.5} but README says {documented}",
            j + 1
        );
        assert!(
            got > jn / 2.0 && got < jn * 2.0,
            "joint {} in ({posture}): {got} not within 2x of Jn {jn}",
            j + 1
        );
    }
    // Joint 1 in (b): the paper's 7.3 overestimates the twin (robot.md: posture (a) governs).
    let j1b = m.mass_matrix_diagonal(d.posture("b").unwrap())[0];
    assert!((j1b - 1.40580).abs() < 1e-5 && j1b < 7.3 / 2.0, "{j1b}");
}

#[test]
fn gravity_torques_into_does_not_allocate() {
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    let q = d.posture("b").unwrap().to_vec();
    let qd = [0.1; 6];
    let mut tau = [0.0; 6];
    let before = allocations();
    for _ in 0..100 {
        m.gravity_torques_into(&q, &mut tau);
        m.friction_torques_into(&qd, &mut tau);
        m.rnea_into(&q, &qd, &qd, &mut tau);
    }
    assert_eq!(allocations() - before, 0, "allocations in the 10 kHz path");
    m.gravity_torques_into(&q, &mut tau);
    // The counter works: the Vec-returning variant allocates.
    let before = allocations();
    let g = m.gravity_torques(&q);
    assert!(allocations() > before);
    assert_eq!(tau.to_vec(), g);
}

#[test]
fn modelling_errors_can_be_given_to_the_controller() {
    let d = load();
    let q = d.posture("b").unwrap().to_vec();
    let truth = NominalModel::new(&d).unwrap();
    let mut m = NominalModel::new(&d).unwrap();
    m.scale_masses(1.2);
    let (g0, g1) = (truth.gravity_torques(&q), m.gravity_torques(&q));
    for (a, b) in g0.iter().zip(&g1) {
        assert!((a * 1.2 - b).abs() < 1e-12);
    }
    m.set_armature(0, 2.0);
    assert_eq!(m.armature(0), 2.0);
    m.scale_armature(0.5);
    assert_eq!(m.armature(0), 1.0);
    m.gravity = Vector3::zeros();
    assert!(m.gravity_torques(&q).iter().all(|t| *t == 0.0));
    // The description (the twin's truth) is untouched.
    assert_eq!(
        NominalModel::new(&d).unwrap().armature(0),
        truth.armature(0)
    );
    assert!((truth.moving_mass() - 5.4).abs() < 1e-12);
}

#[test]
fn nominal_friction() {
    let d = load();
    let m = NominalModel::new(&d).unwrap();
    let mut tau = [0.0; 6];
    m.friction_torques_into(&[1.0, -1.0, 0.0, 0.5, -0.5, 2.0], &mut tau);
    let j = m.joints();
    assert!((tau[0] - (j[0].coulomb_friction + j[0].viscous_friction)).abs() < 1e-12);
    assert!((tau[1] + (j[1].coulomb_friction + j[1].viscous_friction)).abs() < 1e-12);
    assert_eq!(tau[2], 0.0);
    assert_eq!(j[0].coulomb_friction, 1.5);
    assert_eq!(j[0].viscous_friction, 1.92);
}
