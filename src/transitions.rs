//! Transitions measured on real motion (issue 25): a cut, a crossfade and an inertialization
//! ([`quat_anim::pose::Inertialization`]) from one clip to another of the walking actor,
//! played frame by frame with quat-anim's jobs alone (sample, blend, inertialize, local to
//! model), root motion carrying the root, and the joints' world positions recorded, so the
//! three can be compared: how much a joint's velocity changes across the switch, how hard
//! joints accelerate during the transition, and how far a foot planted at the switch slides.

use bevy_quat_anim::KeyframeClip;
use bevy_quat_anim::quat_anim::pose::{
    self, Affine3, BlendLayer, Inertialization, JointTransform, LocalPose,
};
use bevy_quat_anim::quat_anim::state_machine::{Curve, TransitionMode};
use bevy_quat_anim::quat_anim::{Quat, Skeleton, Vec3};

/// Every mode, in the order the figures list them: the cut, the crossfade, the
/// inertialization.
pub const MODES: [TransitionMode; 3] = [
    TransitionMode::Cut,
    TransitionMode::Crossfade,
    TransitionMode::Inertialize,
];

/// A clip as a transition plays it: looping (wrapping its time) or once (holding its end).
#[derive(Clone, Copy, Debug)]
pub struct Playing<'a> {
    /// The clip.
    pub clip: &'a KeyframeClip,
    /// Whether it loops.
    pub looping: bool,
}

impl<'a> Playing<'a> {
    /// `clip`, looping.
    #[must_use]
    pub fn looping(clip: &'a KeyframeClip) -> Self {
        Self {
            clip,
            looping: true,
        }
    }

    /// `clip`, played once (held at its end).
    #[must_use]
    pub fn once(clip: &'a KeyframeClip) -> Self {
        Self {
            clip,
            looping: false,
        }
    }

    fn time(&self, t: f32) -> f32 {
        let d = self.clip.duration().max(1e-6);
        if self.looping {
            t.rem_euclid(d)
        } else {
            t.clamp(0.0, d)
        }
    }

    /// The clip's pose at `t` into `out` (rest where it has no track).
    fn sample(&self, skeleton: &Skeleton, t: f32, out: &mut LocalPose) {
        let t = self.time(t);
        let (rotations, translations, _) = out.columns_mut();
        for (i, name) in skeleton.names.iter().enumerate() {
            let rest = skeleton.rest.joint(i).unwrap_or_default();
            let track = self.clip.track(name);
            rotations[i] = track.map_or(rest.rotation, |k| k.rotation.sample(t));
            translations[i] = track
                .and_then(|k| k.translation.as_ref())
                .map_or(rest.translation, |tr| tr.sample(t));
        }
    }

    /// The root's move over the clip time from `t` to `t + dt`: nothing once a clip played
    /// once has ended.
    fn root_move(&self, t: f32, dt: f32) -> (Vec3, f32) {
        let covered = if self.looping {
            dt
        } else {
            self.time(t + dt) - self.time(t)
        };
        let delta = self.clip.root_delta(covered);
        (delta.translation, delta.yaw)
    }
}

/// One transition to measure: `from` played from `from_start` for `before` seconds, then
/// `to` from `to_start` by `mode` over `duration`, then `after` seconds in all past the
/// switch, at `fps` frames a second.
#[derive(Clone, Copy, Debug)]
pub struct Transition<'a> {
    /// The clip left.
    pub from: Playing<'a>,
    /// Where in it the run starts, seconds.
    pub from_start: f32,
    /// How long it plays before the switch.
    pub before: f32,
    /// The clip entered.
    pub to: Playing<'a>,
    /// Where in it the transition enters, seconds.
    pub to_start: f32,
    /// How.
    pub mode: TransitionMode,
    /// Over how long (a cut ignores it).
    pub duration: f32,
    /// How long the run goes on past the switch.
    pub after: f32,
    /// Frames a second.
    pub fps: f32,
}

