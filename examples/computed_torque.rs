//! Your own controller on the twin: computed torque from the nominal model, under the
//! realistic profile (a one-tick delay, a 2 kHz amplifier, flexible gears, Stribeck friction,
//! and a nominal model 10 % off in inertia and 5 % in mass).
//!
//! τ = M̂(θ)·(kp·e + kd·ė) + ĉ(θ, v̂) + ĝ(θ) + f̂(θ̇_cmd), the first three from the nominal
//! model's recursive Newton-Euler (`rnea`: the links) plus each rotor's reflected inertia
//! (`armature`: rnea leaves it out, and at joint 1 it is most of M̂₁₁), f̂ the nominal Coulomb
//! and viscous friction at the commanded velocity, with e = θ_cmd − θ from the encoders and v̂ a pseudo-derivative; the
//! current reference I = τ / (Gr·Ktn) saturated at the nominal limit. The controller sees
//! only what the real arm's controller sees; the verdict is graded from the twin's truth.
//!
//! ```text
//! cargo run --release --example computed_torque -- scenarios/position.json 5 runs/ct.mcap
//! ```

use patwin::control::{JointTick, PseudoDerivative};
use patwin::scenario::Profile;
use patwin::sim::{ArmController, ArmInput, Sim};

/// Closed-loop natural frequency ω = 30 rad/s, critically damped (s⁻², s⁻¹).
const KP: f64 = 900.0;
const KD: f64 = 60.0;
/// Cutoff of the velocity's pseudo-derivative (rad/s).
const G_VELOCITY: f64 = 2000.0;

/// Computed torque with the nominal model.
pub struct ComputedTorque {
    velocity: Vec<PseudoDerivative>,
    v: Vec<f64>,
    a: Vec<f64>,
    tau: Vec<f64>,
}

impl ComputedTorque {
    /// For `joints` joints at the sample time `ts` (s).
    pub fn new(joints: usize, ts: f64) -> Result<Self, patwin::control::ControlError> {
        Ok(Self {
            velocity: (0..joints)
                .map(|_| PseudoDerivative::new(G_VELOCITY, ts))
                .collect::<Result<_, _>>()?,
            v: vec![0.0; joints],
            a: vec![0.0; joints],
            tau: vec![0.0; joints],
        })
    }
}

impl ArmController for ComputedTorque {
    fn step(&mut self, input: &ArmInput<'_>, currents: &mut [f64], _ticks: &mut [JointTick]) {
        for (j, pd) in self.velocity.iter_mut().enumerate() {
            let theta = input.theta[j];
            if input.tick == 0 {
                pd.reset(theta, 0.0);
            }
            self.v[j] = pd.step(theta);
            let c = &input.commands[j];
            // The commands carry no acceleration: the feedback makes the reference.
            self.a[j] = KP * (c.theta_p + c.theta_a - theta) + KD * (c.v_p + c.v_a - self.v[j]);
        }
        input
            .model
            .rnea_into(input.theta, &self.v, &self.a, &mut self.tau);
        for (j, i) in currents.iter_mut().enumerate() {
            let drive = &input.joints[j].nominal;
            let v_cmd = input.commands[j].v_p + input.commands[j].v_a;
            let friction = drive.coulomb * (v_cmd / drive.v_eps).tanh() + drive.viscous * v_cmd;
            let rotor = input.model.armature(j) * self.a[j];
            *i = ((self.tau[j] + rotor + friction) / (drive.gear_ratio * drive.ktn))
                .clamp(-drive.current_limit, drive.current_limit);
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scenario = args
        .get(1)
        .map_or("scenarios/position.json", String::as_str);
    let seconds = args.get(2).map(|s| s.parse::<f64>()).transpose()?;
    let mut sim = Sim::from_file_as(scenario.as_ref(), seconds, Some(Profile::Realistic))?;
    let ts = sim.setup().scenario().ts_s;
    let joints = sim.setup().description().dof();
    sim = sim.with_controller(ComputedTorque::new(joints, ts)?);
    if let Some(out) = args.get(3) {
        sim = sim.recording(out);
    }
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
    let summary = sim.finish();
    println!("{}", summary.table());
    println!("ending: {:?}", summary.ending);
    println!("max tracking error: {worst:.6e} rad (joint {joint}, t = {at:.4} s)");
    Ok(())
}
