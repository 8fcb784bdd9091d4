//! Biovision Hierarchy (BVH) motion capture: parse, turn into tracks, pose, write back.
//!
//! A BVH file has a `HIERARCHY` of `ROOT`/`JOINT`s, each with an `OFFSET` from its parent and
//! `CHANNELS` (3 rotations, or 3 positions and 3 rotations, in any order), leaf `End Site`s,
//! then `MOTION`: `Frames:`, `Frame Time:` and one line of channel values per frame. Rotation
//! channels are in degrees and compose in file order, each about the axis as already rotated
//! (intrinsic): `Zrotation Yrotation Xrotation` is q = q_z · q_y · q_x, [`EulerOrder::ZYX`].
//! Position channels are file units: the root's are added to its `OFFSET`; a joint other
//! than the root that has them (MotionBuilder-style exports give every joint six) takes them
//! as its local translation in place of its `OFFSET` ([`Bvh::local_offset`]).
//!
//! Real files disagree with their own `Frames:` line; [`Bvh::parse_with_warnings`] loads the
//! declared frames and reports what it ignored after them as [`BvhWarning`]s.
//!
//! The parser is total: any input gives a [`Bvh`] or a [`BvhError`] naming the line, the
//! column and what was expected, never a panic; sizes beyond [`MAX_JOINTS`], [`MAX_DEPTH`] and
//! [`MAX_FRAMES`] are refused before anything is allocated for them.

mod lexer;
mod parse;
mod write;

use crate::math::{EulerOrder, Quat, Vec3};
use crate::pose::JointTransform;
use crate::skeleton::Skeleton;
use crate::track::{Interpolation, RotationTrack, TrackError, Vec3Interpolation, Vec3Track};
use std::fmt;

/// The most joints (ROOT, JOINT and End Site together) a file may declare.
pub const MAX_JOINTS: usize = 1024;
/// The deepest nesting of joints a file may have.
pub const MAX_DEPTH: usize = 64;
/// The most frames a file may declare.
pub const MAX_FRAMES: usize = 1_000_000;

/// One channel of a joint: a position or a rotation about one axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Channel {
    /// Translation along x.
    Xposition,
    /// Translation along y.
    Yposition,
    /// Translation along z.
    Zposition,
    /// Rotation about x, degrees.
    Xrotation,
    /// Rotation about y, degrees.
    Yrotation,
    /// Rotation about z, degrees.
    Zrotation,
}

impl Channel {
    fn parse(word: &str) -> Option<Self> {
        Some(match word {
            "Xposition" => Self::Xposition,
            "Yposition" => Self::Yposition,
            "Zposition" => Self::Zposition,
            "Xrotation" => Self::Xrotation,
            "Yrotation" => Self::Yrotation,
            "Zrotation" => Self::Zrotation,
            _ => return None,
        })
    }

    /// The name as BVH writes it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Xposition => "Xposition",
            Self::Yposition => "Yposition",
            Self::Zposition => "Zposition",
            Self::Xrotation => "Xrotation",
            Self::Yrotation => "Yrotation",
            Self::Zrotation => "Zrotation",
        }
    }

    /// The axis index (0 = x, 1 = y, 2 = z).
    #[must_use]
    pub fn axis(self) -> usize {
        match self {
            Self::Xposition | Self::Xrotation => 0,
            Self::Yposition | Self::Yrotation => 1,
            Self::Zposition | Self::Zrotation => 2,
        }
    }

    /// Whether this is a rotation channel.
    #[must_use]
    pub fn is_rotation(self) -> bool {
        matches!(self, Self::Xrotation | Self::Yrotation | Self::Zrotation)
    }
}

/// A joint of a BVH skeleton.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhJoint {
    /// The joint's name.
    pub name: String,
    /// The parent's index in [`BvhSkeleton::joints`]; `None` for the root.
    pub parent: Option<usize>,
    /// The offset from the parent's origin, in the parent's frame (file units).
    pub offset: Vec3,
    /// The channels, in file order.
    pub channels: Vec<Channel>,
    /// Where the joint's `End Site` is, from the joint, if it has one.
    pub end_site: Option<Vec3>,
    /// The index of this joint's first channel in a frame's values.
    pub first_channel: usize,
}

