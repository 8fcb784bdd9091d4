//! The editor's commands: what every button, key and gizmo drag of the editor issues, and
//! what an edit script (`--edit-script`) says, one a line.

use super::document::Channel;
use super::rig::LegSide;
use quat_anim::{EulerOrder, Quat, Vec3};
use std::path::PathBuf;

/// A rotation as typed: Euler angles in an order, an axis and angle, or a quaternion; all
/// angles in degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RotationInput {
    /// Intrinsic Euler angles (`Quat::from_euler`), degrees, in the order's letters.
    Euler(EulerOrder, [f32; 3]),
    /// Degrees about an axis (normalised).
    AxisAngle(Vec3, f32),
    /// A quaternion (w, x, y, z), normalised.
    Quat(Quat),
}

impl RotationInput {
    /// The rotation, `None` for a zero axis or quaternion or a number that is not finite.
    #[must_use]
    pub fn to_quat(self) -> Option<Quat> {
        let q = match self {
            Self::Euler(order, [a, b, c]) => {
                Quat::from_euler(order, a.to_radians(), b.to_radians(), c.to_radians())
            }
            Self::AxisAngle(axis, degrees) => {
                Quat::from_axis_angle(axis.try_normalize()?, degrees.to_radians())
            }
            Self::Quat(q) => q.try_normalize()?,
        };
        q.to_array().iter().all(|c| c.is_finite()).then_some(q)
    }
}

/// Which frame a rotation's axis is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Space {
    /// The joint's own axes (after its rotation).
    #[default]
    Local,
    /// The model's axes.
    World,
}

/// Which joints a key command takes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Joints {
    /// The selected joint.
    Selected,
    /// Every joint with a track (for keys) or of the skeleton (for posing).
    All,
    /// The joint called this.
    Named(String),
}

/// One edit, as the UI issues it and a script line says it.
#[derive(Clone, Debug, PartialEq)]
pub enum EditCommand {
    /// `select <joint>`: the joint the posing commands act on.
    Select(String),
    /// `time <seconds>`: moves the playhead (posed joints not keyed are let go).
    Time(f32),
    /// `rotate <x|y|z> <degrees> [local|world]`: turns the selected joint.
    Rotate {
        /// The axis: 0 x, 1 y, 2 z.
        axis: usize,
        /// Degrees, counter-clockwise looking down the axis.
        degrees: f32,
        /// Whose axes.
        space: Space,
    },
    /// `set-rotation euler <ORDER> a b c | axis-angle x y z degrees | quat w x y z`: the
    /// selected joint's local rotation.
    SetRotation(RotationInput),
    /// `translate <dx> <dy> <dz>`: moves the selected joint (a root or the hips) in model
    /// space, metres.
    Translate(Vec3),
    /// `pin <left|right>`: holds the foot where it is now while the body is posed.
    Pin(LegSide),
    /// `unpin <left|right>`.
    Unpin(LegSide),
    /// `set-key [all|<joint>]`: keys the pose at the playhead, for the selected joint (the
    /// default) or every posed or tracked joint.
    SetKey(Joints),
    /// `move-key <joint|all> <from> <to>`: moves keys in time.
    MoveKey {
        /// Whose keys.
        joints: Joints,
        /// The keys' time.
        from: f32,
        /// Where they go.
        to: f32,
    },
    /// `delete-key <joint|all> <time>`.
    DeleteKey {
        /// Whose keys.
        joints: Joints,
        /// The keys' time.
        at: f32,
    },
    /// `copy`: the pose at the playhead.
    Copy,
    /// `paste`: the copied pose, every joint posed.
    Paste,
    /// `mirror`: the pose at the playhead mirrored left↔right, every joint posed.
    Mirror,
    /// `set-interpolation <joint> <mode> [rotation|translation|scale]`.
    SetInterpolation {
        /// The track's joint.
        joint: String,
        /// Which channel (rotation by default).
        channel: Channel,
        /// `Step`, `Nlerp`, `Slerp`, `FastSlerp`, `Squad`; `Linear` or `Step` for vectors.
        mode: String,
    },
    /// `duration <seconds>`.
    Duration(f32),
    /// `add-marker <name> <time>`.
    AddMarker(String, f32),
    /// `move-marker <name> <time>`.
    MoveMarker(String, f32),
    /// `rename-marker <name> <new-name>`.
    RenameMarker(String, String),
    /// `root-motion <joint|none>`.
    RootMotion(Option<String>),
    /// `undo`.
    Undo,
    /// `redo`.
    Redo,
    /// `save [path]`: to the given path, or the one the clip was opened from (or `--save`).
    Save(Option<PathBuf>),
}

