//! A clip file open for editing: its text as a lossless tree, the clip it reads as, and the
//! edits (keys set, moved and deleted, interpolation, duration, markers, root motion), each
//! written in the form the file already uses: a key's Euler order and degrees, or its
//! quaternion or axis-angle, at the precision its neighbours were written with.

use super::syntax::{Group, Key, Node, SyntaxTree, quote};
use crate::clip::{ClipFormatError, KeyframeClip, error_at_offset};
use bevy::reflect::TypeRegistryArc;
pub use quat_anim::compress::Channel;
use quat_anim::{EulerOrder, Interpolation, Quat, Vec3, Vec3Interpolation};

/// The fewest decimals an edited number is written with, whatever its neighbours have: a
/// hand-written `5.0` degrees must not round a gizmo's 5.37° to 5.4°.
const FLOOR_DEGREES: usize = 3;
/// For quaternion components and axes.
const FLOOR_UNIT: usize = 5;
/// For translations and scales (metres: 0.1 mm).
const FLOOR_METRES: usize = 4;
/// For times (seconds: 0.1 ms).
const FLOOR_SECONDS: usize = 4;

/// The track's field holding `channel` (a rotation's lists are the track's own).
fn channel_field(channel: Channel) -> Option<&'static str> {
    match channel {
        Channel::Rotation => None,
        Channel::Translation => Some("translation"),
        Channel::Scale => Some("scale"),
    }
}

/// The list of `channel`'s keys' values.
fn keys_field(channel: Channel) -> &'static str {
    match channel {
        Channel::Rotation => "rotations",
        Channel::Translation | Channel::Scale => "values",
    }
}

/// A key's value: a rotation, or a translation or scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KeyValue {
    /// For [`Channel::Rotation`].
    Rotation(Quat),
    /// For [`Channel::Translation`] and [`Channel::Scale`].
    Vector(Vec3),
}

/// Why an edit was refused; the document is as it was before it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EditError {
    /// The edit names something the clip does not have.
    #[error("{0}")]
    Missing(String),
    /// The edit cannot be written in this file's form.
    #[error("{0}")]
    Unsupported(String),
    /// The edited text no longer reads as a clip (times out of order, a marker after the
    /// end): the reader's error.
    #[error("the edit would make the clip invalid: {0}")]
    Invalid(ClipFormatError),
}

/// A `*.qanim.ron` file being edited: the text, kept byte for byte where no edit touched it,
/// and the clip it reads as (its tracks as authored, root travel left in).
#[derive(Clone, Debug)]
pub struct ClipDocument {
    path: String,
    tree: SyntaxTree,
    text: String,
    authored: KeyframeClip,
    root_motion: Option<String>,
    registry: Option<TypeRegistryArc>,
}

impl ClipDocument {
    /// Reads `text` (named `path` in errors) as the clip reader does, property tracks
    /// checked against `registry` where given.
    ///
    /// # Errors
    /// The reader's [`ClipFormatError`], or one at the byte the syntax tree stopped at.
    pub fn parse(
        text: &str,
        path: &str,
        registry: Option<TypeRegistryArc>,
    ) -> Result<Self, ClipFormatError> {
        let (authored, root_motion) = read(text, path, registry.as_ref())?;
        let tree = SyntaxTree::parse(text)
            .map_err(|e| error_at_offset(text, path, e.offset, e.message))?;
        if tree.value.group().is_none_or(|g| g.open != '(') {
            return Err(error_at_offset(
                text,
                path,
                0,
                "expected a clip `( … )`".into(),
            ));
        }
        Ok(Self {
            path: path.to_owned(),
            tree,
            text: text.to_owned(),
            authored,
            root_motion,
            registry,
        })
    }

    /// The file's text now.
    #[must_use]
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The path it was read from, as given.
    #[must_use]
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The clip with its tracks as authored: the `root_motion` joint's travel left in, so a
    /// pose sampled from it is the pose the file describes.
    #[must_use]
    pub fn authored(&self) -> &KeyframeClip {
        &self.authored
    }

    /// The clip as a player loads it (root motion taken out of its joint's track).
    ///
    /// # Errors
    /// As [`KeyframeClip::from_ron_str_checked`]; never for a document, which is checked
    /// after every edit.
    pub fn clip(&self) -> Result<KeyframeClip, ClipFormatError> {
        let root_motion = self.root_motion.as_deref();
        KeyframeClip::played_from(self.authored.clone(), root_motion, &self.text, &self.path)
    }

