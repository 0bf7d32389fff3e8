//! Who may touch whom: collision groups of the arm, its probe, the wall and the operator's hand.
//! The hand and the wall both meet the arm at the probe, a 10 mm ball at tool0.

use rapier3d_f64::prelude::{Group, InteractionGroups, InteractionTestMode};

/// Arm links (the twin's own link group).
pub const ARM: Group = crate::twin::build::LINK_GROUP;
/// The tool probe at `tool0`.
pub const PROBE: Group = Group::GROUP_2;
/// The wall plate.
pub const WALL: Group = Group::GROUP_3;
/// The operator's hand.
pub const HAND: Group = Group::GROUP_4;

fn groups(member: Group, filter: Group) -> InteractionGroups {
    InteractionGroups::new(member, filter, InteractionTestMode::And)
}

/// Groups of an arm link collider: they meet nothing. The arm does not collide with itself
/// (see the twin), and the wall and the hand meet it at the probe. The environment also
/// disables the link colliders, which takes them out of the broad phase as well.
pub fn arm() -> InteractionGroups {
    groups(ARM, Group::NONE)
}

/// Groups of the probe.
pub fn probe() -> InteractionGroups {
    groups(PROBE, WALL.union(HAND))
}

/// Groups of the wall: it only meets the probe.
pub fn wall() -> InteractionGroups {
    groups(WALL, PROBE)
}

/// Groups of the hand: it touches the tool (the probe at tool0) only. The links behind the
/// tool would otherwise sweep into a hand held beside the tool as the arm turns, and a
/// touch is meant at the tool.
pub fn hand() -> InteractionGroups {
    groups(HAND, PROBE)
}
