//! Finding a skeleton's joints by name, by one rule wherever it is done.

use std::collections::HashMap;

/// `joints` by name, in the order given (the skeleton's): where two joints share a name, the
/// first is the one found, the later ones are shadowed. Made once, where a binding is made
/// (clips, retargets, IK chains), so nothing compares names per frame.
pub(crate) fn joints_by_name<'a, T>(
    joints: impl IntoIterator<Item = (&'a str, T)>,
) -> HashMap<&'a str, T> {
    let mut by_name = HashMap::new();
    for (name, joint) in joints {
        by_name.entry(name).or_insert(joint);
    }
    by_name
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_joint_of_a_name_is_found() {
        let found = joints_by_name([("hip", 1), ("knee", 2), ("hip", 3)]);
        assert_eq!(found.get("hip"), Some(&1));
        assert_eq!(found.get("knee"), Some(&2));
        assert_eq!(found.len(), 2);
    }
}
