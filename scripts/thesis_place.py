#!/usr/bin/env python3
"""Files the tables and figures that the validation scripts wrote into a scratch folder under
results/thesis/chN/ by the chapter each belongs to (its name says which: wavy_* ch. 3;
jeffery_*, orbit_*, diatoms*, single_filament_* ch. 4; oscillatory*, osc_tips/ ch. 5; mb_*,
membrane_* ch. 6; tf_*, two_filaments* ch. 7), keeping data/ subfolders. A name that fits no
chapter is an error and nothing is moved.

Usage: scripts/thesis_place.py SCRATCH [DEST=results/thesis]"""
import os
import shutil
import sys


def chapter(rel):
    base = os.path.basename(rel)
    if base.startswith("wavy_"):
        return "ch3"
    if rel.startswith("data/osc_tips/") or base.startswith("oscillatory"):
        return "ch5"
    if base.startswith(("tf_", "series_tf_", "two_filaments")):
        return "ch7"
    if base.startswith(("mb_", "series_mb_", "membrane")):
        return "ch6"
    if base.startswith(("jeffery", "orbit", "diatoms", "single_filament")):
        return "ch4"
    if base == "series_cases.txt":  # both chapters' time-series cases
        return ""
    return None


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    src = sys.argv[1]
    dest = sys.argv[2] if len(sys.argv) == 3 else "results/thesis"
    plan = []
    for root, _, names in os.walk(src):
        for name in names:
            rel = os.path.relpath(os.path.join(root, name), src)
            ch = chapter(rel)
            if ch is None:
                sys.exit(f"thesis_place.py: {rel} fits no chapter; nothing moved")
            plan.append((rel, os.path.join(dest, ch, rel)))
    for rel, target in sorted(plan):
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.move(os.path.join(src, rel), target)
    print(f"{len(plan)} files filed under {dest}/ch3 … ch7")


if __name__ == "__main__":
    main()
