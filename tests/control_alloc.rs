//! Issue 3, "Speed and memory": a control tick allocates nothing, through the start-up switch
//! and the ρ change, for every control type; and a PASF's memory is its two ring buffers.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use patwin::control::{
    Commands, ControlType, Gains, JointControl, JointInput, JointParams, NominalJoint, Pasf,
    PasfParams,
};

// An allocation counter for this test binary (per thread, so parallel tests don't mix).
struct Counting;
thread_local! {
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCS.with(|c| c.get())
}

fn params(control: ControlType) -> JointParams {
    JointParams {
        ts: 1e-4,
        control,
        nominal: NominalJoint {
            jn: 0.86,
            ktn: 0.59,
            gear_ratio: 120.0,
            current_limit: 5.0,
            coulomb: 0.5,
            viscous: 0.1,
            v_eps: 0.01,
        },
        gains: Gains {
            g_dob: 100.0,
            g_rtob: 100.0,
            g_pd: 1000.0,
            ki: 400.0,
            kd: 40.0,
            kf: 2.0,
            mv: 2.0,
            dv: 50.0,
            kv: 400.0,
        },
        // A short start-up so that the switch and the ρ change happen inside the loop.
        pasf: PasfParams {
            t_switch: 0.5,
            ..PasfParams::default()
        },
    }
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
                    i_applied_prev: i_prev[k],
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