    /// The type registry property tracks are checked against.
    #[must_use]
    pub fn registry(&self) -> Option<&TypeRegistryArc> {
        self.registry.as_ref()
    }

    /// The joint whose travel is the clip's root motion.
    #[must_use]
    pub fn root_motion(&self) -> Option<&str> {
        self.root_motion.as_deref()
    }

    /// The joints with tracks, in the file's order.
    #[must_use]
    pub fn track_names(&self) -> Vec<String> {
        self.tracks()
            .map(|g| {
                g.entries
                    .iter()
                    .filter_map(|e| e.key.as_ref().map(Key::name))
                    .collect()
            })
            .unwrap_or_default()
    }

    /// The times of `joint`'s keys on `channel`, as the file has them.
    #[must_use]
    pub fn key_times(&self, joint: &str, channel: Channel) -> Vec<f32> {
        self.channel(joint, channel)
            .and_then(|c| c.field("times"))
            .and_then(Node::group)
            .map(|times| {
                times
                    .entries
                    .iter()
                    .filter_map(|e| e.value.number())
                    .collect()
            })
            .unwrap_or_default()
    }

    /// The interpolation `joint`'s `channel` is written with (the reader's default where
    /// the file names none); `None` without such a channel.
    #[must_use]
    pub fn interpolation(&self, joint: &str, channel: Channel) -> Option<String> {
        let group = self.channel(joint, channel)?;
        Some(match group.field("interpolation").and_then(Node::atom) {
            Some(mode) => mode.to_owned(),
            None if channel == Channel::Rotation => format!("{:?}", Interpolation::default()),
            None => format!("{:?}", Vec3Interpolation::default()),
        })
    }

