//! One clip being edited on one skeleton: the document, the pose at the playhead, the
//! selection, pinned feet, undo and redo, and saving. Every command of the editor, from its
//! window or from a script, goes through [`EditSession::apply`].

use super::command::{EditCommand, Joints, Space};
use super::document::{Channel, ClipDocument, EditError, KeyValue};
use super::rig::{EditRig, LegSide};
use crate::clip::ClipFormatError;
use bevy::reflect::TypeRegistryArc;
use quat_anim::pose::{Affine3, FootGoal, LocalPose};
use quat_anim::{Quat, Vec3};
use std::path::{Path, PathBuf};

/// The undo steps kept (the oldest go first).
pub const UNDO_STEPS: usize = 256;

/// What an undo step restores.
#[derive(Clone, Debug)]
struct Snapshot {
    text: String,
    time: f32,
    pose: LocalPose,
    posed: Vec<bool>,
}

/// Why a save failed; the edits are kept.
#[derive(Debug, thiserror::Error)]
#[error("could not save {path}: {source}")]
pub struct SaveError {
    /// Where it was to be written.
    pub path: PathBuf,
    /// What the file system said.
    pub source: std::io::Error,
}

/// A clip open for editing on a skeleton.
#[derive(Clone, Debug)]
pub struct EditSession {
    document: ClipDocument,
    rig: EditRig,
    file: PathBuf,
    saved_text: String,
    undo: Vec<Snapshot>,
    redo: Vec<Snapshot>,
    selected: Option<usize>,
    time: f32,
    pose: LocalPose,
    posed: Vec<bool>,
    pins: [Option<FootGoal>; 2],
    clipboard: Option<LocalPose>,
}

impl EditSession {
    /// Opens `text`, read from `file`, on `rig`, the playhead at 0.
    ///
    /// # Errors
    /// The clip reader's [`ClipFormatError`].
    pub fn open(
        text: &str,
        file: impl Into<PathBuf>,
        rig: EditRig,
        registry: Option<TypeRegistryArc>,
    ) -> Result<Self, ClipFormatError> {
        let file = file.into();
        let document = ClipDocument::parse(text, &file.display().to_string(), registry)?;
        let mut session = Self {
            saved_text: document.text().to_owned(),
            document,
            file,
            undo: Vec::new(),
            redo: Vec::new(),
            selected: None,
            time: 0.0,
            pose: rig.skeleton().rest.clone(),
            posed: vec![false; rig.len()],
            pins: [None; 2],
            clipboard: None,
            rig,
        };
        session.resample();
        Ok(session)
    }

    /// The same session saving to `file` by default (a `save` without a path).
    #[must_use]
    pub fn saving_to(mut self, file: impl Into<PathBuf>) -> Self {
        self.file = file.into();
        self
    }

    /// Reads `file` and opens it.
    ///
    /// # Errors
    /// The file's read error or the reader's, as a message naming the file.
    pub fn open_file(
        file: &Path,
        rig: EditRig,
        registry: Option<TypeRegistryArc>,
    ) -> Result<Self, String> {
        let text = std::fs::read_to_string(file)
            .map_err(|e| format!("could not read {}: {e}", file.display()))?;
        Self::open(&text, file, rig, registry).map_err(|e| e.to_string())
    }

    /// The document.
    #[must_use]
    pub fn document(&self) -> &ClipDocument {
        &self.document
    }

    /// The rig.
    #[must_use]
    pub fn rig(&self) -> &EditRig {
        &self.rig
    }

    /// The file it saves to by default.
    #[must_use]
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// Whether the text differs from what was last opened or saved.
    #[must_use]
    pub fn is_dirty(&self) -> bool {
        self.document.text() != self.saved_text
    }

    /// The playhead, seconds.
    #[must_use]
    pub fn time(&self) -> f32 {
        self.time
    }

    /// The selected joint.
    #[must_use]
    pub fn selected(&self) -> Option<usize> {
        self.selected
    }

    /// The pose at the playhead, with the edits not yet keyed.
    #[must_use]
    pub fn pose(&self) -> &LocalPose {
        &self.pose
    }

