//! Inertialization (D. Bollo, "Inertialization: High-Performance Animation Transitions in
//! Gears of War", GDC 2018): a transition that switches to the target pose at once and
//! carries the difference between where the joints were going and where the target has them
//! as an offset that decays to zero, so only the target is sampled.
//!
//! At the switch, each joint's offset from the target (a rotation, as an angle about a fixed
//! axis, and a translation, as a length along a fixed direction) and the offset's rate of
//! change are captured ([`Inertialization::start`]). Each frame after, the offset's size
//! follows a quintic ([`Quintic`]) that starts at that value, velocity and an acceleration
//! chosen so it never overshoots, and reaches zero, with zero velocity and acceleration, at
//! the transition's end; [`Inertialization::apply`] adds it to the target.

use super::{LocalPose, PoseError, require};
use crate::math::real::Kernels;
use crate::math::{Quat, Vec3};
use crate::root_motion::wrap_angle;

/// A decaying offset's size over time: Bollo's quintic
/// x(t) = A t⁵ + B t⁴ + C t³ + ½ a₀ t² + v₀ t + x₀ for t < t₁, and 0 from t₁ on.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Quintic {
    /// x₀: the size at the switch (at least 0).
    pub x0: f32,
    /// v₀: its velocity at the switch (negative: towards zero).
    pub v0: f32,
    /// a₀: its acceleration at the switch (at least 0).
    pub a0: f32,
    /// t₁: when it reaches 0, after the clamp.
    pub t1: f32,
    a: f32,
    b: f32,
    c: f32,
}

impl Quintic {
    /// The quintic from size `x0` moving at `v0` (per second; positive grows it) to 0 over at
    /// most `duration` seconds, as the paper sets it up:
    ///
    /// - a velocity towards zero shortens the duration to t₁ = min(t₁, −5 x₀ / v₀), beyond
    ///   which the quintic would pass zero and come back (overshoot);
    /// - a₀ = (−8 v₀ t₁ − 20 x₀) / t₁², clamped at 0 from below for the same reason;
    /// - A = −(a₀ t₁² + 6 v₀ t₁ + 12 x₀) / (2 t₁⁵), B = (3 a₀ t₁² + 16 v₀ t₁ + 30 x₀) / (2 t₁⁴),
    ///   C = −(3 a₀ t₁² + 12 v₀ t₁ + 20 x₀) / (2 t₁³), which make x, x′ and x″ zero at t₁.
    ///
    /// A velocity pointing away from zero (v₀ > 0: the offset was growing at the switch) is
    /// kept, where the paper drops it (v₀ = 0): with a₀ clamped at 0 the curve still never
    /// passes zero (property-tested below for v₀ up to 50 x₀/t₁), it first grows a little
    /// and then decays, and the joint's velocity carries on across the switch instead of
    /// stopping dead, which on the actor's transitions was most of what a switch changed.
    /// A size of 0, or a duration that is not above 0 (or not finite), is no offset at all.
    #[must_use]
    pub fn new(x0: f32, v0: f32, duration: f32) -> Self {
        let usable = |v: f32| v.is_finite();
        if !(x0 > 0.0 && usable(x0) && duration > 0.0 && usable(duration)) {
            return Self::default();
        }
        let v0 = if usable(v0) { v0 } else { 0.0 };
        // x₀ > 0 and v₀ < 0, so −5 x₀ / v₀ is above 0 (at most +∞): so is t₁.
        let t1 = if v0 < 0.0 {
            duration.min(-5.0 * x0 / v0)
        } else {
            duration
        };
        let t1_2 = t1 * t1;
        let a0 = ((-8.0 * v0 * t1 - 20.0 * x0) / t1_2).max(0.0);
        let a = -(a0 * t1_2 + 6.0 * v0 * t1 + 12.0 * x0) / (2.0 * t1_2 * t1_2 * t1);
        let b = (3.0 * a0 * t1_2 + 16.0 * v0 * t1 + 30.0 * x0) / (2.0 * t1_2 * t1_2);
        let c = -(3.0 * a0 * t1_2 + 12.0 * v0 * t1 + 20.0 * x0) / (2.0 * t1_2 * t1);
        Self {
            x0,
            v0,
            a0,
            t1,
            a,
            b,
            c,
        }
    }