    /// The clip's duration as the reader has it.
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.authored.duration()
    }

    /// Re-reads `tree`; keeps it if it is a valid clip, else leaves the document as it was.
    fn commit(&mut self, tree: SyntaxTree) -> Result<(), EditError> {
        let text = tree.to_string();
        let (authored, root_motion) =
            read(&text, &self.path, self.registry.as_ref()).map_err(EditError::Invalid)?;
        self.tree = tree;
        self.text = text;
        self.authored = authored;
        self.root_motion = root_motion;
        Ok(())
    }

    /// Applies `edit` to a copy of the tree and commits it.
    fn edit(
        &mut self,
        edit: impl FnOnce(&mut Group) -> Result<(), EditError>,
    ) -> Result<(), EditError> {
        let mut tree = self.tree.clone();
        let root = tree
            .value
            .group_mut()
            .ok_or_else(|| EditError::Unsupported("the file is not a clip".into()))?;
        edit(root)?;
        self.commit(tree)
    }

    /// Sets `joint`'s key at `time` on `channel` to `value`: the key there (within the
    /// times' written precision) is rewritten, or one is inserted in time order. A joint
    /// without a track gets one; a track without the channel gets it.
    ///
    /// # Errors
    /// [`EditError`] for a value of the wrong kind, a `CubicSpline` channel (whose keys
    /// carry tangents) or an edit the reader refuses.
    pub fn set_key(
        &mut self,
        joint: &str,
        channel: Channel,
        time: f32,
        value: KeyValue,
    ) -> Result<(), EditError> {
        let template = self.rotation_template();
        self.edit(|root| {
            let tracks = tracks_mut(root)?;
            let track = match tracks.position(joint) {
                Some(i) => &mut tracks.entries[i].value,
                None => {
                    let KeyValue::Rotation(q) = value else {
                        return Err(EditError::Missing(format!(
                            "joint {joint:?} has no track to add a {channel:?} key to: key its rotation first"
                        )));
                    };
                    let node = new_track(tracks, &template, time, q)?;
                    tracks.insert(tracks.entries.len(), Some(Key::new(quote(joint))), node);
                    return Ok(());
                }
            };
            let track = track
                .group_mut()
                .ok_or_else(|| unsupported(joint, "its track is not a `( … )`"))?;
            let group = match channel_field(channel) {
                None => track,
                Some(field) => {
                    if track.position(field).is_none() {
                        let KeyValue::Vector(v) = value else {
                            return Err(wrong_kind(joint, channel));
                        };
                        let text = format!(
                            "(times: [{}], values: [{}])",
                            number(time, FLOOR_SECONDS),
                            vector_text(v)
                        );
                        let node = parse_node(&text)?;
                        track.insert(track.entries.len(), Some(Key::new(field)), node);
                        return Ok(());
                    }
                    track
                        .field_mut(field)
                        .and_then(Node::group_mut)
                        .ok_or_else(|| unsupported(joint, "its channel is not a `( … )`"))?
                }
            };
            refuse_cubic(group, joint, channel)?;
            let (times, keys) = lists_mut(group, joint, channel)?;
            let decimals = list_decimals(times, FLOOR_SECONDS);
            let at = find_time(times, time, decimals);
            let template_index = match at {
                Ok(i) => i,
                Err(i) => i.min(keys.entries.len().saturating_sub(1)),
            };
            let template = keys
                .entries
                .get(template_index)
                .map(|e| e.value.clone())
                .ok_or_else(|| unsupported(joint, "the channel has no keys to copy the form of"))?;
            let node = value_node(&template, value, joint, channel)?;
            match at {
                Ok(i) => keys.entries[i].value = node,
                Err(i) => {
                    times.insert(i, None, Node::Atom(number(time, decimals)));
                    keys.insert(i, None, node);
                }
            }
            Ok(())
        })
    }

    /// Removes `joint`'s keys at `time` on every channel. A channel left without keys is
    /// removed (a rotation's with the whole track: the joint goes back to its rest).
    ///
    /// # Errors
    /// [`EditError::Missing`] when no channel has a key there; [`EditError::Invalid`] when
    /// the clip would not read (its `root_motion` joint left without a track).
    pub fn delete_key(&mut self, joint: &str, time: f32) -> Result<(), EditError> {
        self.edit(|root| {
            let tracks = tracks_mut(root)?;
            let index = tracks
                .position(joint)
                .ok_or_else(|| EditError::Missing(format!("joint {joint:?} has no track")))?;
            let track = tracks.entries[index]
                .value
                .group_mut()
                .ok_or_else(|| unsupported(joint, "its track is not a `( … )`"))?;
            let mut removed = false;
            let mut empty = Vec::new();
            for channel in Channel::ALL {
                let Some(group) = channel_mut(track, channel) else {
                    continue;
                };
                let (times, _) = lists_mut(group, joint, channel)?;
                let decimals = list_decimals(times, FLOOR_SECONDS);
                if let Ok(i) = find_time(times, time, decimals) {
                    refuse_cubic(group, joint, channel)?;
                    let (times, keys) = lists_mut(group, joint, channel)?;
                    times.remove(i);
                    keys.remove(i);
                    removed = true;
                    if keys.entries.is_empty() {
                        empty.push(channel);
                    }
                }
            }
            if !removed {
                return Err(EditError::Missing(format!(
                    "joint {joint:?} has no key at {time} s"
                )));
            }
            if empty.contains(&Channel::Rotation) {
                tracks.remove(index);
            } else {
                for channel in empty {
                    if let Some(i) = channel_field(channel).and_then(|f| track.position(f)) {
                        track.remove(i);
                    }
                }
            }
            Ok(())
        })
    }

    /// Moves `joint`'s keys at `from` to `to` on every channel that has one, replacing any
    /// key at `to`.
    ///
    /// # Errors
    /// [`EditError::Missing`] when no channel has a key at `from`; the reader's error for
    /// a move past the clip's written duration that makes it invalid.
    pub fn move_key(&mut self, joint: &str, from: f32, to: f32) -> Result<(), EditError> {
        self.edit(|root| {
            let track = track_mut(root, joint)?;
            let mut moved = false;
            for channel in Channel::ALL {
                let Some(group) = channel_mut(track, channel) else {
                    continue;
                };
                let (times, _) = lists_mut(group, joint, channel)?;
                let decimals = list_decimals(times, FLOOR_SECONDS);
                let Ok(i) = find_time(times, from, decimals) else {
                    continue;
                };
                refuse_cubic(group, joint, channel)?;
                let (times, keys) = lists_mut(group, joint, channel)?;
                let time = times.remove(i).map(|e| e.value);
                let key = keys.remove(i).map(|e| e.value);
                let (Some(_), Some(key)) = (time, key) else {
                    continue;
                };
                match find_time(times, to, decimals) {
                    Ok(j) => keys.entries[j].value = key,
                    Err(j) => {
                        times.insert(j, None, Node::Atom(number(to, decimals)));
                        keys.insert(j, None, key);
                    }
                }
                moved = true;
            }
            if moved {
                Ok(())
            } else {
                Err(EditError::Missing(format!(
                    "joint {joint:?} has no key at {from} s"
                )))
            }
        })
    }

    /// Writes `mode` as `joint`'s `channel` interpolation (`Slerp`, `Squad`, `Step`;
    /// `Linear`, `Step` for a vector channel).
    ///
    /// # Errors
    /// [`EditError`] for an unknown mode, a missing channel, or `CubicSpline`, whose keys
    /// need tangents the editor does not write.
    pub fn set_interpolation(
        &mut self,
        joint: &str,
        channel: Channel,
        mode: &str,
    ) -> Result<(), EditError> {
        let known = match channel {
            Channel::Rotation => ron::from_str::<Interpolation>(mode).is_ok(),
            _ => ron::from_str::<Vec3Interpolation>(mode).is_ok(),
        };
        if !known || mode.contains(['(', ' ']) {
            return Err(EditError::Unsupported(format!(
                "{mode:?} is not an interpolation of a {channel:?} channel"
            )));
        }
        if mode == "CubicSpline" {
            return Err(EditError::Unsupported(
                "CubicSpline keys carry tangents, which the editor does not write".into(),
            ));
        }
        self.edit(|root| {
            let track = track_mut(root, joint)?;
            let group = channel_mut(track, channel).ok_or_else(|| {
                EditError::Missing(format!("joint {joint:?} has no {channel:?} channel"))
            })?;
            set_field(
                group,
                "interpolation",
                Node::Atom(mode.into()),
                keys_field(channel),
            );
            Ok(())
        })
    }

    /// Writes the clip's `duration`.
    ///
    /// # Errors
    /// [`EditError::Invalid`] for a duration the reader refuses (a marker after it).
    pub fn set_duration(&mut self, seconds: f32) -> Result<(), EditError> {
        self.edit(|root| {
            let places = places(root.field("duration").and_then(Node::atom), FLOOR_SECONDS);
            set_field(root, "duration", Node::Atom(number(seconds, places)), "");
            Ok(())
        })
    }

    /// Writes (or, with `None`, removes) the clip's `root_motion` joint.
    ///
    /// # Errors
    /// [`EditError::Invalid`] for a joint without a track.
    pub fn set_root_motion(&mut self, joint: Option<&str>) -> Result<(), EditError> {
        self.edit(|root| {
            match joint {
                Some(joint) => set_field(root, "root_motion", Node::Atom(quote(joint)), "duration"),
                None => {
                    if let Some(i) = root.position("root_motion") {
                        root.remove(i);
                    }
                }
            }
            Ok(())
        })
    }

    /// The markers' names and times, in the file's order.
    #[must_use]
    pub fn markers(&self) -> Vec<(String, f32)> {
        self.authored
            .markers()
            .iter()
            .map(|m| (m.name.clone(), m.time))
            .collect()
    }

    /// Adds a marker `name` at `time` (after the markers before it in time).
    ///
    /// # Errors
    /// [`EditError::Invalid`] for a time after the clip's end.
    pub fn add_marker(&mut self, name: &str, time: f32) -> Result<(), EditError> {
        self.edit(|root| {
            if root.position("markers").is_none() {
                set_field(root, "markers", parse_node("[]")?, "root_motion");
            }
            let markers = root
                .field_mut("markers")
                .and_then(Node::group_mut)
                .ok_or_else(|| EditError::Unsupported("`markers` is not a list".into()))?;
            let written = markers
                .entries
                .iter()
                .find_map(|e| e.value.group()?.field("time")?.atom());
            let decimals = places(written, FLOOR_SECONDS);
            let at = markers
                .entries
                .iter()
                .position(|e| marker_time(&e.value).is_some_and(|t| t > time))
                .unwrap_or(markers.entries.len());
            let node = parse_node(&format!(
                "(name: {}, time: {})",
                quote(name),
                number(time, decimals)
            ))?;
            markers.insert(at, None, node);
            Ok(())
        })
    }

    /// Moves the marker `name` to `time`.
    ///
    /// # Errors
    /// [`EditError::Missing`] without such a marker; [`EditError::Invalid`] past the end.
    pub fn move_marker(&mut self, name: &str, time: f32) -> Result<(), EditError> {
        self.edit_marker(name, |marker| {
            let field = marker
                .field_mut("time")
                .ok_or_else(|| EditError::Unsupported(format!("marker {name:?} has no time")))?;
            *field = Node::Atom(number(time, places(field.atom(), FLOOR_SECONDS)));
            Ok(())
        })
    }

    /// Renames the marker `name` to `to`.
    ///
    /// # Errors
    /// [`EditError::Missing`] without such a marker.
    pub fn rename_marker(&mut self, name: &str, to: &str) -> Result<(), EditError> {
        self.edit_marker(name, |marker| {
            if let Some(field) = marker.field_mut("name") {
                *field = Node::Atom(quote(to));
            }
            Ok(())
        })
    }

    fn edit_marker(
        &mut self,
        name: &str,
        edit: impl FnOnce(&mut Group) -> Result<(), EditError>,
    ) -> Result<(), EditError> {
        self.edit(|root| {
            let marker = root
                .field_mut("markers")
                .and_then(Node::group_mut)
                .and_then(|markers| {
                    markers.entries.iter_mut().find_map(|e| {
                        let group = e.value.group_mut()?;
                        let named = group.field("name")?.atom().and_then(super::syntax::unquote);
                        (named.as_deref() == Some(name)).then_some(group)
                    })
                })
                .ok_or_else(|| EditError::Missing(format!("no marker is named {name:?}")))?;
            edit(marker)
        })
    }

    fn tracks(&self) -> Option<&Group> {
        self.tree.value.group()?.field("tracks")?.group()
    }

    fn channel(&self, joint: &str, channel: Channel) -> Option<&Group> {
        let track = self.tracks()?.field(joint)?.group()?;
        match channel_field(channel) {
            None => Some(track),
            Some(field) => track.field(field)?.group(),
        }
    }

    /// The first rotation key of the file: the form a new track's key is written in.
    fn rotation_template(&self) -> Option<Node> {
        self.tracks()?.entries.iter().find_map(|e| {
            let keys = e.value.group()?.field("rotations")?.group()?;
            Some(keys.entries.first()?.value.clone())
        })
    }
}