    /// Whether joint `joint` is posed but not keyed.
    #[must_use]
    pub fn is_posed(&self, joint: usize) -> bool {
        self.posed.get(joint).copied().unwrap_or(false)
    }

    /// The foot goal a leg is pinned to.
    #[must_use]
    pub fn pin(&self, side: LegSide) -> Option<FootGoal> {
        self.pins[side as usize]
    }

    /// The undo steps there are, and the redo steps.
    #[must_use]
    pub fn history_len(&self) -> (usize, usize) {
        (self.undo.len(), self.redo.len())
    }

    /// Whether `joint` may be translated: a root, the hips (the root motion's joint) or a
    /// joint with translation keys; the others keep their bones' lengths.
    #[must_use]
    pub fn can_translate(&self, joint: usize) -> bool {
        let name = self.rig.name(joint);
        self.rig
            .skeleton()
            .parents
            .get(joint)
            .is_some_and(Option::is_none)
            || !self
                .document
                .key_times(name, Channel::Translation)
                .is_empty()
            || self.document.root_motion() == Some(name)
    }

    /// The undo steps now: give it to [`squash_undo_since`](Self::squash_undo_since) after
    /// a drag's many small edits to make them one step.
    #[must_use]
    pub fn undo_mark(&self) -> usize {
        self.undo.len()
    }

    /// Folds every undo step after `mark` into the first of them: undoing then goes back to
    /// where the session stood at the mark, in one step.
    pub fn squash_undo_since(&mut self, mark: usize) {
        if self.undo.len() > mark + 1 {
            self.undo.truncate(mark + 1);
        }
    }

    /// A joint's key times on every channel, in order, each once.
    #[must_use]
    pub fn key_times(&self, joint: &str) -> Vec<f32> {
        let mut times: Vec<f32> = Channel::ALL
            .iter()
            .flat_map(|&c| self.document.key_times(joint, c))
            .collect();
        times.sort_by(f32::total_cmp);
        times.dedup_by(|a, b| (*a - *b).abs() < 1e-5);
        times
    }

    /// The selected joint's keys just before and just after the playhead (any joint's, with
    /// none selected): where an onion skin's ghosts stand.
    #[must_use]
    pub fn neighbouring_keys(&self) -> [Option<f32>; 2] {
        let names: Vec<String> = match self.selected {
            Some(joint) => vec![self.rig.name(joint).to_owned()],
            None => self.document.track_names(),
        };
        let mut before: Option<f32> = None;
        let mut after: Option<f32> = None;
        for name in names {
            for t in self.key_times(&name) {
                if t < self.time - 1e-4 {
                    before = Some(before.map_or(t, |b| b.max(t)));
                } else if t > self.time + 1e-4 {
                    after = Some(after.map_or(t, |a| a.min(t)));
                }
            }
        }
        [before, after]
    }

    /// The pose's model-space transforms.
    #[must_use]
    pub fn models(&self) -> Vec<Affine3> {
        let mut models = Vec::new();
        self.rig.models(&self.pose, &mut models);
        models
    }

    /// The pose `time` seconds in, as the clip has it (no unkeyed edits): for ghosts.
    #[must_use]
    pub fn pose_at(&self, time: f32) -> LocalPose {
        let mut pose = LocalPose::default();
        self.rig.pose_at(self.document.authored(), time, &mut pose);
        pose
    }

    /// Runs one command. A command that changes the clip or the pose is one undo step.
    ///
    /// # Errors
    /// What the command could not do, the session left as it was.
    pub fn apply(&mut self, command: &EditCommand) -> Result<(), EditError> {
        self.apply_all(std::slice::from_ref(command))
    }

