//! The walking actor's clips, authored from a gait model and written as `*.qanim.ron` in
//! degrees.
//!
//! Hand-typed angles cannot keep a planted foot still: the hip, knee and ankle must turn
//! together so that the ankle stays put while the body passes over it. So the walk is authored
//! the way an animator with IK would: the model says where each foot and the pelvis are at
//! each moment of the cycle (heel strike, foot flat, heel off, toe off, swing), two-bone IK
//! turns that into hip, knee and ankle rotations, arms and spine follow simple swings, and
//! every joint's local rotation is written as Euler angles in degrees.
//! `cargo run --example author_clips` rewrites `assets/clips/{walk,idle}.qanim.ron`.

use bevy_quat_anim::SkeletonDesc;
use bevy_quat_anim::quat_anim::{DMat3, DQuat, DVec3, EulerOrder};
use std::f64::consts::PI;
use std::fmt::Write as _;

/// The walk: one cycle (two steps) of `PERIOD` seconds covering `STRIDE` metres.
pub const PERIOD: f64 = WALK.period;
/// Metres the actor advances per walk cycle.
pub const STRIDE: f64 = WALK.stride;
/// Keys per cycle (the file has one more: the last equals the first, closing the loop).
pub const KEYS: usize = 32;
/// Fractions of a leg's walk cycle: heel strike at 0, foot flat from `FOOT_FLAT` to
/// `HEEL_OFF` (the ankle does not move), toe off at `TOE_OFF`, then swing.
pub const FOOT_FLAT: f64 = WALK.foot_flat;
/// See [`FOOT_FLAT`].
pub const HEEL_OFF: f64 = WALK.heel_off;
/// See [`FOOT_FLAT`].
pub const TOE_OFF: f64 = WALK.toe_off;
/// The heel and toe contact points in the foot's frame, from the ankle (metres).
pub const HEEL: [f64; 3] = [-0.06, -0.07, 0.0];
/// See [`HEEL`].
pub const TOE: [f64; 3] = [0.16, -0.07, 0.0];

/// A gait: the timing of each leg's cycle and how the body carries itself. The walk and
/// the run are two of them, written by the same model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gait {
    /// Seconds per cycle (two steps).
    pub period: f64,
    /// Metres per cycle.
    pub stride: f64,
    /// Fraction of a leg's cycle when the foot lies flat after heel strike.
    pub foot_flat: f64,
    /// When the heel lifts (the foot rolls over the toe).
    pub heel_off: f64,
    /// When the toe leaves the ground (then swing to the next heel strike at 1).
    pub toe_off: f64,
    /// When, in stance, the flat foot's ankle is under the hip.
    pub mid_stance: f64,
    /// The foot's pitch at heel strike (degrees, toe up) and at toe-off.
    pub pitch: (f64, f64),
    /// How high the swinging foot lifts above its straight path (metres).
    pub clearance: f64,
    /// The pelvis' mean height, its bob (metres) and when in the cycle it is lowest.
    pub pelvis: (f64, f64, f64),
    /// The trunk's forward lean (degrees).
    pub lean: f64,
    /// The arms' swing amplitude and the elbows' mean bend (degrees).
    pub arms: (f64, f64),
}

/// The walk: 1 m in 1 s, the feet flat from 5 % to 40 % of each leg's cycle.
pub const WALK: Gait = Gait {
    period: 1.0,
    stride: 1.0,
    foot_flat: 0.05,
    heel_off: 0.40,
    toe_off: 0.62,
    mid_stance: 0.3,
    pitch: (8.0, -35.0),
    clearance: 0.05,
    pelvis: (1.010, 0.012, 0.0),
    lean: 2.0,
    arms: (18.0, 23.0),
};

/// The run: 3 m/s (1.98 m in 0.66 s), each foot on the ground a third of its cycle, both off
/// it between a toe-off and the other foot's strike; lower, leaning, arms bent.
pub const RUN: Gait = Gait {
    period: 0.66,
    stride: 1.98,
    foot_flat: 0.03,
    heel_off: 0.20,
    toe_off: 0.32,
    mid_stance: 0.12,
    pitch: (4.0, -30.0),
    clearance: 0.16,
    pelvis: (0.955, 0.025, 0.12),
    lean: 8.0,
    arms: (28.0, 80.0),
};

