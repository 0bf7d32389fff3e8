//! The twin's dynamics *at speed*: at 50 random states with every joint moving (and 50 more
//! with the wrist, joints 4-6, at up to 90 % of its velocity limits), the one-step
//! acceleration of the rapier arm satisfies the nominal model's inverse dynamics
//! `M(q) q̈ + C(q, q̇) q̇ + g(q) = τ − b q̇` (armature included) up to the integrator's own,
//! computable O(dt) term. The vendored rapier rewrote the multibody mass matrix and Coriolis
//! assembly (vendor/rapier3d-f64/PATCHED.md); the other tests check them from rest only.
//!
//! # The tolerance, from the integrator
//!
//! rapier's multibody step (`Multibody::update_mass_matrix` / `update_acceleration` in
//! vendor/rapier3d-f64/src/dynamics/joint/multibody_joint/multibody.rs) evaluates everything at
//! the start of the step (q, q̇) and solves for the acceleration `a` with an augmented matrix:
//!
//! ```text
//! (M + A + dt·B + dt·K_r) a = τ − h(q, q̇) − B q̇,     q̇⁺ = q̇ + dt·a
//! ```
//!
//! with M the links' mass matrix, A the armature, B the viscous damping (made implicit),
//! h = C(q, q̇) q̇ + g(q) the explicit Coriolis, centrifugal, gyroscopic and gravity terms, and
//! `K_r ≈ K = ∂(C(q, q̇) q̇)/∂q̇` their linearisation in q̇ (rapier's "semi-implicit Coriolis": the
//! Jacobian-derivative terms `Jᵀ M ∂(J̇q̇)/∂q̇` and the gyroscopic derivative `[ω]×I − [Iω]×`,
//! added as `dt·K_r` to the augmented matrix). When `dt·max|q̇| ≥ 1e-3` an energy guard may
//! re-solve without `dt·K_r`. Without Coulomb friction and away from the joint limits no
//! constraint acts, so with one solver iteration the step's `a = (q̇⁺ − q̇)/dt` satisfies exactly
//!
//! ```text
//! r := τ − [(M + A) a + h + B q̇] = dt·(B + K_r) a     (or dt·B a after the guard)
//! ```
//!
//! The exact derivative `K` is computed per state from the nominal model, by central
//! differences of `h(q̇) = rnea(q, q̇, 0) − g(q)`, which is quadratic in q̇, so the difference is
//! exact up to rounding. rapier's own `K_r` is a linearisation built from the same terms but is
//! not exactly `K` (see `GAMMA`), so the asserted per-joint bound is
//!
//! ```text
//! |r_i − dt·B_i a_i| ≤ GAMMA·dt·(Σ_j |K_ij|)·‖a‖∞ + ε_i,     GAMMA = 2
//! ```
//!
//! ε_i covers rounding: the acceleration from a velocity difference loses `~1e-15·|q̇|/dt`
//! (1e-10 rad/s² here), times M's row, plus relative 1e-9 of the torques involved.
//!
//! Second, independent of K_r's details: with E = B + K_r, `a(dt) = (M + dt E)⁻¹ rhs`, so the
//! Richardson extrapolation `2 a(dt/2) − a(dt)` of a twin stepping at dt/2 and one at dt has
//! the residual `2 (dt/2)² E M⁻¹ E a + O(dt³)`, asserted against
//! `1.5 · 2 (dt/2)² (max b + GAMMA ‖K‖∞)² ‖M⁻¹‖∞ ‖a‖∞` (+ rounding).
//!
//! The test can fail: the first-order check against a reference without the Coriolis term (both
//! checks), or against a twin whose upper-arm or forearm mass (and inertia) is 1 % off, must fail
//! (asserted below).

use std::path::Path;

use nalgebra::{DMatrix, DVector};
use patwin::robot::{NominalModel, RobotDescription};
use patwin::twin::{Twin, TwinParams};

const STATES: usize = 50;

fn load() -> RobotDescription {
    RobotDescription::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf"))
        .expect("the shipped URDF loads")
}

/// SplitMix64: a seeded, dependency-free PRNG; `uniform` in [lo, hi).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// One random state and torque: q 0.05 rad inside the limits, |q̇| a fraction of the velocity
/// limit (see [`Speeds`]), |τ| up to 20 % of the peak torque.
struct Sample {
    q: Vec<f64>,
    qd: Vec<f64>,
    tau: Vec<f64>,
}

/// How fast the joints move, as fractions of their velocity limits.
#[derive(Clone, Copy)]
enum Speeds {
    /// Every joint 10-50 %.
    All,
    /// The wrist (joints 4-6) at 50-90 %, joints 1-3 at 5-20 %: the wrist's own Coriolis,
    /// centrifugal and gyroscopic terms dominate the step (R, B and T up to 4.7, 6.3 and
    /// 7.9 rad/s; dt·max|q̇| stays below rapier's 1e-3 energy-guard threshold).
    Wrist,
}