    /// Runs `commands` as one undo step (a drag of several keys, a gizmo's whole drag):
    /// all of them, or, where one fails, none.
    ///
    /// # Errors
    /// The first command's error; the session is as it was before the first.
    pub fn apply_all(&mut self, commands: &[EditCommand]) -> Result<(), EditError> {
        let before = self.snapshot();
        let (saved_undo, saved_redo) = (self.undo.len(), self.redo.clone());
        let (selected, pins, clipboard) = (self.selected, self.pins, self.clipboard.clone());
        let mut changed = false;
        for command in commands {
            match self.run(command) {
                Ok(edit) => changed |= edit,
                Err(error) => {
                    self.restore(before);
                    self.undo.truncate(saved_undo);
                    self.redo = saved_redo;
                    (self.selected, self.pins, self.clipboard) = (selected, pins, clipboard);
                    return Err(error);
                }
            }
        }
        if changed {
            self.undo.push(before);
            if self.undo.len() > UNDO_STEPS {
                self.undo.remove(0);
            }
            self.redo.clear();
        }
        Ok(())
    }

    /// One command; `Ok(true)` where it is an edit to undo.
    fn run(&mut self, command: &EditCommand) -> Result<bool, EditError> {
        match command {
            EditCommand::Select(name) => {
                self.selected = Some(self.joint(name)?);
                Ok(false)
            }
            EditCommand::Time(time) => {
                self.time = time.clamp(0.0, self.document.duration());
                self.posed.fill(false);
                self.resample();
                Ok(false)
            }
            EditCommand::Rotate {
                axis,
                degrees,
                space,
            } => {
                let joint = self.selected_joint()?;
                let mut unit = [0.0; 3];
                unit[*axis.min(&2)] = 1.0;
                let turn = Quat::from_axis_angle(
                    Vec3::new(unit[0], unit[1], unit[2]),
                    degrees.to_radians(),
                );
                let local = self.pose.rotations()[joint];
                let rotation = match space {
                    Space::Local => local * turn,
                    Space::World => {
                        let parent = self.parent_rotation(joint);
                        parent.conjugate() * turn * parent * local
                    }
                };
                self.set_rotation(joint, rotation.normalize());
                Ok(true)
            }
            EditCommand::SetRotation(input) => {
                let joint = self.selected_joint()?;
                let rotation = input.to_quat().ok_or_else(|| {
                    EditError::Unsupported(format!("{input:?} is not a rotation"))
                })?;
                self.set_rotation(joint, rotation);
                Ok(true)
            }
            EditCommand::Translate(delta) => {
                let joint = self.selected_joint()?;
                if !self.can_translate(joint) {
                    return Err(EditError::Unsupported(format!(
                        "joint {:?} does not translate: only a root, the hips or a joint with translation keys do",
                        self.rig.name(joint)
                    )));
                }
                let local = self
                    .parent_rotation(joint)
                    .conjugate()
                    .rotate_vector(*delta);
                self.pose.translations_mut()[joint] += local;
                self.posed[joint] = true;
                self.solve_pins();
                Ok(true)
            }
            EditCommand::Pin(side) => {
                let goal = self.rig.foot_goal(*side, &self.pose).ok_or_else(|| {
                    EditError::Missing(format!("the skeleton has no {side:?} leg to pin"))
                })?;
                self.pins[*side as usize] = Some(goal);
                Ok(false)
            }
            EditCommand::Unpin(side) => {
                self.pins[*side as usize] = None;
                Ok(false)
            }
            EditCommand::SetKey(joints) => {
                let tracks = self.document.track_names();
                let joints: Vec<usize> = match joints {
                    Joints::All => (0..self.rig.len())
                        .filter(|&j| self.posed[j] || tracks.iter().any(|n| n == self.rig.name(j)))
                        .collect(),
                    // The legs the pins solved are keyed with the joint that moved them.
                    one => std::iter::once(self.joint_of(one)?)
                        .chain(self.pinned_legs().filter(|&j| self.posed[j]))
                        .collect(),
                };
                for &joint in &joints {
                    self.key_joint(joint)?;
                }
                for joint in joints {
                    self.posed[joint] = false;
                }
                self.resample();
                Ok(true)
            }
            EditCommand::MoveKey { joints, from, to } => {
                let duration = self.document.duration();
                if !(0.0..=duration).contains(to) {
                    return Err(EditError::Unsupported(format!(
                        "{to} s is outside the clip (0 to {duration} s): set its duration first"
                    )));
                }
                for name in self.key_joints(joints, *from)? {
                    self.document.move_key(&name, *from, *to)?;
                }
                self.resample();
                Ok(true)
            }
            EditCommand::DeleteKey { joints, at } => {
                for name in self.key_joints(joints, *at)? {
                    self.document.delete_key(&name, *at)?;
                }
                self.resample();
                Ok(true)
            }
            EditCommand::Copy => {
                self.clipboard = Some(self.pose.clone());
                Ok(false)
            }
            EditCommand::Paste => {
                let pose = self
                    .clipboard
                    .clone()
                    .ok_or_else(|| EditError::Missing("nothing has been copied".into()))?;
                self.pose = pose;
                self.posed.fill(true);
                Ok(true)
            }
            EditCommand::Mirror => {
                self.pose = self.rig.mirrored(&self.pose);
                self.posed.fill(true);
                Ok(true)
            }
            EditCommand::SetInterpolation {
                joint,
                channel,
                mode,
            } => {
                self.document.set_interpolation(joint, *channel, mode)?;
                self.resample();
                Ok(true)
            }
            EditCommand::Duration(seconds) => {
                self.document.set_duration(*seconds)?;
                self.time = self.time.min(self.document.duration());
                self.resample();
                Ok(true)
            }
            EditCommand::AddMarker(name, time) => {
                self.document.add_marker(name, *time).map(|()| true)
            }
            EditCommand::MoveMarker(name, time) => {
                self.document.move_marker(name, *time).map(|()| true)
            }
            EditCommand::RenameMarker(name, to) => {
                self.document.rename_marker(name, to).map(|()| true)
            }
            EditCommand::RootMotion(joint) => self
                .document
                .set_root_motion(joint.as_deref())
                .map(|()| true),
            EditCommand::Undo => {
                let step = self
                    .undo
                    .pop()
                    .ok_or_else(|| EditError::Missing("nothing to undo".into()))?;
                self.redo.push(self.snapshot());
                self.restore(step);
                Ok(false)
            }
            EditCommand::Redo => {
                let step = self
                    .redo
                    .pop()
                    .ok_or_else(|| EditError::Missing("nothing to redo".into()))?;
                self.undo.push(self.snapshot());
                self.restore(step);
                Ok(false)
            }
            EditCommand::Save(path) => {
                let path = path.clone().unwrap_or_else(|| self.file.clone());
                self.save_to(&path)
                    .map_err(|e| EditError::Unsupported(e.to_string()))?;
                Ok(false)
            }
        }
    }