/// Why a script line is not a command.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct CommandError(pub String);

impl EditCommand {
    /// Reads one script line; `Ok(None)` for a blank line or a `#` comment.
    ///
    /// # Errors
    /// [`CommandError`] naming the unknown command or the argument that does not read.
    pub fn parse(line: &str) -> Result<Option<Self>, CommandError> {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            return Ok(None);
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        let (name, args) = (words[0], &words[1..]);
        let number = |i: usize| -> Result<f32, CommandError> {
            let word = args
                .get(i)
                .ok_or_else(|| CommandError(format!("`{name}` needs argument {}", i + 1)))?;
            word.parse::<f32>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| CommandError(format!("`{name}`: {word:?} is not a number")))
        };
        let word = |i: usize| -> Result<String, CommandError> {
            args.get(i)
                .map(|w| (*w).to_owned())
                .ok_or_else(|| CommandError(format!("`{name}` needs argument {}", i + 1)))
        };
        let joints = |i: usize| -> Result<Joints, CommandError> {
            Ok(match word(i)?.as_str() {
                "all" => Joints::All,
                "selected" => Joints::Selected,
                other => Joints::Named(other.to_owned()),
            })
        };
        let side = |i: usize| -> Result<LegSide, CommandError> {
            match word(i)?.as_str() {
                "left" => Ok(LegSide::Left),
                "right" => Ok(LegSide::Right),
                other => Err(CommandError(format!(
                    "`{name}`: {other:?} is not left or right"
                ))),
            }
        };
        let command = match name {
            "select" => Self::Select(word(0)?),
            "time" => Self::Time(number(0)?),
            "rotate" => {
                let axis = match word(0)?.as_str() {
                    "x" => 0,
                    "y" => 1,
                    "z" => 2,
                    other => {
                        return Err(CommandError(format!(
                            "`rotate`: {other:?} is not x, y or z"
                        )));
                    }
                };
                let space = match args.get(2).copied() {
                    None | Some("local") => Space::Local,
                    Some("world") => Space::World,
                    Some(other) => {
                        return Err(CommandError(format!(
                            "`rotate`: {other:?} is not local or world"
                        )));
                    }
                };
                Self::Rotate {
                    axis,
                    degrees: number(1)?,
                    space,
                }
            }
            "set-rotation" => Self::SetRotation(match word(0)?.as_str() {
                "euler" => {
                    let order = ron::from_str::<EulerOrder>(&word(1)?).map_err(|_| {
                        CommandError(format!(
                            "`set-rotation`: {:?} is not an Euler order (XYZ … ZYX)",
                            args[1]
                        ))
                    })?;
                    RotationInput::Euler(order, [number(2)?, number(3)?, number(4)?])
                }
                "axis-angle" => RotationInput::AxisAngle(
                    Vec3::new(number(1)?, number(2)?, number(3)?),
                    number(4)?,
                ),
                "quat" => {
                    RotationInput::Quat(Quat::new(number(1)?, number(2)?, number(3)?, number(4)?))
                }
                other => {
                    return Err(CommandError(format!(
                        "`set-rotation`: {other:?} is not euler, axis-angle or quat"
                    )));
                }
            }),
            "translate" => Self::Translate(Vec3::new(number(0)?, number(1)?, number(2)?)),
            "pin" => Self::Pin(side(0)?),
            "unpin" => Self::Unpin(side(0)?),
            "set-key" => Self::SetKey(if args.is_empty() {
                Joints::Selected
            } else {
                joints(0)?
            }),
            "move-key" => Self::MoveKey {
                joints: joints(0)?,
                from: number(1)?,
                to: number(2)?,
            },
            "delete-key" => Self::DeleteKey {
                joints: joints(0)?,
                at: number(1)?,
            },
            "copy" => Self::Copy,
            "paste" => Self::Paste,
            "mirror" => Self::Mirror,
            "set-interpolation" => Self::SetInterpolation {
                joint: word(0)?,
                mode: word(1)?,
                channel: match args.get(2).copied() {
                    None | Some("rotation") => Channel::Rotation,
                    Some("translation") => Channel::Translation,
                    Some("scale") => Channel::Scale,
                    Some(other) => {
                        return Err(CommandError(format!(
                            "`set-interpolation`: {other:?} is not rotation, translation or scale"
                        )));
                    }
                },
            },
            "duration" => Self::Duration(number(0)?),
            "add-marker" => Self::AddMarker(word(0)?, number(1)?),
            "move-marker" => Self::MoveMarker(word(0)?, number(1)?),
            "rename-marker" => Self::RenameMarker(word(0)?, word(1)?),
            "root-motion" => Self::RootMotion(match word(0)?.as_str() {
                "none" => None,
                joint => Some(joint.to_owned()),
            }),
            "undo" => Self::Undo,
            "redo" => Self::Redo,
            "save" => Self::Save(args.first().map(PathBuf::from)),
            other => return Err(CommandError(format!("unknown command `{other}`"))),
        };
        let wanted = match &command {
            Self::Rotate { .. } | Self::SetInterpolation { .. } => 3,
            Self::SetRotation(_) => 5,
            Self::Translate(_) | Self::MoveKey { .. } => 3,
            Self::DeleteKey { .. }
            | Self::AddMarker(..)
            | Self::MoveMarker(..)
            | Self::RenameMarker(..) => 2,
            Self::Select(_)
            | Self::Time(_)
            | Self::Pin(_)
            | Self::Unpin(_)
            | Self::SetKey(_)
            | Self::Duration(_)
            | Self::RootMotion(_)
            | Self::Save(_) => 1,
            Self::Copy | Self::Paste | Self::Mirror | Self::Undo | Self::Redo => 0,
        };
        if args.len() > wanted {
            return Err(CommandError(format!(
                "`{name}` takes at most {wanted} arguments"
            )));
        }
        Ok(Some(command))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_lines_read_as_commands() {
        assert_eq!(EditCommand::parse("  # a comment").unwrap(), None);
        assert_eq!(
            EditCommand::parse("rotate z 15 world").unwrap(),
            Some(EditCommand::Rotate {
                axis: 2,
                degrees: 15.0,
                space: Space::World
            })
        );
        assert_eq!(
            EditCommand::parse("set-key all").unwrap(),
            Some(EditCommand::SetKey(Joints::All))
        );
        assert_eq!(
            EditCommand::parse("move-key l_thigh 0.25 0.3").unwrap(),
            Some(EditCommand::MoveKey {
                joints: Joints::Named("l_thigh".into()),
                from: 0.25,
                to: 0.3
            })
        );
        assert!(matches!(
            EditCommand::parse("set-rotation euler ZYX 0 10 20").unwrap(),
            Some(EditCommand::SetRotation(RotationInput::Euler(
                EulerOrder::ZYX,
                [0.0, 10.0, 20.0]
            )))
        ));
    }

    #[test]
    fn bad_lines_say_why() {
        let error = |line| EditCommand::parse(line).unwrap_err().0;
        assert!(error("spin x 1").contains("unknown command `spin`"));
        assert!(error("rotate w 1").contains("\"w\" is not x, y or z"));
        assert!(error("time soon").contains("\"soon\" is not a number"));
        assert!(error("time NaN").contains("is not a number"));
        assert!(error("undo now").contains("at most 0"));
        assert!(error("pin middle").contains("not left or right"));
    }

    #[test]
    fn typed_rotations_agree() {
        let euler = RotationInput::Euler(EulerOrder::ZYX, [0.0, 0.0, 90.0])
            .to_quat()
            .unwrap();
        let axis = RotationInput::AxisAngle(Vec3::X, 90.0).to_quat().unwrap();
        let quat = RotationInput::Quat(Quat::new(1.0, 1.0, 0.0, 0.0))
            .to_quat()
            .unwrap();
        assert!(euler.angle_between(axis) < 1e-6);
        assert!(quat.angle_between(axis) < 1e-6);
        assert_eq!(RotationInput::AxisAngle(Vec3::ZERO, 1.0).to_quat(), None);
    }
}
