//! IEEE 754 half floats, for the clip-wide ranges a file stores: the conversions the format
//! needs, rounded the way the ranges need (a minimum down, an end up), offline only.

/// The largest finite half float.
pub(super) const MAX: f32 = 65504.0;

/// The half float of these bits, exactly (infinities and NaNs as such).
pub(super) fn to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exponent = i32::from((h >> 10) & 0x1f);
    let mantissa = f32::from(h & 0x3ff);
    sign * match exponent {
        0 => mantissa * (2.0f32).powi(-24),
        31 if mantissa == 0.0 => f32::INFINITY,
        31 => f32::NAN,
        _ => (1.0 + mantissa / 1024.0) * (2.0f32).powi(exponent - 15),
    }
}

/// The bits of the largest half float at or below `v` (`v` finite, within ±[`MAX`]).
pub(super) fn floor(v: f32) -> u16 {
    if v >= 0.0 {
        magnitude_at_most(v)
    } else {
        0x8000 | magnitude_at_least(-v)
    }
}

/// The bits of the smallest half float at or above `v` (`v` finite, within ±[`MAX`]).
pub(super) fn ceil(v: f32) -> u16 {
    if v > 0.0 {
        magnitude_at_least(v)
    } else {
        // −0 for 0: the magnitude at most |v| of a non-positive v.
        0x8000 | magnitude_at_most(-v)
    }
}

/// The largest positive half's bits whose value is at most `m` (≥ 0): positive halves
/// order as their bits do, so a bisection over them.
fn magnitude_at_most(m: f32) -> u16 {
    let (mut low, mut high) = (0u16, 0x7bff);
    while low < high {
        let mid = low + (high - low).div_ceil(2);
        if to_f32(mid) <= m {
            low = mid;
        } else {
            high = mid - 1;
        }
    }
    low
}

/// The smallest positive half's bits whose value is at least `m` (≥ 0).
fn magnitude_at_least(m: f32) -> u16 {
    let at_most = magnitude_at_most(m);
    if to_f32(at_most) >= m {
        at_most
    } else {
        (at_most + 1).min(0x7bff)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halves_by_hand_and_rounding_brackets_the_value() {
        assert_eq!(to_f32(0x3c00), 1.0);
        assert_eq!(to_f32(0xc000), -2.0);
        assert_eq!(to_f32(0x7bff), MAX);
        assert_eq!(to_f32(0x0001), 2f32.powi(-24));
        assert_eq!(to_f32(0x3555), 0.333_251_95);
        for v in [
            0.0, 1.0, -1.0, 0.1, -0.1, 1e-6, -1e-6, 123.456, -65000.0, 0.999_9,
        ] {
            let (down, up) = (to_f32(floor(v)), to_f32(ceil(v)));
            assert!(down <= v && v <= up, "{v}: {down} {up}");
            assert!(up - down <= v.abs() * 1e-3 + 1e-7, "{v}: {down} {up}");
        }
        assert_eq!(to_f32(floor(0.5)), 0.5);
        assert_eq!(to_f32(ceil(0.5)), 0.5);
    }
}