/// `text` read as the clip reader reads it: the clip with its tracks as authored and its
/// `root_motion` joint, refused where a player could not load it either (the joint without a
/// track to take travel from).
fn read(
    text: &str,
    path: &str,
    registry: Option<&TypeRegistryArc>,
) -> Result<(KeyframeClip, Option<String>), ClipFormatError> {
    let registry = registry.map(TypeRegistryArc::read);
    let (authored, root_motion) = KeyframeClip::read_as_authored(text, path, registry.as_deref())?;
    if root_motion.is_some() {
        KeyframeClip::played_from(authored.clone(), root_motion.as_deref(), text, path)?;
    }
    Ok((authored, root_motion))
}

fn unsupported(joint: &str, why: &str) -> EditError {
    EditError::Unsupported(format!("joint {joint:?}: {why}"))
}

fn wrong_kind(joint: &str, channel: Channel) -> EditError {
    unsupported(
        joint,
        &format!("a {channel:?} key takes another kind of value"),
    )
}

fn parse_node(text: &str) -> Result<Node, EditError> {
    Node::parse(text).map_err(|e| EditError::Unsupported(format!("{text:?}: {}", e.message)))
}

fn tracks_mut(root: &mut Group) -> Result<&mut Group, EditError> {
    root.field_mut("tracks")
        .and_then(Node::group_mut)
        .ok_or_else(|| EditError::Unsupported("the clip has no `tracks: { … }`".into()))
}

