//! A P/A control whose separation filter is your own: the paper's PVAF (periodic velocity,
//! aperiodic force) with a comb filter in place of the PASF, graded by the same verdict.
//!
//! The comb keeps one period Π of the periodic estimate and updates it a period later,
//! p_k = α·x_k + (1 − α)·p_{k−N} with N = Π/ts, so that the periodic part converges by a
//! factor (1 − α) per period. α follows the pipeline's ρ as the PASF's convergence would:
//! (1 − α) = e^(−ρΠ), i.e. α = 0.86 during start-up (ρ = 1 rad/s) and 0.02 after it
//! (ρ = 0.01 rad/s) at Π = 2 s. The aperiodic part is x − p. Everything else is the scenario's
//! PVAF: its DOB, RTOB, gains and law ([`JointControl::with_separators`]).
//!
//! ```text
//! cargo run --release --example comb_pvaf -- scenarios/pvaf.json 40 runs/comb.mcap summary.json
//! ```
//!
//! (an empty recording argument, `""`, records nothing)
//!
//! ```text
//! ```

use patwin::control::{ControlError, JointControl, SeparationFilter};
use patwin::scenario::Setup;
use patwin::sim::{JointLaws, RunOptions, Sim};

/// The comb filter of one signal.
#[derive(Debug, Clone)]
pub struct Comb {
    /// The period Π (s).
    period_s: f64,
    /// The weight of the new sample, from ρ.
    alpha: f64,
    /// The periodic estimate of the last period, one sample per tick.
    ring: Vec<f64>,
    at: usize,
}

impl Comb {
    /// A comb of period `period_s` (s) at the sample time `ts` (s).
    pub fn new(period_s: f64, ts: f64) -> Self {
        let n = (period_s / ts).round().max(1.0) as usize;
        Self {
            period_s,
            alpha: 1.0,
            ring: vec![0.0; n],
            at: 0,
        }
    }
}

impl SeparationFilter for Comb {
    fn step(&mut self, x: f64) -> (f64, f64) {
        let p = self.alpha * x + (1.0 - self.alpha) * self.ring[self.at];
        self.ring[self.at] = p;
        self.at = (self.at + 1) % self.ring.len();
        (p, x - p)
    }

    fn set_rho(&mut self, rho: f64) -> Result<(), ControlError> {
        self.alpha = 1.0 - (-rho * self.period_s).exp();
        Ok(())
    }

    fn fill(&mut self, x: f64) {
        self.ring.fill(x);
    }

    fn box_clone(&self) -> Box<dyn SeparationFilter> {
        Box::new(self.clone())
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scenario = args.get(1).map_or("scenarios/pvaf.json", String::as_str);
    let seconds = args.get(2).map(|s| s.parse::<f64>()).transpose()?;
    let setup = Setup::from_file(scenario.as_ref(), seconds)?;
    let ts = setup.scenario().ts_s;
    // The scenario's own joint controllers, the controlled ones with combs in place of PASFs.
    let controllers = setup
        .joint_params()
        .iter()
        .enumerate()
        .map(|(j, p)| {
            let c = JointControl::new(p)?;
            if setup.controlled().contains(&j) {
                let period = p.pasf.period;
                Ok(c.with_separators(|_| Box::new(Comb::new(period, ts))))
            } else {
                c.without_separation()
            }
        })
        .collect::<Result<Vec<_>, ControlError>>()?;
    let mut sim =
        Sim::new(setup, RunOptions::default()).with_controller(JointLaws::new(controllers, None));
    if let Some(out) = args.get(3).filter(|o| !o.is_empty()) {
        sim = sim.recording(out);
    }
    sim.run();
    let summary = sim.finish();
    println!("{}", summary.table());
    if let Some(path) = args.get(4) {
        std::fs::write(path, serde_json::to_string_pretty(&summary)?)?;
    }
    Ok(())
}