    /// The size `t` seconds after the switch: x(t) before t₁, exactly 0 from t₁ on (and x₀
    /// before the switch).
    #[must_use]
    pub fn at(&self, t: f32) -> f32 {
        if t >= self.t1 {
            return 0.0;
        }
        let t = t.max(0.0);
        // Horner's form of A t⁵ + B t⁴ + C t³ + ½ a₀ t² + v₀ t + x₀.
        ((((self.a * t + self.b) * t + self.c) * t + 0.5 * self.a0) * t + self.v0) * t + self.x0
    }
}

/// One joint's rotation offset: an angle about a fixed axis.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct RotationOffset {
    axis: Vec3,
    angle: Quintic,
}

/// One joint's translation offset: a distance along a fixed direction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct TranslationOffset {
    slot: u32,
    direction: Vec3,
    distance: Quintic,
}

/// A running inertialization for a pose of a fixed number of joints: sized once
/// ([`new`](Self::new)), started at each switch, applied each frame; neither allocates.
///
/// Interrupting one is starting another from the last two poses it *output*: the new offsets
/// are taken from where the joints are, decaying offsets included, so a chain of transitions
/// stays continuous.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Inertialization {
    /// Per joint, its rotation offset.
    rotations: Vec<RotationOffset>,
    /// The joints whose translations differ at the switch, each with its offset: most of a
    /// skeleton's joints keep their bone lengths, so applying reads only these (capacity for
    /// every joint, so starting never allocates).
    translations: Vec<TranslationOffset>,
    duration: f32,
}

/// The twist angle of `q` about the unit `axis`, taking `q` on the side of `reference`.
fn angle_about(q: Quat, axis: Vec3, reference: Quat) -> f32 {
    let q = if q.dot(reference) < 0.0 { -q } else { q };
    2.0 * q.vector().dot(axis).atan2(q.w)
}

impl Inertialization {
    /// A step to take the poses "a step before" the switch at ([`start`](Self::start)),
    /// seconds: small against any frame, so the offsets' rates are the clips' own and the
    /// transition is the same at any frame rate.
    pub const RATE_STEP: f32 = 1.0 / 240.0;

    /// No offsets yet, for poses of `len` joints.
    #[must_use]
    pub fn new(len: usize) -> Self {
        Self {
            rotations: vec![RotationOffset::default(); len],
            translations: Vec::with_capacity(len),
            duration: 0.0,
        }
    }

    /// How many joints it holds offsets for.
    #[must_use]
    pub fn len(&self) -> usize {
        self.rotations.len()
    }