impl BvhJoint {
    /// Whether the joint has position channels.
    #[must_use]
    pub fn has_position(&self) -> bool {
        self.channels.iter().any(|c| !c.is_rotation())
    }

    /// The Tait–Bryan order of the rotation channels, when they are three distinct axes.
    #[must_use]
    pub fn rotation_order(&self) -> Option<EulerOrder> {
        let axes: Vec<usize> = self
            .channels
            .iter()
            .filter(|c| c.is_rotation())
            .map(|c| c.axis())
            .collect();
        <[usize; 3]>::try_from(axes)
            .ok()
            .and_then(EulerOrder::from_axes)
    }
}

/// A skeleton: joints in file order, every parent before its children.
#[derive(Clone, Debug, PartialEq)]
pub struct BvhSkeleton {
    /// The joints.
    pub joints: Vec<BvhJoint>,
}

/// World positions of a posed skeleton.
#[derive(Clone, Debug, PartialEq)]
pub struct Positions {
    /// Each joint's origin.
    pub joints: Vec<Vec3>,
    /// Each joint's End Site, if it has one.
    pub end_sites: Vec<Option<Vec3>>,
}

impl BvhSkeleton {
    /// The index of the joint called `name`.
    #[must_use]
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// World positions of every joint and End Site for local `rotations` (one per joint) and
    /// the root's translation, every other joint at its `OFFSET`: [`Self::forward_kinematics_offsets`]
    /// with the root's offset moved by `root_translation`. Missing rotations read as identity.
    #[must_use]
    pub fn forward_kinematics(&self, rotations: &[Quat], root_translation: Vec3) -> Positions {
        let offsets: Vec<Vec3> = self
            .joints
            .iter()
            .map(|j| match j.parent {
                None => j.offset + root_translation,
                Some(_) => j.offset,
            })
            .collect();
        self.forward_kinematics_offsets(rotations, &offsets)
    }

    /// World positions of every joint and End Site for local `rotations` and local
    /// `offsets` (one each per joint; the root's offset is its world position):
    /// world(j) = world(parent) + R(parent) · offset(j), R(j) = R(parent) · rotation(j),
    /// composing down the hierarchy. Missing rotations read as identity, missing offsets as
    /// the joint's `OFFSET`.
    #[must_use]
    pub fn forward_kinematics_offsets(&self, rotations: &[Quat], offsets: &[Vec3]) -> Positions {
        let n = self.joints.len();
        let mut world_rotation = vec![Quat::IDENTITY; n];
        let mut joints = vec![Vec3::ZERO; n];
        for (i, joint) in self.joints.iter().enumerate() {
            let local = rotations.get(i).copied().unwrap_or(Quat::IDENTITY);
            let offset = offsets.get(i).copied().unwrap_or(joint.offset);
            match joint.parent {
                Some(p) if p < i => {
                    joints[i] = joints[p] + world_rotation[p].rotate_vector(offset);
                    world_rotation[i] = world_rotation[p] * local;
                }
                _ => {
                    joints[i] = offset;
                    world_rotation[i] = local;
                }
            }
        }
        let end_sites = self
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| {
                j.end_site
                    .map(|e| joints[i] + world_rotation[i].rotate_vector(e))
            })
            .collect();
        Positions { joints, end_sites }
    }
}

/// A parsed BVH file: the skeleton and its motion.
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    /// The skeleton.
    pub skeleton: BvhSkeleton,
    /// Seconds per frame.
    pub frame_time: f32,
    /// Channel values, frame after frame, `channel_count()` per frame.
    values: Vec<f32>,
    channel_count: usize,
}

/// What a BVH file got wrong, and where.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("line {line}, column {column}: {kind}")]
pub struct BvhError {
    /// The line, from 1.
    pub line: usize,
    /// The column, from 1.
    pub column: usize,
    /// What was wrong.
    pub kind: BvhErrorKind,
}