impl Gait {
    /// Metres per second.
    #[must_use]
    pub fn speed(&self) -> f64 {
        self.stride / self.period
    }
}

fn v3(a: [f64; 3]) -> DVec3 {
    DVec3::from_array(a)
}

fn about(axis: DVec3, degrees: f64) -> DQuat {
    DQuat::from_axis_angle(axis, degrees.to_radians())
}

fn smooth(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// The rotation whose local +Y is `y` and local +Z is `z` (made perpendicular to `y`).
fn frame(y: DVec3, z: DVec3) -> DQuat {
    let z = (z - y * y.dot(z)).normalize();
    let x = y.cross(z);
    DQuat::from_rotation_matrix(&DMat3::from_cols(x, y, z))
}

/// The skeleton's joints as the model needs them.
struct Rig {
    names: Vec<String>,
    offsets: Vec<DVec3>,
}

impl Rig {
    fn new(desc: &SkeletonDesc) -> Self {
        let names = desc.joints.iter().map(|j| j.name.clone()).collect();
        let offsets = desc
            .joints
            .iter()
            .map(|j| DVec3::new(j.offset.0 as f64, j.offset.1 as f64, j.offset.2 as f64))
            .collect();
        Self { names, offsets }
    }

    fn index(&self, name: &str) -> usize {
        self.names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("the rig needs a joint {name:?}"))
    }

    fn offset(&self, name: &str) -> DVec3 {
        self.offsets[self.index(name)]
    }
}

/// Where a foot is: ankle position and pitch (degrees, toe up positive), in the walking frame
/// (the actor's root moving at `STRIDE / PERIOD` along +X).
#[derive(Clone, Copy)]
struct FootState {
    ankle: DVec3,
    pitch: f64,
}

/// The foot of a leg whose cycle starts `phase_offset` into the gait, at time `t`, in the
/// actor's root frame (which moves with the root).
fn foot(gait: &Gait, t: f64, phase_offset: f64, side: f64) -> FootState {
    let speed = gait.speed();
    let cycle = t / gait.period + phase_offset;
    let phase = cycle - cycle.floor();
    let start = t - phase * gait.period;
    // The flat-foot ankle is under the hip at mid-stance.
    let planted = speed * (start + gait.mid_stance * gait.period) - speed * t;
    let (strike_pitch, toe_off_pitch) = gait.pitch;
    let state = |phase: f64, planted: f64| -> FootState {
        let z = side * 0.09;
        let flat = DVec3::new(planted, -HEEL[1], z);
        let pivot = |point: [f64; 3], pitch: f64| {
            let p = flat + v3(point);
            FootState {
                ankle: p + about(DVec3::Z, pitch).rotate_vector(-v3(point)),
                pitch,
            }
        };
        if phase < gait.foot_flat {
            pivot(HEEL, strike_pitch * (1.0 - smooth(phase / gait.foot_flat)))
        } else if phase < gait.heel_off {
            FootState {
                ankle: flat,
                pitch: 0.0,
            }
        } else {
            pivot(
                TOE,
                toe_off_pitch * smooth((phase - gait.heel_off) / (gait.toe_off - gait.heel_off)),
            )
        }
    };
    if phase < gait.toe_off {
        return state(phase, planted);
    }
    let s = (phase - gait.toe_off) / (1.0 - gait.toe_off);
    let from = state(gait.toe_off - 1e-9, planted);
    let to = state(0.0, planted + gait.stride);
    let ease = smooth(s);
    let ankle = DVec3::new(
        from.ankle.x + (to.ankle.x - from.ankle.x) * ease,
        from.ankle.y + (to.ankle.y - from.ankle.y) * s + gait.clearance * (PI * s).sin(),
        from.ankle.z,
    );
    FootState {
        ankle,
        pitch: from.pitch + (to.pitch - from.pitch) * ease,
    }
}

