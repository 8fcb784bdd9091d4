//! Writing a take back as BVH text.

use super::Bvh;
use crate::math::Vec3;
use crate::pose::LocalPose;
use std::fmt::Write as _;

impl Bvh {
    /// The same skeleton and frame time with one frame per pose of `poses` (local, one
    /// joint per joint of the skeleton): each joint's rotation channels from its rotation
    /// as the angles of its channels' order (in degrees), its position channels from its
    /// translation (the root's less its `OFFSET`, as [`local_offset`](Self::local_offset)
    /// adds it). A joint whose rotation channels are not three distinct axes keeps frame 0's
    /// values of them; joints a pose lacks keep frame 0's values. What a decompressed or
    /// edited take is written back as, to check it in any BVH tool.
    #[must_use]
    pub fn with_poses(&self, poses: &[LocalPose]) -> Self {
        let first = self.frame(0).to_vec();
        let mut values = Vec::with_capacity(poses.len() * self.channel_count);
        for pose in poses {
            let mut frame = first.clone();
            frame.resize(self.channel_count, 0.0);
            for (j, joint) in self.skeleton.joints.iter().enumerate() {
                let Some(local) = pose.joint(j) else { continue };
                let angles = joint
                    .rotation_order()
                    .map(|order| local.rotation.to_euler(order));
                let position = if joint.parent.is_none() {
                    local.translation - joint.offset
                } else {
                    local.translation
                };
                let mut rotation = 0;
                for (k, channel) in joint.channels.iter().enumerate() {
                    let Some(slot) = frame.get_mut(joint.first_channel + k) else {
                        continue;
                    };
                    if channel.is_rotation() {
                        if let Some(angles) = angles {
                            *slot = angles[rotation].to_degrees();
                        }
                        rotation += 1;
                    } else {
                        *slot = position.to_array()[channel.axis()];
                    }
                }
            }
            values.extend(frame);
        }
        Self {
            skeleton: self.skeleton.clone(),
            frame_time: self.frame_time,
            values,
            channel_count: self.channel_count,
        }
    }

    /// The file as BVH text, tab-indented, values written so they read back exactly.
    #[must_use]
    pub fn to_bvh_string(&self) -> String {
        let mut out = String::from("HIERARCHY\n");
        let joints = &self.skeleton.joints;
        let depth = |mut j: usize| {
            let mut d = 0;
            while let Some(p) = joints[j].parent {
                d += 1;
                j = p;
            }
            d
        };
        let v3 = |v: Vec3| format!("{} {} {}", v.x, v.y, v.z);
        for (i, joint) in joints.iter().enumerate() {
            let indent = "\t".repeat(depth(i));
            let keyword = if joint.parent.is_none() {
                "ROOT"
            } else {
                "JOINT"
            };
            let _ = writeln!(out, "{indent}{keyword} {}\n{indent}{{", joint.name);
            let _ = writeln!(out, "{indent}\tOFFSET {}", v3(joint.offset));
            let names: Vec<&str> = joint.channels.iter().map(|c| c.name()).collect();
            let _ = writeln!(
                out,
                "{indent}\tCHANNELS {} {}",
                names.len(),
                names.join(" ")
            );
            if let Some(site) = joint.end_site {
                let _ = writeln!(
                    out,
                    "{indent}\tEnd Site\n{indent}\t{{\n{indent}\t\tOFFSET {}\n{indent}\t}}",
                    v3(site)
                );
            }
            // Close this joint and any ancestors the next joint does not descend from.
            let next_depth = joints.get(i + 1).map_or(0, |_| depth(i + 1));
            for d in (next_depth..=depth(i)).rev() {
                let _ = writeln!(out, "{}}}", "\t".repeat(d));
            }
        }
        let _ = writeln!(
            out,
            "MOTION\nFrames: {}\nFrame Time: {}",
            self.frame_count(),
            self.frame_time
        );
        for f in 0..self.frame_count() {
            let line: Vec<String> = self.frame(f).iter().map(|v| v.to_string()).collect();
            let _ = writeln!(out, "{}", line.join(" "));
        }
        out
    }
}