/// `joint`'s track, to change.
fn track_mut<'a>(root: &'a mut Group, joint: &str) -> Result<&'a mut Group, EditError> {
    tracks_mut(root)?
        .field_mut(joint)
        .and_then(Node::group_mut)
        .ok_or_else(|| EditError::Missing(format!("joint {joint:?} has no track")))
}

fn channel_mut(track: &mut Group, channel: Channel) -> Option<&mut Group> {
    match channel_field(channel) {
        None => Some(track),
        Some(field) => track.field_mut(field)?.group_mut(),
    }
}

/// The channel's `times` list and its keys' list.
fn lists_mut<'a>(
    group: &'a mut Group,
    joint: &str,
    channel: Channel,
) -> Result<(&'a mut Group, &'a mut Group), EditError> {
    let times = group.position("times");
    let keys = group.position(keys_field(channel));
    let (Some(times), Some(keys)) = (times, keys) else {
        return Err(unsupported(joint, "a channel without `times` or its keys"));
    };
    let (low, high) = (times.min(keys), times.max(keys));
    let (head, rest) = group.entries.split_at_mut(high);
    let (a, b) = (&mut head[low].value, &mut rest[0].value);
    let (times, keys) = if times < keys { (a, b) } else { (b, a) };
    match (times.group_mut(), keys.group_mut()) {
        (Some(t), Some(k)) if t.open == '[' && k.open == '[' => Ok((t, k)),
        _ => Err(unsupported(joint, "`times` and the keys must be lists")),
    }
}