/// The kinds of [`BvhError`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BvhErrorKind {
    /// The file ended early.
    #[error("the file ends where {expected} was expected")]
    UnexpectedEnd {
        /// What was expected.
        expected: &'static str,
    },
    /// Something else stood where a keyword or value was expected.
    #[error("expected {expected}, found {found:?}")]
    Expected {
        /// What was expected.
        expected: &'static str,
        /// What was there.
        found: String,
    },
    /// A channel name that BVH does not have.
    #[error(
        "unknown channel {0:?}: expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation"
    )]
    UnknownChannel(String),
    /// A `CHANNELS` count other than 3 or 6.
    #[error("a joint has {0} channels: expected 3 or 6")]
    ChannelCount(usize),
    /// Text where a finite number was expected.
    #[error("expected a finite number, found {0:?}")]
    BadNumber(String),
    /// Joints nested deeper than [`MAX_DEPTH`].
    #[error("joints nest deeper than {MAX_DEPTH} levels")]
    TooDeep,
    /// More joints than [`MAX_JOINTS`].
    #[error("more than {MAX_JOINTS} joints")]
    TooManyJoints,
    /// A frame count beyond [`MAX_FRAMES`].
    #[error("{declared} frames declared: more than {MAX_FRAMES}")]
    TooManyFrames {
        /// The declared count.
        declared: usize,
    },
    /// Fewer frame lines than `Frames:` declared.
    #[error("{declared} frames declared, {found} found")]
    MissingFrames {
        /// The declared count.
        declared: usize,
        /// The lines found.
        found: usize,
    },
    /// A frame line with the wrong number of values.
    #[error("frame {frame} has {found} values: expected {expected}, one per channel")]
    WrongValueCount {
        /// The frame index, from 0.
        frame: usize,
        /// Values needed.
        expected: usize,
        /// Values found.
        found: usize,
    },
}

/// What [`Bvh::parse_with_warnings`] ignored in a file it loaded, and where.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("line {line}: {kind}")]
pub struct BvhWarning {
    /// The first line ignored, from 1.
    pub line: usize,
    /// What was ignored.
    pub kind: BvhWarningKind,
}

/// The kinds of [`BvhWarning`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BvhWarningKind {
    /// Whole frame lines past the `Frames:` count (some exporters write one more).
    #[error("{extra} frame line(s) past the {declared} declared, ignored")]
    ExtraFrames {
        /// The declared count, the frames loaded.
        declared: usize,
        /// The frame lines ignored.
        extra: usize,
    },
    /// Lines past the declared frames that are not frames (wrong value count, or not
    /// numbers).
    #[error("{lines} line(s) after the frames that are not frames, ignored; the first: {first:?}")]
    TrailingText {
        /// How many such lines.
        lines: usize,
        /// The first of them, trimmed (at most 40 characters).
        first: String,
    },
}

impl Bvh {
    /// The number of frames.
    #[must_use]
    pub fn frame_count(&self) -> usize {
        self.values
            .len()
            .checked_div(self.channel_count)
            .unwrap_or(0)
    }

    /// The number of channels per frame.
    #[must_use]
    pub fn channel_count(&self) -> usize {
        self.channel_count
    }

    /// The channel values of `frame` (empty past the last frame).
    #[must_use]
    pub fn frame(&self, frame: usize) -> &[f32] {
        let start = frame.saturating_mul(self.channel_count);
        self.values
            .get(start..start + self.channel_count)
            .unwrap_or(&[])
    }

    /// A joint's local rotation at `frame`: its rotation channels composed in file order,
    /// each about the already-rotated axis (through [`Quat::from_euler`] for Tait–Bryan
    /// orders). Identity past the last frame.
    #[must_use]
    pub fn local_rotation(&self, frame: usize, joint: usize) -> Quat {
        let (Some(j), values) = (self.skeleton.joints.get(joint), self.frame(frame)) else {
            return Quat::IDENTITY;
        };
        if values.is_empty() {
            return Quat::IDENTITY;
        }
        let rotations: Vec<(Channel, f32)> = j
            .channels
            .iter()
            .enumerate()
            .filter(|(_, c)| c.is_rotation())
            .map(|(k, &c)| (c, values[j.first_channel + k].to_radians()))
            .collect();
        if let (Some(order), [a, b, c]) = (j.rotation_order(), rotations.as_slice()) {
            return Quat::from_euler(order, a.1, b.1, c.1);
        }
        let axis = |c: Channel| [Vec3::X, Vec3::Y, Vec3::Z][c.axis()];
        rotations.iter().fold(Quat::IDENTITY, |q, &(c, angle)| {
            q * Quat::from_axis_angle(axis(c), angle)
        })
    }

