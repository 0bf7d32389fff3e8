//! The robot's poses and shapes as Foxglove messages: `/tf` (`foxglove.FrameTransforms`, parents
//! from the URDF) and `/scene` (`foxglove.SceneUpdate`).

use std::collections::BTreeMap;

use foxglove::messages::{
    Color, CubePrimitive, FrameTransform, FrameTransforms, Pose, Quaternion,
    SceneEntity as FgEntity, SceneEntityDeletion, SceneUpdate, SpherePrimitive, Timestamp, Vector3,
    scene_entity_deletion,
};
use nalgebra::Isometry3;

use crate::record::tick::{SceneEntity, SceneShape};

/// A Foxglove timestamp from simulation nanoseconds.
pub fn timestamp(time_ns: u64) -> Timestamp {
    let sec = (time_ns / 1_000_000_000).min(u32::MAX as u64) as u32;
    Timestamp::new(sec, (time_ns % 1_000_000_000) as u32)
}

fn vector3(v: &nalgebra::Vector3<f64>) -> Vector3 {
    Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

fn quaternion(iso: &Isometry3<f64>) -> Quaternion {
    let q = iso.rotation.quaternion();
    Quaternion {
        x: q.i,
        y: q.j,
        z: q.k,
        w: q.w,
    }
}

fn pose(iso: &Isometry3<f64>) -> Pose {
    Pose {
        position: Some(vector3(&iso.translation.vector)),
        orientation: Some(quaternion(iso)),
    }
}

fn color(rgba: &[f64; 4]) -> Color {
    Color {
        r: rgba[0],
        g: rgba[1],
        b: rgba[2],
        a: rgba[3],
    }
}

/// Where each `/tf` transform comes from: the frame pair and how its pose is computed from the
/// world poses of a tick.
#[derive(Debug, Clone, PartialEq)]
pub enum TfSource {
    /// world -> link `i` (pose `links[i]`).
    WorldToLink(usize),
    /// link `parent` -> link `child` (pose `links[parent]⁻¹ · links[child]`).
    LinkToLink {
        /// Index of the parent link.
        parent: usize,
        /// Index of the child link.
        child: usize,
    },
    /// Identity (the base frame when it is not itself a URDF link).
    Identity,
    /// world -> "operator".
    Operator,
    /// world -> "wall".
    Wall,
}

/// The `/tf` layout of a recording: one transform per entry, frames named after the URDF links.
#[derive(Debug, Clone)]
pub struct TfLayout {
    /// Per transform: parent frame, child frame and where its pose comes from.
    pub entries: Vec<(String, String, TfSource)>,
}

impl TfLayout {
    /// Builds the tree Foxglove needs to draw the URDF: world -> base frame, then every link
    /// from its URDF parent link (so that the tree agrees with the one the URDF layer builds from
    /// the joints), and world -> "operator", world -> "wall" for the bodies the scenario has.
    ///
    /// The parent of a link is read from the URDF's `<joint>` elements; when the URDF cannot be
    /// parsed or a link's parent is not among `link_names`, the previous link of the list is used
    /// (a serial chain). Poses stay right in every case, since each transform is computed from
    /// the world poses of both frames.
    pub fn new(
        urdf_text: &str,
        link_names: &[String],
        base_frame: &str,
        operator: bool,
        wall: bool,
    ) -> TfLayout {
        let parents = urdf_parents(urdf_text);
        let index: BTreeMap<&str, usize> = link_names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.as_str(), i))
            .collect();
        let mut entries = Vec::new();
        if link_names.is_empty() {
            entries.push(("world".into(), base_frame.into(), TfSource::Identity));
        } else {
            entries.push(("world".into(), base_frame.into(), TfSource::WorldToLink(0)));
            if link_names[0] != base_frame {
                entries.push((base_frame.into(), link_names[0].clone(), TfSource::Identity));
            }
        }
        for (child, name) in link_names.iter().enumerate().skip(1) {
            let parent = parents
                .get(name.as_str())
                .and_then(|p| index.get(p.as_str()).copied())
                .filter(|&p| p != child)
                .unwrap_or(child - 1);
            entries.push((
                link_names[parent].clone(),
                name.clone(),
                TfSource::LinkToLink { parent, child },
            ));
        }
        if operator {
            entries.push(("world".into(), "operator".into(), TfSource::Operator));
        }
        if wall {
            entries.push(("world".into(), "wall".into(), TfSource::Wall));
        }
        TfLayout { entries }
    }

    /// A `FrameTransforms` message with every frame pair and identity poses, to be updated in
    /// place by [`TfLayout::update`] (no allocation per tick).
    pub fn template(&self) -> FrameTransforms {
        FrameTransforms {
            transforms: self
                .entries
                .iter()
                .map(|(parent, child, _)| FrameTransform {
                    timestamp: Some(timestamp(0)),
                    parent_frame_id: parent.clone(),
                    child_frame_id: child.clone(),
                    translation: Some(Vector3::default()),
                    rotation: Some(Quaternion {
                        w: 1.0,
                        ..Default::default()
                    }),
                })
                .collect(),
        }
    }

    /// Writes the poses of one tick into `msg` (made by [`TfLayout::template`]).
    pub fn update(
        &self,
        msg: &mut FrameTransforms,
        time_ns: u64,
        poses: &crate::record::tick::Poses,
    ) {
        let stamp = timestamp(time_ns);
        for ((_, _, source), tf) in self.entries.iter().zip(msg.transforms.iter_mut()) {
            let iso = match source {
                TfSource::WorldToLink(i) => poses.links[*i],
                TfSource::LinkToLink { parent, child } => {
                    poses.links[*parent].inv_mul(&poses.links[*child])
                }
                TfSource::Identity => Isometry3::identity(),
                TfSource::Operator => poses.operator,
                TfSource::Wall => poses.wall,
            };
            tf.timestamp = Some(stamp);
            tf.translation = Some(vector3(&iso.translation.vector));
            tf.rotation = Some(quaternion(&iso));
        }
    }
}