/// Two-bone IK: the world rotations of thigh and shin that put the ankle at `ankle` from a
/// hip at `hip`, the knee bending towards `forward`. Returns them and how far the target was
/// out of reach (0 when reached).
fn leg_ik(hip: DVec3, ankle: DVec3, forward: DVec3, thigh: f64, shin: f64) -> (DQuat, DQuat, f64) {
    let d = ankle - hip;
    let reach = d.length();
    let r = reach.min(0.9999 * (thigh + shin));
    let dir = d * (1.0 / reach);
    let bend = (forward - dir * forward.dot(dir)).normalize();
    let cos_a = ((thigh * thigh + r * r - shin * shin) / (2.0 * thigh * r)).clamp(-1.0, 1.0);
    let a = cos_a.acos();
    let knee = hip + (dir * a.cos() + bend * a.sin()) * thigh;
    let thigh_dir = (knee - hip) * (1.0 / thigh);
    let shin_dir = (hip + dir * r - knee).normalize();
    let hinge = dir.cross(bend).normalize();
    (frame(-thigh_dir, hinge), frame(-shin_dir, hinge), reach - r)
}

/// One pose: every joint's local rotation and the pelvis translation.
struct Pose {
    local: Vec<DQuat>,
    pelvis: DVec3,
}

/// The gait's pose at time `t`; also returns the worst IK miss (metres).
fn gait_pose(gait: &Gait, rig: &Rig, t: f64) -> (Pose, f64) {
    let w = 2.0 * PI * t / gait.period;
    let mut local = vec![DQuat::IDENTITY; rig.names.len()];
    // Pelvis: lowest twice a cycle (at the heel strikes of a walk, mid-stance of a run),
    // rotating forward with the swinging leg, dropping on the swing side, swaying over the
    // stance leg.
    let (height, bob, lowest) = gait.pelvis;
    let pelvis = DVec3::new(
        0.0,
        height - bob * (2.0 * (w - 2.0 * PI * lowest)).cos(),
        -0.02 * (w - 0.1 * PI).sin(),
    );
    let yaw = -4.0 * w.cos();
    let roll = 3.0 * (w - 0.1 * PI).sin();
    let pelvis_rot = about(DVec3::Y, yaw) * about(DVec3::X, roll);
    local[rig.index("pelvis")] = pelvis_rot;
    // Spine and chest turn against the pelvis; the head stays level and facing forward.
    let spine = about(DVec3::Y, 2.0 * w.cos()) * about(DVec3::Z, -gait.lean);
    let chest = about(DVec3::Y, 4.0 * w.cos()) * about(DVec3::X, -roll * 0.5);
    local[rig.index("spine")] = spine;
    local[rig.index("chest")] = chest;
    let neck = about(DVec3::Z, 3.0);
    local[rig.index("neck")] = neck;
    local[rig.index("head")] = (pelvis_rot * spine * chest * neck).conjugate();
    // Arms swing against the legs: the left arm forward when the right leg is.
    let (arm_swing, elbow_bend) = gait.arms;
    for (side, sign, phase) in [("l", -1.0, 0.0), ("r", 1.0, PI)] {
        let swing = -arm_swing * (w + phase).cos() + 2.0;
        local[rig.index(&format!("{side}_upper_arm"))] =
            about(DVec3::X, -sign * 6.0) * about(DVec3::Z, swing);
        let elbow = elbow_bend - 8.0 * (w + phase).cos();
        local[rig.index(&format!("{side}_forearm"))] = about(DVec3::Z, elbow);
        local[rig.index(&format!("{side}_hand"))] = about(DVec3::Z, 5.0);
    }
    // Legs by IK onto the feet of the gait model.
    let mut worst = 0.0f64;
    let forward = pelvis_rot.rotate_vector(DVec3::X);
    for (side, sign, offset) in [("l", -1.0, 0.0), ("r", 1.0, 0.5)] {
        let hip = pelvis + pelvis_rot.rotate_vector(rig.offset(&format!("{side}_thigh")));
        let f = foot(gait, t, offset, sign);
        let thigh_len = -rig.offset(&format!("{side}_shin")).y;
        let shin_len = -rig.offset(&format!("{side}_foot")).y;
        let (thigh_world, shin_world, miss) = leg_ik(hip, f.ankle, forward, thigh_len, shin_len);
        worst = worst.max(miss);
        local[rig.index(&format!("{side}_thigh"))] = pelvis_rot.conjugate() * thigh_world;
        local[rig.index(&format!("{side}_shin"))] = thigh_world.conjugate() * shin_world;
        local[rig.index(&format!("{side}_foot"))] =
            shin_world.conjugate() * about(DVec3::Z, f.pitch);
    }
    (Pose { local, pelvis }, worst)
}

