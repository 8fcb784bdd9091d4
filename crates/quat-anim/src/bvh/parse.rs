//! Parsing a BVH file: the hierarchy, then the motion, every error at its line and column.

use super::lexer::{Lexer, at, expected_at, parse_number};
use super::*;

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
/// per frame, as many frames as `Frames:` declares, and warnings for the non-empty lines
/// after them, which are ignored.
// The MOTION section's grammar, line by line, every error at its place: a split would pass
// the line and column state through every piece.
fn parse_motion(
    lexer: &mut Lexer<'_>,
    channel_count: usize,
) -> Result<(f32, Vec<f32>, Vec<BvhWarning>), BvhError> {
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
    let mut after = IgnoredLines::default();
    for text in lines {
        line += 1;
        if text.trim().is_empty() {
            continue;
        }
        if found == declared {
            after.note(text, line, channel_count);
            continue;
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
    Ok((frame_time, values, after.warnings(declared)))
}

/// The lines after the declared frames, sorted into frames and other text.
#[derive(Default)]
struct IgnoredLines {
    /// The count of whole frame lines and the line of the first.
    frames: Option<(usize, usize)>,
    /// The count of other lines, the line of the first and its text.
    text: Option<(usize, usize, String)>,
}

impl IgnoredLines {
    fn note(&mut self, text: &str, line: usize, channel_count: usize) {
        let mut scratch = Vec::new();
        let is_frame = parse_frame_line(text, line, channel_count, &mut scratch)
            .is_ok_and(|count| count == channel_count);
        if is_frame {
            self.frames.get_or_insert((0, line)).0 += 1;
        } else {
            let first = || text.trim().chars().take(40).collect();
            self.text.get_or_insert_with(|| (0, line, first())).0 += 1;
        }
    }

    fn warnings(self, declared: usize) -> Vec<BvhWarning> {
        let frames = self.frames.map(|(extra, line)| BvhWarning {
            line,
            kind: BvhWarningKind::ExtraFrames { declared, extra },
        });
        let text = self.text.map(|(lines, line, first)| BvhWarning {
            line,
            kind: BvhWarningKind::TrailingText { lines, first },
        });
        frames.into_iter().chain(text).collect()
    }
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
    /// Lines after the declared frames are ignored; [`parse_with_warnings`](Self::parse_with_warnings)
    /// says which.
    ///
    /// # Errors
    /// [`BvhError`] with the line, column and what was expected, for any malformed input.
    pub fn parse(text: &str) -> Result<Self, BvhError> {
        Self::parse_with_warnings(text).map(|(bvh, _)| bvh)
    }

    /// Parses a BVH file as [`parse`](Self::parse) does, and returns with it what was
    /// ignored: frame lines past the `Frames:` count, and lines after the frames that are not
    /// frames. Fewer frame lines than declared is an error ([`BvhErrorKind::MissingFrames`]).
    ///
    /// # Errors
    /// As [`parse`](Self::parse).
    pub fn parse_with_warnings(text: &str) -> Result<(Self, Vec<BvhWarning>), BvhError> {
        let mut lexer = Lexer::new(text);
        let (joints, channel_count) = parse_hierarchy(&mut lexer)?;
        let (frame_time, values, warnings) = parse_motion(&mut lexer, channel_count)?;
        let bvh = Self {
            skeleton: BvhSkeleton { joints },
            frame_time,
            values,
            channel_count,
        };
        Ok((bvh, warnings))
    }
}
