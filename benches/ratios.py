#!/usr/bin/env python3
"""Prints a Markdown table of criterion medians and ratios from the last `cargo bench` run.

Usage: python3 benches/ratios.py [CARGO_TARGET_DIR]
Each criterion group holds one benchmark per implementation; the first listed in BASELINES
for the group is the denominator of the ratio.
"""
import json
import os
import sys
from pathlib import Path

BASELINES = ["glam", "glam_search_slerp"]

target = Path(sys.argv[1] if len(sys.argv) > 1 else os.environ.get(
    "CARGO_TARGET_DIR", Path.home() / ".cache/bevy_quat_anim/target"))
root = target / "criterion"
print("| group | implementation | median | ratio to baseline |")
print("|---|---|---:|---:|")
for group in sorted(p for p in root.iterdir() if p.is_dir() and p.name != "report"):
    medians = {}
    for estimates in group.glob("*/*/new/estimates.json"):
        implementation = estimates.parent.parent.parent.name
        medians[implementation] = json.loads(estimates.read_text())["median"]["point_estimate"]
    baseline = next((medians[b] for b in BASELINES if b in medians), None)
    for implementation, ns in sorted(medians.items()):
        ratio = f"{ns / baseline:.2f}" if baseline else "-"
        print(f"| {group.name} | {implementation} | {ns / 1000:.2f} µs | {ratio} |")
