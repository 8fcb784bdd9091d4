//! One-shots (Unreal's montages, Unity's one-shot states): a clip played once over what
//! plays, blended in at its start and out before its end, or out early when something
//! interrupts it. The weight envelope, engine-agnostic.

use super::desc::Curve;

/// A one-shot's weight over its own time: up from 0 over `blend_in`, 1, then down to 0
/// over the last `blend_out` seconds of `duration`, each along `curve`. Where the blends
/// overlap (a clip shorter than both), the lower of the two.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OneShotEnvelope {
    /// The clip's length played, seconds.
    pub duration: f32,
    /// Seconds to blend in.
    pub blend_in: f32,
    /// Seconds to blend out, before the end.
    pub blend_out: f32,
    /// The blends' shape.
    pub curve: Curve,
}

impl OneShotEnvelope {
    /// The weight at time `t` into the one-shot: 0 before 0 and from `duration` on.
    #[must_use]
    pub fn weight(&self, t: f32) -> f32 {
        if !(t >= 0.0 && t < self.duration) {
            return 0.0;
        }
        let rise = ramp(self.curve, t, self.blend_in);
        let fall = ramp(self.curve, self.duration - t, self.blend_out);
        rise.min(fall)
    }

    /// The weight `since` seconds after an interruption at `from` (the weight then): down to
    /// 0 over `over` seconds along the curve, so an interrupted one-shot fades from where it
    /// was, without a pop.
    #[must_use]
    pub fn interrupted(&self, from: f32, since: f32, over: f32) -> f32 {
        from * (1.0 - ramp(self.curve, since, over))
    }
}

/// The curve's weight `t` seconds into a ramp of `length` seconds (1 from `length` on, and
/// for a ramp of no length).
fn ramp(curve: Curve, t: f32, length: f32) -> f32 {
    if length > 0.0 {
        curve.weight(t / length)
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const WAVE: OneShotEnvelope = OneShotEnvelope {
        duration: 1.5,
        blend_in: 0.25,
        blend_out: 0.5,
        curve: Curve::Linear,
    };

    #[test]
    fn it_rises_holds_and_falls_to_zero_exactly_at_its_end() {
        assert_eq!(WAVE.weight(0.0), 0.0);
        assert!((WAVE.weight(0.125) - 0.5).abs() < 1e-6);
        assert_eq!(WAVE.weight(0.6), 1.0);
        assert!((WAVE.weight(1.25) - 0.5).abs() < 1e-6);
        assert_eq!(WAVE.weight(1.5), 0.0);
        assert_eq!(WAVE.weight(-0.1), 0.0);
        assert_eq!(WAVE.weight(f32::NAN), 0.0);
    }

    #[test]
    fn a_clip_shorter_than_its_blends_peaks_below_one() {
        let short = OneShotEnvelope {
            duration: 0.5,
            ..WAVE
        };
        let peak = (0..=100)
            .map(|i| short.weight(i as f32 * 0.005))
            .fold(0.0f32, f32::max);
        assert!(peak < 1.0 && peak > 0.5, "{peak}");
    }

    proptest! {
        #[test]
        fn the_envelope_and_its_interruption_never_jump(
            t in 0.0f32..1.5, dt in 0.0001f32..0.01, cut in 0.0f32..1.5
        ) {
            // The steepest slope: 1 over the shorter blend, for a linear ramp.
            let slope = 1.0 / WAVE.blend_in.min(WAVE.blend_out);
            prop_assert!((WAVE.weight(t + dt) - WAVE.weight(t)).abs() <= slope * dt + 1e-5);
            let from = WAVE.weight(cut);
            prop_assert!((WAVE.interrupted(from, 0.0, 0.2) - from).abs() < 1e-6);
            prop_assert_eq!(WAVE.interrupted(from, 0.2, 0.2), 0.0);
        }
    }
}
