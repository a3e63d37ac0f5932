//! The verification suite behind `ibsweep verify`: each check measures an error or an order
//! of convergence against an exact answer and compares it with a stated tolerance.
//! Tests call the same functions and assert `pass`, so the CLI and CI check one thing.

pub mod fluid;
pub mod ib;

use std::fmt;

/// What a check measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Measure {
    /// An error that must stay at or below `tol`.
    Error { value: f64, tol: f64 },
    /// An observed convergence order that must lie in `[lo, hi]`.
    Order { value: f64, lo: f64, hi: f64 },
    /// A value reported beside a reference number, that must lie in `[lo, hi]`.
    Value { value: f64, lo: f64, hi: f64 },
}

/// One line of the verification report.
#[derive(Clone, Debug)]
pub struct Check {
    pub name: String,
    pub measure: Measure,
    /// Extra evidence (errors per resolution, reference numbers …).
    pub detail: String,
}

impl Check {
    pub fn error(name: &str, value: f64, tol: f64, detail: impl Into<String>) -> Self {
        Check {
            name: name.into(),
            measure: Measure::Error { value, tol },
            detail: detail.into(),
        }
    }

    pub fn order(name: &str, value: f64, lo: f64, hi: f64, detail: impl Into<String>) -> Self {
        Check {
            name: name.into(),
            measure: Measure::Order { value, lo, hi },
            detail: detail.into(),
        }
    }

    pub fn value(name: &str, value: f64, lo: f64, hi: f64, detail: impl Into<String>) -> Self {
        Check {
            name: name.into(),
            measure: Measure::Value { value, lo, hi },
            detail: detail.into(),
        }
    }

    pub fn pass(&self) -> bool {
        match self.measure {
            Measure::Error { value, tol } => value.is_finite() && value <= tol,
            Measure::Order { value, lo, hi } | Measure::Value { value, lo, hi } => {
                value.is_finite() && value >= lo && value <= hi
            }
        }
    }
}

impl fmt::Display for Check {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let verdict = if self.pass() { "pass" } else { "FAIL" };
        let (what, tol) = match self.measure {
            Measure::Error { value, tol } => (format!("error {value:.3e}"), format!("≤ {tol:.1e}")),
            Measure::Order { value, lo, hi } => {
                (format!("order {value:.3}"), format!("in [{lo}, {hi}]"))
            }
            Measure::Value { value, lo, hi } => {
                (format!("value {value:.4}"), format!("in [{lo}, {hi}]"))
            }
        };
        write!(
            f,
            "{verdict:4}  {:<34} {what:<20} {tol:<18} {}",
            self.name, self.detail
        )
    }
}

/// Observed order from errors at successively halved steps: the least-squares slope of
/// log(error) against log(step).
pub fn observed_order(steps: &[f64], errors: &[f64]) -> f64 {
    let n = steps.len() as f64;
    let xs: Vec<f64> = steps.iter().map(|s| s.ln()).collect();
    let ys: Vec<f64> = errors.iter().map(|e| e.ln()).collect();
    let mx = xs.iter().sum::<f64>() / n;
    let my = ys.iter().sum::<f64>() / n;
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// Observed order `p` of three values `v` on grids `h[0] > h[1] > h[2]` in any ratios (no
/// exact answer needed): the `p > 0` with `(h0^p − h1^p)/(h1^p − h2^p) = (v0 − v1)/(v1 − v2)`,
/// which for equal ratios `r` is `ln|Δ_coarse/Δ_fine| / ln r`. None where the two changes
/// differ in sign or one is zero, where their ratio q is at most ln(h0/h1)/ln(h1/h2) (the
/// p → 0 limit; for equal ratios: changes that do not shrink), or where it needs p > 40.
pub fn order_from_changes(h: [f64; 3], v: [f64; 3]) -> Option<f64> {
    let (dc, df) = (v[0] - v[1], v[1] - v[2]);
    let ordered = h[0] > h[1] && h[1] > h[2] && h[2] > 0.0;
    let same_sign = dc != 0.0 && df != 0.0 && dc.signum() == df.signum();
    if !ordered || !same_sign || !(dc / df).is_finite() {
        return None;
    }
    let q = dc / df;
    // g is invariant under scaling h, so work with h/h1 (no underflow of h^40)
    let (a, c) = (h[0] / h[1], h[2] / h[1]);
    // g(p) rises from ln(h0/h1)/ln(h1/h2) at p → 0 without bound
    let g = |p: f64| (a.powf(p) - 1.0) / (1.0 - c.powf(p));
    let (mut lo, mut hi) = (1e-9, 40.0);
    if q <= g(lo) || q > g(hi) {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) < q { lo = mid } else { hi = mid }
    }
    Some(0.5 * (lo + hi))
}

/// A named check, as listed by a suite.
pub type NamedCheck = (&'static str, fn() -> Check);

/// Which group of checks to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Suite {
    Fluid,
    Ib,
    All,
}

/// Run a suite, calling `report` as each check finishes.
pub fn run(suite: Suite, mut report: impl FnMut(&Check)) -> Vec<Check> {
    let mut out = Vec::new();
    let mut push = |c: Check| {
        report(&c);
        out.push(c);
    };
    let mut groups: Vec<NamedCheck> = Vec::new();
    if matches!(suite, Suite::Fluid | Suite::All) {
        groups.extend(fluid::checks());
    }
    if matches!(suite, Suite::Ib | Suite::All) {
        groups.extend(ib::checks());
    }
    for (_, f) in groups {
        push(f());
    }
    out
}