    /// A joint's raw position channels at `frame` (zero where it has none): for the root, the
    /// displacement from its `OFFSET`; see [`local_offset`](Self::local_offset) for where a
    /// joint stands from its parent.
    #[must_use]
    pub fn local_translation(&self, frame: usize, joint: usize) -> Vec3 {
        let (Some(j), values) = (self.skeleton.joints.get(joint), self.frame(frame)) else {
            return Vec3::ZERO;
        };
        let mut t = [0.0f32; 3];
        for (k, c) in j.channels.iter().enumerate() {
            if !c.is_rotation()
                && let Some(v) = values.get(j.first_channel + k)
            {
                t[c.axis()] = *v;
            }
        }
        Vec3::from_array(t)
    }

    /// Where a joint stands from its parent's origin at `frame`, in the parent's frame (the
    /// root: from the world's origin). The root: its `OFFSET` plus its position channels; a
    /// joint other than the root with position channels: those channels, in place of its
    /// `OFFSET`; any other joint: its `OFFSET`.
    #[must_use]
    pub fn local_offset(&self, frame: usize, joint: usize) -> Vec3 {
        let Some(j) = self.skeleton.joints.get(joint) else {
            return Vec3::ZERO;
        };
        match (j.parent, j.has_position()) {
            (None, _) => j.offset + self.local_translation(frame, joint),
            (Some(_), true) => self.local_translation(frame, joint),
            (Some(_), false) => j.offset,
        }
    }

    /// Every joint's local transform at `frame`: its rotation
    /// ([`local_rotation`](Self::local_rotation)), its translation
    /// ([`local_offset`](Self::local_offset)), unit scale.
    #[must_use]
    pub fn pose(&self, frame: usize) -> Vec<JointTransform> {
        (0..self.skeleton.joints.len())
            .map(|j| JointTransform {
                rotation: self.local_rotation(frame, j),
                translation: self.local_offset(frame, j),
                scale: Vec3::ONE,
            })
            .collect()
    }

    /// World positions of every joint and End Site at `frame`, position channels honoured.
    #[must_use]
    pub fn positions(&self, frame: usize) -> Positions {
        let joints = 0..self.skeleton.joints.len();
        let rotations: Vec<Quat> = joints
            .clone()
            .map(|j| self.local_rotation(frame, j))
            .collect();
        let offsets: Vec<Vec3> = joints.map(|j| self.local_offset(frame, j)).collect();
        self.skeleton
            .forward_kinematics_offsets(&rotations, &offsets)
    }

    /// The key times of every frame: `frame × frame_time`.
    #[must_use]
    pub fn times(&self) -> Vec<f32> {
        (0..self.frame_count())
            .map(|f| f as f32 * self.frame_time)
            .collect()
    }

    /// A joint's rotation over the take, one key per frame.
    ///
    /// # Errors
    /// [`TrackError`] when the file has no frames or a zero frame time (keys would not be
    /// strictly increasing).
    pub fn rotation_track(
        &self,
        joint: usize,
        interpolation: Interpolation,
    ) -> Result<RotationTrack, TrackError> {
        let rotations = (0..self.frame_count()).map(|f| self.local_rotation(f, joint));
        RotationTrack::new(self.times(), rotations, interpolation)
    }

    /// A joint's translation over the take ([`local_offset`](Self::local_offset), one key
    /// per frame), for the root and for any joint with position channels; `None` for a joint
    /// that stays at its `OFFSET`.
    ///
    /// # Errors
    /// As [`rotation_track`](Self::rotation_track).
    pub fn translation_track(&self, joint: usize) -> Result<Option<Vec3Track>, TrackError> {
        let Some(j) = self.skeleton.joints.get(joint) else {
            return Ok(None);
        };
        if j.parent.is_some() && !j.has_position() {
            return Ok(None);
        }
        let values = (0..self.frame_count()).map(|f| self.local_offset(f, joint));
        Vec3Track::new(self.times(), values, Vec3Interpolation::Linear).map(Some)
    }

