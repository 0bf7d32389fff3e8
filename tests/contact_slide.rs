//! A fingertip sliding from one link onto the next (issue 21): PVAI's fingertip on the forearm,
//! frictionless and pushed at a slant towards the wrist, runs off the forearm's end (r 30 mm)
//! onto link 4's housing (r 25 mm). Under the engine's rigid contact the landing was an impulse
//! μv/dt (862.7 N for a 0.45 m/s slide); under the compliant contact no tick may exceed what the
//! springs and masses allow: the holding spring's pull plus the landing of the hand's mass on
//! the skin's stiffness at the speed it slid, ISO/TS 15066's v √(m k).

mod common;

use std::path::Path;

use common::*;
use nalgebra::{Point3, Vector3};
use patwin::contact::operator::SKIN_DISSIPATION_S_PER_M;
use patwin::contact::{BodyRegion, OperatorLimit};
use patwin::record::tick::Tick;
use patwin::robot::RobotDescription;
use patwin::scenario::Setup;
use patwin::sim::{self, Ending, RunOptions};
use patwin::twin::{Twin, TwinParams};

/// Index of link_3_u and link_4_r among the URDF's links (`/tf` poses; the base is 0).
const LINK_3: usize = 3;
const LINK_4: usize = 4;

#[test]
fn a_frictionless_fingertip_sliding_from_link_3_onto_link_4_stays_within_its_springs_and_mass() {
    let desc = RobotDescription::load(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("robot/motoman_yr_upj3.urdf"),
    )
    .unwrap();
    let mut s = load("tuned/pvai");
    // The push: into the forearm at PVAI's spot (2 mm from its end, on its surface at
    // (0, 21.2, -21.2) mm in link 3's frame) and 0.3 of that along the forearm towards link 4,
    // in the world at posture (b); the path rides on link 3 from there.
    let twin = Twin::new(
        &desc,
        TwinParams::from_description(&desc),
        desc.posture("b").unwrap(),
    )
    .unwrap();
    let l3 = twin.link_pose(LINK_3);
    let inward = l3.rotation * Vector3::new(0.0, -1.0, 1.0).normalize();
    let along = l3.rotation * Vector3::x();
    let d = (inward + along * 0.3).normalize();
    let (depth, holding) = (0.03, 2000.0);
    {
        let op = s.operator.as_mut().unwrap();
        assert_eq!(op.link, "link_3_u");
        assert_eq!(op.body_region, BodyRegion::HandsAndFingers);
        op.friction = 0.0;
        op.stiffness_n_per_m = holding;
        let t = op.touch.as_mut().unwrap();
        t.direction = [d.x, d.y, d.z];
        t.touch_time_s = 11.0;
        t.depth_m = depth;
        t.speed_m_per_s = 0.02;
        t.standoff_m = 0.004;
    }
    s.safety.operator = OperatorLimit::Off;
    s.duration_s = 13.0;
    s.events_s = vec![[11.0, 13.0]];
    // Poses every tick, for the hand's speed relative to link 4.
    s.record.tf_rate_hz = 10_000.0;
    let setup = Setup::build(s, &scenario_path("tuned/pvai"), None).expect("builds");
    let names = setup.environment().contact_names().to_vec();
    let link3 = names.iter().position(|n| n == "link_3_u").unwrap() as u16;
    let link4 = names.iter().position(|n| n == "link_4_r").unwrap() as u16;

    let mut forces = Vec::new();
    let mut prev: Option<Point3<f64>> = None;
    let mut slide_m_per_s = 0.0f64;
    // (first tick with a contact on link 4, force on links 3 and 4 at the last tick)
    let mut landed = None;
    let mut last = (0.0, 0.0);
    let mut obs = |t: &Tick| {
        let poses = t.poses.as_ref().expect("poses every tick");
        let hand = Point3::from(poses.operator.translation.vector);
        // The hand's centre in link 4's frame: its speed there is the hand's speed relative to
        // the surface it lands on.
        let on4 = poses.links[LINK_4].inverse() * hand;
        if let Some(p) = prev
            && t.contact.operator_force > 0.0
        {
            slide_m_per_s = slide_m_per_s.max((on4 - p).norm() / 1e-4);
        }
        prev = Some(on4);
        forces.push(t.contact.operator_force);
        let on = |link| {
            t.contact
                .contacts
                .iter()
                .filter(|c| c.body == "operator" && c.link == link)
                .map(|c| Vector3::from(c.force).norm())
                .sum::<f64>()
        };
        if landed.is_none() && on(link4) > 0.0 {
            landed = Some(t.time_ns as f64 * 1e-9);
        }
        last = (on(link3), on(link4));
    };
    let summary = sim::run(setup, RunOptions::default().observe(&mut obs));
    assert_eq!(summary.ending, Ending::Completed);

    let landed = landed.expect("the fingertip never reached link 4");
    assert!(
        landed > 11.5 && landed < 12.5,
        "it reached link 4 at {landed} s"
    );
    assert!(
        last.1 > 0.5 * (last.0 + last.1),
        "link 4 carries {:.1} N of {:.1} N at the end",
        last.1,
        last.0 + last.1
    );
    // It slid: faster than the path's 0.02 m/s by the spring's pull along the slant.
    assert!(slide_m_per_s > 0.1, "slid at {slide_m_per_s} m/s");

    // What the springs and masses allow: the holding spring pulls at most k_h · depth (the whole
    // path's depth against an arm that does not yield), and a landing at the relative speed v
    // adds the hand's mass on the skin, v √(m k) (1 + 1.5 α v) (Hunt–Crossley's peak is below
    // this). The engine's rigid contact gave μv/dt here, about 0.5 · 0.15 / 1e-4 = 750 N.
    let hand = BodyRegion::HandsAndFingers.figures();
    let v = slide_m_per_s;
    let allowed = holding * depth
        + v * (hand.mass_kg * hand.stiffness_n_per_m).sqrt()
            * (1.0 + 1.5 * SKIN_DISSIPATION_S_PER_M * v);
    let (k, peak) = forces
        .iter()
        .enumerate()
        .fold((0, 0.0f64), |b, (k, &f)| if f > b.1 { (k, f) } else { b });
    eprintln!(
        "landed on link 4 at {landed:.4} s, slid at {v:.3} m/s; peak {peak:.1} N at tick {k}, \
         allowed {allowed:.1} N; at the end {:.1} N on link 3 and {:.1} N on link 4",
        last.0, last.1
    );
    assert!(
        peak <= allowed,
        "tick {k}: {peak:.1} N above the {allowed:.1} N the springs and masses allow"
    );
    // And the slide is seen in the force, not filtered away: it dips as the fingertip rolls
    // over the forearm's edge and rises again on link 4.
    assert!(peak > 0.5 * holding * depth, "peak {peak} N");
}
