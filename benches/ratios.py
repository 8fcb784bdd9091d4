#!/usr/bin/env python3
"""Prints a Markdown table of criterion medians and ratios from the last `cargo bench` run.

Usage: python3 benches/ratios.py [CARGO_TARGET_DIR]
Benchmarks are criterion's group/implementation/parameter; within a group and parameter the
first implementation found in BASELINES is the denominator of the ratio.
"""
import json
import os
import sys
from pathlib import Path

BASELINES = ["glam", "glam_search_slerp", "glam_slerp_loop", "bevy_animation", "scalar"]

target = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get(
    "CARGO_TARGET_DIR", Path.home() / ".cache/bevy_quat_anim/target"))
root = target / "criterion"
print("| group | parameter | implementation | median | ratio to baseline |")
print("|---|---|---|---:|---:|")
for group in sorted(p for p in root.iterdir() if p.is_dir() and p.name != "report"):
    medians = {}
    for estimates in group.glob("*/*/new/estimates.json"):
        parameter = estimates.parent.parent.name
        implementation = estimates.parent.parent.parent.name
        medians[(parameter, implementation)] = json.loads(estimates.read_text())["median"]["point_estimate"]
    parameters = sorted({p for p, _ in medians}, key=lambda p: (len(p), p))
    for parameter in parameters:
        row = {i: ns for (p, i), ns in medians.items() if p == parameter}
        baseline = next((row[b] for b in BASELINES if b in row), None)
        if baseline is None:  # e.g. glam's slerp loop sits in its own parameter column
            baseline = next((ns for (p, i), ns in medians.items() if i in BASELINES), None)
        for implementation, ns in sorted(row.items()):
            ratio = f"{ns / baseline:.2f}" if baseline else "-"
            print(f"| {group.name} | {parameter} | {implementation} | {ns / 1000:.2f} µs | {ratio} |")
