//! The walking example's uneven ground along its path (+x): a 10 % slope up to 20 cm, a
//! flat top, two 10 cm steps down, a 15 cm step up and down again, then flat. Each step's edge
//! is a 2 cm smoothstep, so the ground has a normal everywhere.

use bevy::math::Vec2;
use bevy_quat_anim::ik::{FootPlacement, GroundHeight, Leg};

/// (x where a rise starts, its width, its height): the ground is the sum of the rises begun.
const RISES: [(f32, f32, f32); 6] = [
    (1.0, 2.0, 0.2),    // the slope, 10 %
    (4.5, 0.02, -0.1),  // a step down
    (5.0, 0.02, -0.1),  // and another, back to 0
    (6.0, 0.02, 0.15),  // a step up
    (7.5, 0.02, -0.15), // and down
    (9.0, 0.0, 0.0),
];

/// The ground's height at (x, z), metres; it does not depend on z.
#[must_use]
pub fn height(xz: Vec2) -> f32 {
    RISES
        .iter()
        .map(|&(start, width, rise)| {
            let s = if width > 0.0 {
                ((xz.x - start) / width).clamp(0.0, 1.0)
            } else {
                f32::from(xz.x >= start)
            };
            // The slope rises linearly; a step's edge eases in and out.
            let shape = if width >= 1.0 {
                s
            } else {
                s * s * (3.0 - 2.0 * s)
            };
            rise * shape
        })
        .sum()
}

/// The ground as foot placement takes it.
#[must_use]
pub fn ground() -> GroundHeight {
    GroundHeight::new(height)
}

/// The walking actor's foot placement on [`ground`]: both legs, the pelvis, the ankles
/// following the slope.
#[must_use]
pub fn foot_placement() -> FootPlacement {
    let leg = |side: &str| Leg {
        hip: format!("{side}_thigh"),
        knee: format!("{side}_shin"),
        ankle: format!("{side}_foot"),
    };
    FootPlacement {
        ground: ground(),
        legs: vec![leg("l"), leg("r")],
        pelvis: "pelvis".into(),
        ankle_roll: 1.0,
        enabled: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ground_by_hand() {
        let at = |x: f32| height(Vec2::new(x, 0.3));
        assert_eq!(at(0.5), 0.0);
        assert!((at(2.0) - 0.1).abs() < 1e-6, "half way up the slope");
        assert!((at(4.0) - 0.2).abs() < 1e-6);
        assert!((at(4.8) - 0.1).abs() < 1e-6);
        assert!(at(5.5).abs() < 1e-6);
        assert!((at(7.0) - 0.15).abs() < 1e-6);
        assert!(at(8.0).abs() < 1e-6);
        // No step is higher than 15 cm: the largest change over 2 cm.
        let worst = (0..1000)
            .map(|i| i as f32 * 0.01)
            .map(|x| (at(x + 0.02) - at(x)).abs())
            .fold(0.0, f32::max);
        assert!(worst <= 0.15 + 1e-6, "{worst}");
    }
}
