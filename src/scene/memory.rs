//! Peak-memory estimate of one case from its parameters alone, checked before anything is
//! allocated: a mistyped `N = 10000000000` or `nx = 8589934592` must be a clear error, not an
//! allocation abort. The estimate is an upper bound built from what dominates:
//! * grid fields: ≈ 200 bytes per cell measured (peak RSS of explicit runs from 512×128 to
//!   2048×512 grows 195–202 B/cell), counted as 256;
//! * the implicit schemes' preconditioner: three dense (2P)×(2P) f64 matrices for P filament
//!   points (W, K and I − ½θ·dt·W·K while it is assembled);
//! * the Lagrangian points themselves and a fixed 32 MiB for the program.

use super::Params;
use super::key;
use crate::error::ConfigError;
use std::sync::atomic::{AtomicU64, Ordering};

const BYTES_PER_CELL: u128 = 256;
const BYTES_PER_POINT: u128 = 256;
const BASE_BYTES: u128 = 32 << 20;

/// The limit set by `--max-memory` (0: not set, use [`default_limit`]).
static LIMIT: AtomicU64 = AtomicU64::new(0);

/// Set the per-case memory limit (bytes) for this process.
pub fn set_limit(bytes: u64) {
    LIMIT.store(bytes, Ordering::Relaxed);
}

/// The per-case limit in force: `--max-memory`, else half the machine's RAM.
pub fn limit() -> u64 {
    match LIMIT.load(Ordering::Relaxed) {
        0 => default_limit(),
        b => b,
    }
}

/// Half of `MemTotal` in /proc/meminfo (8 GiB if unknown): several cases run at once.
pub fn default_limit() -> u64 {
    // read once: `expand` checks every case of a sweep
    static RAM_HALF: std::sync::OnceLock<u64> = std::sync::OnceLock::new();
    *RAM_HALF.get_or_init(read_default_limit)
}

fn read_default_limit() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| {
            let line = t.lines().find(|l| l.starts_with("MemTotal:"))?;
            let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
            Some(kb.saturating_mul(1024) / 2)
        })
        .unwrap_or(8 << 30)
}

/// Filaments a scene builds, each of `N` points (1 for a name no scene has: the build
/// refuses it anyway).
fn filaments(scene: &str) -> u128 {
    super::registry::entry(scene).map_or(1, |e| e.scene.filaments())
}

fn count(p: &Params, key: &str) -> Result<u128, ConfigError> {
    match p.get(key) {
        None => Ok(0),
        Some(_) => p.usize(key).map(|n| n as u128),
    }
}

/// Estimated peak bytes of one case (u128: no product of sizes can overflow it).
pub fn estimate(scene: &str, p: &Params) -> Result<u128, ConfigError> {
    // saturating: N = 2^63 − 1 squared overflows even u128 (an estimate past the limit is
    // all that matters)
    let cells = count(p, key::NX)?.saturating_mul(count(p, key::NY)?);
    // a thick filament carries 2m satellite points per centre-line point, m = ⌈a/ds⌉
    // (body/ribbon.rs); the dense matrices are built over all of them
    let n = count(p, "N")?;
    let per_point = match (p.get("thickness"), p.get("L")) {
        (Some(_), Some(_)) if n > 1 => {
            let (thickness, length) = (p.f64("thickness")?, p.f64("L")?);
            let ds = length / (n - 1) as f64;
            if thickness > 0.0 && ds > 0.0 {
                let m = (0.5 * thickness / ds - 1e-9).ceil().max(1.0) as u128;
                m.saturating_mul(2).saturating_add(1)
            } else {
                1
            }
        }
        _ => 1,
    };
    let fil_points = filaments(scene).saturating_mul(n).saturating_mul(per_point);
    let points = fil_points.saturating_add(count(p, "wall_points")?.saturating_mul(2));
    let implicit = matches!(
        p.get(key::SCHEME),
        Some(super::Value::Str(s)) if s.starts_with("implicit") || s.starts_with("stokes")
    );
    let dense = if implicit {
        let n2 = fil_points.saturating_mul(2);
        n2.saturating_mul(n2).saturating_mul(24)
    } else {
        0
    };
    Ok(BASE_BYTES
        .saturating_add(BYTES_PER_CELL.saturating_mul(cells))
        .saturating_add(BYTES_PER_POINT.saturating_mul(points))
        .saturating_add(dense))
}

/// Human-readable bytes (binary units).
pub fn human(bytes: u128) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut x = bytes as f64;
    let mut u = 0;
    while x >= 1024.0 && u + 1 < units.len() {
        x /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{bytes} B")
    } else {
        format!("{x:.1} {}", units[u])
    }
}

/// Refuse a case whose estimate exceeds the limit in force, naming what dominates it.
pub fn check(scene: &str, p: &Params) -> Result<u128, ConfigError> {
    let est = estimate(scene, p)?;
    let lim = limit() as u128;
    if est > lim {
        let implicit_part = {
            let mut q = p.clone();
            q.set("scheme", "explicit")?;
            est - estimate(scene, &q)?
        };
        let why = if implicit_part > est / 2 {
            format!(
                "{} of it the implicit scheme's dense matrices for N = {} points; use fewer \
                 points or --set scheme=explicit",
                human(implicit_part),
                p.usize("N").unwrap_or(0)
            )
        } else {
            format!(
                "mostly the {}×{} grid and N = {} points; use a smaller grid or fewer points",
                p.usize(key::NX).unwrap_or(0),
                p.usize(key::NY).unwrap_or(0),
                p.usize("N").unwrap_or(0)
            )
        };
        return Err(ConfigError::invalid(
            "memory",
            format!(
                "this case needs an estimated {} at its peak, more than the limit of {} \
                 ({why}; or raise the limit with --max-memory)",
                human(est),
                human(lim)
            ),
        ));
    }
    Ok(est)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::scene;

    #[test]
    fn estimate_grows_with_cells_and_with_the_square_of_implicit_points() {
        let mut p = scene("tethered_filament").unwrap().defaults;
        p.apply_text(&["scheme=explicit".into()]).unwrap();
        let base = estimate("tethered_filament", &p).unwrap();
        let mut q = p.clone();
        q.apply_text(&["nx=512".into(), "ny=128".into()]).unwrap();
        let grid4 = estimate("tethered_filament", &q).unwrap();
        // 4× the cells: 3 × 256 × 256·64 more bytes
        assert_eq!(grid4 - base, 3 * 256 * 256 * 64);
        let mut r = p.clone();
        r.apply_text(&["scheme=implicit".into(), "N=10000".into()])
            .unwrap();
        let e = estimate("tethered_filament", &r).unwrap();
        assert!(e > 3 * 20000u128 * 20000 * 8, "{e}");
        // the thesis's two-filament scene at 512×128, N = 100, fits easily
        let mut t = scene("two_filaments_shear").unwrap().defaults;
        t.apply_text(&["nx=512".into(), "ny=128".into(), "N=100".into()])
            .unwrap();
        assert!(estimate("two_filaments_shear", &t).unwrap() < 1 << 30);
    }
}
