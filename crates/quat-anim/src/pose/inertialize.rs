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
use crate::math::lanes::{F32x4, hamilton4};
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

impl RotationOffset {
    /// This offset applied to `rotation`, `t` seconds after the switch: exp(axis · x(t)) ·
    /// rotation. The reference form of [`RotationLanes::rotate`], which takes four joints
    /// at once.
    #[inline]
    fn rotate(&self, t: f32, rotation: &mut Quat) {
        let angle = self.angle.at(t);
        if angle != 0.0 {
            // The axis is unit already: (cos θ/2, axis sin θ/2) without normalising it.
            let (s, c) = half_angle_sin_cos(angle);
            *rotation = Quat::from_scalar_vector(c, self.axis * s) * *rotation;
        }
    }
}

/// Four joints' rotation offsets lane by lane (structure of arrays), so that applying them
/// is four joints per operation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(align(16))]
struct RotationLanes {
    /// The axes' x, y and z.
    axis: [[f32; 4]; 3],
    /// The angles' quintics: A, B, C, a₀, v₀, x₀ and t₁ (as in [`Quintic`]).
    a: [f32; 4],
    b: [f32; 4],
    c: [f32; 4],
    a0: [f32; 4],
    v0: [f32; 4],
    x0: [f32; 4],
    t1: [f32; 4],
    /// The latest of the four t₁: from then on these joints are the target's.
    ends: f32,
}

impl RotationLanes {
    /// Lane `lane`'s offset.
    fn get(&self, lane: usize) -> RotationOffset {
        RotationOffset {
            axis: Vec3::new(self.axis[0][lane], self.axis[1][lane], self.axis[2][lane]),
            angle: Quintic {
                x0: self.x0[lane],
                v0: self.v0[lane],
                a0: self.a0[lane],
                t1: self.t1[lane],
                a: self.a[lane],
                b: self.b[lane],
                c: self.c[lane],
            },
        }
    }

    /// Makes lane `lane`'s offset `offset`.
    fn set(&mut self, lane: usize, offset: RotationOffset) {
        let (axis, q) = (offset.axis, offset.angle);
        [self.axis[0][lane], self.axis[1][lane], self.axis[2][lane]] = [axis.x, axis.y, axis.z];
        [self.x0[lane], self.v0[lane], self.a0[lane], self.t1[lane]] = [q.x0, q.v0, q.a0, q.t1];
        [self.a[lane], self.b[lane], self.c[lane]] = [q.a, q.b, q.c];
        self.ends = self.t1.iter().copied().fold(0.0, f32::max);
    }

    /// [`RotationOffset::rotate`] lane by lane: the rare block [`rotate`](Self::rotate)
    /// leaves to the reference, kept out of line so the fast path keeps its registers.
    #[cold]
    #[inline(never)]
    fn rotate_one_by_one(&self, t: f32, rotations: &mut [Quat; 4]) {
        for (lane, rotation) in rotations.iter_mut().enumerate() {
            self.get(lane).rotate(t, rotation);
        }
    }