/// Standing at ease: breathing, a slow weight shift, feet planted under the hips.
fn idle_pose(rig: &Rig, t: f64, period: f64) -> Pose {
    let w = 2.0 * PI * t / period;
    let mut local = vec![DQuat::IDENTITY; rig.names.len()];
    let pelvis = DVec3::new(0.0, 1.02 - 0.004 * (2.0 * w).cos(), 0.015 * w.sin());
    let pelvis_rot = about(DVec3::X, 1.0 * w.sin());
    local[rig.index("pelvis")] = pelvis_rot;
    let spine = about(DVec3::Z, -1.5 - 1.0 * (2.0 * w).sin());
    let chest = about(DVec3::Z, 1.0 * (2.0 * w).sin()) * about(DVec3::X, -0.8 * w.sin());
    local[rig.index("spine")] = spine;
    local[rig.index("chest")] = chest;
    local[rig.index("neck")] = about(DVec3::Z, 2.0);
    local[rig.index("head")] =
        (pelvis_rot * spine * chest).conjugate() * about(DVec3::Y, 10.0 * w.sin());
    for (side, sign) in [("l", -1.0), ("r", 1.0)] {
        local[rig.index(&format!("{side}_upper_arm"))] =
            about(DVec3::X, -sign * (7.0 + 1.0 * (2.0 * w).sin())) * about(DVec3::Z, 3.0);
        local[rig.index(&format!("{side}_forearm"))] = about(DVec3::Z, 12.0);
    }
    let forward = pelvis_rot.rotate_vector(DVec3::X);
    for (side, sign) in [("l", -1.0), ("r", 1.0)] {
        let hip = pelvis + pelvis_rot.rotate_vector(rig.offset(&format!("{side}_thigh")));
        let ankle = DVec3::new(0.0, -HEEL[1], sign * 0.11);
        let (thigh_world, shin_world, _) = leg_ik(
            hip,
            ankle,
            forward,
            -rig.offset(&format!("{side}_shin")).y,
            -rig.offset(&format!("{side}_foot")).y,
        );
        local[rig.index(&format!("{side}_thigh"))] = pelvis_rot.conjugate() * thigh_world;
        local[rig.index(&format!("{side}_shin"))] = thigh_world.conjugate() * shin_world;
        local[rig.index(&format!("{side}_foot"))] = shin_world.conjugate();
    }
    Pose { local, pelvis }
}

/// The jump's moments, seconds into its clip: the knees bend from the walk's height into a
/// crouch until `crouch`, the legs push (heels off, then the toes) until `take_off`, the body
/// flies until `land`, and the knees absorb the landing until `absorbed`, then straighten
/// to the walk's height by `duration`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JumpTimes {
    /// The crouch's lowest point.
    pub crouch: f64,
    /// The toes leave the ground.
    pub take_off: f64,
    /// The feet touch down, flat.
    pub land: f64,
    /// The knees' deepest bend after landing.
    pub absorbed: f64,
    /// The clip's end: standing at the walk's height, moving at its speed.
    pub duration: f64,
}

/// The actor's jump from a walk at 1 m/s: a 0.4 s flight, 1.25 s in all.
pub const JUMP: JumpTimes = JumpTimes {
    crouch: 0.30,
    take_off: 0.42,
    land: 0.82,
    absorbed: 1.02,
    duration: 1.25,
};

