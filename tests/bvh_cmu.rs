//! The CMU walk (`data::CMU_WALK`, read from `../shared/data`): its facts, poses checked
//! against forward kinematics written here with per-axis rotation matrices, round trips, bad
//! input, and keyframe reduction. Each test skips where the data is absent.

use bevy_quat_anim_workspace::data::CMU_WALK;
use quat_anim::bvh::{Bvh, Channel};
use quat_anim::{EulerOrder, Interpolation, Quat};

/// The take's text, or `None` (the test skips) where the data is absent.
fn text() -> Option<String> {
    CMU_WALK.read_text_for_test()
}

#[test]
fn the_take_has_the_documented_shape() {
    let Some(text) = text() else {
        return;
    };
    let bvh = Bvh::parse(&text).unwrap();
    let joints = &bvh.skeleton.joints;
    assert_eq!(joints.len(), 31);
    assert_eq!(joints[0].name, "Hips");
    assert_eq!(joints.iter().filter(|j| j.end_site.is_some()).count(), 7);
    assert_eq!(bvh.channel_count(), 96);
    assert_eq!(bvh.frame_count(), 994);
    assert!((bvh.frame_time - 0.0083333).abs() < 1e-9);
    use Channel::*;
    assert_eq!(
        joints[0].channels,
        [
            Xposition, Yposition, Zposition, Zrotation, Yrotation, Xrotation
        ]
    );
    let zyx = joints[1..]
        .iter()
        .filter(|j| j.rotation_order() == Some(EulerOrder::ZYX))
        .count();
    let zxy = joints[1..]
        .iter()
        .filter(|j| j.rotation_order() == Some(EulerOrder::ZXY))
        .count();
    assert_eq!((zyx, zxy), (18, 12));
    // Depth in parent links below the root (the data's README counts it so).
    let depth = |mut j: usize| {
        let mut d = 0;
        while let Some(p) = joints[j].parent {
            d += 1;
            j = p;
        }
        d
    };
    assert_eq!((0..joints.len()).map(depth).max(), Some(9));
}

/// 3x3 rotation about one axis, in f64, row-major.
fn axis_matrix(axis: usize, degrees: f64) -> [[f64; 3]; 3] {
    let (s, c) = degrees.to_radians().sin_cos();
    match axis {
        0 => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
    }
}

fn matmul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn apply(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|k| m[i][k] * v[k]).sum())
}

#[test]
fn world_positions_match_matrix_forward_kinematics_written_here() {
    let Some(text) = text() else {
        return;
    };
    let bvh = Bvh::parse(&text).unwrap();
    let joints = &bvh.skeleton.joints;
    for frame in [0, 1, 250, 600, 993] {
        let values = bvh.frame(frame);
        let mut rotation = vec![[[0.0; 3]; 3]; joints.len()];
        let mut position = vec![[0.0f64; 3]; joints.len()];
        for (i, joint) in joints.iter().enumerate() {
            let mut local = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
            let mut translation = [0.0f64; 3];
            for (k, channel) in joint.channels.iter().enumerate() {
                let v = values[joint.first_channel + k] as f64;
                match channel {
                    Channel::Xposition => translation[0] = v,
                    Channel::Yposition => translation[1] = v,
                    Channel::Zposition => translation[2] = v,
                    Channel::Xrotation => local = matmul(&local, &axis_matrix(0, v)),
                    Channel::Yrotation => local = matmul(&local, &axis_matrix(1, v)),
                    Channel::Zrotation => local = matmul(&local, &axis_matrix(2, v)),
                }
            }
            let offset = [
                joint.offset.x as f64,
                joint.offset.y as f64,
                joint.offset.z as f64,
            ];
            match joint.parent {
                None => {
                    position[i] = std::array::from_fn(|a| translation[a] + offset[a]);
                    rotation[i] = local;
                }
                Some(p) => {
                    let moved = apply(&rotation[p], offset);
                    position[i] = std::array::from_fn(|a| position[p][a] + moved[a]);
                    rotation[i] = matmul(&rotation[p], &local);
                }
            }
        }
        let ours = bvh.positions(frame);
        for name in [
            "Hips",
            "LeftAnkle",
            "RightToe",
            "Head",
            "LeftWrist",
            "LFingers",
            "RThumb",
        ] {
            let i = bvh.skeleton.index_of(name).unwrap();
            let p = ours.joints[i];
            let error = ((p.x as f64 - position[i][0]).powi(2)
                + (p.y as f64 - position[i][1]).powi(2)
                + (p.z as f64 - position[i][2]).powi(2))
            .sqrt();
            assert!(
                error < 1e-3,
                "frame {frame} {name}: {p:?} vs {:?}",
                position[i]
            );
        }
    }
}

