//! Root motion: a clip's travel over the ground, taken from its root (hips) joint's track and
//! separated from the motion in place.
//!
//! The ground is the root's XZ plane (Y up); a turn is a yaw about +Y. A clip's root motion
//! is its mean motion: the steady speed and turn rate that carry the root from the hips'
//! ground position and heading at the clip's start to those at its end
//! ([`RootMotion::extract`]). Everything else the hips do (the sway, the surge of each step,
//! the pelvis' swing) stays in the pose, which is rebuilt relative to that moving root, so
//! root motion plus the pose in place is the authored animation: a planted foot stays
//! planted. Because the motion is steady, the root's move over any stretch of clip time τ
//! depends on τ alone ([`RootMotion::delta`]): loop wraps, reverse playback (negative τ) and
//! any frame length come out exact, and clips blended by weights blend their deltas.

use crate::math::{Quat, Vec3};

use crate::track::{Interpolation, RotationTrack, TrackError, Vec3Interpolation, Vec3Track};

/// A move of the root over some stretch of clip time, in the root's own frame at the start
/// of the stretch: `translation` along the ground, then (or meanwhile) `yaw` radians about
/// +Y.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RootDelta {
    /// The ground-plane displacement (y is 0), in the root's frame at the stretch's start.
    pub translation: Vec3,
    /// The turn about +Y, radians (counter-clockwise seen from above).
    pub yaw: f32,
}

impl RootDelta {
    /// No move.
    pub const ZERO: Self = Self {
        translation: Vec3::ZERO,
        yaw: 0.0,
    };

    /// The weighted sum of deltas (weights as given, not normalised): how layers and blend
    /// spaces combine their clips' moves.
    #[must_use]
    pub fn weighted_sum(deltas: impl IntoIterator<Item = (Self, f32)>) -> Self {
        deltas.into_iter().fold(Self::ZERO, |sum, (delta, w)| Self {
            translation: sum.translation + delta.translation * w,
            yaw: sum.yaw + delta.yaw * w,
        })
    }

    /// The turn as a quaternion about +Y.
    #[must_use]
    pub fn rotation(self) -> Quat {
        Quat::from_axis_angle(Vec3::Y, self.yaw)
    }

    /// `self` followed by `next` (whose translation is in the frame `self` ends in).
    #[must_use]
    pub fn then(self, next: Self) -> Self {
        Self {
            translation: self.translation + yaw_rotate(self.yaw, next.translation),
            yaw: self.yaw + next.yaw,
        }
    }
}

/// `v` turned by `yaw` about +Y.
fn yaw_rotate(yaw: f32, v: Vec3) -> Vec3 {
    let (s, c) = yaw.sin_cos();
    Vec3::new(c * v.x + s * v.z, v.y, -s * v.x + c * v.z)
}

/// The heading of a rotation: the angle of its twist about +Y, in (−π, π].
#[must_use]
pub fn yaw_of(rotation: Quat) -> f32 {
    wrap_angle(2.0 * rotation.y.atan2(rotation.w))
}

/// `a` wrapped into (−π, π].
pub(crate) fn wrap_angle(a: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w <= -PI { w + TAU } else { w }
}

/// A clip's root motion: a steady ground velocity (in the root's frame) and turn rate, from
/// a start position in the clip's frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootMotion {
    /// Where the root is at clip time 0, in the clip's frame (the hips' ground position).
    pub start: Vec3,
    /// Metres per second of clip time along the ground, in the root's own (turning) frame.
    pub velocity: Vec3,
    /// Radians per second of clip time about +Y.
    pub turn_rate: f32,
}

/// A hips track made relative to the moving root: what [`RootMotion::extract`] returns
/// beside the motion.
#[derive(Clone, Debug, PartialEq)]
pub struct InPlace {
    /// The hips' rotation relative to the root's heading.
    pub rotation: RotationTrack,
    /// The hips' translation relative to the root (its ground travel removed), if the
    /// hips had a translation track.
    pub translation: Option<Vec3Track>,
}

/// ∫₀^τ R_y(ω s) ds applied to `v`: the ground covered in τ at velocity `v` turning at ω.
fn swept(v: Vec3, omega: f32, tau: f32) -> Vec3 {
    let a = omega * tau;
    // sin(ωτ)/ω and (1 − cos ωτ)/ω, by their series where ωτ is small (no 0/0); above that,
    // 1 − cos ωτ as 2 sin²(ωτ/2), since 1 − cos of a small angle cancels away most of
    // an f32's digits (at ωτ = 0.0016, a 5 % error in the sideways drift).
    let (s, c) = if a.abs() < 1e-3 {
        (
            tau * (1.0 - a * a / 6.0),
            0.5 * a * tau * (1.0 - a * a / 12.0),
        )
    } else {
        let half = (0.5 * a).sin();
        (a.sin() / omega, 2.0 * half * half / omega)
    };
    Vec3::new(v.x * s + v.z * c, 0.0, -v.x * c + v.z * s)
}

impl RootMotion {
    /// No motion.
    pub const NONE: Self = Self {
        start: Vec3::ZERO,
        velocity: Vec3::ZERO,
        turn_rate: 0.0,
    };