/// The jump's mean speed over the ground (m/s): the walk's, so a jump from the walk keeps
/// the actor's pace, and the root motion of both is the same before and after.
const JUMP_SPEED: f64 = 1.0;
/// The pelvis' height at take-off and touch-down (legs almost straight) and in the crouch.
const JUMP_PELVIS: (f64, f64) = (0.99, 0.80);
/// Gravity (m/s²): the flight is ballistic.
const GRAVITY: f64 = 9.81;
/// How far the knees pull the ankles up towards the hips in mid-flight (metres).
const TUCK: f64 = 0.25;
/// The pelvis' speed over the ground at moments of the jump (m/s): slowing into the crouch,
/// driven forward by the push, steady in flight (`None`: the speed that makes the jump's
/// mean [`JUMP_SPEED`]), braked by the landing, back to the walk's at the end.
const JUMP_PACE: [(f64, Option<f64>); 6] = [
    (0.0, Some(1.0)),
    (0.25, Some(0.45)),
    (JUMP.take_off, None),
    (JUMP.land, None),
    (1.0, Some(0.45)),
    (JUMP.duration, Some(1.0)),
];

/// A value keyed at times, eased between keys by a smooth step (clamped outside them).
fn keyed(keys: &[(f64, f64)], t: f64) -> f64 {
    let Some(after) = keys.iter().position(|&(at, _)| at > t) else {
        return keys[keys.len() - 1].1;
    };
    if after == 0 {
        return keys[0].1;
    }
    let ((t0, v0), (t1, v1)) = (keys[after - 1], keys[after]);
    v0 + (v1 - v0) * smooth((t - t0) / (t1 - t0))
}

/// The cubic from value `y0`, slope `m0` at s = 0 to `y1`, `m1` at s = 1 (slopes per unit s).
fn hermite(y0: f64, m0: f64, y1: f64, m1: f64, s: f64) -> f64 {
    let (s2, s3) = (s * s, s * s * s);
    (2.0 * s3 - 3.0 * s2 + 1.0) * y0
        + (s3 - 2.0 * s2 + s) * m0
        + (-2.0 * s3 + 3.0 * s2) * y1
        + (s3 - s2) * m1
}

/// The pelvis' height during the jump: eased down into the crouch, pushed up to leave the
/// ground at the speed the flight needs, a parabola in flight, caught by the knees, then
/// straightened.
fn jump_height(t: f64) -> f64 {
    let j = JUMP;
    let (air, low) = JUMP_PELVIS;
    let start = WALK.pelvis.0;
    let flight = j.land - j.take_off;
    let lift = GRAVITY * flight / 2.0;
    if t < j.crouch {
        start + (low - start) * smooth(t / j.crouch)
    } else if t < j.take_off {
        let span = j.take_off - j.crouch;
        hermite(low, 0.0, air, lift * span, (t - j.crouch) / span)
    } else if t < j.land {
        let s = t - j.take_off;
        air + lift * s - GRAVITY * s * s / 2.0
    } else if t < j.absorbed {
        let span = j.absorbed - j.land;
        hermite(air, -lift * span, low, 0.0, (t - j.land) / span)
    } else {
        low + (start - low) * smooth((t - j.absorbed) / (j.duration - j.absorbed))
    }
}

/// The pelvis' travel over the ground since the jump began (metres): its pace
/// ([`JUMP_PACE`]) integrated, the flight's pace chosen so the whole jump's mean is
/// [`JUMP_SPEED`].
fn jump_travel(t: f64) -> f64 {
    let integral = |flight: f64, until: f64| {
        let keys = JUMP_PACE.map(|(at, v)| (at, v.unwrap_or(flight)));
        let steps = 2000;
        let h = until / steps as f64;
        // Simpson's rule: the pace is smooth between keys.
        (0..steps)
            .map(|i| {
                let a = i as f64 * h;
                h / 6.0 * (keyed(&keys, a) + 4.0 * keyed(&keys, a + h / 2.0) + keyed(&keys, a + h))
            })
            .sum::<f64>()
    };
    // The travel is linear in the flight's pace.
    let whole = |flight| integral(flight, JUMP.duration);
    let flight = (JUMP_SPEED * JUMP.duration - whole(0.0)) / (whole(1.0) - whole(0.0));
    integral(flight, t)
}

