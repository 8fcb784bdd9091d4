//! Turns the last `cargo bench --bench crowd` run into BENCHMARKS.md's crowd tables (printed
//! as Markdown) and the plot of frame time against the number of skeletons for both engines
//! (`docs/crowd.svg`). Every figure is criterion's median from that run; nothing is typed in.
//!
//! ```sh
//! cargo bench --bench crowd
//! cargo run --release --example crowd_plot
//! ```
//!
//! Criterion's results are read from `$CARGO_TARGET_DIR/criterion` (by default
//! `~/.cache/bevy_quat_anim/target`, where `.ci/run` builds).

use bevy_quat_anim_workspace::crowd::{Engine, fox};
use bevy_quat_anim_workspace::data::FOX;
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::error::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The engines in the benchmark, how the plot names them, and their colours.
const ENGINES: [(Engine, &str, RGBColor); 3] = [
    (Engine::QuatAnim, "bevy_quat_anim", RGBColor(214, 84, 38)),
    (
        Engine::BevyAnimation,
        "bevy_animation 0.19",
        RGBColor(38, 110, 196),
    ),
    (
        Engine::Still,
        "no animation (floor)",
        RGBColor(120, 120, 120),
    ),
];

/// Medians in milliseconds by (engine, N), for one criterion group.
type Medians = BTreeMap<(String, usize), f64>;

fn criterion_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(
        || {
            let home = std::env::var_os("HOME").unwrap_or_default();
            Path::new(&home).join(".cache/bevy_quat_anim/target")
        },
        PathBuf::from,
    );
    target.join("criterion")
}

/// Reads every `<group>/<engine>/<N>/new/estimates.json` median.
fn medians(group: &str) -> Result<Medians, Box<dyn Error>> {
    let mut out = Medians::new();
    let dir = criterion_dir().join(group);
    for engine in std::fs::read_dir(&dir).map_err(|e| format!("{}: {e}", dir.display()))? {
        let engine = engine?.path();
        let Some(name) = engine
            .file_name()
            .and_then(|n| n.to_str())
            .map(str::to_owned)
        else {
            continue;
        };
        if !Engine::ALL.iter().any(|engine| engine.id() == name) {
            continue;
        }
        for run in std::fs::read_dir(&engine)? {
            let run = run?.path();
            let Some(count) = run
                .file_name()
                .and_then(|n| n.to_str())
                .and_then(|n| n.parse().ok())
            else {
                continue;
            };
            let file = run.join("new/estimates.json");
            let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&file)?)?;
            let ns = json["median"]["point_estimate"]
                .as_f64()
                .ok_or_else(|| format!("{}: no median", file.display()))?;
            out.insert((name.clone(), count), ns / 1e6);
        }
    }
    Ok(out)
}

fn counts(medians: &Medians) -> Vec<usize> {
    let mut counts: Vec<usize> = medians.keys().map(|(_, n)| *n).collect();
    counts.sort_unstable();
    counts.dedup();
    counts
}

/// The Markdown table of one group: times, the raw ratio, and the cost above the floor of
/// still skeletons, per frame and per node (`nodes` per skeleton).
fn table(title: &str, medians: &Medians, nodes: usize) -> String {
    let get = |engine: Engine, n: usize| medians.get(&(engine.id().to_owned(), n)).copied();
    let mut out = format!(
        "{title}\n\n| N skeletons | bevy_quat_anim | bevy_animation | no animation | ratio \
         | ratio above the floor | ns per node above the floor (ours / theirs) |\n\
         |---:|---:|---:|---:|---:|---:|---:|\n"
    );
    for n in counts(medians) {
        let (Some(ours), Some(theirs)) = (get(Engine::QuatAnim, n), get(Engine::BevyAnimation, n))
        else {
            continue;
        };
        let floor = get(Engine::Still, n).unwrap_or(0.0);
        let per_joint = |ms: f64| (ms - floor) * 1e6 / (n * nodes) as f64;
        out += &format!(
            "| {n} | {ours:.3} ms | {theirs:.3} ms | {floor:.3} ms | {:.2} ({:.1}x) | {:.2} ({:.1}x) \
             | {:.1} / {:.1} |\n",
            ours / theirs,
            theirs / ours,
            (ours - floor) / (theirs - floor),
            (theirs - floor) / (ours - floor),
            per_joint(ours),
            per_joint(theirs),
        );
    }
    out
}

/// One log-log panel: milliseconds per frame against N, a line per engine.
fn panel(
    area: &DrawingArea<SVGBackend, plotters::coord::Shift>,
    title: &str,
    medians: &Medians,
    nodes: usize,
) -> Result<(), Box<dyn Error>> {
    let (lo, hi) = medians
        .values()
        .fold((f64::MAX, f64::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    let counts = counts(medians);
    let (first, last) = (counts[0] as f64, counts[counts.len() - 1] as f64);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (first * 0.8..last * 1.25).log_scale(),
            (lo * 0.7..hi * 1.4).log_scale(),
        )?;
    chart
        .configure_mesh()
        .x_desc(format!("skeletons ({nodes} nodes each)"))
        .y_desc("ms per frame (median)")
        .x_label_formatter(&|n| format!("{n:.0}"))
        .y_label_formatter(&|ms| format!("{ms}"))
        .draw()?;
    for (engine, label, colour) in ENGINES {
        let points: Vec<(f64, f64)> = counts
            .iter()
            .filter_map(|&n| {
                medians
                    .get(&(engine.id().to_owned(), n))
                    .map(|&ms| (n as f64, ms))
            })
            .collect();
        chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart.draw_series(points.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

fn main() -> ExitCode {
    let fox_path = match FOX.locate(None) {
        Ok(path) => path,
        Err(missing) => {
            eprintln!("{missing}");
            return ExitCode::from(2);
        }
    };
    match plot(&fox_path) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}

/// Prints the tables and writes the plot from the last crowd run.
fn plot(fox_path: &Path) -> Result<(), Box<dyn Error>> {
    // The rig the benchmark spawned, for the per-node figures.
    let nodes = fox(fox_path)?.0.names.len();
    let frame = medians("crowd_frame")?;
    let systems = medians("crowd_systems")?;
    println!(
        "{}",
        table(
            "Animation systems alone (`PostUpdate`, no propagation):",
            &systems,
            nodes,
        )
    );
    println!(
        "{}",
        table(
            "Whole frame (`App::update` with transform propagation):",
            &frame,
            nodes,
        )
    );
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/crowd.svg");
    let root = SVGBackend::new(&out, (1100, 460)).into_drawing_area();
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(550);
    panel(&left, "Whole frame, with propagation", &frame, nodes)?;
    panel(&right, "Animation systems alone", &systems, nodes)?;
    root.present()?;
    println!("wrote {}", out.display());
    Ok(())
}
