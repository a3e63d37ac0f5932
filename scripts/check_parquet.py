#!/usr/bin/env python3
"""Independent check of a Parquet file written by ibsweep, using pyarrow.

Usage:
    python3 scripts/check_parquet.py FILE [--expect-rows N] [--expect-columns a,b,c]
                                          [--exact-columns] [--show]

Exits 0 when the file reads and matches every expectation given, 1 on a mismatch,
2 when the file cannot be read (or pyarrow is missing: `pip install pyarrow`).
"""

import argparse
import json
import sys


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file", help="Parquet file to check")
    ap.add_argument("--expect-rows", type=int, help="expected number of rows")
    ap.add_argument(
        "--expect-columns",
        help="comma-separated column names that must be present (in this order with --exact-columns)",
    )
    ap.add_argument(
        "--exact-columns",
        action="store_true",
        help="the file's columns must be exactly --expect-columns, in order",
    )
    ap.add_argument("--show", action="store_true", help="print schema, metadata and first rows")
    args = ap.parse_args()

    try:
        import pyarrow.parquet as pq
    except ImportError:
        print("check_parquet: pyarrow is not installed (pip install pyarrow)", file=sys.stderr)
        return 2

    try:
        table = pq.read_table(args.file)
        meta = pq.read_metadata(args.file)
    except Exception as e:  # noqa: BLE001 - any read failure is reported the same way
        print(f"check_parquet: {args.file}: cannot read: {e}", file=sys.stderr)
        return 2

    problems = []
    if args.expect_rows is not None and table.num_rows != args.expect_rows:
        problems.append(f"expected {args.expect_rows} rows, found {table.num_rows}")
    if meta.num_rows != table.num_rows:
        problems.append(f"footer says {meta.num_rows} rows, data has {table.num_rows}")

    names = table.column_names
    if args.expect_columns is not None:
        expected = [c.strip() for c in args.expect_columns.split(",") if c.strip()]
        missing = [c for c in expected if c not in names]
        if missing:
            problems.append(f"missing columns {missing}; file has {names}")
        if args.exact_columns and names != expected:
            problems.append(f"columns are {names}, expected exactly {expected}")

    if args.show:
        print(table.schema)
        kv = meta.metadata or {}
        for k, v in kv.items():
            if k != b"ARROW:schema":
                print(f"{k.decode()}: {v.decode()}")
        print(json.dumps(table.slice(0, 5).to_pylist(), indent=1, default=str))

    if problems:
        for p in problems:
            print(f"check_parquet: {args.file}: {p}", file=sys.stderr)
        return 1
    print(f"check_parquet: {args.file}: ok ({table.num_rows} rows, {len(names)} columns)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