    /// Whether it holds none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.rotations.is_empty()
    }

    /// When its last offset reaches zero, seconds after the switch: `duration`, or less where
    /// every joint's offset was already heading to zero fast enough to be clamped.
    #[must_use]
    pub fn duration(&self) -> f32 {
        self.duration
    }

    /// Whether every offset is zero `t` seconds after the switch: the target plays alone.
    #[must_use]
    pub fn is_done(&self, t: f32) -> bool {
        t >= self.duration
    }

    /// Starts a transition at the switch from the source to the target. `previous` is the
    /// pose the source shows at the switch (a clip's pose at that time; for an interrupted
    /// inertialization, its output then) and `before_previous` the source `dt` earlier;
    /// `target` is the target's pose at the switch and `target_before` its pose `dt` earlier.
    /// Then [`apply`](Self::apply) at `t` seconds after the switch on the target's pose then
    /// is the output: at `t` = 0 the source's pose exactly, the joints moving on at the
    /// source's speed. `dt` need not be the frame's: a fixed small step makes the offsets'
    /// rates, and so the whole transition, the same at any frame rate. Where the target's
    /// earlier pose is not to be had, pass its pose at the switch for both (the paper's
    /// approximation, which adds the target's own velocity to the first frames).
    ///
    /// Per joint, with the offset rotation q₀ = previous · target⁻¹ = (axis, x₀) and
    /// q₋₁ = before_previous · target_before⁻¹, the angle's velocity is
    /// v₀ = (x₀ − x₋₁) / dt, x₋₁ being q₋₁'s twist about the same axis; the translation's
    /// likewise along the offset's direction. The parts of the velocities across the axis and
    /// the direction are dropped, as in the paper. Scales are the target's.
    ///
    /// # Errors
    /// [`PoseError::TooShort`] when a pose holds fewer joints than [`len`](Self::len); nothing
    /// is changed then.
    pub fn start(
        &mut self,
        (previous, before_previous): (&LocalPose, &LocalPose),
        (target, target_before): (&LocalPose, &LocalPose),
        dt: f32,
        duration: f32,
    ) -> Result<(), PoseError> {
        const JOB: &str = "inertialize start";
        let n = self.rotations.len();
        require(JOB, "previous", n, previous.len())?;
        require(JOB, "before_previous", n, before_previous.len())?;
        require(JOB, "target", n, target.len())?;
        require(JOB, "target_before", n, target_before.len())?;
        let per_second = if dt > 0.0 && dt.is_finite() {
            1.0 / dt
        } else {
            0.0
        };
        let mut longest = 0.0f32;
        let columns = previous
            .rotations()
            .iter()
            .zip(before_previous.rotations())
            .zip(target.rotations().iter().zip(target_before.rotations()))
            .zip(
                previous
                    .translations()
                    .iter()
                    .zip(before_previous.translations())
                    .zip(
                        target
                            .translations()
                            .iter()
                            .zip(target_before.translations()),
                    ),
            );
        self.translations.clear();
        for (slot, (joint, ((rotations, targets), (positions, target_positions)))) in
            self.rotations.iter_mut().zip(columns).enumerate()
        {
            let (&q, &q_before) = rotations;
            let (&goal, &goal_before) = targets;
            let offset = (q * goal.conjugate()).normalize();
            let (axis, x0) = offset.to_axis_angle();
            let offset_before = (q_before * goal_before.conjugate()).normalize();
            let x_before = angle_about(offset_before, axis, offset);
            joint.axis = axis;
            // The change over the step, the short way round: near a half turn the twist
            // before may read as its wrap on the other side.
            let turned = wrap_angle(x0 - x_before);
            joint.angle = Quintic::new(x0, turned * per_second, duration);
            let (&p, &p_before) = positions;
            let (&at, &at_before) = target_positions;
            let away = p - at;
            let x0 = away.length();
            let direction = if x0 > 0.0 { away * (1.0 / x0) } else { Vec3::X };
            let x_before = (p_before - at_before).dot(direction);
            let distance = Quintic::new(x0, (x0 - x_before) * per_second, duration);
            longest = longest.max(joint.angle.t1).max(distance.t1);
            if distance.t1 > 0.0 {
                self.translations.push(TranslationOffset {
                    slot: slot as u32,
                    direction,
                    distance,
                });
            }
        }
        self.duration = longest;
        Ok(())
    }

    /// The same offsets for a pose whose joints moved to other slots (a skeleton bound
    /// again mid-transition): slot `i` takes the offsets of the old slot `old_slots[i]`, or
    /// none. Allocates (the new length's offsets): a rebinding's work, not a frame's.
    pub fn remap(&mut self, old_slots: &[Option<usize>]) {
        self.rotations = old_slots
            .iter()
            .map(|old| {
                old.and_then(|o| self.rotations.get(o))
                    .copied()
                    .unwrap_or_default()
            })
            .collect();
        let mut translations = Vec::with_capacity(old_slots.len());
        for (new, old) in old_slots.iter().enumerate() {
            let moved = self
                .translations
                .iter()
                .filter(|t| Some(t.slot as usize) == *old);
            translations.extend(moved.map(|t| TranslationOffset {
                slot: new as u32,
                ..*t
            }));
        }
        self.translations = translations;
    }

    /// The output `t` seconds after the switch: `target` (the target's pose then) with each
    /// joint's decayed offsets added, rotation exp(axis · x(t)) · target and translation
    /// target + direction · x(t); exactly `target` from [`duration`](Self::duration) on.
    ///
    /// # Errors
    /// [`PoseError::TooShort`] when `target` or `out` holds fewer joints than
    /// [`len`](Self::len); `out` is not written then.
    pub fn apply(&self, t: f32, target: &LocalPose, out: &mut LocalPose) -> Result<(), PoseError> {
        const JOB: &str = "inertialize apply";
        let n = self.rotations.len();
        require(JOB, "target", n, target.len())?;
        require(JOB, "out", n, out.len())?;
        let (rotations, translations, scales) = out.columns_mut();
        rotations[..n].copy_from_slice(&target.rotations()[..n]);
        translations[..n].copy_from_slice(&target.translations()[..n]);
        scales[..n].copy_from_slice(&target.scales()[..n]);
        self.apply_in_place(t, out)
    }

    /// [`apply`](Self::apply) with the target's pose in `pose`, which becomes the output:
    /// what a character's frame calls (one pose buffer, read and written once).
    ///
    /// # Errors
    /// [`PoseError::TooShort`] when `pose` holds fewer joints than [`len`](Self::len); it
    /// is not written then.
    pub fn apply_in_place(&self, t: f32, pose: &mut LocalPose) -> Result<(), PoseError> {
        require(
            "inertialize apply",
            "pose",
            self.rotations.len(),
            pose.len(),
        )?;
        if self.is_done(t) {
            return Ok(());
        }
        let (rotations, translations, _) = pose.columns_mut();
        // Every frame of every inertializing character: zipped columns (no bounds checks),
        // the half angle's sine and cosine by slerp's polynomial.
        for (offset, rotation) in self.rotations.iter().zip(rotations.iter_mut()) {
            let angle = offset.angle.at(t);
            if angle != 0.0 {
                // The axis is unit already: (cos θ/2, axis sin θ/2) without normalising it.
                let (s, c) = half_angle_sin_cos(angle);
                *rotation = Quat::from_scalar_vector(c, offset.axis * s) * *rotation;
            }
        }
        for offset in &self.translations {
            if let Some(at) = translations.get_mut(offset.slot as usize) {
                *at += offset.direction * offset.distance.at(t);
            }
        }
        Ok(())
    }
}

