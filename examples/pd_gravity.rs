//! Your own controller on the twin: a PD with gravity compensation on all six joints.
//!
//! Each joint gets τ = ĝ(θ) + f̂(θ̇_cmd) + M̂ⱼⱼ(θ)·(kp·(θ_cmd − θ) + kd·(θ̇_cmd − v̂)), with ĝ the
//! nominal model's gravity at the measured angles, f̂ the nominal friction (Coulomb and
//! viscous) at the commanded velocity, M̂ⱼⱼ the joint's inertia on the nominal mass matrix's
//! diagonal (rotor included), v̂ a pseudo-derivative of the encoder angle, and the current
//! reference I = τ / (Gr·Ktn) saturated at the drive's nominal limit. Without the friction
//! feedforward the forearm's dry friction alone holds it about 0.09 rad off its command. The scenario's
//! commands, the truth grader, the verdict, the safety monitor and the recording are the
//! twin's, exactly as for a built-in control. The controller also records its own signals, the
//! position error and the velocity estimate of each joint, as the topic `/signals`
//! ([`ArmController::signals`]): Foxglove plots them by name.
//!
//! ```text
//! cargo run --release --example pd_gravity -- scenarios/position.json 5 runs/pd.mcap
//! ```

use patwin::control::{JointTick, PseudoDerivative};
use patwin::sim::{ArmController, ArmInput, SignalSpec, Sim};

/// Stiffness and damping per unit of inertia: kp = ω², kd = 2ζω with ω = 30 rad/s, ζ = 1
/// (s⁻², s⁻¹).
const KP: f64 = 900.0;
const KD: f64 = 60.0;
/// Cutoff of the velocity's pseudo-derivative (rad/s).
const G_VELOCITY: f64 = 2000.0;

/// The PD with gravity compensation.
pub struct PdGravity {
    velocity: Vec<PseudoDerivative>,
    /// The joints' names (for the signals' names).
    names: Vec<String>,
    /// Per joint, this tick's position error θ_cmd − θ (rad) and velocity estimate v̂ (rad/s).
    error: Vec<f64>,
    v_hat: Vec<f64>,
}

impl ArmController for PdGravity {
    fn step(&mut self, input: &ArmInput<'_>, currents: &mut [f64], _ticks: &mut [JointTick]) {
        let tau_g = input.model.gravity_torques(input.theta);
        let inertia = input.model.mass_matrix_diagonal(input.theta);
        for (j, pd) in self.velocity.iter_mut().enumerate() {
            let theta = input.theta[j];
            if input.tick == 0 {
                pd.reset(theta, 0.0);
            }
            let v = pd.step(theta);
            let c = &input.commands[j];
            let drive = &input.joints[j].nominal;
            let v_cmd = c.v_p + c.v_a;
            let friction = drive.coulomb * (v_cmd / drive.v_eps).tanh() + drive.viscous * v_cmd;
            let tau = tau_g[j]
                + friction
                + inertia[j] * (KP * (c.theta_p + c.theta_a - theta) + KD * (c.v_p + c.v_a - v));
            currents[j] = (tau / (drive.gear_ratio * drive.ktn))
                .clamp(-drive.current_limit, drive.current_limit);
            self.error[j] = c.theta_p + c.theta_a - theta;
            self.v_hat[j] = v;
        }
    }

    /// `e_<joint>` (rad) and `v_<joint>` (rad/s) for each joint: `/signals`.
    fn signals(&self) -> Vec<SignalSpec> {
        let errors = self
            .names
            .iter()
            .map(|n| SignalSpec::new(format!("e_{n}"), "rad"));
        let speeds = self
            .names
            .iter()
            .map(|n| SignalSpec::new(format!("v_{n}"), "rad/s"));
        errors.chain(speeds).collect()
    }

    fn write_signals(&self, values: &mut [f64]) {
        let (e, v) = values.split_at_mut(self.error.len());
        e.copy_from_slice(&self.error);
        v.copy_from_slice(&self.v_hat);
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scenario = args
        .get(1)
        .map_or("scenarios/position.json", String::as_str);
    let seconds = args.get(2).map(|s| s.parse::<f64>()).transpose()?;
    let mut sim = Sim::from_file(scenario.as_ref(), seconds)?;
    let ts = sim.setup().scenario().ts_s;
    let names: Vec<String> = (sim.setup().description().joints.iter())
        .map(|j| j.name.clone())
        .collect();
    let joints = names.len();
    let pd = PdGravity {
        velocity: (0..joints)
            .map(|_| PseudoDerivative::new(G_VELOCITY, ts))
            .collect::<Result<_, _>>()?,
        names,
        error: vec![0.0; joints],
        v_hat: vec![0.0; joints],
    };
    sim = sim.with_controller(pd);
    if let Some(out) = args.get(3) {
        sim = sim.recording(out);
    }
    // Stepped here (rather than `sim.run()`) to watch the tracking between ticks: the largest
    // gap between the true angles and the position command over the run.
    let (mut worst, mut at, mut joint) = (0.0f64, 0.0, 0);
    while sim.step() {
        let (truth, sensed) = (sim.truth(), sim.sensed());
        for (j, (q, c)) in truth.position.iter().zip(sensed.commands).enumerate() {
            let e = (q - (c.theta_p + c.theta_a)).abs();
            if e > worst {
                (worst, at, joint) = (e, sensed.t, j + 1);
            }
        }
    }
    let q = sim.truth().position.clone();
    let summary = sim.finish();
    println!("{}", summary.table());
    println!("ending: {:?}", summary.ending);
    println!("max tracking error: {worst:.6e} rad (joint {joint}, t = {at:.4} s)");
    println!("final true angles (rad): {q:?}");
    Ok(())
}