/// The jump's pose at clip time `t`, in the frame the jump starts in (the pelvis carries
/// the travel); also returns the worst IK miss (metres).
fn jump_pose(rig: &Rig, t: f64) -> (Pose, f64) {
    let j = JUMP;
    let mut local = vec![DQuat::IDENTITY; rig.names.len()];
    let pelvis = DVec3::new(jump_travel(t), jump_height(t), 0.0);
    // The trunk leans into the crouch and over the landing; the head stays level.
    let lean = keyed(
        &[
            (0.0, WALK.lean),
            (j.crouch, 22.0),
            (j.take_off + 0.05, 4.0),
            (j.land, 4.0),
            (j.absorbed, 16.0),
            (j.duration, WALK.lean),
        ],
        t,
    );
    let spine = about(DVec3::Z, -lean * 0.6);
    let chest = about(DVec3::Z, -lean * 0.4);
    local[rig.index("spine")] = spine;
    local[rig.index("chest")] = chest;
    let neck = about(DVec3::Z, 3.0);
    local[rig.index("neck")] = neck;
    local[rig.index("head")] = (spine * chest * neck).conjugate();
    // The arms swing back into the crouch, up and forward with the push, out in flight.
    let swing = keyed(
        &[
            (0.0, 2.0),
            (j.crouch - 0.02, -45.0),
            (j.take_off + 0.03, 75.0),
            (j.land, 45.0),
            (j.absorbed, 25.0),
            (j.duration, 2.0),
        ],
        t,
    );
    let elbow = keyed(
        &[
            (0.0, WALK.arms.1),
            (j.take_off, 15.0),
            (j.land, 35.0),
            (j.duration, WALK.arms.1),
        ],
        t,
    );
    for (side, sign) in [("l", -1.0), ("r", 1.0)] {
        let spread = keyed(
            &[
                (0.0, 6.0),
                (j.take_off, 10.0),
                (j.land, 25.0),
                (j.duration, 6.0),
            ],
            t,
        );
        local[rig.index(&format!("{side}_upper_arm"))] =
            about(DVec3::X, -sign * spread) * about(DVec3::Z, swing);
        local[rig.index(&format!("{side}_forearm"))] = about(DVec3::Z, elbow);
        local[rig.index(&format!("{side}_hand"))] = about(DVec3::Z, 5.0);
    }
    // The feet: planted side by side before take-off (just behind where the crouch puts the
    // pelvis) and after touch-down (ahead of the pelvis, braking); the heels and then the
    // toes leave in the push; in flight each ankle goes from where it left to where it lands,
    // relative to its hip, pulled up by the tucked knees.
    let ground_at = |x: f64, side: f64| DVec3::new(x, -HEEL[1], side * 0.11);
    let push = |t: f64, side: f64| {
        let flat = ground_at(jump_travel(0.25) - 0.02, side);
        let pitch = -35.0 * smooth((t - (j.crouch + 0.02)) / (j.take_off - j.crouch - 0.02));
        let toe = flat + v3(TOE);
        FootState {
            ankle: toe + about(DVec3::Z, pitch).rotate_vector(-v3(TOE)),
            pitch,
        }
    };
    let landed = |side: f64| FootState {
        ankle: ground_at(jump_travel(j.land) + 0.14, side),
        pitch: 0.0,
    };
    let hip_at = |t: f64, name: &str| {
        DVec3::new(jump_travel(t), jump_height(t), 0.0) + rig.offset(&format!("{name}_thigh"))
    };
    let mut worst = 0.0f64;
    for (side, sign) in [("l", -1.0), ("r", 1.0)] {
        let hip = pelvis + rig.offset(&format!("{side}_thigh"));
        let f = if t <= j.take_off {
            push(t, sign)
        } else if t >= j.land {
            landed(sign)
        } else {
            let s = (t - j.take_off) / (j.land - j.take_off);
            let (from, to) = (push(j.take_off, sign), landed(sign));
            let from_hip = from.ankle - hip_at(j.take_off, side);
            let to_hip = to.ankle - hip_at(j.land, side);
            let ease = smooth(s);
            FootState {
                ankle: hip
                    + from_hip.lerp(to_hip, ease)
                    + DVec3::new(0.0, TUCK * (PI * s).sin(), 0.0),
                pitch: from.pitch + (to.pitch - from.pitch) * ease,
            }
        };
        let thigh_len = -rig.offset(&format!("{side}_shin")).y;
        let shin_len = -rig.offset(&format!("{side}_foot")).y;
        let (thigh_world, shin_world, miss) = leg_ik(hip, f.ankle, DVec3::X, thigh_len, shin_len);
        worst = worst.max(miss);
        local[rig.index(&format!("{side}_thigh"))] = thigh_world;
        local[rig.index(&format!("{side}_shin"))] = thigh_world.conjugate() * shin_world;
        local[rig.index(&format!("{side}_foot"))] =
            shin_world.conjugate() * about(DVec3::Z, f.pitch);
    }
    (Pose { local, pelvis }, worst)
}