/// child link -> parent link, from the URDF's joints (empty when the text does not parse).
fn urdf_parents(urdf_text: &str) -> BTreeMap<String, String> {
    let mut parents = BTreeMap::new();
    let Ok(doc) = roxmltree::Document::parse(urdf_text) else {
        return parents;
    };
    for joint in doc.descendants().filter(|n| n.has_tag_name("joint")) {
        let link_of = |tag: &str| {
            joint
                .children()
                .find(|c| c.has_tag_name(tag))
                .and_then(|c| c.attribute("link"))
                .map(str::to_string)
        };
        if let (Some(parent), Some(child)) = (link_of("parent"), link_of("child")) {
            parents.insert(child, parent);
        }
    }
    parents
}

/// A `/scene` update: every entity (replacing those with the same id) and a deletion for each
/// id of `previous` that is gone.
pub fn scene_update(
    time_ns: u64,
    entities: &[SceneEntity],
    previous: &[SceneEntity],
) -> SceneUpdate {
    let stamp = timestamp(time_ns);
    let deletions = previous
        .iter()
        .filter(|old| !entities.iter().any(|e| e.id == old.id))
        .map(|old| SceneEntityDeletion {
            timestamp: Some(stamp),
            r#type: scene_entity_deletion::Type::MatchingId as i32,
            id: old.id.clone(),
        })
        .collect();
    let entities = entities
        .iter()
        .map(|e| {
            let mut entity = FgEntity {
                timestamp: Some(stamp),
                frame_id: e.frame_id.clone(),
                id: e.id.clone(),
                // Follow the entity's frame ("operator", "wall") as /tf moves it.
                frame_locked: true,
                ..Default::default()
            };
            match e.shape {
                SceneShape::Cube { size } => entity.cubes.push(CubePrimitive {
                    pose: Some(pose(&e.pose)),
                    size: Some(Vector3 {
                        x: size[0],
                        y: size[1],
                        z: size[2],
                    }),
                    color: Some(color(&e.rgba)),
                }),
                SceneShape::Sphere { diameter } => entity.spheres.push(SpherePrimitive {
                    pose: Some(pose(&e.pose)),
                    size: Some(Vector3 {
                        x: diameter,
                        y: diameter,
                        z: diameter,
                    }),
                    color: Some(color(&e.rgba)),
                }),
            }
            entity
        })
        .collect();
    SceneUpdate {
        deletions,
        entities,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parents_follow_the_urdf() {
        let urdf = r#"<robot name="r">
            <link name="base_link"/><link name="a"/><link name="b"/><link name="c"/>
            <joint name="j1" type="revolute"><parent link="base_link"/><child link="a"/></joint>
            <joint name="j2" type="revolute"><parent link="a"/><child link="b"/></joint>
            <joint name="j3" type="fixed"><parent link="a"/><child link="c"/></joint>
        </robot>"#;
        let names: Vec<String> = ["base_link", "a", "b", "c"].map(String::from).to_vec();
        let layout = TfLayout::new(urdf, &names, "base_link", true, true);
        let pairs: Vec<(&str, &str)> = layout
            .entries
            .iter()
            .map(|(p, c, _)| (p.as_str(), c.as_str()))
            .collect();
        assert_eq!(
            pairs,
            [
                ("world", "base_link"),
                ("base_link", "a"),
                ("a", "b"),
                ("a", "c"),
                ("world", "operator"),
                ("world", "wall")
            ]
        );
        // Without an operator and a wall, their frames are not in the tree.
        let bare = TfLayout::new(urdf, &names, "base_link", false, false);
        assert!(
            bare.entries
                .iter()
                .all(|(_, c, _)| c != "operator" && c != "wall")
        );
        assert_eq!(bare.entries.len(), 4);
    }
}