/// Plays `transition` and returns each frame's joints' world positions, and the index of the
/// switch frame (the first frame of the clip entered).
///
/// # Panics
/// When the skeleton's parents do not come before their joints (a skeleton file guarantees it).
#[must_use]
pub fn play(skeleton: &Skeleton, transition: &Transition) -> (Vec<Vec<Vec3>>, usize) {
    let n = skeleton.names.len();
    let dt = 1.0 / transition.fps;
    let frames_before = (transition.before * transition.fps).round() as usize;
    let frames_after = (transition.after * transition.fps).round() as usize;
    let (from, to, entered) = (transition.from, transition.to, transition.to_start);
    let (mut a, mut b, mut out) = (
        LocalPose::identity(n),
        LocalPose::identity(n),
        LocalPose::identity(n),
    );
    let (mut source, mut source_before) = (LocalPose::identity(n), LocalPose::identity(n));
    let (mut target, mut target_before) = (LocalPose::identity(n), LocalPose::identity(n));
    let mut inertia = Inertialization::new(n);
    let mut model = vec![Affine3::IDENTITY; n];
    let (mut root_at, mut heading) = (Vec3::ZERO, 0.0f32);
    let mut positions = Vec::with_capacity(frames_before + frames_after + 1);
    for frame in 0..=frames_before + frames_after {
        let since = (frame as f32 - frames_before as f32) * dt;
        let from_time = transition.from_start + frame as f32 * dt;
        // The root's move over the frame just ended, by the clips playing in it.
        let (step, turn) = if frame == 0 {
            (Vec3::ZERO, 0.0)
        } else if since <= 0.0 {
            from.root_move(from_time - dt, dt)
        } else {
            let moved = to.root_move(entered + since - dt, dt);
            match transition.mode {
                TransitionMode::Crossfade if since - dt < transition.duration => {
                    let w = Curve::SmoothStep.weight((since - dt) / transition.duration);
                    let left = from.root_move(from_time - dt, dt);
                    (
                        left.0 * (1.0 - w) + moved.0 * w,
                        left.1 * (1.0 - w) + moved.1 * w,
                    )
                }
                _ => moved,
            }
        };
        root_at += Quat::from_axis_angle(Vec3::Y, heading).rotate_vector(step);
        heading += turn;
        if since < 0.0 {
            from.sample(skeleton, from_time, &mut out);
        } else {
            match transition.mode {
                TransitionMode::Cut => to.sample(skeleton, entered + since, &mut out),
                TransitionMode::Crossfade => {
                    let w = Curve::SmoothStep.weight(since / transition.duration.max(1e-6));
                    from.sample(skeleton, from_time, &mut a);
                    to.sample(skeleton, entered + since, &mut b);
                    let layers = [BlendLayer::new(&a, 1.0 - w), BlendLayer::new(&b, w)];
                    pose::blend(&layers, &[], &skeleton.rest, 0.0, &mut out)
                        .expect("poses sized for the skeleton");
                }
                TransitionMode::Inertialize => {
                    if since == 0.0 {
                        // Both clips at the switch and a fixed step before it, so the
                        // offsets and their rates are the same at any frame rate.
                        from.sample(skeleton, from_time, &mut source);
                        from.sample(
                            skeleton,
                            from_time - Inertialization::RATE_STEP,
                            &mut source_before,
                        );
                        to.sample(skeleton, entered, &mut target);
                        to.sample(
                            skeleton,
                            entered - Inertialization::RATE_STEP,
                            &mut target_before,
                        );
                        inertia
                            .start(
                                (&source, &source_before),
                                (&target, &target_before),
                                Inertialization::RATE_STEP,
                                transition.duration,
                            )
                            .expect("poses sized for the skeleton");
                    }
                    to.sample(skeleton, entered + since, &mut b);
                    inertia
                        .apply(since, &b, &mut out)
                        .expect("poses sized for the skeleton");
                }
            }
        }
        let root = Affine3::from_joint(&JointTransform {
            rotation: Quat::from_axis_angle(Vec3::Y, heading),
            translation: root_at,
            scale: Vec3::ONE,
        });
        pose::local_to_model(&out, &skeleton.parents, &root, &mut model)
            .expect("a skeleton file's parents come first");
        positions.push(model.iter().map(|m| m.translation).collect());
    }
    (positions, frames_before)
}