/// The jump clip's text, and the worst IK miss over its keys (metres): 50 keys over
/// [`JUMP`]'s 1.25 s, the pelvis carrying the travel (the clip's root motion, 1 m/s) and the
/// rise and fall (in the pose), markers at take-off and touch-down.
#[must_use]
pub fn jump_clip(skeleton: &SkeletonDesc) -> (String, f64) {
    let rig = Rig::new(skeleton);
    let keys = 50;
    let times: Vec<f64> = (0..=keys)
        .map(|i| i as f64 * JUMP.duration / keys as f64)
        .collect();
    let mut worst = 0.0f64;
    let poses: Vec<Pose> = times
        .iter()
        .map(|&t| {
            let (pose, miss) = jump_pose(&rig, t);
            worst = worst.max(miss);
            pose
        })
        .collect();
    let header = "The walking actor's jump from the walk: crouch, take-off, 0.4 s of flight, landing\n\
                  absorbed by the knees; 1.25 s, 1.25 m forward, every joint in degrees. Authored by\n\
                  the gait model (`cargo run --example author_clips`, src/gait.rs).";
    let markers = [("take_off", JUMP.take_off), ("land", JUMP.land)];
    let text = write_clip(header, &rig, &times, &poses, Some("pelvis"), &markers);
    (text, worst)
}

/// Writes poses as a clip: Euler ZYX degrees per joint, the pelvis translation, markers;
/// with `root_motion`, the joint the clip's root motion is taken from.
fn write_clip(
    header: &str,
    rig: &Rig,
    times: &[f64],
    poses: &[Pose],
    root_motion: Option<&str>,
    markers: &[(&str, f64)],
) -> String {
    let mut out = String::new();
    for line in header.lines() {
        let _ = writeln!(out, "// {line}");
    }
    let duration = times[times.len() - 1];
    let _ = writeln!(out, "(\n    duration: {duration:.4},");
    if let Some(joint) = root_motion {
        let _ = writeln!(out, "    root_motion: \"{joint}\",");
    }
    let _ = writeln!(out, "    markers: [");
    for (name, time) in markers {
        // A foot's strike fires on the foot, saying which: what the scene's dust puffs and
        // footstep sounds read.
        let strike = ["left", "right"]
            .into_iter()
            .find(|side| *name == format!("{side}_foot_down"));
        match strike {
            Some(side) => {
                let joint = &side[..1];
                let _ = writeln!(
                    out,
                    "        (name: \"{name}\", time: {time:.4}, on: \"{joint}_foot\", payload: (foot: \"{side}\")),"
                );
            }
            None => {
                let _ = writeln!(out, "        (name: \"{name}\", time: {time:.4}),");
            }
        }
    }
    let _ = writeln!(out, "    ],\n    tracks: {{");
    let time_list = times
        .iter()
        .map(|t| format!("{t:.5}"))
        .collect::<Vec<_>>()
        .join(", ");
    for (j, name) in rig.names.iter().enumerate() {
        let _ = writeln!(
            out,
            "        \"{name}\": (\n            times: [{time_list}],\n            rotations: ["
        );
        for pose in poses {
            let [a, b, c] = pose.local[j].to_euler(EulerOrder::ZYX).map(f64::to_degrees);
            let _ = writeln!(
                out,
                "                Euler(order: ZYX, degrees: ({a:.3}, {b:.3}, {c:.3})),"
            );
        }
        let _ = writeln!(out, "            ],");
        if name == "pelvis" {
            let values = poses
                .iter()
                .map(|p| format!("({:.4}, {:.4}, {:.4})", p.pelvis.x, p.pelvis.y, p.pelvis.z))
                .collect::<Vec<_>>()
                .join(", ");
            let _ = writeln!(
                out,
                "            translation: (times: [{time_list}], values: [{values}]),"
            );
        }
        let _ = writeln!(out, "        ),");
    }
    let _ = writeln!(out, "    }},\n)");
    out
}

