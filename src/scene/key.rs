//! The parameter keys that code outside the scene files reads or sets by name (the grid,
//! step, scheme and kernel, typed in `numerics.rs`), as TOML, `--set`, case files and summary
//! columns spell them.

pub const NX: &str = "nx";
pub const NY: &str = "ny";
pub const LX: &str = "Lx";
pub const LY: &str = "Ly";
pub const DT: &str = "dt";
pub const SCHEME: &str = "scheme";
pub const KERNEL: &str = "kernel";
pub const KERNEL_SIGMA: &str = "kernel_sigma";
