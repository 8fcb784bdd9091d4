//! Writing a take back as BVH text.

use super::Bvh;
use crate::math::Vec3;
use std::fmt::Write as _;

impl Bvh {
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