fn refuse_cubic(group: &Group, joint: &str, channel: Channel) -> Result<(), EditError> {
    if group.field("interpolation").and_then(Node::atom) == Some("CubicSpline") {
        return Err(unsupported(
            joint,
            &format!(
                "its {channel:?} channel is CubicSpline, whose keys carry tangents: set another interpolation first"
            ),
        ));
    }
    Ok(())
}

/// Sets field `name` to `value`, adding it after the field `after` (or last) if missing.
fn set_field(group: &mut Group, name: &str, value: Node, after: &str) {
    if let Some(node) = group.field_mut(name) {
        *node = value;
        return;
    }
    let at = group.position(after).map_or(group.entries.len(), |i| i + 1);
    group.insert(at, Some(Key::new(name)), value);
}

fn marker_time(node: &Node) -> Option<f32> {
    node.group()?.field("time")?.number()
}

/// The decimals a number is written with (6 for an exponent form).
fn decimals(text: &str) -> usize {
    if text.contains(['e', 'E']) {
        return 6;
    }
    text.split_once('.')
        .map_or(0, |(_, fraction)| fraction.len())
}

/// The decimals a number `written` so has, at least `floor` (`floor` for none written): what
/// its replacement is written with.
fn places(written: Option<&str>, floor: usize) -> usize {
    written.map_or(floor, decimals).max(floor)
}

/// The decimals of the list's first number, at least `floor`.
fn list_decimals(list: &Group, floor: usize) -> usize {
    places(list.entries.first().and_then(|e| e.value.atom()), floor)
}

/// `value` at `decimals` places, a rounded-away sign dropped (`0.000`, not `-0.000`).
fn number(value: f32, decimals: usize) -> String {
    let text = format!("{value:.decimals$}");
    match text.strip_prefix('-') {
        Some(magnitude) if magnitude.bytes().all(|b| b == b'0' || b == b'.') => {
            magnitude.to_owned()
        }
        _ => text,
    }
}

/// `Ok(index)` of the key at `time` (within half the last written decimal), or `Err` where
/// one would be inserted to keep the times in order.
fn find_time(times: &Group, time: f32, decimals: usize) -> Result<usize, usize> {
    let tolerance = 0.5 * 10f32.powi(-(decimals as i32)) + 1e-7;
    let mut insert = times.entries.len();
    for (i, entry) in times.entries.iter().enumerate() {
        let Some(t) = entry.value.number() else {
            continue;
        };
        if (t - time).abs() <= tolerance {
            return Ok(i);
        }
        if t > time {
            insert = insert.min(i);
        }
    }
    Err(insert)
}

fn vector_text(v: Vec3) -> String {
    let n = |x| number(x, FLOOR_METRES);
    format!("({}, {}, {})", n(v.x), n(v.y), n(v.z))
}

/// A new track: a list of one time and one rotation key, in the file's first key's form,
/// laid out as its first track (lists on their own lines where its are).
fn new_track(
    tracks: &Group,
    template: &Option<Node>,
    time: f32,
    q: Quat,
) -> Result<Node, EditError> {
    let fallback = parse_node("Euler(order: ZYX, degrees: (0.000, 0.000, 0.000))")?;
    let template = template.clone().unwrap_or(fallback);
    let key = value_node(&template, KeyValue::Rotation(q), "(new)", Channel::Rotation)?;
    let indent = tracks
        .entries
        .first()
        .and_then(|e| e.value.group())
        .and_then(|g| g.entries.first())
        .map(|e| e.lead.clone());
    let text = match indent {
        Some(lead) if lead.contains('\n') => {
            let close = lead.rsplit_once("    ").map_or("\n", |(head, _)| head);
            format!(
                "({lead}times: [{}],{lead}rotations: [{key}],{close})",
                number(time, FLOOR_SECONDS + 1)
            )
        }
        _ => format!(
            "(times: [{}], rotations: [{key}])",
            number(time, FLOOR_SECONDS + 1)
        ),
    };
    parse_node(&text)
}