    /// [`RotationOffset::rotate`] for the four joints at once, with its operations in its
    /// order (the quintic by Horner, the half angle's sine and cosine by slerp's polynomial,
    /// the Hamilton product as `Quat`'s SSE form pairs its terms), so the same bits on x86-64.
    /// A block with an angle past a half turn (an offset that grew after the switch) goes
    /// joint by joint, as the reference does.
    #[inline]
    fn rotate(&self, t: f32, rotations: &mut [Quat; 4]) {
        let lanes = F32x4::from_array;
        let (zero, half, quadrant) = (
            F32x4::splat(0.0),
            F32x4::splat(0.5),
            F32x4::splat(core::f32::consts::FRAC_PI_2),
        );
        let from = F32x4::splat(t.max(0.0));
        let polynomial = ((((lanes(self.a) * from + lanes(self.b)) * from + lanes(self.c)) * from
            + half * lanes(self.a0))
            * from
            + lanes(self.v0))
            * from
            + lanes(self.x0);
        let angle = F32x4::splat(t).ge(lanes(self.t1)).select(zero, polynomial);
        let half_angle = half * angle;
        let size = half_angle.abs();
        if !size.within(zero, quadrant).all() {
            self.rotate_one_by_one(t, rotations);
            return;
        }
        let (s, c) = (half_angle.sin_quadrant(), (quadrant - size).sin_quadrant());
        let [ow, ox, oy, oz] = [
            c,
            lanes(self.axis[0]) * s,
            lanes(self.axis[1]) * s,
            lanes(self.axis[2]) * s,
        ];
        let rows = rotations.map(|q| F32x4::from_array(q.to_array()));
        let [rw, rx, ry, rz] = F32x4::transpose(rows);
        let product = hamilton4([ow, ox, oy, oz], [rw, rx, ry, rz]);
        // A zero angle leaves its joint as it was, as the reference skips it.
        let turning = angle.ne(zero);
        let out = F32x4::transpose(core::array::from_fn(|i| {
            turning.select(product[i], [rw, rx, ry, rz][i])
        }));
        for (rotation, row) in rotations.iter_mut().zip(out) {
            row.store_quat(rotation);
        }
    }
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
    /// Per four joints, their rotation offsets (the last block's spare lanes none).
    rotations: Vec<RotationLanes>,
    /// How many joints.
    joints: usize,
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
            rotations: vec![RotationLanes::default(); len.div_ceil(4)],
            joints: len,
            translations: Vec::with_capacity(len),
            duration: 0.0,
        }
    }

    /// How many joints it holds offsets for.
    #[must_use]
    pub fn len(&self) -> usize {
        self.joints
    }

    /// Whether it holds none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.joints == 0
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
        let n = self.joints;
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
        for (slot, ((rotations, targets), (positions, target_positions))) in
            columns.take(n).enumerate()
        {
            let (&q, &q_before) = rotations;
            let (&goal, &goal_before) = targets;
            let offset = (q * goal.conjugate()).normalize();
            let (axis, x0) = offset.to_axis_angle();
            let offset_before = (q_before * goal_before.conjugate()).normalize();
            let x_before = angle_about(offset_before, axis, offset);
            // The change over the step, the short way round: near a half turn the twist
            // before may read as its wrap on the other side.
            let turned = wrap_angle(x0 - x_before);
            let angle = Quintic::new(x0, turned * per_second, duration);
            self.rotations[slot / 4].set(slot % 4, RotationOffset { axis, angle });
            let (&p, &p_before) = positions;
            let (&at, &at_before) = target_positions;
            let away = p - at;
            let x0 = away.length();
            let direction = if x0 > 0.0 { away * (1.0 / x0) } else { Vec3::X };
            let x_before = (p_before - at_before).dot(direction);
            let distance = Quintic::new(x0, (x0 - x_before) * per_second, duration);
            longest = longest.max(angle.t1).max(distance.t1);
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
        let mut rotations = vec![RotationLanes::default(); old_slots.len().div_ceil(4)];
        for (new, old) in old_slots.iter().enumerate() {
            if let Some(old) = old.filter(|&o| o < self.joints) {
                rotations[new / 4].set(new % 4, self.rotations[old / 4].get(old % 4));
            }
        }
        self.rotations = rotations;
        self.joints = old_slots.len();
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
        let n = self.joints;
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
        require("inertialize apply", "pose", self.joints, pose.len())?;
        if self.is_done(t) {
            return Ok(());
        }
        let (rotations, translations, _) = pose.columns_mut();
        // Every frame of every inertializing character: four joints an operation, a block
        // skipped whole once its offsets have ended.
        let mut blocks = rotations[..self.joints].chunks_exact_mut(4);
        for (lanes, block) in self.rotations.iter().zip(&mut blocks) {
            if t < lanes.ends {
                let block: &mut [Quat; 4] = block.try_into().expect("chunks of four");
                lanes.rotate(t, block);
            }
        }
        let rest = blocks.into_remainder();
        if let Some(lanes) = self.rotations.get(self.joints / 4).filter(|l| t < l.ends) {
            // The spare lanes hold no offset: identities in, ignored out.
            let mut block = [Quat::IDENTITY; 4];
            block[..rest.len()].copy_from_slice(rest);
            lanes.rotate(t, &mut block);
            rest.copy_from_slice(&block[..rest.len()]);
        }
        for offset in &self.translations {
            if let Some(at) = translations.get_mut(offset.slot as usize) {
                *at += offset.direction * offset.distance.at(t);
            }
        }
        Ok(())
    }
}

/// sin and cos of θ/2: for θ in [−π, π] (an offset's angle, which the quintic keeps from
/// passing zero but for rounding) by the polynomial slerp uses for a quadrant (error below
/// 2e-7; it is odd, and the cosine is even, so |θ/2| serves), beyond it by libm.
#[inline]
fn half_angle_sin_cos(angle: f32) -> (f32, f32) {
    let half = 0.5 * angle;
    let size = half.abs();
    if size <= core::f32::consts::FRAC_PI_2 {
        (
            half.sin_quadrant(),
            (core::f32::consts::FRAC_PI_2 - size).sin_quadrant(),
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
        /// The kernel that takes four joints an operation against the reference joint by
        /// joint: the same bits on x86-64 (the same operations in the same order), within
        /// 1e-6 elsewhere (where `Quat`'s product sums its terms in another order). Joint
        /// counts that are not multiples of four, offsets that have ended and angles past a
        /// half turn (the joint-by-joint fallback) included.
        #[test]
        fn four_joints_at_once_give_what_the_reference_gives_joint_by_joint(
            joints in proptest::collection::vec(
                (
                    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
                    (-0.1f32..3.6, -40.0f32..40.0, 0.0f32..0.6),
                    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
                ),
                1..12,
            ),
            t in -0.1f32..0.7,
        ) {
            let n = joints.len();
            let mut inertia = Inertialization::new(n);
            let mut pose = LocalPose::identity(n);
            let mut reference = Vec::with_capacity(n);
            for (i, ((ax, ay, az), (x0, v0, duration), (w, x, y, z))) in joints.into_iter().enumerate() {
                let axis = Vec3::new(ax, ay, az + 2.0).normalize();
                let offset = RotationOffset { axis, angle: Quintic::new(x0, v0, duration) };
                inertia.rotations[i / 4].set(i % 4, offset);
                inertia.duration = inertia.duration.max(offset.angle.t1);
                let mut rotation = Quat::new(w + 2.0, x, y, z).normalize();
                pose.rotations_mut()[i] = rotation;
                offset.rotate(t, &mut rotation);
                reference.push(rotation);
            }
            inertia.apply_in_place(t, &mut pose).unwrap();
            for (got, want) in pose.rotations().iter().zip(&reference) {
                if cfg!(target_arch = "x86_64") {
                    prop_assert_eq!(got.to_array().map(f32::to_bits), want.to_array().map(f32::to_bits));
                } else {
                    prop_assert!(got.max_abs_diff(*want) <= 1e-6, "{got:?} {want:?}");
                }
            }
        }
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
