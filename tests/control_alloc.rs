//! Issue 3, "Speed and memory": a control tick allocates nothing, through the start-up switch
//! and the ρ change, for every control type; and a PASF's memory is its two ring buffers.

#[path = "control_common/mod.rs"]
mod common;
#[path = "common/counting_alloc.rs"]
mod counting_alloc;

use common::joint_params;
use counting_alloc::allocations;
use patwin::control::{Commands, ControlType, JointControl, JointInput, JointParams, Pasf};

fn params(control: ControlType) -> JointParams {
    let mut p = joint_params(control);
    // A short start-up so that the switch and the ρ change happen inside the loop.
    p.pasf.t_switch = 0.5;
    p
}

#[test]
fn a_control_tick_allocates_nothing() {
    for control in ControlType::ALL {
        let mut joints: Vec<JointControl> = (0..6)
            .map(|_| JointControl::new(&params(control)).unwrap())
            .collect();
        let mut i_prev = [0.0f64; 6];
        let before = allocations();
        for n in 0..10_000u32 {
            let t = f64::from(n) * 1e-4;
            for (k, j) in joints.iter_mut().enumerate() {
                let out = j.step(&JointInput {
                    t,
                    theta: 1e-3 * (t * 3.0 + k as f64).sin(),
                    i_ref_prev: i_prev[k],
                    tau_gravity: 1.0,
                    cmd: Commands {
                        theta_p: 1e-3,
                        f_a: 0.5,
                        ..Default::default()
                    },
                });
                i_prev[k] = out.current;
            }
        }
        assert_eq!(
            allocations() - before,
            0,
            "{control}: allocations in 10 000 ticks"
        );
        assert!(i_prev.iter().all(|i| i.is_finite()), "{control}");
    }
}

#[test]
fn a_pasf_holds_two_ring_buffers_of_one_period() {
    // Π = 2 s at 0.1 ms: N = 20 000 samples, two f64 each: 320 kB, allocated once.
    let before = allocations();
    let mut f = Pasf::new(2.0, 1.0, 1e-4).unwrap();
    assert_eq!(f.samples_per_period(), 20_000);
    assert_eq!(allocations() - before, 1, "one buffer");
    let before = allocations();
    for n in 0..100_000 {
        f.step(f64::from(n).sin());
    }
    assert_eq!(allocations() - before, 0, "nothing grows with run length");
}