/// What a transition did to the motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Figures {
    /// The largest change of a joint's world velocity from the frame before the switch to
    /// the switch frame, m/s.
    pub velocity_jump: f32,
    /// The largest joint acceleration from the switch to `duration` after it, m/s².
    pub peak_acceleration: f32,
    /// How far the foot that was planted at the switch (of `feet`, the slowest on the frame
    /// before it) slides over the ground while it stays down (within 3 cm of its height at
    /// the switch) in the transition's duration, m.
    pub stance_slide: f32,
}

/// The figures of a run of [`play`]: `positions`, its `switch` frame, at `fps`, over the
/// transition's `duration`, the feet being the joints `feet`.
#[must_use]
pub fn figures(
    positions: &[Vec<Vec3>],
    switch: usize,
    fps: f32,
    duration: f32,
    feet: &[usize],
) -> Figures {
    let velocity =
        |frame: usize, joint: usize| (positions[frame][joint] - positions[frame - 1][joint]) * fps;
    let joints = positions[0].len();
    let velocity_jump = (0..joints)
        .map(|j| (velocity(switch, j) - velocity(switch - 1, j)).length())
        .fold(0.0, f32::max);
    let end = (switch + (duration * fps).ceil() as usize).min(positions.len() - 1);
    let mut peak_acceleration = 0.0f32;
    for frame in switch.max(2)..=end {
        for j in 0..joints {
            let a = (velocity(frame, j) - velocity(frame - 1, j)).length() * fps;
            peak_acceleration = peak_acceleration.max(a);
        }
    }
    let speed = |foot: usize| velocity(switch - 1, foot).length();
    let planted = feet
        .iter()
        .copied()
        .min_by(|&a, &b| speed(a).total_cmp(&speed(b)));
    let stance_slide = planted.map_or(0.0, |foot| {
        let at = positions[switch - 1][foot];
        let ground = |p: Vec3| Vec3::new(p.x - at.x, 0.0, p.z - at.z).length();
        (switch..=end)
            .map(|f| positions[f][foot])
            .take_while(|p| p.y < at.y + 0.03)
            .map(ground)
            .fold(0.0, f32::max)
    });
    Figures {
        velocity_jump,
        peak_acceleration,
        stance_slide,
    }
}

/// The figures of one transition by each mode, in [`MODES`]' order (cut, crossfade,
/// inertialize), on one line under `name`: the velocity changes (and, for the crossfade and
/// the inertialization, as a share of the cut's), the peak accelerations and the stance
/// slides, as the tests print them for the README's tables.
#[must_use]
pub fn figures_line(name: &str, [cut, fade, inertial]: &[Figures; 3]) -> String {
    let share = |f: &Figures| 100.0 * f.velocity_jump / cut.velocity_jump;
    format!(
        "{name}: velocity change {:.2} / {:.3} ({:.1} %) / {:.3} ({:.1} %) m/s; peak acceleration \
         {:.0} / {:.0} / {:.0} m/s²; stance slide {:.1} / {:.1} / {:.1} mm",
        cut.velocity_jump,
        fade.velocity_jump,
        share(fade),
        inertial.velocity_jump,
        share(inertial),
        cut.peak_acceleration,
        fade.peak_acceleration,
        inertial.peak_acceleration,
        1e3 * cut.stance_slide,
        1e3 * fade.stance_slide,
        1e3 * inertial.stance_slide,
    )
}
