//! What the `compress` example does, where tests can call it: a BVH take, every animation
//! of a glTF file or a `.qanim.ron` clip compressed to `*.qanim.bin` files, with what each
//! achieved, and a decompressed take written back as BVH.

use bevy_quat_anim::KeyframeClip;
use bevy_quat_anim::import::gltf::{clips_from_gltf, rest_skeleton_from_gltf};
use bevy_quat_anim::quat_anim::bvh::Bvh;
use bevy_quat_anim::quat_anim::compress::{
    CompressError, CompressedClip, CompressionReport, CompressionSettings, compress,
};
use bevy_quat_anim::quat_anim::pose::LocalPose;
use bevy_quat_anim::quat_anim::{Interpolation, JointTracks, Quat, Skeleton, TrackCursor, Vec3};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How tall a standing person is, in metres: what a BVH take's units are guessed from
/// when none are given (CMU's takes come out at 0.0567 m a unit, against their stated
/// 0.056444; centimetre takes at about 0.01).
const PERSON_HEIGHT: f32 = 1.7;

/// How far keyframe reduction alone may move a key, for the comparison: the `mocap`
/// example's reduced take (0.5°, 5 mm).
pub const REDUCE_DEGREES: f32 = 0.5;
/// See [`REDUCE_DEGREES`].
pub const REDUCE_METRES: f32 = 0.005;

/// One compressed clip and what it achieved.
#[derive(Debug)]
pub struct Compressed {
    /// The animation's name (a glTF file's), or `None` for a file's one clip.
    pub name: Option<String>,
    /// The clip.
    pub clip: CompressedClip,
    /// Its sizes and errors.
    pub report: CompressionReport,
    /// Seconds the compression took.
    pub seconds: f32,
    /// The skeleton's metres per unit that the budget was measured in.
    pub metres_per_unit: f32,
    /// The source's bytes after keyframe reduction alone ([`REDUCE_DEGREES`],
    /// [`REDUCE_METRES`]), each key as its time and `f32`s.
    pub reduced_bytes: usize,
    /// The skeleton it was measured on, whose rest the clip's dropped channels take.
    pub skeleton: Skeleton,
}

impl Compressed {
    /// How tall the skeleton stands at rest, in its units: the span of its joints' heights
    /// in model space. What to check `metres_per_unit` against.
    #[must_use]
    pub fn rest_height(&self) -> f32 {
        let Ok(model) = self.skeleton.rest_model() else {
            return 0.0;
        };
        height_span(model.iter().map(|m| m.translation.y)).max(0.0)
    }
}

/// The highest of `heights` less the lowest (−∞ for none).
fn height_span(heights: impl Iterator<Item = f32>) -> f32 {
    let (low, high) = heights.fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), y| {
        (l.min(y), h.max(y))
    });
    high - low
}

/// `clip` decoded at each of `times`, each pose on `rest` (which its default channels keep).
fn decoded_poses(clip: &CompressedClip, rest: &LocalPose, times: &[f32]) -> Vec<LocalPose> {
    let mut cursor = TrackCursor::default();
    times
        .iter()
        .map(|&t| {
            let mut pose = rest.clone();
            let _ = clip.sample(t, &mut cursor, &mut pose);
            pose
        })
        .collect()
}

/// What one compression gives: the clip and its report, or why it failed.
type CompressResult = Result<(CompressedClip, CompressionReport), CompressError>;

/// What the input was read as, beside its clips: a BVH take can be written back.
#[derive(Debug)]
pub enum Input {
    /// A BVH take.
    Bvh(Bvh),
    /// A glTF file or a `.qanim.ron` clip.
    Other,
}

