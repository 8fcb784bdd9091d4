//! Biovision Hierarchy (BVH) motion capture: parse, turn into tracks, pose, write back.
//!
//! A BVH file has a `HIERARCHY` of `ROOT`/`JOINT`s, each with an `OFFSET` from its parent and
//! `CHANNELS` (3 rotations, or 3 positions and 3 rotations, in any order), leaf `End Site`s,
//! then `MOTION`: `Frames:`, `Frame Time:` and one line of channel values per frame. Rotation
//! channels are in degrees and compose in file order, each about the axis as already rotated
//! (intrinsic): `Zrotation Yrotation Xrotation` is q = q_z · q_y · q_x, [`EulerOrder::ZYX`].
//!
//! The parser is total: any input gives a [`Bvh`] or a [`BvhError`] naming the line, the
//! column and what was expected, never a panic; sizes beyond [`MAX_JOINTS`], [`MAX_DEPTH`] and
//! [`MAX_FRAMES`] are refused before anything is allocated for them.

use crate::{
    EulerOrder, Interpolation, Quat, RotationTrack, TrackError, Vec3, Vec3Interpolation, Vec3Track,
};
use std::fmt::{self, Write as _};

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
    /// The parent's index in [`Skeleton::joints`]; `None` for the root.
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
pub struct Skeleton {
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

impl Skeleton {
    /// The index of the joint called `name`.
    #[must_use]
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// World positions of every joint and End Site for local `rotations` (one per joint) and
    /// the root's translation: world(j) = world(parent) + R(parent) · offset(j), composing
    /// rotations down the hierarchy. Missing rotations read as identity.
    #[must_use]
    pub fn forward_kinematics(&self, rotations: &[Quat], root_translation: Vec3) -> Positions {
        let n = self.joints.len();
        let mut world_rotation = vec![Quat::IDENTITY; n];
        let mut joints = vec![Vec3::ZERO; n];
        for (i, joint) in self.joints.iter().enumerate() {
            let local = rotations.get(i).copied().unwrap_or(Quat::IDENTITY);
            match joint.parent {
                Some(p) if p < i => {
                    joints[i] = joints[p] + world_rotation[p].rotate_vector(joint.offset);
                    world_rotation[i] = world_rotation[p] * local;
                }
                _ => {
                    joints[i] = root_translation + joint.offset;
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
    pub skeleton: Skeleton,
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
    /// More frame lines than `Frames:` declared.
    #[error("more frame lines than the {declared} declared")]
    ExtraFrames {
        /// The declared count.
        declared: usize,
    },
}

/// A word of the file with where it starts.
#[derive(Clone, Copy)]
struct Token<'a> {
    text: &'a str,
    line: usize,
    column: usize,
}

/// Splits the hierarchy into words, tracking line and column (CR counts as white space).
struct Lexer<'a> {
    rest: &'a str,
    line: usize,
    column: usize,
}

impl<'a> Lexer<'a> {
    fn new(text: &'a str) -> Self {
        Self {
            rest: text,
            line: 1,
            column: 1,
        }
    }

    fn skip_space(&mut self) {
        while let Some(c) = self.rest.chars().next() {
            if !c.is_whitespace() {
                break;
            }
            if c == '\n' {
                self.line += 1;
                self.column = 1;
            } else {
                self.column += 1;
            }
            self.rest = &self.rest[c.len_utf8()..];
        }
    }

    fn next(&mut self) -> Option<Token<'a>> {
        self.skip_space();
        if self.rest.is_empty() {
            return None;
        }
        let end = self
            .rest
            .find(char::is_whitespace)
            .unwrap_or(self.rest.len());
        let token = Token {
            text: &self.rest[..end],
            line: self.line,
            column: self.column,
        };
        self.column += self.rest[..end].chars().count();
        self.rest = &self.rest[end..];
        Some(token)
    }

    fn error_here(&self, kind: BvhErrorKind) -> BvhError {
        BvhError {
            line: self.line,
            column: self.column,
            kind,
        }
    }

    fn expect_token(&mut self, expected: &'static str) -> Result<Token<'a>, BvhError> {
        self.next()
            .ok_or_else(|| self.error_here(BvhErrorKind::UnexpectedEnd { expected }))
    }

    fn expect_word(&mut self, word: &'static str) -> Result<Token<'a>, BvhError> {
        let token = self.expect_token(word)?;
        if token.text == word {
            Ok(token)
        } else {
            Err(expected_at(token, word))
        }
    }

    fn number(&mut self, expected: &'static str) -> Result<f32, BvhError> {
        let token = self.expect_token(expected)?;
        parse_number(token.text)
            .ok_or_else(|| at(token, BvhErrorKind::BadNumber(token.text.to_owned())))
    }

    fn vec3(&mut self) -> Result<Vec3, BvhError> {
        Ok(Vec3::new(
            self.number("an x offset")?,
            self.number("a y offset")?,
            self.number("a z offset")?,
        ))
    }

    /// The next token as a count (a whole number), or an error expecting `expected`.
    fn count(&mut self, expected: &'static str) -> Result<(usize, Token<'a>), BvhError> {
        let token = self.expect_token(expected)?;
        let count = token
            .text
            .parse()
            .map_err(|_| expected_at(token, expected))?;
        Ok((count, token))
    }
}

fn at(token: Token<'_>, kind: BvhErrorKind) -> BvhError {
    BvhError {
        line: token.line,
        column: token.column,
        kind,
    }
}

/// The located error for `token` standing where `expected` should: the one form every
/// "expected X, found Y" of the parser takes.
fn expected_at(token: Token<'_>, expected: &'static str) -> BvhError {
    at(
        token,
        BvhErrorKind::Expected {
            expected,
            found: token.text.to_owned(),
        },
    )
}

/// A finite decimal number: `.0083333`, `-1e-3` and the like.
fn parse_number(text: &str) -> Option<f32> {
    text.parse::<f32>().ok().filter(|v| v.is_finite())
}

/// What may follow inside a joint's braces, or after the root's.
fn next_in_hierarchy(open: &[usize]) -> &'static str {
    if open.is_empty() {
        "MOTION"
    } else {
        "JOINT, End Site or }"
    }
}

/// Parses the `HIERARCHY` section, up to and including the `MOTION` keyword: the joints in
/// file order and the number of channels per frame.
fn parse_hierarchy(lexer: &mut Lexer<'_>) -> Result<(Vec<BvhJoint>, usize), BvhError> {
    lexer.expect_word("HIERARCHY")?;
    let root = lexer.expect_token("ROOT")?;
    if root.text != "ROOT" {
        return Err(expected_at(root, "ROOT"));
    }
    let mut joints: Vec<BvhJoint> = Vec::new();
    let mut channel_count = 0usize;
    // The joints whose braces are open, innermost last.
    let mut open: Vec<usize> = Vec::new();
    let mut keyword = root;
    loop {
        match keyword.text {
            "ROOT" if !joints.is_empty() => {
                return Err(expected_at(keyword, "JOINT, End Site or }"));
            }
            "ROOT" | "JOINT" => {
                if joints.len() >= MAX_JOINTS {
                    return Err(at(keyword, BvhErrorKind::TooManyJoints));
                }
                if open.len() >= MAX_DEPTH {
                    return Err(at(keyword, BvhErrorKind::TooDeep));
                }
                let joint = parse_joint(lexer, open.last().copied(), channel_count)?;
                channel_count += joint.channels.len();
                joints.push(joint);
                open.push(joints.len() - 1);
            }
            "End" => {
                lexer.expect_word("Site")?;
                let Some(&owner) = open.last() else {
                    return Err(expected_at(keyword, "ROOT"));
                };
                lexer.expect_word("{")?;
                lexer.expect_word("OFFSET")?;
                let site = lexer.vec3()?;
                lexer.expect_word("}")?;
                joints[owner].end_site = Some(site);
            }
            "}" => {
                if open.pop().is_none() {
                    return Err(expected_at(keyword, "MOTION"));
                }
            }
            "MOTION" if open.is_empty() && !joints.is_empty() => break,
            _ => return Err(expected_at(keyword, next_in_hierarchy(&open))),
        }
        keyword = lexer.expect_token(next_in_hierarchy(&open))?;
    }
    Ok((joints, channel_count))
}

/// Parses a joint after its `ROOT` or `JOINT` keyword, up to its channel list: name, `{`,
/// `OFFSET`, `CHANNELS`. Its channels start at `first_channel` of each frame.
fn parse_joint(
    lexer: &mut Lexer<'_>,
    parent: Option<usize>,
    first_channel: usize,
) -> Result<BvhJoint, BvhError> {
    let name = lexer.expect_token("a joint name")?;
    if name.text == "{" {
        return Err(expected_at(name, "a joint name"));
    }
    lexer.expect_word("{")?;
    lexer.expect_word("OFFSET")?;
    let offset = lexer.vec3()?;
    lexer.expect_word("CHANNELS")?;
    let (count, count_token) = lexer.count("a channel count")?;
    if count != 3 && count != 6 {
        return Err(at(count_token, BvhErrorKind::ChannelCount(count)));
    }
    let mut channels = Vec::with_capacity(count);
    for _ in 0..count {
        let token = lexer.expect_token("a channel name")?;
        channels.push(
            Channel::parse(token.text)
                .ok_or_else(|| at(token, BvhErrorKind::UnknownChannel(token.text.to_owned())))?,
        );
    }
    Ok(BvhJoint {
        name: name.text.to_owned(),
        parent,
        offset,
        channels,
        end_site: None,
        first_channel,
    })
}

/// Parses the `MOTION` section after its keyword: the frame time and `channel_count` values
/// per frame, exactly as many frames as `Frames:` declares.
fn parse_motion(lexer: &mut Lexer<'_>, channel_count: usize) -> Result<(f32, Vec<f32>), BvhError> {
    lexer.expect_word("Frames:")?;
    let (declared, frames_token) = lexer.count("a frame count")?;
    lexer.expect_word("Frame")?;
    lexer.expect_word("Time:")?;
    let frame_time = lexer.number("the frame time")?;
    if declared > MAX_FRAMES {
        return Err(at(frames_token, BvhErrorKind::TooManyFrames { declared }));
    }
    // Reserve no more than the rest of the file could hold (two bytes per value, "0 "), so
    // a huge declared count costs nothing before it is found to be false.
    let room = lexer.rest.len() / (2 * channel_count.max(1)) + 1;
    let mut values = Vec::with_capacity(declared.min(room) * channel_count);
    let mut found = 0usize;
    let mut line = lexer.line;
    // The rest of the line holding the frame time belongs to the header.
    let mut lines = lexer.rest.split('\n');
    let header_rest = lines.next().unwrap_or("");
    if !header_rest.trim().is_empty() {
        let column = lexer.column + header_rest.find(|c: char| !c.is_whitespace()).unwrap_or(0);
        return Err(BvhError {
            line,
            column,
            kind: BvhErrorKind::Expected {
                expected: "the end of the Frame Time line",
                found: header_rest.trim().to_owned(),
            },
        });
    }
    for text in lines {
        line += 1;
        if text.trim().is_empty() {
            continue;
        }
        if found == declared {
            return Err(BvhError {
                line,
                column: 1,
                kind: BvhErrorKind::ExtraFrames { declared },
            });
        }
        let count = parse_frame_line(text, line, channel_count, &mut values)?;
        if count != channel_count {
            return Err(BvhError {
                line,
                column: 1,
                kind: BvhErrorKind::WrongValueCount {
                    frame: found,
                    expected: channel_count,
                    found: count,
                },
            });
        }
        found += 1;
    }
    if found < declared {
        return Err(BvhError {
            line,
            column: 1,
            kind: BvhErrorKind::MissingFrames { declared, found },
        });
    }
    Ok((frame_time, values))
}

/// Appends the first `channel_count` numbers of frame line `text` (line `line`) to `values`
/// and returns how many words the line holds.
fn parse_frame_line(
    text: &str,
    line: usize,
    channel_count: usize,
    values: &mut Vec<f32>,
) -> Result<usize, BvhError> {
    let mut count = 0usize;
    let mut column = 1usize;
    let mut rest = text;
    while !rest.is_empty() {
        let start = rest
            .find(|c: char| !c.is_whitespace())
            .unwrap_or(rest.len());
        column += rest[..start].chars().count();
        rest = &rest[start..];
        if rest.is_empty() {
            break;
        }
        let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
        let word = &rest[..end];
        if count < channel_count {
            let value = parse_number(word).ok_or_else(|| BvhError {
                line,
                column,
                kind: BvhErrorKind::BadNumber(word.to_owned()),
            })?;
            values.push(value);
        }
        count += 1;
        column += word.chars().count();
        rest = &rest[end..];
    }
    Ok(count)
}

impl Bvh {
    /// Parses a BVH file (CRLF, LF or both, tabs or spaces): its hierarchy, then its motion.
    ///
    /// # Errors
    /// [`BvhError`] with the line, column and what was expected, for any malformed input.
    pub fn parse(text: &str) -> Result<Self, BvhError> {
        let mut lexer = Lexer::new(text);
        let (joints, channel_count) = parse_hierarchy(&mut lexer)?;
        let (frame_time, values) = parse_motion(&mut lexer, channel_count)?;
        Ok(Self {
            skeleton: Skeleton { joints },
            frame_time,
            values,
            channel_count,
        })
    }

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

    /// A joint's position channels at `frame` (zero where it has none).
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

    /// Every joint's local rotation at `frame`.
    #[must_use]
    pub fn pose(&self, frame: usize) -> Vec<Quat> {
        (0..self.skeleton.joints.len())
            .map(|j| self.local_rotation(frame, j))
            .collect()
    }

    /// World positions of every joint and End Site at `frame`.
    #[must_use]
    pub fn positions(&self, frame: usize) -> Positions {
        self.skeleton
            .forward_kinematics(&self.pose(frame), self.local_translation(frame, 0))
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

    /// The root's translation over the take, one key per frame.
    ///
    /// # Errors
    /// As [`rotation_track`](Self::rotation_track).
    pub fn root_translation_track(&self) -> Result<Vec3Track, TrackError> {
        let values = (0..self.frame_count()).map(|f| self.local_translation(f, 0));
        Vec3Track::new(self.times(), values, Vec3Interpolation::Linear)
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

impl fmt::Display for Channel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let e = Bvh::parse(&TINY.replace("Frames: 2", "Frames: 1")).unwrap_err();
        assert_eq!(e.kind, BvhErrorKind::ExtraFrames { declared: 1 });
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
}