    /// Writes the text to `path` by way of a temporary file beside it, renamed over it, so
    /// a failed write leaves the old file whole; the edits stay either way.
    ///
    /// # Errors
    /// [`SaveError`] naming the path and the file system's error.
    pub fn save_to(&mut self, path: &Path) -> Result<(), SaveError> {
        let error = |source| SaveError {
            path: path.to_owned(),
            source,
        };
        let mut temporary = path.as_os_str().to_owned();
        temporary.push(format!(".saving-{}", std::process::id()));
        let temporary = PathBuf::from(temporary);
        if let Err(e) = std::fs::write(&temporary, self.document.text()) {
            let _ = std::fs::remove_file(&temporary);
            return Err(error(e));
        }
        if let Err(e) = std::fs::rename(&temporary, path) {
            let _ = std::fs::remove_file(&temporary);
            return Err(error(e));
        }
        self.saved_text = self.document.text().to_owned();
        Ok(())
    }

    fn snapshot(&self) -> Snapshot {
        Snapshot {
            text: self.document.text().to_owned(),
            time: self.time,
            pose: self.pose.clone(),
            posed: self.posed.clone(),
        }
    }

    fn restore(&mut self, step: Snapshot) {
        if step.text != self.document.text() {
            // A text the document held once reads again.
            if let Ok(document) =
                ClipDocument::parse(&step.text, self.document.path(), self.document_registry())
            {
                self.document = document;
            }
        }
        self.time = step.time;
        self.pose = step.pose;
        self.posed = step.posed;
    }

