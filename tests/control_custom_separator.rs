//! A user's own separation filter in a joint's pipeline ([`JointControl::with_separators`]):
//! the library's own PASF, handed in as a user's filter, gives the built-in pipeline's ticks to
//! the bit (so the pipeline fills it, tells it ρ and steps it exactly as its own), and a filter
//! that separates nothing makes the aperiodic parts zero.

#[path = "control_common/mod.rs"]
mod common;

use patwin::control::{
    Commands, ControlError, ControlType, JointControl, JointInput, Pasf, SeparationFilter,
};

/// The first-order PASF behind the user's trait.
#[derive(Debug, Clone)]
struct Mine(Pasf);

impl SeparationFilter for Mine {
    fn step(&mut self, x: f64) -> (f64, f64) {
        self.0.step(x)
    }
    fn set_rho(&mut self, rho: f64) -> Result<(), ControlError> {
        self.0.set_rho(rho)
    }
    fn fill(&mut self, x: f64) {
        self.0.fill(x)
    }
    fn box_clone(&self) -> Box<dyn SeparationFilter> {
        Box::new(self.clone())
    }
}

/// Everything periodic: no separation at all.
#[derive(Debug, Clone)]
struct AllPeriodic;

impl SeparationFilter for AllPeriodic {
    fn step(&mut self, x: f64) -> (f64, f64) {
        (x, 0.0)
    }
    fn fill(&mut self, _x: f64) {}
    fn box_clone(&self) -> Box<dyn SeparationFilter> {
        Box::new(AllPeriodic)
    }
}

/// 12 s of a joint under PVAF through the start-up's switch of ρ at 10 s.
fn ticks(mut c: JointControl) -> Vec<patwin::control::JointTick> {
    let mut i_prev = 0.0;
    (0..120_000)
        .map(|k| {
            let t = k as f64 * 1e-4;
            let theta = 0.3 + 0.05 * (std::f64::consts::PI * t).sin() + 0.01 * (t - 11.0).max(0.0);
            let out = c.step(&JointInput {
                t,
                theta,
                i_ref_prev: i_prev,
                tau_gravity: 0.5,
                cmd: Commands {
                    theta_p: 0.3,
                    f_a: 1.0,
                    ..Default::default()
                },
            });
            i_prev = out.current;
            out
        })
        .collect()
}

#[test]
fn the_pasf_as_a_users_filter_is_the_built_in_pipeline_to_the_bit() {
    let p = common::joint_params(ControlType::Pvaf);
    assert_eq!(p.pasf.order, 1, "the first-order PASF is the default");
    let built_in = ticks(JointControl::new(&p).unwrap());
    let (period, rho) = (p.pasf.period, p.pasf.rho_startup);
    let mine = ticks(
        JointControl::new(&p)
            .unwrap()
            .with_separators(|_| Box::new(Mine(Pasf::new(period, rho, p.ts).unwrap()))),
    );
    for (k, (a, b)) in built_in.iter().zip(&mine).enumerate() {
        for (x, y) in [
            (a.current, b.current),
            (a.v_p, b.v_p),
            (a.v_a, b.v_a),
            (a.f_p, b.f_p),
            (a.f_a, b.f_a),
            (a.theta_p, b.theta_p),
        ] {
            assert_eq!(x.to_bits(), y.to_bits(), "tick {k}: {a:?} against {b:?}");
        }
    }
}

#[test]
fn a_filter_that_separates_nothing_leaves_no_aperiodic_part() {
    let p = common::joint_params(ControlType::Pvaf);
    let out = ticks(
        JointControl::new(&p)
            .unwrap()
            .with_separators(|_| Box::new(AllPeriodic)),
    );
    let last = out.last().unwrap();
    assert_eq!((last.v_a, last.f_a, last.theta_a), (0.0, 0.0, 0.0));
    assert_eq!(last.v_p, last.v);
    assert_eq!(last.f_p, last.f);
}
