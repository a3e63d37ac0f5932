#!/usr/bin/env python3
"""A/B timing of two ibsweep binaries on two-filament cases at the ch. 7 campaign's settings.

usage: scripts/bench_ab.py BASE_BIN NEW_BIN [--t-end T] [--repeats R] [--labels A,B]
                           [--md OUT.md]

Runs each case of CASES with `ibsweep case … --threads 1` (sweeps/two_filaments.toml's
[params], its D per L), the two binaries alternated R times, one run at a time, and prints
Markdown: per case the median wall seconds of each binary (the process's elapsed time), the
ratio base/new, whether the two runs' time series and result columns are bitwise equal
(everything but timing and provenance), and the largest difference of the filaments' β over
the time series. `--labels` names the binaries in the table (default:
their paths). Both binaries run in the same session on the same
machine, so the ratio is what holds when the machine is noisy; the seconds are not.
"""
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import polars as pl

from run_tables import emit, take_md

SETTINGS = ["bending_trapezoid=true", "N=0", "point_spacing=0.26", "contact_range=0",
            "contact_gap=1"]
# (L, D, K, Kb): a rigid and a soft pair per length, the soft ones the campaign's most tumbling
CASES = [(0.1, 0.3, 10.0, 0.1), (0.1, 0.3, 32.0, 0.001),
         (0.2, 0.3, 10.0, 0.1), (0.2, 0.3, 32.0, 0.001),
         (0.3, 0.33, 10.0, 0.1), (0.3, 0.33, 32.0, 0.001)]
# columns that differ between two runs of the same case by design
VOLATILE = {"wall_seconds", "cell_steps_per_second", "checkpoints_written",
            "checkpoint_seconds", "git_commit", "git_dirty", "source_hash", "host",
            "finished_unix", "ibsweep_version"}


def run(binary, case, t_end, out):
    L, D, K, Kb = case
    sets = SETTINGS + [f"L={L}", f"D={D}", f"K={K}", f"Kb={Kb}", f"t_end={t_end}"]
    args = [binary, "case", "two_filaments_shear", "--threads", "1", "--out", str(out)]
    for s in sets:
        args += ["--set", s]
    start = time.perf_counter()
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def same_results(a, b):
    """Whether the two runs' results are bitwise equal, and the largest difference of the
    filaments' β (degrees) over the time series."""
    ta, tb = pl.read_parquet(a / "timeseries.parquet"), pl.read_parquet(b / "timeseries.parquet")
    sa, sb = pl.read_parquet(a / "summary.parquet"), pl.read_parquet(b / "summary.parquet")
    cols = [c for c in sa.columns if c not in VOLATILE]
    beta = [c for c in ta.columns if c.endswith("_beta_deg")]
    dbeta = max((ta[c] - tb[c]).abs().max() for c in beta) if ta.height == tb.height else None
    return ta.equals(tb) and sa.select(cols).equals(sb.select(cols)), dbeta


def main(argv):
    md, argv = take_md(argv)
    t_end, repeats = 1.0, 2
    if "--t-end" in argv:
        i = argv.index("--t-end")
        t_end = float(argv[i + 1])
        del argv[i:i + 2]
    if "--repeats" in argv:
        i = argv.index("--repeats")
        repeats = int(argv[i + 1])
        del argv[i:i + 2]
    labels = None
    if "--labels" in argv:
        i = argv.index("--labels")
        labels = argv[i + 1].split(",")
        del argv[i:i + 2]
    if len(argv) != 2:
        sys.exit(__doc__)
    base, new = argv
    names = labels if labels and len(labels) == 2 else [base, new]
    lines = [f"A/B of {names[0]} (base) and {names[1]} (new): {len(CASES)} two-filament cases",
             f"at the ch. 7 campaign's settings, t_end = {t_end}, one thread, the binaries",
             f"alternated {repeats}×; median elapsed seconds (`scripts/bench_ab.py`).", "",
             "| L | K | Kb | base s | new s | base/new | bitwise equal | max Δβ (°) |",
             "|---|---|---|---|---|---|---|---|"]
    totals = [0.0, 0.0]
    with tempfile.TemporaryDirectory() as tmp:
        for case in CASES:
            times = ([], [])
            for r in range(repeats):
                for k, binary in enumerate((base, new)):
                    times[k].append(run(binary, case, t_end, Path(tmp) / f"{k}"))
            equal, dbeta = same_results(Path(tmp) / "0", Path(tmp) / "1")
            tb, tn = statistics.median(times[0]), statistics.median(times[1])
            totals[0] += tb
            totals[1] += tn
            L, _, K, Kb = case
            lines.append(f"| {L} | {K:g} | {Kb:g} | {tb:.2f} | {tn:.2f} | {tb / tn:.2f} | "
                         f"{'yes' if equal else 'no'} | "
                         f"{'–' if dbeta is None else f'{dbeta:.1e}'} |")
            print(lines[-1], file=sys.stderr)
    lines += ["", f"Sum of medians: {totals[0]:.1f} s against {totals[1]:.1f} s, "
              f"base/new = {totals[0] / totals[1]:.2f}."]
    emit("\n".join(lines) + "\n", md)


if __name__ == "__main__":
    main(sys.argv[1:])
