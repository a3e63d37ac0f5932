"""Pair each stokes case with its Navier–Stokes twin (same parameters but scheme and dt) in
one or more campaign folders and print the campaign observables side by side (issue 14).

usage: python3 scripts/stokes_vs_ns.py RUN_DIR [RUN_DIR ...]
Reads RUN_DIR/cases/*/summary.parquet, so a campaign still running can be read too."""
import glob
import sys

import pandas as pd

OBS = ["orbit_class", "tumbling_half_turns", "min_beta_deg", "contraction",
       "final_theta_deg", "final_separation", "max_length_error_pct"]
SKIP = {"scheme", "dt", "case_id"}


def load(dirs):
    rows = [pd.read_parquet(f) for d in dirs for f in glob.glob(f"{d}/cases/*/summary.parquet")]
    return pd.concat(rows, ignore_index=True)


def main():
    d = load(sys.argv[1:])
    d = d[d["status"] == "done"]
    params = [c for c in ["scene", "Re", "K", "Kb", "L", "D"] if c in d.columns]
    obs = [c for c in OBS if c in d.columns]
    ns = d[d["scheme"] != "stokes"]
    st = d[d["scheme"] == "stokes"]
    for _, a in ns.iterrows():
        for _, b in st.iterrows():
            if all((a[p] == b[p]) or (pd.isna(a[p]) and pd.isna(b[p])) for p in params):
                key = " ".join(f"{p}={a[p]}" for p in params if p != "scene")
                print(f"{a['scene']} {key}: {a['scheme']} dt={a['dt']} vs stokes dt={b['dt']}")
                for c in obs:
                    x, y = a[c], b[c]
                    if isinstance(x, str) or isinstance(y, str):
                        print(f"   {c:22s} {x!s:>12} {y!s:>12}")
                    elif pd.notna(x):
                        diff = y - x
                        if c.endswith("theta_deg"):  # angles: the difference modulo a turn
                            diff = (diff + 180.0) % 360.0 - 180.0
                        print(f"   {c:22s} {x:12.5g} {y:12.5g}   diff {diff:+.3g}")
                print(f"   {'wall_seconds':22s} {a['wall_seconds']:12.1f} {b['wall_seconds']:12.1f}"
                      f"   ratio {b['wall_seconds'] / a['wall_seconds']:.2f}")
                print(f"   {'gmres_iterations_mean':22s} {a['gmres_iterations_mean']:12.2f}"
                      f" {b['gmres_iterations_mean']:12.2f}")


if __name__ == "__main__":
    main()