#[test]
fn parse_write_parse_gives_the_same_poses() {
    let Some(text) = text() else {
        return;
    };
    let bvh = Bvh::parse(&text).unwrap();
    let again = Bvh::parse(&bvh.to_bvh_string()).unwrap();
    assert_eq!(again, bvh);
    for frame in [0, 500, 993] {
        assert_eq!(again.pose(frame), bvh.pose(frame));
    }
}

/// A small deterministic generator (xorshift), so failures reproduce.
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 % n.max(1) as u64) as usize
    }
}

#[test]
fn thousands_of_mutations_parse_or_fail_but_never_panic() {
    // The hierarchy and the first 40 frames: every structure of the file, small enough to
    // parse thousands of times.
    let Some(full) = text() else {
        return;
    };
    let motion = full.find("MOTION").unwrap();
    let frames: Vec<&str> = full[motion..].lines().skip(3).take(40).collect();
    let base = format!(
        "{}MOTION\nFrames: 40\nFrame Time: .0083333\n{}\n",
        &full[..motion],
        frames.join("\n")
    );
    assert!(Bvh::parse(&base).is_ok());
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let (mut ok, mut err) = (0, 0);
    for i in 0..4000 {
        let mut bytes = base.clone().into_bytes();
        match i % 4 {
            0 => bytes.truncate(rng.below(bytes.len())),
            1 => {
                for _ in 0..1 + rng.below(4) {
                    let at = rng.below(bytes.len());
                    bytes[at] = b" \t\r\n{}.-+e0123456789XYZabcdef#"[rng.below(30)];
                }
            }
            _ => {
                let mut lines: Vec<&[u8]> = base.as_bytes().split(|&b| b == b'\n').collect();
                let at = rng.below(lines.len());
                if i % 4 == 2 {
                    lines.insert(at, lines[at]);
                } else {
                    lines.remove(at);
                }
                bytes = lines.join(&b'\n');
            }
        }
        let text = String::from_utf8_lossy(&bytes);
        match std::panic::catch_unwind(|| Bvh::parse(&text)) {
            Ok(Ok(_)) => ok += 1,
            Ok(Err(e)) => {
                assert!(e.line >= 1 && e.column >= 1, "{e}");
                err += 1;
            }
            Err(_) => panic!(
                "mutation {i} panicked the parser:\n{}",
                &text[..text.len().min(300)]
            ),
        }
    }
    assert!(ok > 0 && err > 1000, "ok {ok}, err {err}");
}

#[test]
fn keyframe_reduction_on_the_take() {
    let Some(text) = text() else {
        return;
    };
    let bvh = Bvh::parse(&text).unwrap();
    let tracks: Vec<_> = (0..bvh.skeleton.joints.len())
        .map(|j| bvh.rotation_track(j, Interpolation::Slerp).unwrap())
        .collect();
    let before: usize = tracks.iter().map(|t| t.len()).sum();
    let mut report = Vec::new();
    for degrees in [0.1f32, 0.5, 1.0] {
        let tolerance = degrees.to_radians();
        let mut after = 0;
        let mut worst = 0.0f32;
        for track in &tracks {
            let reduced = track.reduce(tolerance);
            after += reduced.len();
            for (&t, &key) in track.times().iter().zip(track.keys()) {
                worst = worst.max(reduced.sample(t).angle_between(key));
            }
        }
        assert!(
            worst <= tolerance * 1.0001,
            "{degrees}°: worst {}°",
            worst.to_degrees()
        );
        report.push((degrees, after, worst.to_degrees()));
    }
    for (degrees, after, worst) in &report {
        println!(
            "tolerance {degrees}°: {before} keys -> {after} ({:.1}x fewer), worst error {worst:.3}°",
            before as f32 / *after as f32
        );
    }
    let at_half_degree = report[1].1;
    assert!(
        before >= 5 * at_half_degree,
        "0.5°: {before} -> {at_half_degree} keys, less than 5x"
    );
    let translation = bvh.translation_track(0).unwrap().unwrap();
    let reduced = translation.reduce(0.05);
    assert!(reduced.len() * 5 < translation.len());
    let _ = Quat::IDENTITY;
}