fn samples(desc: &RobotDescription, seed: u64, speeds: Speeds) -> Vec<Sample> {
    let mut rng = Rng(seed);
    (0..STATES)
        .map(|_| {
            let mut s = Sample {
                q: vec![],
                qd: vec![],
                tau: vec![],
            };
            for (i, j) in desc.joints.iter().enumerate() {
                s.q.push(rng.uniform(j.lower + 0.05, j.upper - 0.05));
                let (lo, hi) = match (speeds, i >= 3) {
                    (Speeds::All, _) => (0.1, 0.5),
                    (Speeds::Wrist, true) => (0.5, 0.9),
                    (Speeds::Wrist, false) => (0.05, 0.2),
                };
                let v = rng.uniform(lo, hi) * j.velocity_limit;
                s.qd.push(if rng.next() & 1 == 0 { v } else { -v });
                let peak = j.motor.peak_torque();
                s.tau.push(rng.uniform(-0.2 * peak, 0.2 * peak));
            }
            s
        })
        .collect()
}

/// What the reference includes (the full one, or one with a term dropped to show the check
/// can fail).
#[derive(Clone, Copy, PartialEq)]
enum Reference {
    Full,
    WithoutCoriolis,
}

/// Worst results over the states.
#[derive(Debug, Default)]
struct Report {
    /// max over states and joints of |r_i − dt (B a)_i| / bound_i (≤ 1 passes).
    bound_ratio: f64,
    /// max over states of ‖r_R‖∞ / bound of the Richardson-extrapolated residual (≤ 1 passes).
    richardson_ratio: f64,
    /// max |r_i| (N m), max dt·|(K a)_i| (N m), max |r_R,i| (N m), for the record.
    residual: f64,
    coriolis_step_term: f64,
    richardson_residual: f64,
    /// max over states of ‖r − dt B a‖∞ / ‖dt K a‖∞: how far rapier's linearisation is from the
    /// exact derivative (1 would be exact).
    linearisation_ratio: f64,
    /// Per joint: max over states of |r_i − dt (B a)_i| / bound_i, and of the Coriolis,
    /// centrifugal and gyroscopic torque |C(q, q̇) q̇|_i (N m) the reference carries.
    joint_bound_ratio: Vec<f64>,
    joint_coriolis: Vec<f64>,
}

/// h(q, q̇) − g(q) = C(q, q̇) q̇ of the nominal model.
fn coriolis(model: &NominalModel, q: &[f64], qd: &[f64], g: &[f64]) -> DVector<f64> {
    let zero = vec![0.0; q.len()];
    let h = model.rnea(q, qd, &zero);
    DVector::from_iterator(q.len(), h.iter().zip(g).map(|(h, g)| h - g))
}

/// K = ∂(C q̇)/∂q̇ by central differences (exact for a quadratic, up to rounding).
fn coriolis_jacobian(model: &NominalModel, q: &[f64], qd: &[f64], g: &[f64]) -> DMatrix<f64> {
    let n = q.len();
    let mut k = DMatrix::zeros(n, n);
    for c in 0..n {
        let eps = 1e-3 * (1.0 + qd[c].abs());
        let (mut p, mut m) = (qd.to_vec(), qd.to_vec());
        p[c] += eps;
        m[c] -= eps;
        let col = (coriolis(model, q, &p, g) - coriolis(model, q, &m, g)) / (2.0 * eps);
        k.set_column(c, &col);
    }
    k
}

/// The twin of `desc` without Coulomb friction (a velocity constraint in rapier's solver, not a
/// term of the augmented solve), stepping at `ts`; viscous damping and armature as the files
/// say.
fn twin(desc: &RobotDescription, ts: f64) -> Twin {
    let mut params = TwinParams::from_description(desc);
    for j in &mut params.joints {
        j.coulomb_friction = 0.0;
    }
    params.ts = ts;
    assert_eq!(params.solver_iterations, 1);
    Twin::new(desc, params, &vec![0.0; desc.dof()]).unwrap()
}

/// One step from (q, q̇) with link torques τ: the state as the twin holds it, the applied
/// torques and the acceleration (q̇⁺ − q̇)/dt.
fn one_step(
    twin: &mut Twin,
    desc: &RobotDescription,
    s: &Sample,
) -> (Vec<f64>, DVector<f64>, DVector<f64>) {
    let n = desc.dof();
    let currents: Vec<f64> = desc
        .joints
        .iter()
        .zip(&s.tau)
        .map(|(j, t)| t / (j.motor.gear_ratio * j.motor.torque_constant))
        .collect();
    twin.set_joint_state(&s.q, &s.qd).unwrap();
    let q = twin.state().position.clone();
    assert_eq!(twin.state().velocity, s.qd, "velocities set");
    twin.set_currents(&currents);
    let tau = DVector::from_column_slice(&twin.state().torque);
    twin.step();
    let dt = twin.params().ts;
    let a = DVector::from_iterator(
        n,
        twin.state()
            .velocity
            .iter()
            .zip(&s.qd)
            .map(|(v1, v0)| (v1 - v0) / dt),
    );
    (q, tau, a)
}

