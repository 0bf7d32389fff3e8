//! Who may touch whom: collision groups of the arm's links, its probe, the wall and the
//! operator's hand. Two links never meet (the arm does not collide with itself).
//!
//! The arm's link colliders meet the hand and the wall, with one exception that the geometry
//! forces: what is placed against the probe does not meet the wrist. The probe is a 10 mm ball
//! at the flange face (tool0), and the wrist's shapes around the tool axis are wider than it
//! (R, B and T: 22-25 mm in radius in the bundled URDF), so a plate or a palm placed beside the
//! probe sits inside them: in posture (w) the wall's plate would cut 8-15 mm into links 4-6 and
//! the force experiment's resting palm 5 mm into links 5 and 6. The probe stands for a tool
//! that reaches past the wrist, so the wall (always placed against the probe) and a touch at
//! the tool meet the probe and the links before the wrist ([`ARM`]); a touch on a link meets
//! every link collider ([`ARM`] and [`WRIST`]) and the probe.

use rapier3d_f64::prelude::{Group, InteractionGroups, InteractionTestMode};

/// Arm links before the wrist (the base, S, L, U: the twin's own link group).
pub const ARM: Group = crate::twin::build::LINK_GROUP;
/// The tool probe at `tool0`.
pub const PROBE: Group = Group::GROUP_2;
/// The wall plate.
pub const WALL: Group = Group::GROUP_3;
/// The operator's hand.
pub const HAND: Group = Group::GROUP_4;
/// The wrist links (R, B, T: the last three links of a six-joint arm).
pub const WRIST: Group = Group::GROUP_5;

fn groups(member: Group, filter: Group) -> InteractionGroups {
    InteractionGroups::new(member, filter, InteractionTestMode::And)
}

/// True for the links of the wrist: the last three links of an arm of `dof` joints (links 4-6
/// of the six-joint arm; none for an arm of fewer than four joints).
pub fn is_wrist(link: usize, dof: usize) -> bool {
    dof > 3 && link + 3 > dof
}

/// Groups of the link collider of link `link` (0 = base) of an arm of `dof` joints: the links
/// before the wrist meet the wall and the hand, the wrist links the hand only; no link meets
/// another link or the probe.
pub fn link(link: usize, dof: usize) -> InteractionGroups {
    if is_wrist(link, dof) {
        groups(WRIST, HAND)
    } else {
        groups(ARM, WALL.union(HAND))
    }
}

/// Groups of the probe.
pub fn probe() -> InteractionGroups {
    groups(PROBE, WALL.union(HAND))
}

/// Groups of the wall: it meets the probe and the links before the wrist.
pub fn wall() -> InteractionGroups {
    groups(WALL, PROBE.union(ARM))
}

/// Groups of the hand of a touch: at the tool (`on_link` false) it meets the probe and the
/// links before the wrist; on a link it meets the probe and every link.
pub fn hand(on_link: bool) -> InteractionGroups {
    if on_link {
        groups(HAND, PROBE.union(ARM).union(WRIST))
    } else {
        groups(HAND, PROBE.union(ARM))
    }
}
