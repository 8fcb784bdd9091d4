//! Compresses a clip to `*.qanim.bin` (issue 27): a BVH take, every animation of a glTF file
//! (one file each, named after it) or a `.qanim.ron` clip, at an error budget measured as ACL
//! measures it (virtual vertices 3 cm from each joint, in model space). Prints, per clip, the
//! raw bytes as ACL counts them, the bytes after keyframe reduction alone (0.5°, 5 mm, as
//! the `mocap` example reduces), the compressed bytes and the ratio, the worst and the
//! 99th-percentile error, and how long it took; `--write-bvh` writes a BVH take back
//! decompressed, sampled at its own frames, for any BVH tool to check.
//!
//! ```text
//! cargo run --release --example compress -- IN OUT.qanim.bin [--error CM] [--units M] [--write-bvh FILE]
//! cargo run --release --example compress -- ../shared/data/mocap/cmu_131_01.bvh /tmp/walk.qanim.bin --write-bvh /tmp/walk.bvh
//! ```
//!
//! `--error`: the budget in centimetres (default 0.01). `--units`: the skeleton's metres per
//! unit (default: glTF and `.qanim.ron` 1, a BVH take guessed from its height).

use bevy_quat_anim_workspace::compression::{Input, compress_file, decompressed_bvh, output_path};
use std::path::PathBuf;
use std::process::ExitCode;

const USAGE: &str =
    "usage: compress IN OUT.qanim.bin [--error CM] [--units METRES_PER_UNIT] [--write-bvh FILE]";

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("{message}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let (mut paths, mut error_cm, mut units, mut bvh_out) = (Vec::new(), 0.01f32, None, None);
    while let Some(arg) = args.next() {
        let mut value = |what: &str| args.next().ok_or(format!("{arg} needs {what}\n{USAGE}"));
        match arg.as_str() {
            "--error" => error_cm = number(&value("centimetres")?)?,
            "--units" => units = Some(number(&value("metres per unit")?)?),
            "--write-bvh" => bvh_out = Some(PathBuf::from(value("a file")?)),
            "-h" | "--help" => return Err(USAGE.into()),
            _ => paths.push(PathBuf::from(arg)),
        }
    }
    let [input, output] = <[PathBuf; 2]>::try_from(paths).map_err(|_| USAGE.to_string())?;
    let (clips, source) = compress_file(&input, error_cm, units)?;
    for compressed in &clips {
        let path = output_path(&output, compressed.name.as_deref());
        std::fs::write(&path, compressed.clip.to_bytes())
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let r = &compressed.report;
        println!(
            "{}: raw {} B, reduced {} B, compressed {} B, {:.2}:1, worst {:.4} cm, 99th percentile {:.4} cm, {:.2} s ({} m a unit, the skeleton {:.3} units tall at rest)",
            path.display(),
            r.raw_bytes,
            compressed.reduced_bytes,
            r.compressed_bytes,
            r.ratio(),
            r.worst_error * 100.0,
            r.p99_error * 100.0,
            compressed.seconds,
            compressed.metres_per_unit,
            compressed.rest_height(),
        );
    }
    if let Some(file) = bvh_out {
        let (Input::Bvh(bvh), [compressed]) = (&source, clips.as_slice()) else {
            return Err("--write-bvh needs a BVH take as its input".into());
        };
        std::fs::write(&file, decompressed_bvh(bvh, compressed).to_bvh_string())
            .map_err(|e| format!("{}: {e}", file.display()))?;
        println!(
            "{}: the take decompressed, at its {} frames",
            file.display(),
            bvh.frame_count()
        );
    }
    Ok(())
}

fn number(text: &str) -> Result<f32, String> {
    text.parse()
        .ok()
        .filter(|v: &f32| v.is_finite() && *v > 0.0)
        .ok_or_else(|| format!("{text:?} is not a positive number\n{USAGE}"))
}