/// Rapier's linearisation K_r is not the exact derivative K (`rapiers_linearisation`, ignored,
/// identifies K_r from ∂a/∂τ at the first state: entries differ by up to about half, e.g.
/// K_r[1][1] = -0.029 against K[1][1] = -0.051; ‖(K_r − K) a‖∞ reaches 2.5 ‖K a‖∞ where K a is
/// small), but it is built from the same products of Jacobians, inertias and velocities: its
/// rows are bounded by GAMMA times the absolute row sums of K, times ‖a‖∞. Observed: the
/// residual uses at most 0.33 of that bound over 100 states.
const GAMMA: f64 = 2.0;

fn check(twin_desc: &RobotDescription, reference: Reference, seed: u64) -> Report {
    check_with(twin_desc, reference, seed, Speeds::All)
}

fn check_with(
    twin_desc: &RobotDescription,
    reference: Reference,
    seed: u64,
    speeds: Speeds,
) -> Report {
    let desc = load();
    let model = NominalModel::new(&desc).unwrap();
    let dt = TwinParams::from_description(&desc).ts;
    let n = desc.dof();
    let mut twin1 = twin(twin_desc, dt);
    let mut twin2 = twin(twin_desc, dt / 2.0);
    let b = DVector::from_iterator(n, desc.joints.iter().map(|j| j.viscous_friction));
    let bmax = b.amax();
    let mut rep = Report {
        joint_bound_ratio: vec![0.0; n],
        joint_coriolis: vec![0.0; n],
        ..Report::default()
    };
    for s in samples(&desc, seed, speeds) {
        let (q, tau, a) = one_step(&mut twin1, twin_desc, &s);
        let (q2, tau2, a2) = one_step(&mut twin2, twin_desc, &s);
        // The angles to rounding (each twin adds a displacement to its own last angles).
        assert!(q.iter().zip(&q2).all(|(x, y)| (x - y).abs() < 1e-12));
        assert_eq!(tau, tau2);

        let g = model.gravity_torques(&q);
        let c = coriolis(&model, &q, &s.qd, &g);
        let k = coriolis_jacobian(&model, &q, &s.qd, &g);
        let m = model.mass_matrix(&q); // armature included
        let minv = m.clone().try_inverse().unwrap();
        let qd = DVector::from_column_slice(&s.qd);
        let g = DVector::from_column_slice(&g);
        let h = match reference {
            Reference::Full => &c + &g,
            Reference::WithoutCoriolis => g.clone(),
        };
        let rhs = &tau - &h - b.component_mul(&qd);
        let r = &rhs - &m * &a;
        let ba = dt * b.component_mul(&a);
        let ka = dt * (&k * &a);
        let amax = a.amax();
        for i in 0..n {
            // Rounding: a from a velocity difference (1e-15·|q̇|/dt per joint, times M's row),
            // and 1e-9 of the torques involved.
            let eps = 1e-15 * qd.amax().max(1.0) / dt * m.row(i).abs().sum()
                + 1e-9 * (tau[i].abs() + h[i].abs() + (&m * &a)[i].abs() + 1e-3);
            let bound = GAMMA * dt * k.row(i).abs().sum() * amax + eps;
            let ratio = (r[i] - ba[i]).abs() / bound;
            rep.bound_ratio = rep.bound_ratio.max(ratio);
            rep.joint_bound_ratio[i] = rep.joint_bound_ratio[i].max(ratio);
            rep.joint_coriolis[i] = rep.joint_coriolis[i].max(c[i].abs());
            rep.residual = rep.residual.max(r[i].abs());
            rep.coriolis_step_term = rep.coriolis_step_term.max(ka[i].abs());
        }
        rep.linearisation_ratio = rep.linearisation_ratio.max((&r - &ba).amax() / ka.amax());

        // Richardson: with E = B + K_rapier, a(dt) = (M + dt E)⁻¹ rhs, so 2 a(dt/2) − a(dt) =
        // a_ct − 2 (dt/2)² (M⁻¹E)² a_ct + O(dt³): its residual r_R = rhs − M a_R is
        // 2 (dt/2)² E M⁻¹ E a, bounded by 2 (dt/2)² ‖E‖² ‖M⁻¹‖ ‖a‖ (∞-norms), with
        // ‖E‖ ≤ max b + GAMMA ‖K‖; times 1.5 for the O(dt³) rest; plus rounding (a from a
        // velocity difference at dt/2, 2·1e-15·|q̇|/(dt/2) through M, twice).
        let a_r = 2.0 * &a2 - &a;
        let r_r = &rhs - &m * &a_r;
        let norm_inf = |x: &DMatrix<f64>| (0..n).map(|i| x.row(i).abs().sum()).fold(0.0, f64::max);
        let e = bmax + GAMMA * norm_inf(&k);
        let h2 = dt / 2.0;
        let eps = 4.0 * 1e-15 * qd.amax().max(1.0) / h2 * norm_inf(&m)
            + 1e-9 * (tau.amax() + h.amax() + (&m * &a).amax() + 1e-3);
        let bound = 1.5 * 2.0 * h2 * h2 * e * e * norm_inf(&minv) * amax + eps;
        rep.richardson_ratio = rep.richardson_ratio.max(r_r.amax() / bound);
        rep.richardson_residual = rep.richardson_residual.max(r_r.amax());
    }
    rep
}

