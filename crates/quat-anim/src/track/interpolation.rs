//! How a track moves between its keys: the modes of rotation and of vector tracks.

/// How a [`RotationTrack`](super::RotationTrack) moves between two keys.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Interpolation {
    /// Hold each key until the next one.
    Step,
    /// [`Quat::nlerp`](crate::Quat::nlerp): on the great arc, not at constant speed.
    Nlerp,
    /// [`Quat::slerp`](crate::Quat::slerp): on the great arc at constant speed.
    #[default]
    Slerp,
    /// [`Quat::fast_slerp`](crate::Quat::fast_slerp): slerp to within 7.8·10⁻⁴ rad, cheaper.
    FastSlerp,
    /// [`Quat::squad`](crate::Quat::squad) with time-weighted control points: a C¹ curve
    /// (continuous angular velocity) through the keys, for any key spacing.
    Squad,
    /// glTF's `CUBICSPLINE`: a Hermite curve per segment from each key's in-tangent, value and
    /// out-tangent, normalised.
    CubicSpline,
}

impl Interpolation {
    /// Every mode, for menus.
    pub const ALL: [Self; 6] = [
        Self::Step,
        Self::Nlerp,
        Self::Slerp,
        Self::FastSlerp,
        Self::Squad,
        Self::CubicSpline,
    ];

    /// The mode of a translation track that goes with this rotation mode: `Step` and
    /// `CubicSpline` keep their meaning, every other mode is `Linear`.
    #[inline]
    #[must_use]
    pub const fn for_translation(self) -> Vec3Interpolation {
        match self {
            Self::Step => Vec3Interpolation::Step,
            Self::CubicSpline => Vec3Interpolation::CubicSpline,
            Self::Nlerp | Self::Slerp | Self::FastSlerp | Self::Squad => Vec3Interpolation::Linear,
        }
    }
}

/// How a [`Vec3Track`](super::Vec3Track) moves between two keys.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Vec3Interpolation {
    /// Hold each key until the next one.
    Step,
    /// Straight lines between keys.
    #[default]
    Linear,
    /// glTF's `CUBICSPLINE`: a Hermite curve from in-tangent, value and out-tangent per key.
    CubicSpline,
}