    /// The take's skeleton as the pose jobs read it: its joints' names and parents, each at
    /// its `OFFSET`, unrotated (a BVH's rest).
    #[must_use]
    pub fn rest_skeleton(&self) -> Skeleton {
        Skeleton::from_offsets(
            self.skeleton
                .joints
                .iter()
                .map(|j| (j.name.as_str(), j.parent, j.offset)),
        )
    }

    /// Every joint's tracks over the take, in joint order: its rotation
    /// ([`rotation_track`](Self::rotation_track)) and its translation where it moves
    /// ([`translation_track`](Self::translation_track)).
    ///
    /// # Errors
    /// As [`rotation_track`](Self::rotation_track).
    pub fn tracks(
        &self,
        interpolation: Interpolation,
    ) -> Result<Vec<(RotationTrack, Option<Vec3Track>)>, TrackError> {
        (0..self.skeleton.joints.len())
            .map(|j| {
                Ok((
                    self.rotation_track(j, interpolation)?,
                    self.translation_track(j)?,
                ))
            })
            .collect()
    }
}

impl fmt::Display for Channel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fmt::Write as _;

    const TINY: &str = "HIERARCHY\r\nROOT Hips\r\n{\r\n\tOFFSET 0 0 0\r\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\r\n\tJOINT Knee\r\n\t{\r\n\t\tOFFSET 0 -1 0\r\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\r\n\t\tEnd Site\r\n\t\t{\r\n\t\t\tOFFSET 0 -1 0\r\n\t\t}\r\n\t}\r\n}\r\nMOTION\r\nFrames: 2\r\nFrame Time: .5\n1 2 3 0 0 90 0 0 0\n0 0 0 0 0 0 0 0 0\n";

    #[test]
    fn a_tiny_file_by_hand() {
        let bvh = Bvh::parse(TINY).unwrap();
        assert_eq!(bvh.frame_count(), 2);
        assert_eq!(bvh.frame_time, 0.5);
        assert_eq!(
            bvh.skeleton.joints[1].rotation_order(),
            Some(EulerOrder::ZXY)
        );
        // Frame 0: root at (1, 2, 3) turned 90° about x: the knee hangs along +z... (0, −1, 0) → (0, 0, −1).
        let p = bvh.positions(0);
        assert!(
            p.joints[1].max_abs_diff(Vec3::new(1.0, 2.0, 2.0)) < 1e-6,
            "{:?}",
            p.joints[1]
        );
        assert!(
            p.end_sites[1]
                .unwrap()
                .max_abs_diff(Vec3::new(1.0, 2.0, 1.0))
                < 1e-6
        );
        let again = Bvh::parse(&bvh.to_bvh_string()).unwrap();
        assert_eq!(again, bvh);
    }

    #[test]
    fn poses_written_back_read_back_as_the_same_rotations_and_offsets() {
        // Both files: every channel order, position channels on the root and below it.
        for text in [TINY, SIX] {
            let bvh = Bvh::parse(text).unwrap();
            let poses: Vec<crate::pose::LocalPose> = (0..bvh.frame_count())
                .map(|f| crate::pose::LocalPose::from_joints(bvh.pose(f)))
                .collect();
            let again = Bvh::parse(&bvh.with_poses(&poses).to_bvh_string()).unwrap();
            assert_eq!(again.frame_count(), bvh.frame_count());
            for f in 0..bvh.frame_count() {
                for j in 0..bvh.skeleton.joints.len() {
                    let (a, b) = (bvh.local_rotation(f, j), again.local_rotation(f, j));
                    assert!(
                        a.angle_between(b) < 1e-5,
                        "frame {f} joint {j}: {a:?} {b:?}"
                    );
                    let (a, b) = (bvh.local_offset(f, j), again.local_offset(f, j));
                    assert!(a.max_abs_diff(b) < 1e-5, "frame {f} joint {j}: {a:?} {b:?}");
                }
            }
        }
    }

    #[test]
    fn errors_name_line_column_and_expectation() {
        let e = Bvh::parse("HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 x\n").unwrap_err();
        assert_eq!((e.line, e.column), (4, 13));
        assert_eq!(e.kind, BvhErrorKind::BadNumber("x".into()));
        let e =
            Bvh::parse(&TINY.replace("Zrotation Xrotation", "Zrotation Wrotation")).unwrap_err();
        assert_eq!(e.kind, BvhErrorKind::UnknownChannel("Wrotation".into()));
        let e = Bvh::parse(&TINY.replace("Frames: 2", "Frames: 3")).unwrap_err();
        assert_eq!(
            e.kind,
            BvhErrorKind::MissingFrames {
                declared: 3,
                found: 2
            }
        );
        let e = Bvh::parse(&TINY.replace("0 0 0 0 0 0 0 0 0\n", "0 0 0 0 0 0 0 0\n")).unwrap_err();
        assert_eq!(
            e.kind,
            BvhErrorKind::WrongValueCount {
                frame: 1,
                expected: 9,
                found: 8
            }
        );
        assert_eq!(e.line, 20);
        let e = Bvh::parse(&TINY.replace("Frames: 2", "Frames: 99999999999")).unwrap_err();
        assert!(matches!(e.kind, BvhErrorKind::TooManyFrames { .. }));
        let e = Bvh::parse("HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 4 Xrotation")
            .unwrap_err();
        assert_eq!(e.kind, BvhErrorKind::ChannelCount(4));
        let e = Bvh::parse("HIERARCHY\nROOT").unwrap_err();
        assert!(matches!(e.kind, BvhErrorKind::UnexpectedEnd { .. }));
        let e = Bvh::parse(&TINY.replace("1 2 3", "1 nan 3")).unwrap_err();
        assert_eq!(e.kind, BvhErrorKind::BadNumber("nan".into()));
        assert_eq!((e.line, e.column), (19, 3));
    }

    #[test]
    fn too_many_values_and_too_many_joints_are_refused() {
        let e =
            Bvh::parse(&TINY.replace("0 0 0 0 0 0 0 0 0\n", "0 0 0 0 0 0 0 0 0 0\n")).unwrap_err();
        assert_eq!(
            e.kind,
            BvhErrorKind::WrongValueCount {
                frame: 1,
                expected: 9,
                found: 10
            }
        );
        let mut text = String::from(
            "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n",
        );
        for i in 1..=MAX_JOINTS {
            let _ = write!(
                text,
                "JOINT j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n}}\n"
            );
        }
        assert_eq!(
            Bvh::parse(&text).unwrap_err().kind,
            BvhErrorKind::TooManyJoints
        );
    }

    #[test]
    fn nesting_beyond_the_limit_is_refused() {
        let mut text = String::from(
            "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n",
        );
        for i in 1..=MAX_DEPTH {
            let _ = write!(
                text,
                "JOINT j{i}\n{{\nOFFSET 0 1 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n"
            );
        }
        assert_eq!(Bvh::parse(&text).unwrap_err().kind, BvhErrorKind::TooDeep);
    }

    /// Every joint with six channels, positions unlike the offsets (which a reader that
    /// ignored them would use): hips at (10, 0, 0) + offset (1, 1, 1); the knee at its
    /// channels (0, −3, 0), not its OFFSET (0, −1, 0); the ankle at (0, −2, 0).
    const SIX: &str = "HIERARCHY\nROOT Hips\n{\n OFFSET 1 1 1\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n JOINT Knee\n {\n  OFFSET 0 -1 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT Ankle\n  {\n   OFFSET 0 -1 0\n   CHANNELS 6 Zrotation Xrotation Yrotation Xposition Yposition Zposition\n   End Site\n   {\n    OFFSET 0 0 1\n   }\n  }\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n10 0 0 0 0 0 0 -3 0 90 0 0 0 0 0 0 -2 0\n10 0 0 0 0 0 0 -3 0 0 0 0 90 0 0 0 -2 0.5\n";

    #[test]
    fn position_channels_of_every_joint_are_its_translation() {
        let bvh = Bvh::parse(SIX).unwrap();
        assert!(bvh.skeleton.joints.iter().all(BvhJoint::has_position));
        // Frame 0: hips at (11, 1, 1); the knee 3 below, turned 90° about z, so the ankle's
        // (0, −2, 0) becomes (2, 0, 0): (13, −2, 1); its End Site (0, 0, 1) keeps z: (13, −2, 2).
        let p = bvh.positions(0);
        let expected = [
            Vec3::new(11.0, 1.0, 1.0),
            Vec3::new(11.0, -2.0, 1.0),
            Vec3::new(13.0, -2.0, 1.0),
        ];
        let near =
            |got: Vec3, want: Vec3| assert!(got.max_abs_diff(want) < 1e-5, "{got:?} != {want:?}");
        for (&got, want) in p.joints.iter().zip(expected) {
            near(got, want);
        }
        near(p.end_sites[2].unwrap(), Vec3::new(13.0, -2.0, 2.0));
        // Frame 1: the ankle (channels after its rotations) turned 90° about z itself, at
        // (0, −2, 0.5) from the knee: (11, −4, 1.5); its End Site along its own z: (11, −4, 2.5).
        let p = bvh.positions(1);
        near(p.joints[2], Vec3::new(11.0, -4.0, 1.5));
        near(p.end_sites[2].unwrap(), Vec3::new(11.0, -4.0, 2.5));
        let pose = bvh.pose(1);
        assert_eq!(pose[0].translation, Vec3::new(11.0, 1.0, 1.0));
        assert_eq!(pose[1].translation, Vec3::new(0.0, -3.0, 0.0));
        assert_eq!(pose[2].translation, Vec3::new(0.0, -2.0, 0.5));
        // Every joint with positions gets a translation track of those values.
        for joint in 0..3 {
            let track = bvh.translation_track(joint).unwrap().unwrap();
            for frame in 0..2 {
                let t = frame as f32 * bvh.frame_time;
                assert_eq!(track.sample(t), bvh.local_offset(frame, joint));
            }
        }
        // The writer keeps them: the file reads back the same.
        assert_eq!(Bvh::parse(&bvh.to_bvh_string()).unwrap(), bvh);
    }

    #[test]
    fn a_joint_without_positions_stays_at_its_offset() {
        let bvh = Bvh::parse(TINY).unwrap();
        assert_eq!(bvh.local_offset(0, 1), Vec3::new(0.0, -1.0, 0.0));
        assert_eq!(bvh.translation_track(1).unwrap(), None);
        assert_eq!(bvh.local_offset(0, 0), Vec3::new(1.0, 2.0, 3.0));
        assert!(bvh.translation_track(0).unwrap().is_some());
    }

    #[test]
    fn lines_past_the_declared_frames_are_loaded_around_and_reported() {
        // One frame line more than declared (line 20), as some exporters write.
        let (bvh, warnings) =
            Bvh::parse_with_warnings(&TINY.replace("Frames: 2", "Frames: 1")).unwrap();
        assert_eq!(bvh.frame_count(), 1);
        assert_eq!(bvh.frame(0), Bvh::parse(TINY).unwrap().frame(0));
        assert_eq!(
            warnings,
            [BvhWarning {
                line: 20,
                kind: BvhWarningKind::ExtraFrames {
                    declared: 1,
                    extra: 1
                }
            }]
        );
        // Text after the frames: both lines counted, the first quoted.
        let text = format!("{TINY}\n# exported by a tool\nEND\n");
        let (bvh, warnings) = Bvh::parse_with_warnings(&text).unwrap();
        assert_eq!(bvh, Bvh::parse(TINY).unwrap());
        assert_eq!(
            warnings,
            [BvhWarning {
                line: 22,
                kind: BvhWarningKind::TrailingText {
                    lines: 2,
                    first: "# exported by a tool".into()
                }
            }]
        );
        assert_eq!(
            warnings[0].to_string(),
            "line 22: 2 line(s) after the frames that are not frames, ignored; the first: \"# exported by a tool\""
        );
        // A well-formed file has none.
        assert!(Bvh::parse_with_warnings(TINY).unwrap().1.is_empty());
    }
}