/// `value` written in `template`'s form: its Euler order, quaternion or axis-angle, each
/// number at the template's precision (at least the floors above).
fn value_node(
    template: &Node,
    value: KeyValue,
    joint: &str,
    channel: Channel,
) -> Result<Node, EditError> {
    let mut node = template.clone();
    let group = node
        .group_mut()
        .ok_or_else(|| unsupported(joint, "a key that is not a `( … )`"))?;
    match (value, group.name.as_str()) {
        (KeyValue::Vector(v), "") => {
            set_numbers(group, &[v.x, v.y, v.z], FLOOR_METRES)
                .ok_or_else(|| wrong_kind(joint, channel))?;
        }
        (KeyValue::Rotation(q), "Euler") => {
            let order = group
                .field("order")
                .and_then(Node::atom)
                .and_then(|o| ron::from_str::<EulerOrder>(o).ok())
                .ok_or_else(|| unsupported(joint, "an Euler key without a known order"))?;
            let [a, b, c] = q.to_euler(order).map(f32::to_degrees);
            let degrees = group
                .field_mut("degrees")
                .and_then(Node::group_mut)
                .ok_or_else(|| unsupported(joint, "an Euler key without degrees"))?;
            set_numbers(degrees, &[a, b, c], FLOOR_DEGREES)
                .ok_or_else(|| unsupported(joint, "an Euler key's degrees are not three"))?;
        }
        (KeyValue::Rotation(q), "Quat") => {
            let old: Vec<f32> = group
                .entries
                .iter()
                .filter_map(|e| e.value.number())
                .collect();
            let old = Quat::new(
                old.first().copied().unwrap_or(1.0),
                old.get(1).copied().unwrap_or(0.0),
                old.get(2).copied().unwrap_or(0.0),
                old.get(3).copied().unwrap_or(0.0),
            );
            // The same rotation in the old key's hemisphere, so the numbers change little.
            let q = if q.dot(old) < 0.0 { -q } else { q };
            set_numbers(group, &[q.w, q.x, q.y, q.z], FLOOR_UNIT)
                .ok_or_else(|| unsupported(joint, "a Quat key of other than four numbers"))?;
        }
        (KeyValue::Rotation(q), "AxisAngle") => {
            let (mut axis, mut angle) = q.to_axis_angle();
            let old_axis = group.field("axis").and_then(Node::group).map(|g| {
                let n: Vec<f32> = g.entries.iter().filter_map(|e| e.value.number()).collect();
                Vec3::new(
                    n.first().copied().unwrap_or(0.0),
                    n.get(1).copied().unwrap_or(0.0),
                    n.get(2).copied().unwrap_or(0.0),
                )
            });
            if old_axis.is_some_and(|old| old.dot(axis) < 0.0) {
                axis = -axis;
                angle = -angle;
            }
            let axis_group = group
                .field_mut("axis")
                .and_then(Node::group_mut)
                .ok_or_else(|| unsupported(joint, "an AxisAngle key without an axis"))?;
            set_numbers(axis_group, &[axis.x, axis.y, axis.z], FLOOR_UNIT)
                .ok_or_else(|| unsupported(joint, "an axis of other than three numbers"))?;
            let degrees = group
                .field_mut("degrees")
                .ok_or_else(|| unsupported(joint, "an AxisAngle key without degrees"))?;
            let written = places(degrees.atom(), FLOOR_DEGREES);
            *degrees = Node::Atom(number(angle.to_degrees(), written));
        }
        _ => return Err(wrong_kind(joint, channel)),
    }
    Ok(node)
}

