#!/usr/bin/env python3
"""The stretch ripple of the soft membrane with and without the spacing filter.

usage: scripts/membrane_ripple.py IBSWEEP_BIN [--md OUT.md]

Runs the membrane at Hy = 0.75, Kb = 0.1, L = 1 (sweeps/membrane.toml's settings otherwise) with
the spacing filter at 4σ (the default), 2σ and off, to t = 4 with `--fields vtk` at the end, and
reads the final body points (fields/bodies_t*.vtp). For each run it prints the flow-rate ratio,
the elastic energy at t = 4, and the link lengths' relative deviation from their mean split by
wavelength into bands in units of σ. The series is the filter's own: a cosine series over the
links between the first and last points the pins do not hold (points 1 … N − 2), mode j of
wavelength 2ℓ/j for that range's length ℓ, so the filter at wσ removes the modes shorter than
wσ there (what the step adds after the filter remains); the Gaussian of width σ hides from the
fluid what is shorter than about 2σ. Two more columns measure position and leakage: the
membrane's mid-point height, and the flux between it and the top wall, ψ(top) − ψ(membrane),
from the stream function of the final fields/flow_t*.vtr at each point (smallest and largest
along the membrane; an impermeable membrane keeps it the same at every x), and two more split
the ripple's rms between the outer quarters of the links (next to the pins) and the middle half.
"""
import math
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import polars as pl
from run_tables import body_snapshots, emit, take_md

SIGMA = 1.0 / 32.0  # the membrane scene's kernel_sigma
SETTINGS = ["Hy=0.75", "Kb=0.1", "L=1"]
FILTERS = [4.0, 2.0, 0.0]
BANDS = [(8.0, math.inf), (4.0, 8.0), (2.0, 4.0), (0.0, 2.0)]


def gap_flux(folder, points, lx=4.0, ly=1.0):
    """(min, max) over the membrane's points of ψ(top wall) − ψ(point), ψ bilinear on nodes."""
    text = sorted((folder / "fields").glob("flow_t*.vtr"))[-1].read_text()
    ext = [int(x) for x in re.search(r'WholeExtent="([^"]+)"', text).group(1).split()]
    nx, ny = ext[1], ext[3]
    raw = re.search(r'Name="psi"[^>]*>([^<]+)<', text).group(1).split()
    psi = [[float(raw[j * (nx + 1) + i]) for i in range(nx + 1)] for j in range(ny + 1)]
    hx, hy = lx / nx, ly / ny

    def at(x, y):
        i, j = min(int(x / hx), nx - 1), min(int(y / hy), ny - 1)
        tx, ty = x / hx - i, y / hy - j
        return ((1 - tx) * (1 - ty) * psi[j][i] + tx * (1 - ty) * psi[j][i + 1]
                + (1 - tx) * ty * psi[j + 1][i] + tx * ty * psi[j + 1][i + 1])

    flux = [psi[ny][nx // 2] - at(x, y) for x, y in points]
    return min(flux), max(flux)


def link_deviations(points):
    """Each link's length relative to the mean link, minus one, and the summed length."""
    ds = [math.dist(a, b) for a, b in zip(points, points[1:])]
    mean = sum(ds) / len(ds)
    return [d / mean - 1.0 for d in ds], sum(ds)


def band_amplitudes(dev, total):
    """RMS of the deviations `dev` (links of summed length `total`) in each wavelength band of
    BANDS (units of σ), and over all of them."""
    m = len(dev)
    out = [0.0] * len(BANDS)
    for j in range(1, m):
        c = 2.0 / m * sum(d * math.cos(math.pi * j * (k + 0.5) / m) for k, d in enumerate(dev))
        wavelength = 2.0 * total / j / SIGMA
        for b, (lo, hi) in enumerate(BANDS):
            if lo <= wavelength < hi:
                out[b] += c * c / 2.0
    rms = math.sqrt(sum(d * d for d in dev) / m)
    return rms, [math.sqrt(x) for x in out]


def ripple_by_region(dev):
    """RMS of the deviations `dev` over the outer quarters of the links and over the middle
    half: where along the membrane the ripple sits."""
    q = len(dev) // 4
    outer, middle = dev[:q] + dev[-q:], dev[q:-q]
    return tuple(math.sqrt(sum(d * d for d in v) / len(v)) for v in (outer, middle))


def main():
    args = sys.argv[1:]
    md, args = take_md(args)
    if len(args) != 1:
        sys.exit(__doc__)
    head = ["spacing filter", "flow-rate ratio", "elastic energy (t = 4)", "mid-point y",
            "gap flux along it", "ripple rms", "outer quarters", "middle half"]
    head += [f"{lo:g}–{hi:g}σ" if hi < math.inf else f"> {lo:g}σ" for lo, hi in BANDS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    with tempfile.TemporaryDirectory() as tmp:
        for w in FILTERS:
            out = Path(tmp) / f"filter{w:g}"
            cmd = [args[0], "case", "membrane", "--threads", "2", "--out", str(out),
                   "--fields", "vtk", "--field-interval", "4"]
            for s in SETTINGS + [f"spacing_filter={w:g}"]:
                cmd += ["--set", s]
            run = subprocess.run(cmd, capture_output=True, text=True)
            if run.returncode != 0:
                sys.exit(f"{' '.join(cmd)} failed:\n{run.stderr}")
            ratio = pl.read_parquet(out / "summary.parquet")["flow_rate_ratio"][0]
            energy = pl.read_parquet(out / "timeseries.parquet")["elastic_energy"][-1]
            points = list(body_snapshots(out))[-1][1]
            dev, total = link_deviations(points[1:-1])  # the range the filter acts on
            rms, bands = band_amplitudes(dev, total)
            low, high = gap_flux(out, points)
            label = f"{w:g}σ" if w > 0 else "off"
            mid = points[len(points) // 2][1]
            outer, middle = ripple_by_region(dev)
            cells = [label, f"{ratio:.4g}", f"{energy:.3g}", f"{mid:.4f}",
                     f"{low:.4f}–{high:.4f}", f"{rms:.2e}", f"{outer:.2e}", f"{middle:.2e}"]
            lines.append("| " + " | ".join(cells + [f"{b:.2e}" for b in bands]) + " |")
    emit("\n".join(lines) + "\n", md)


if __name__ == "__main__":
    main()