    /// The steady motion that covers `displacement` (along the ground, in the frame at the
    /// start; its y is ignored) while turning by `turn` radians over `duration` seconds of
    /// clip time. A duration that is not positive and finite gives no motion.
    #[must_use]
    pub fn uniform(displacement: Vec3, turn: f32, duration: f32) -> Self {
        if !(duration.is_finite() && duration > 0.0 && turn.is_finite()) {
            return Self::NONE;
        }
        let omega = turn / duration;
        // velocity = M(T)⁻¹ · displacement, where M(T) v = swept(v, ω, T) is a rotation
        // times a scale in the ground plane.
        let unit_x = swept(Vec3::X, omega, duration);
        let (s, c) = (unit_x.x, -unit_x.z);
        let d = Vec3::new(displacement.x, 0.0, displacement.z);
        let det = s * s + c * c;
        let velocity = if det > 0.0 {
            Vec3::new((s * d.x - c * d.z) / det, 0.0, (c * d.x + s * d.z) / det)
        } else {
            Vec3::ZERO
        };
        Self {
            start: Vec3::ZERO,
            velocity,
            turn_rate: omega,
        }
    }

    /// The root's move over `tau` seconds of clip time (negative: played backward), in its
    /// frame at the start of the stretch. Depends on `tau` alone, since the motion is steady.
    #[must_use]
    pub fn delta(&self, tau: f32) -> RootDelta {
        if !tau.is_finite() {
            return RootDelta::ZERO;
        }
        RootDelta {
            translation: swept(self.velocity, self.turn_rate, tau),
            yaw: self.turn_rate * tau,
        }
    }

    /// Where the root is at clip time `t`, in the clip's frame.
    #[must_use]
    pub fn position(&self, t: f32) -> Vec3 {
        self.start + self.delta(t).translation
    }

    /// The root's heading at clip time `t`, relative to the clip's frame.
    #[must_use]
    pub fn yaw(&self, t: f32) -> f32 {
        self.turn_rate * t
    }

    /// Ground speed, metres per second of clip time.
    #[must_use]
    pub fn speed(&self) -> f32 {
        self.velocity.length()
    }

    /// The root motion of a clip of `duration` whose root (hips) joint has these tracks, and
    /// those tracks made relative to the moving root. The motion carries the hips' ground
    /// position (their translation's x and z) and heading (the twist of their rotation about
    /// +Y, followed key by key so turns past a half-turn count) from clip time 0 to
    /// `duration`, steadily; the in-place tracks keep the rest: the height, the sway and
    /// surge about the steady path, the pelvis' swing. Keys are transformed where they are
    /// (`CubicSpline` tracks are sampled at their keys into linear ones, their tangents
    /// being no longer valid once the root moves under them).
    ///
    /// # Errors
    /// [`TrackError`] if a rebuilt track is invalid (a non-finite duration makes a key
    /// non-finite).
    pub fn extract(
        translation: Option<&Vec3Track>,
        rotation: &RotationTrack,
        duration: f32,
    ) -> Result<(Self, InPlace), TrackError> {
        let ground = |v: Vec3| Vec3::new(v.x, 0.0, v.z);
        // The heading, unwrapped across the keys: the turn is the sum of each step's.
        let times = rotation.times();
        let mut turn = 0.0;
        let mut previous = yaw_of(rotation.sample(0.0));
        for &t in times.iter().filter(|&&t| t > 0.0 && t < duration) {
            let yaw = yaw_of(rotation.sample(t));
            turn += wrap_angle(yaw - previous);
            previous = yaw;
        }
        turn += wrap_angle(yaw_of(rotation.sample(duration)) - previous);
        let (start, end) = translation.map_or((Vec3::ZERO, Vec3::ZERO), |track| {
            (ground(track.sample(0.0)), ground(track.sample(duration)))
        });
        // The displacement in the clip's frame; the heading at the start is the pose's, so
        // the root starts facing the clip's +X and the displacement is taken as it is.
        let mut motion = Self::uniform(end - start, turn, duration);
        motion.start = start;
        let unturn = |t: f32| Quat::from_axis_angle(Vec3::Y, -motion.yaw(t));
        let rotations: Vec<Quat> = times
            .iter()
            .zip(rotation.keys())
            .map(|(&t, &q)| unturn(t) * q)
            .collect();
        let rotation_mode = match rotation.interpolation() {
            Interpolation::CubicSpline => Interpolation::Slerp,
            mode => mode,
        };
        let in_place_rotation = RotationTrack::new(times.to_vec(), rotations, rotation_mode)?;
        let in_place_translation = translation
            .map(|track| {
                let values: Vec<Vec3> = track
                    .times()
                    .iter()
                    .zip(track.values())
                    .map(|(&t, &v)| unturn(t).rotate_vector(v - motion.position(t)))
                    .collect();
                let mode = match track.interpolation() {
                    Vec3Interpolation::CubicSpline => Vec3Interpolation::Linear,
                    mode => mode,
                };
                Vec3Track::new(track.times().to_vec(), values, mode)
            })
            .transpose()?;
        Ok((
            motion,
            InPlace {
                rotation: in_place_rotation,
                translation: in_place_translation,
            },
        ))
    }
}
