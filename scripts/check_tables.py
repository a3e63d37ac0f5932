#!/usr/bin/env python3
"""Independent check (pyarrow, and polars where installed) that campaign summaries of one
scene stack: the same columns and types whatever failed, missing values as nulls (no NaN),
`failure` a string column, and time series joinable on `case_id`.

Usage:
    python3 scripts/check_tables.py CAMPAIGN_DIR [CAMPAIGN_DIR ...]

Exits 0 when every check holds, 1 on a mismatch (each printed), 2 when pyarrow is missing.
"""

import glob
import os
import sys


def main() -> int:
    try:
        import pyarrow as pa
        import pyarrow.compute as pc
        import pyarrow.parquet as pq
    except ImportError:
        print("check_tables: pyarrow is not installed", file=sys.stderr)
        return 2
    dirs = sys.argv[1:]
    if not dirs:
        print(__doc__, file=sys.stderr)
        return 2
    problems = []
    tables = [pq.read_table(os.path.join(d, "summary.parquet")) for d in dirs]
    first = tables[0].schema
    for d, t in zip(dirs, tables):
        if not t.schema.equals(first):
            problems.append(f"{d}: schema differs from {dirs[0]}")
        if t.schema.field("failure").type != pa.string():
            problems.append(f"{d}: failure is {t.schema.field('failure').type}, not string")
        for f in t.schema:
            if pa.types.is_floating(f.type):
                nans = pc.sum(pc.is_nan(t.column(f.name).drop_null())).as_py() or 0
                if nans:
                    problems.append(f"{d}: {nans} NaN in {f.name} (missing must be null)")
    if problems:
        for p in problems:
            print("check_tables: " + p, file=sys.stderr)
        return 1
    both = pa.concat_tables(tables)
    print(f"pyarrow: {both.num_rows} rows, {both.num_columns} columns from {len(dirs)} campaigns")
    for d in dirs:
        ids = set(pq.read_table(os.path.join(d, "summary.parquet")).column("case_id").to_pylist())
        for p in glob.glob(os.path.join(d, "cases", "*", "timeseries.parquet")):
            ts = pq.read_table(p)
            case = os.path.basename(os.path.dirname(p))
            got = set(ts.column("case_id").to_pylist())
            if got != {case} or case not in ids:
                problems.append(f"{p}: case_id {got}, folder {case}")
    try:
        import polars as pl
    except ImportError:
        print("polars not installed: skipped pl.concat")
    else:
        frames = [pl.read_parquet(os.path.join(d, "summary.parquet")) for d in dirs]
        df = pl.concat(frames)
        mean = df.select(pl.col("f1_min_d_ee").mean()).item()
        if mean is None or mean != mean:
            problems.append(f"polars: mean of f1_min_d_ee is {mean}")
        print(f"polars: concat {df.height} rows; mean f1_min_d_ee {mean:.6g} over the non-null rows")
    for p in problems:
        print("check_tables: " + p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