/// Compresses `input` (`.bvh` or a BVH under another extension, `.glb`/`.gltf`,
/// `.qanim.ron`) at `error_cm` centimetres. `metres_per_unit` overrides the skeleton's
/// units: by default 1 for glTF (its specification's metres) and for `.qanim.ron` (the
/// project's clips), and a BVH take's guessed from its height ([`bvh_metres_per_unit`]).
///
/// # Errors
/// A message naming the file and what failed: reading, parsing, compressing.
pub fn compress_file(
    input: &Path,
    error_cm: f32,
    metres_per_unit: Option<f32>,
) -> Result<(Vec<Compressed>, Input), String> {
    let shown = input.display();
    let bytes = std::fs::read(input).map_err(|e| format!("{shown}: {e}"))?;
    let name = input.to_string_lossy().to_lowercase();
    let settings = |unit: f32| CompressionSettings::in_units(unit).with_error(error_cm / 100.0);
    // Times one compression of `tracks` (the source, which keyframe reduction also reads).
    let run =
        |name: Option<String>,
         skeleton: Skeleton,
         tracks: &[Option<JointTracks<'_>>],
         unit: f32,
         compressing: &dyn Fn(&Skeleton, &CompressionSettings) -> CompressResult| {
            let started = Instant::now();
            let (clip, report) =
                compressing(&skeleton, &settings(unit)).map_err(|e| format!("{shown}: {e}"))?;
            let seconds = started.elapsed().as_secs_f32();
            Ok::<_, String>(Compressed {
                name,
                clip,
                report,
                seconds,
                metres_per_unit: unit,
                reduced_bytes: reduced_bytes(tracks, unit),
                skeleton,
            })
        };
    // A clip keeps its duration, markers and root motion in the file.
    let run_clip = |name: Option<String>, skeleton: Skeleton, clip: &KeyframeClip, unit: f32| {
        let tracks = clip.tracks_of(&skeleton.names);
        run(name, skeleton, &tracks, unit, &|skeleton, settings| {
            clip.compressed_keys(skeleton, settings)
        })
    };
    if name.ends_with(".glb") || name.ends_with(".gltf") {
        let skeleton = rest_skeleton_from_gltf(&bytes).map_err(|e| format!("{shown}: {e}"))?;
        let clips = clips_from_gltf(&bytes).map_err(|e| format!("{shown}: {e}"))?;
        let unit = metres_per_unit.unwrap_or(1.0);
        let mut out = Vec::new();
        for (animation, clip) in clips {
            out.push(run_clip(Some(animation), skeleton.clone(), &clip, unit)?);
        }
        return Ok((out, Input::Other));
    }
    let text = String::from_utf8(bytes).map_err(|_| format!("{shown}: not UTF-8 text"))?;
    if name.ends_with(".ron") {
        let clip =
            KeyframeClip::from_ron_str(&text, &shown.to_string()).map_err(|e| e.to_string())?;
        // A clip without a skeleton: each joint on its own, at rest unrotated.
        let names: Vec<String> = clip.tracks().map(|(n, _)| n.to_owned()).collect();
        let skeleton = Skeleton::from_offsets(names.iter().map(|n| (n.as_str(), None, Vec3::ZERO)));
        let unit = metres_per_unit.unwrap_or(1.0);
        return Ok((vec![run_clip(None, skeleton, &clip, unit)?], Input::Other));
    }
    let bvh = Bvh::parse(&text).map_err(|e| format!("{shown}: {e}"))?;
    let source = bvh
        .tracks(Interpolation::Slerp)
        .map_err(|e| format!("{shown}: {e}"))?;
    let tracks: Vec<Option<JointTracks<'_>>> = source
        .iter()
        .map(|(r, t)| Some(JointTracks::from((r, t.as_ref()))))
        .collect();
    let unit = metres_per_unit.unwrap_or_else(|| bvh_metres_per_unit(&bvh));
    let compressed = run(
        None,
        bvh.rest_skeleton(),
        &tracks,
        unit,
        &|skeleton, settings| compress(skeleton, &tracks, settings),
    )?;
    Ok((vec![compressed], Input::Bvh(bvh)))
}

/// The bytes of `tracks` reduced by [`REDUCE_DEGREES`] and [`REDUCE_METRES`] (in metres, so
/// that many of the skeleton's units): a rotation key's time and four floats, a vector key's
/// time and three.
fn reduced_bytes(tracks: &[Option<JointTracks<'_>>], metres_per_unit: f32) -> usize {
    let metres = REDUCE_METRES / metres_per_unit;
    tracks
        .iter()
        .flatten()
        .map(|t| {
            let vectors = [t.translation, t.scale].into_iter().flatten();
            20 * t.rotation.reduce(REDUCE_DEGREES.to_radians()).len()
                + vectors.map(|v| 16 * v.reduce(metres).len()).sum::<usize>()
        })
        .sum()
}

/// A BVH take's metres per unit, guessed from how tall its skeleton stands at rest (its
/// joints and end sites, unrotated) against a person's 1.7 m.
#[must_use]
pub fn bvh_metres_per_unit(bvh: &Bvh) -> f32 {
    let rest = vec![Quat::IDENTITY; bvh.skeleton.joints.len()];
    let at = bvh.skeleton.forward_kinematics(&rest, Vec3::ZERO);
    let heights = at
        .joints
        .iter()
        .chain(at.end_sites.iter().flatten())
        .map(|p| p.y);
    let tall = height_span(heights);
    if tall.is_finite() && tall > 0.0 {
        PERSON_HEIGHT / tall
    } else {
        1.0
    }
}

/// The take `bvh` with its frames decompressed from `compressed` (sampled at the take's own
/// frame times, on its skeleton's rest).
#[must_use]
pub fn decompressed_bvh(bvh: &Bvh, compressed: &Compressed) -> Bvh {
    let poses = decoded_poses(&compressed.clip, &compressed.skeleton.rest, &bvh.times());
    bvh.with_poses(&poses)
}

/// Where a clip of `output` goes: `output` itself for a file's one clip, or with the
/// animation's name before `.qanim.bin` for one of several (`fox.qanim.bin` and "Walk":
/// `fox.Walk.qanim.bin`).
#[must_use]
pub fn output_path(output: &Path, animation: Option<&str>) -> PathBuf {
    let Some(animation) = animation else {
        return output.to_path_buf();
    };
    let file = output
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let stem = file.strip_suffix(".qanim.bin").unwrap_or(&file);
    let safe: String = animation
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    output.with_file_name(format!("{stem}.{safe}.qanim.bin"))
}
