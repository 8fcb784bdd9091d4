//! The float blending job: layers' curves, morph weights and other animated floats into one
//! set, by the same rule the pose's translations blend by.

use super::error::{PoseError, require};

/// One layer of a [`blend_floats`]: its values and its weight at each of them (a layer that
/// does not animate a float weighs 0 there). Weights that are negative or NaN count as 0.
#[derive(Clone, Copy, Debug)]
pub struct FloatLayer<'a> {
    /// The layer's value of each float.
    pub values: &'a [f32],
    /// Its weight at each float.
    pub weights: &'a [f32],
}

impl FloatLayer<'_> {
    #[inline(always)]
    fn weight_at(&self, i: usize) -> f32 {
        let w = self.weights[i];
        if w > 0.0 { w } else { 0.0 }
    }
}

/// Blends `layers` into `output`, then adds `additive` on top: at each float i, with wₗ a
/// layer's weight there and W = Σ wₗ,
///
/// output = Σ wₗ vₗ / W, and below `threshold` the default dᵢ joins the sum at weight
/// `threshold` − W (so a float no layer animates is at its default, and one whose layers
/// fade out slides there);
///
/// then output += Σ aₖ vₖ over the additive layers, each at its weight aₖ: [`blend`]'s rule
/// for translations, float by float.
///
/// Contract: `defaults` and every layer's values and weights hold at least `output.len()`
/// floats. No allocation.
///
/// # Errors
/// [`PoseError::TooShort`] naming the input that is too small; nothing is written.
///
/// [`blend`]: super::blend
pub fn blend_floats(
    layers: &[FloatLayer<'_>],
    additive: &[FloatLayer<'_>],
    defaults: &[f32],
    threshold: f32,
    output: &mut [f32],
) -> Result<(), PoseError> {
    const JOB: &str = "blend_floats";
    let n = output.len();
    require(JOB, "the defaults", n, defaults.len())?;
    for layer in layers.iter().chain(additive) {
        require(JOB, "a layer's values", n, layer.values.len())?;
        require(JOB, "a layer's weights", n, layer.weights.len())?;
    }
    let threshold = if threshold > 0.0 { threshold } else { 0.0 };
    for (i, out) in output.iter_mut().enumerate() {
        let (mut sum, mut total) = (0.0, 0.0);
        for layer in layers {
            let w = layer.weight_at(i);
            sum += w * layer.values[i];
            total += w;
        }
        if total < threshold {
            sum += (threshold - total) * defaults[i];
            total = threshold;
        }
        *out = if total > 0.0 {
            sum / total
        } else {
            defaults[i]
        };
        for layer in additive {
            *out += layer.weight_at(i) * layer.values[i];
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layers_normalise_the_default_fills_below_the_threshold_and_offsets_add() {
        let a = FloatLayer {
            values: &[1.0, 1.0, 1.0],
            weights: &[0.75, 0.05, 0.0],
        };
        let b = FloatLayer {
            values: &[3.0, 3.0, 3.0],
            weights: &[0.25, 0.0, -1.0],
        };
        let lean = FloatLayer {
            values: &[10.0, 10.0, 10.0],
            weights: &[0.5, 0.0, 1.0],
        };
        let defaults = [-1.0, -1.0, 2.0];
        let mut out = [f32::NAN; 3];
        blend_floats(&[a, b], &[lean], &defaults, 0.1, &mut out).unwrap();
        // 0: (0.75·1 + 0.25·3) / 1 = 1.5, plus 0.5·10.
        // 1: 0.05 of the layer and 0.05 of the default: (0.05·1 − 0.05) / 0.1 = 0.
        // 2: no weight at all (a negative one counts as 0): the default, plus 10.
        assert_eq!(out, [6.5, 0.0, 12.0]);
        let short = blend_floats(&[a], &[], &defaults[..2], 0.1, &mut out);
        assert!(matches!(
            short,
            Err(PoseError::TooShort {
                what: "the defaults",
                needed: 3,
                got: 2,
                ..
            })
        ));
        // With threshold 0 a float every layer leaves is at its default.
        let none = FloatLayer {
            values: &[5.0],
            weights: &[0.0],
        };
        let mut one = [0.0];
        blend_floats(&[none], &[], &[4.0], 0.0, &mut one).unwrap();
        assert_eq!(one, [4.0]);
    }
}