#[test]
fn accelerations_at_speed_match_the_inverse_dynamics_within_the_integrators_term() {
    let desc = load();
    for seed in [1u64, 2] {
        assert_within_bounds(
            &check(&desc, Reference::Full, seed),
            &format!("seed {seed}"),
        );
    }
}

/// Both ratios of a check within 1: the residual inside the integrator's term, the
/// extrapolated one inside its O(dt²) bound.
fn assert_within_bounds(rep: &Report, what: &str) {
    eprintln!("{what}: {rep:?}");
    assert!(
        rep.bound_ratio <= 1.0,
        "{what}: residual beyond the integrator's bound: {rep:?}"
    );
    assert!(
        rep.richardson_ratio <= 1.0,
        "{what}: extrapolated residual beyond its O(dt²) bound: {rep:?}"
    );
}

#[test]
fn the_check_fails_without_the_coriolis_term() {
    let rep = check(&load(), Reference::WithoutCoriolis, 1);
    eprintln!("without Coriolis: {rep:?}");
    assert!(rep.bound_ratio > 1.0, "{rep:?}");
    assert!(rep.richardson_ratio > 1.0, "{rep:?}");
}

#[test]
fn the_check_fails_for_a_link_mass_one_percent_off() {
    for link in [2, 3] {
        let mut twin_desc = load();
        let l = &mut twin_desc.links[link];
        l.mass *= 1.01;
        l.inertia *= 1.01;
        let rep = check(&twin_desc, Reference::Full, 1);
        eprintln!("link {link} mass +1 %: {rep:?}");
        assert!(rep.bound_ratio > 1.0, "link {link}: {rep:?}");
    }
}

/// The wrist at speed: joints 4-6 at 50-90 % of their velocity limits (the proximal joints
/// slow), against the same bounds. The wrist's links are light (0.56, 0.16 and 0.14 kg), so its
/// Coriolis, centrifugal and gyroscopic torques are small in N m (up to about 0.015 N m on
/// joint 4), but the check resolves them on each wrist joint: without them every wrist joint's
/// residual exceeds its bound several times (`the_wrist_check_fails_without_the_coriolis_term`),
/// and so does a wrist link whose mass and inertia are 1 % off.
#[test]
fn the_wrist_at_speed_matches_the_inverse_dynamics_within_the_integrators_term() {
    let desc = load();
    for seed in [3u64, 4] {
        let rep = check_with(&desc, Reference::Full, seed, Speeds::Wrist);
        assert_within_bounds(&rep, &format!("wrist, seed {seed}"));
    }
}

#[test]
fn the_wrist_check_fails_without_the_coriolis_term() {
    let rep = check_with(&load(), Reference::WithoutCoriolis, 3, Speeds::Wrist);
    eprintln!("wrist without Coriolis: {rep:?}");
    // Each wrist joint on its own, not only the arm as a whole.
    for (i, &r) in rep.joint_bound_ratio.iter().enumerate().skip(3) {
        assert!(r > 1.0, "joint {}: {r} within the bound: {rep:?}", i + 1);
    }
}

#[test]
fn the_wrist_check_fails_for_a_wrist_link_one_percent_off() {
    for link in [4, 5, 6] {
        let mut twin_desc = load();
        let l = &mut twin_desc.links[link];
        l.mass *= 1.01;
        l.inertia *= 1.01;
        let rep = check_with(&twin_desc, Reference::Full, 3, Speeds::Wrist);
        eprintln!("wrist, link {link} mass +1 %: {rep:?}");
        let wrist = rep.joint_bound_ratio[3..]
            .iter()
            .fold(0.0f64, |a, &b| a.max(b));
        assert!(wrist > 1.0, "link {link}: {rep:?}");
    }
}
