//! Tables: Parquet (and CSV) writing and reading of columnar results.