/// The walk clip's text, and the worst IK miss over its keys (metres).
#[must_use]
pub fn walk_clip(skeleton: &SkeletonDesc) -> (String, f64) {
    let header = "The walking actor's walk cycle: two steps, 1 s, 1 m, every joint in degrees.\n\
                  Authored from a gait model with leg IK by `cargo run --example author_clips`\n\
                  (src/gait.rs); edit the model and re-run rather than editing keys by hand.";
    gait_clip(&WALK, skeleton, header)
}

/// The run clip's text, and the worst IK miss over its keys (metres).
#[must_use]
pub fn run_clip(skeleton: &SkeletonDesc) -> (String, f64) {
    let header = "The walking actor's run: two steps, 0.66 s, 1.98 m (3 m/s), a flight phase\n\
                  between the steps, every joint in degrees. Authored by the gait model that\n\
                  wrote the walk (`cargo run --example author_clips`, src/gait.rs).";
    gait_clip(&RUN, skeleton, header)
}

/// A gait's clip: `KEYS` keys a cycle, the pelvis carrying the travel (the clip's root
/// motion), markers at each foot's strike, heel-off and toe-off.
fn gait_clip(gait: &Gait, skeleton: &SkeletonDesc, header: &str) -> (String, f64) {
    let rig = Rig::new(skeleton);
    let p = gait.period;
    let times: Vec<f64> = (0..=KEYS).map(|i| i as f64 * p / KEYS as f64).collect();
    let mut worst = 0.0f64;
    let mut poses: Vec<Pose> = times[..KEYS]
        .iter()
        .map(|&t| {
            let (pose, miss) = gait_pose(gait, &rig, t);
            worst = worst.max(miss);
            pose
        })
        .collect();
    // The loop closes exactly: the last key is the first, a stride on.
    poses.push(Pose {
        local: poses[0].local.clone(),
        pelvis: poses[0].pelvis,
    });
    // The model walks in a frame moving with the actor; the clip's pelvis carries the
    // travel itself, which the player takes out again as root motion (`root_motion`).
    for (pose, &t) in poses.iter_mut().zip(&times) {
        pose.pelvis.x += gait.stride * t / p;
    }
    let markers = [
        ("left_foot_down", 0.0),
        ("right_toe_off", (gait.toe_off - 0.5) * p),
        ("left_heel_off", gait.heel_off * p),
        ("right_foot_down", 0.5 * p),
        ("left_toe_off", gait.toe_off * p),
        ("right_heel_off", (gait.heel_off + 0.5) * p),
    ];
    let mut markers = markers.to_vec();
    for marker in &mut markers {
        marker.1 = marker.1.rem_euclid(p);
    }
    let text = write_clip(header, &rig, &times, &poses, Some("pelvis"), &markers);
    (text, worst)
}

/// The idle clip's text: 3 s of standing at ease.
#[must_use]
pub fn idle_clip(skeleton: &SkeletonDesc) -> String {
    let rig = Rig::new(skeleton);
    let period = 3.0;
    let keys = 12;
    let times: Vec<f64> = (0..=keys)
        .map(|i| i as f64 * period / keys as f64)
        .collect();
    let mut poses: Vec<Pose> = times[..keys]
        .iter()
        .map(|&t| idle_pose(&rig, t, period))
        .collect();
    poses.push(Pose {
        local: poses[0].local.clone(),
        pelvis: poses[0].pelvis,
    });
    let header = "The walking actor standing at ease: 3 s, breathing and shifting weight, degrees.\n\
                  Authored by `cargo run --example author_clips` (src/gait.rs).";
    write_clip(header, &rig, &times, &poses, None, &[])
}
