//! The walking example's uneven ground along its path (+x): a 10 % slope up to 20 cm, a
//! flat top, two 10 cm steps down, a 15 cm step up and down again, then flat. Each step's edge
//! is a 2 cm smoothstep, so the ground has a normal everywhere.

use bevy::asset::RenderAssetUsages;
use bevy::math::{Vec2, Vec3};
use bevy::mesh::{Indices, Mesh, PrimitiveTopology};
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
        weight_curve: None,
    };
    FootPlacement {
        ground: ground(),
        legs: vec![leg("l"), leg("r")],
        pelvis: "pelvis".into(),
        ankle_roll: 1.0,
        enabled: true,
    }
}

/// The terrain's surface from x = `from` to `to`, z in ±`half_width`, as a mesh with a
/// column of vertices every 1 cm in x (so each 2 cm step edge has its shape) and normals from
/// [`GroundHeight::normal`].
#[must_use]
pub fn mesh(from: f32, to: f32, half_width: f32) -> Mesh {
    let ground = ground();
    let columns = ((to - from) / 0.01).ceil() as usize + 1;
    let mut positions = Vec::with_capacity(columns * 2);
    let mut normals = Vec::with_capacity(columns * 2);
    let mut indices = Vec::with_capacity((columns - 1) * 6);
    for c in 0..columns {
        let x = from + c as f32 * 0.01;
        for z in [-half_width, half_width] {
            let xz = Vec2::new(x, z);
            positions.push([x, height(xz), z]);
            let n: Vec3 = ground.normal(xz);
            normals.push(n.to_array());
        }
        if c + 1 < columns {
            let i = (c * 2) as u32;
            indices.extend_from_slice(&[i, i + 1, i + 2, i + 1, i + 3, i + 2]);
        }
    }
    Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
    .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, normals)
    .with_inserted_indices(Indices::U32(indices))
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