/// sin and cos of θ/2: for θ in [0, π] (an offset's angle, which the quintic keeps from
/// passing zero) by the polynomial slerp uses for a quadrant (error below 2e-7), beyond it
/// by libm.
#[inline]
fn half_angle_sin_cos(angle: f32) -> (f32, f32) {
    let half = 0.5 * angle;
    if (0.0..=core::f32::consts::FRAC_PI_2).contains(&half) {
        (
            half.sin_quadrant(),
            (core::f32::consts::FRAC_PI_2 - half).sin_quadrant(),
        )
    } else {
        half.sin_cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn the_half_angles_sine_and_cosine_agree_with_libm_on_and_off_the_quadrant() {
        for i in 0..=4000 {
            let angle = i as f32 * (2.0 * core::f32::consts::PI / 4000.0) - 0.5;
            let (s, c) = half_angle_sin_cos(angle);
            let (es, ec) = (0.5 * angle).sin_cos();
            assert!(
                (s - es).abs() < 3e-7 && (c - ec).abs() < 3e-7,
                "{angle}: {s} {c}"
            );
        }
    }

    /// x, x′ and x″ at `t` by the quintic's own coefficients, for checking its end conditions.
    fn derivatives(q: &Quintic, t: f32) -> (f32, f32, f32) {
        let (a, b, c) = (q.a, q.b, q.c);
        let x = q.at(t);
        let v = (((5.0 * a * t + 4.0 * b) * t + 3.0 * c) * t + q.a0) * t + q.v0;
        let acc = ((20.0 * a * t + 12.0 * b) * t + 6.0 * c) * t + q.a0;
        (x, v, acc)
    }

    #[test]
    fn from_rest_the_offset_eases_out_as_the_smoother_step_worked_by_hand() {
        // v₀ = 0 gives a₀ = max(−20 x₀/t₁², 0) = 0 and x = x₀ (1 − 10 s³ + 15 s⁴ − 6 s⁵).
        let q = Quintic::new(2.0, 0.0, 0.5);
        assert_eq!((q.v0, q.a0, q.t1), (0.0, 0.0, 0.5));
        let s: f32 = 0.3;
        let expect = 2.0 * (1.0 - 10.0 * s.powi(3) + 15.0 * s.powi(4) - 6.0 * s.powi(5));
        assert!(
            (q.at(0.15) - expect).abs() < 1e-6,
            "{} {expect}",
            q.at(0.15)
        );
        assert_eq!(q.at(0.0), 2.0);
        assert_eq!(q.at(0.5), 0.0);
        assert_eq!(q.at(7.0), 0.0);
    }

    #[test]
    fn a_velocity_away_from_zero_is_kept_and_a_fast_one_towards_it_shortens_the_blend() {
        let growing = Quintic::new(1.0, 3.0, 0.4);
        assert_eq!((growing.v0, growing.a0, growing.t1), (3.0, 0.0, 0.4));
        assert!(growing.at(0.05) > 1.0, "it grows first");
        // −5 x₀ / v₀ = −5 · 1 / −20 = 0.25 s < 0.4 s; then a₀ = (160·0.25 − 20)/0.0625 = 320.
        let q = Quintic::new(1.0, -20.0, 0.4);
        assert!((q.t1 - 0.25).abs() < 1e-6);
        assert!((q.a0 - 320.0).abs() < 1e-2, "{}", q.a0);
        assert_eq!(Quintic::new(0.0, -1.0, 0.3), Quintic::default());
        assert_eq!(Quintic::new(f32::NAN, 0.0, 0.3).at(0.0), 0.0);
        assert_eq!(Quintic::new(1.0, f32::NAN, 0.3).v0, 0.0);
    }

    proptest! {
        #[test]
        fn the_quintic_starts_at_its_value_and_velocity_ends_flat_at_zero_and_never_overshoots(
            x0 in 1e-3f32..3.0,
            v0 in -50.0f32..50.0,
            duration in 0.05f32..1.0,
        ) {
            let q = Quintic::new(x0, v0, duration);
            let (x, v, _) = derivatives(&q, 0.0);
            prop_assert!((x - x0).abs() <= 1e-6 * x0.max(1.0));
            prop_assert!((v - v0).abs() <= 1e-4 * v0.abs().max(1.0));
            prop_assert!(q.t1 <= duration && q.t1 > 0.0);
            // Just before t₁ everything is nearly zero; at and after it, exactly.
            // The scales: the size and what the start velocity adds over t₁.
            let size = x0 + v0.abs() * q.t1;
            let (x, v, a) = derivatives(&q, q.t1 * (1.0 - 1e-4));
            prop_assert!(x.abs() < 1e-4 * size.max(1.0), "x {x}");
            prop_assert!(v.abs() < 1e-2 * (size / q.t1).max(1.0), "v {v}");
            prop_assert!(a.abs() < 1e-1 * (size / (q.t1 * q.t1)).max(1.0), "a {a}");
            prop_assert_eq!(q.at(q.t1), 0.0);
            prop_assert_eq!(q.at(q.t1 + 1.0), 0.0);
            // No overshoot: the size never passes zero, and it grows past x₀ only when it was
            // growing at the switch (by at most v₀ t₁, the distance its start velocity covers).
            for i in 0..=200 {
                let x = q.at(q.t1 * i as f32 / 200.0);
                prop_assert!(x >= -1e-5 * size.max(1.0), "x {x} at {i}");
                prop_assert!(x <= x0 * (1.0 + 1e-5) + v0.max(0.0) * q.t1, "x {x} at {i}");
            }
        }
    }
}