/// Rewrites a group of exactly `values.len()` number atoms, each at its own precision (at
/// least `floor`); `None` for a group of another shape.
fn set_numbers(group: &mut Group, values: &[f32], floor: usize) -> Option<()> {
    if group.entries.len() != values.len() {
        return None;
    }
    for (entry, value) in group.entries.iter_mut().zip(values) {
        let written = places(Some(entry.value.atom()?), floor);
        entry.value = Node::Atom(number(*value, written));
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLIP: &str = "// a comment\n(\n    duration: 1.0,\n    markers: [(name: \"a\", time: 0.5)],\n    tracks: {\n        \"arm\": (\n            times: [0.0, 1.0],\n            rotations: [\n                Euler(order: ZYX, degrees: (0.0, 0.0, 0.0)),\n                Euler(order: ZYX, degrees: (0.0, 0.0, 90.0)),\n            ],\n        ),\n        \"hand\": (times: [0.0], rotations: [Quat(1.0, 0.0, 0.0, 0.0)]),\n    },\n)\n";

    fn open() -> ClipDocument {
        ClipDocument::parse(CLIP, "test.qanim.ron", None).unwrap()
    }

    #[test]
    fn an_unedited_document_is_its_text() {
        assert_eq!(open().text(), CLIP);
    }

    #[test]
    fn a_key_is_written_in_its_neighbours_form_on_its_own_line() {
        let mut doc = open();
        let q = Quat::from_axis_angle(Vec3::X, 30f32.to_radians());
        doc.set_key("arm", Channel::Rotation, 0.5, KeyValue::Rotation(q))
            .unwrap();
        let text = doc.text();
        assert!(
            text.contains("times: [0.0000, 0.5000, 1.0]")
                || text.contains("times: [0.0, 0.5000, 1.0]"),
            "{text}"
        );
        assert!(
            text.contains("                Euler(order: ZYX, degrees: (0.000, 0.000, 30.000)),\n"),
            "{text}"
        );
        let before: Vec<&str> = CLIP.lines().collect();
        let after: Vec<&str> = text.lines().collect();
        assert_eq!(after.len(), before.len() + 1);
        let track = doc.authored().track("arm").unwrap();
        assert!(track.rotation.sample(0.5).angle_between(q) < 1e-4);
    }

    #[test]
    fn rewriting_a_quaternion_key_keeps_its_form() {
        let mut doc = open();
        let q = Quat::from_axis_angle(Vec3::Y, 1.0);
        doc.set_key("hand", Channel::Rotation, 0.0, KeyValue::Rotation(q))
            .unwrap();
        let expected = format!(
            "rotations: [Quat({:.5}, 0.00000, {:.5}, 0.00000)]",
            q.w, q.y
        );
        assert!(doc.text().contains(&expected), "{}", doc.text());
    }

    #[test]
    fn deleting_moving_and_refusing() {
        let mut doc = open();
        doc.move_key("arm", 1.0, 0.75).unwrap();
        assert_eq!(doc.key_times("arm", Channel::Rotation), vec![0.0, 0.75]);
        doc.delete_key("arm", 0.0).unwrap();
        assert_eq!(doc.key_times("arm", Channel::Rotation), vec![0.75]);
        assert!(matches!(
            doc.delete_key("arm", 0.3),
            Err(EditError::Missing(_))
        ));
        // A marker after the end is the reader's to refuse; the document stays as it was.
        let text = doc.text().to_owned();
        assert!(matches!(
            doc.move_marker("a", 2.0),
            Err(EditError::Invalid(_))
        ));
        assert_eq!(doc.text(), text);
        doc.delete_key("hand", 0.0).unwrap();
        assert_eq!(doc.track_names(), vec!["arm".to_owned()]);
    }

    #[test]
    fn interpolation_duration_markers_root_motion() {
        let mut doc = open();
        doc.set_interpolation("arm", Channel::Rotation, "Squad")
            .unwrap();
        assert!(
            doc.text().contains("            interpolation: Squad,\n"),
            "{}",
            doc.text()
        );
        assert!(
            doc.set_interpolation("arm", Channel::Rotation, "Wobbly")
                .is_err()
        );
        doc.set_duration(2.0).unwrap();
        assert!(doc.text().contains("duration: 2.0000,"));
        doc.add_marker("b", 1.5).unwrap();
        doc.rename_marker("a", "c").unwrap();
        assert_eq!(
            doc.markers(),
            vec![("c".to_owned(), 0.5), ("b".to_owned(), 1.5)]
        );
        doc.set_root_motion(Some("arm")).unwrap();
        assert_eq!(doc.root_motion(), Some("arm"));
        assert!(doc.set_root_motion(Some("nobody")).is_err());
        doc.set_root_motion(None).unwrap();
        assert_eq!(doc.root_motion(), None);
    }

    #[test]
    fn a_new_track_and_a_new_channel() {
        let mut doc = open();
        let q = Quat::from_axis_angle(Vec3::Z, 0.5);
        doc.set_key("leg", Channel::Rotation, 0.25, KeyValue::Rotation(q))
            .unwrap();
        doc.set_key(
            "leg",
            Channel::Translation,
            0.25,
            KeyValue::Vector(Vec3::new(0.0, 1.0, 0.0)),
        )
        .unwrap();
        let track = doc.authored().track("leg").unwrap();
        assert!(track.rotation.sample(0.0).angle_between(q) < 1e-4);
        assert_eq!(
            track.translation.as_ref().unwrap().sample(0.0),
            Vec3::new(0.0, 1.0, 0.0)
        );
    }
}
