"""Shared by the table scripts: read a campaign's summary (a folder or a .parquet, optionally
`@KEY=VALUE` to keep one setting of a swept key), the `--md OUT.md` option, and the body
points of a case's vtk snapshots."""
import re
from pathlib import Path

import polars as pl


def read_summary(spec):
    """`PATH[@KEY=VALUE]`: a run folder (its summary.parquet, or its cases' summaries merged if
    the campaign has not written one yet) or a summary file, with the rows where KEY = VALUE
    (numbers to a relative 1e-12, strings exactly)."""
    path, _, filt = spec.partition("@")
    p = Path(path)
    if p.is_dir():
        top = p / "summary.parquet"
        if top.exists():
            d = pl.read_parquet(top)
        else:
            d = pl.concat([pl.read_parquet(f) for f in sorted(p.glob("cases/*/summary.parquet"))],
                          how="diagonal_relaxed")
    else:
        d = pl.read_parquet(p)
    if filt:
        key, value = filt.split("=")
        if d.schema[key] == pl.String:
            d = d.filter(pl.col(key) == value)
        else:
            d = d.filter((pl.col(key) - float(value)).abs() <= 1e-12 * max(1.0, abs(float(value))))
    return d


def take_md(argv):
    """(OUT.md or None, argv without `--md OUT.md`)."""
    if "--md" not in argv:
        return None, argv
    i = argv.index("--md")
    return argv[i + 1], argv[:i] + argv[i + 2:]


def emit(text, md):
    """Print the table, and write it to `md` if given."""
    print(text)
    if md:
        Path(md).write_text(text)


def body_snapshots(folder):
    """(t, points) for each body snapshot `fields/bodies_t*.vtp` of an `ibsweep case --fields
    vtk` folder, in time order; points are (x, y) of every body, concatenated."""
    for f in sorted((Path(folder) / "fields").glob("bodies_t*.vtp")):
        text = f.read_text()
        t = float(re.search(r'Name="TimeValue"[^>]*>([^<]+)<', text).group(1))
        raw = re.search(r"<Points>\s*<DataArray[^>]*>([^<]+)</DataArray>", text).group(1)
        v = [float(x) for x in raw.split()]
        yield t, [(v[i], v[i + 1]) for i in range(0, len(v), 3)]