    fn document_registry(&self) -> Option<TypeRegistryArc> {
        self.document.registry().cloned()
    }

    /// The pose at the playhead from the clip, the joints posed and not keyed kept as posed.
    fn resample(&mut self) {
        let kept = self.pose.clone();
        self.rig
            .pose_at(self.document.authored(), self.time, &mut self.pose);
        for (joint, _) in self.posed.iter().enumerate().filter(|(_, posed)| **posed) {
            if let Some(transform) = kept.joint(joint) {
                self.pose.set_joint(joint, transform);
            }
        }
    }

    /// The joints of the pinned legs.
    fn pinned_legs(&self) -> impl Iterator<Item = usize> + '_ {
        LegSide::BOTH
            .into_iter()
            .filter(|&side| self.pins[side as usize].is_some())
            .filter_map(|side| self.rig.leg(side))
            .flat_map(|leg| [leg.hip, leg.knee, leg.ankle])
    }

    fn joint(&self, name: &str) -> Result<usize, EditError> {
        self.rig
            .index_of(name)
            .ok_or_else(|| EditError::Missing(format!("the skeleton has no joint {name:?}")))
    }

    fn selected_joint(&self) -> Result<usize, EditError> {
        self.selected
            .ok_or_else(|| EditError::Missing("no joint is selected".into()))
    }

    fn joint_of(&self, joints: &Joints) -> Result<usize, EditError> {
        match joints {
            Joints::Named(name) => self.joint(name),
            _ => self.selected_joint(),
        }
    }

    /// The tracks a key command at `time` takes: every one with a key there, for `all`.
    fn key_joints(&self, joints: &Joints, time: f32) -> Result<Vec<String>, EditError> {
        Ok(match joints {
            Joints::All => self
                .document
                .track_names()
                .into_iter()
                .filter(|name| self.key_times(name).iter().any(|t| (t - time).abs() < 5e-5))
                .collect(),
            one => vec![self.rig.name(self.joint_of(one)?).to_owned()],
        })
    }

    /// The model rotation of `joint`'s parent (the identity for a root).
    fn parent_rotation(&self, joint: usize) -> Quat {
        let models = self.models();
        self.rig.skeleton().parents[joint].map_or(Quat::IDENTITY, |p| models[p].rotation())
    }

    fn set_rotation(&mut self, joint: usize, rotation: Quat) {
        self.pose.rotations_mut()[joint] = rotation;
        self.posed[joint] = true;
        self.solve_pins();
    }

    /// Puts pinned feet back on their pins, the legs posed.
    fn solve_pins(&mut self) {
        if self.pins.iter().all(Option::is_none) {
            return;
        }
        if let Ok(solved) = self.rig.pin_feet(self.pins, &mut self.pose) {
            for side in LegSide::BOTH {
                if let (true, Some(leg)) = (solved[side as usize], self.rig.leg(side)) {
                    for joint in [leg.hip, leg.knee, leg.ankle] {
                        self.posed[joint] = true;
                    }
                }
            }
        }
    }

    /// Writes `joint`'s pose at the playhead as keys: its rotation, and its translation
    /// where it has translation keys or has moved from its rest.
    fn key_joint(&mut self, joint: usize) -> Result<(), EditError> {
        let name = self.rig.name(joint).to_owned();
        let rotation = self.pose.rotations()[joint];
        self.document.set_key(
            &name,
            Channel::Rotation,
            self.time,
            KeyValue::Rotation(rotation),
        )?;
        let translation = self.pose.translations()[joint];
        let rest = self.rig.skeleton().rest.translations()[joint];
        let has_channel = !self
            .document
            .key_times(&name, Channel::Translation)
            .is_empty();
        if has_channel || (translation - rest).length() > 1e-6 {
            self.document.set_key(
                &name,
                Channel::Translation,
                self.time,
                KeyValue::Vector(translation),
            )?;
        }
        Ok(())
    }
}
