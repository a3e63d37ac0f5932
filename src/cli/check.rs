//! Range checks of numeric command-line options and environment variables, as clap value
//! parsers: a bad value (nan, inf, negative, zero, absurdly large) is refused while the
//! arguments are parsed, with the option's name, instead of panicking deep inside (a NaN
//! `Duration`, an inf estimate, a thread pool of 2^64 threads).

/// A float in `(0, max]`, finite.
fn float_in(s: &str, max: f64, what: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if x.is_finite() && x > 0.0 && x <= max {
        Ok(x)
    } else {
        Err(format!("expected {what} in (0, {max:e}], got {s}"))
    }
}

/// An integer in `[min, max]`.
fn int_in(s: &str, min: u64, max: u64) -> Result<u64, String> {
    let x: u64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number from {min} to {max}"))?;
    if (min..=max).contains(&x) {
        Ok(x)
    } else {
        Err(format!(
            "expected a whole number from {min} to {max}, got {s}"
        ))
    }
}

/// Wall-clock seconds between checkpoints: at most 10^7 s (four months), which a
/// `Duration` holds comfortably.
pub fn seconds(s: &str) -> Result<f64, String> {
    float_in(s, 1e7, "a number of seconds")
}

/// Seconds between progress lines: 0 (none) or as [`seconds`].
pub fn seconds_or_zero(s: &str) -> Result<f64, String> {
    if s.trim().parse::<f64>() == Ok(0.0) {
        return Ok(0.0);
    }
    seconds(s)
}

/// Seconds of timing for `bench` (up to an hour per grid).
pub fn bench_seconds(s: &str) -> Result<f64, String> {
    float_in(s, 3600.0, "a number of seconds")
}

/// A throughput in cell·steps per second (the fastest machine measured ~2.5e7 per core).
pub fn rate(s: &str) -> Result<f64, String> {
    float_in(s, 1e15, "cell·steps per second")
}

/// A time step or duration in the scene's time unit.
pub fn time(s: &str) -> Result<f64, String> {
    float_in(s, 1e6, "a time")
}

/// A stiffness (Ks, Kb).
pub fn stiffness(s: &str) -> Result<f64, String> {
    float_in(s, 1e12, "a stiffness")
}

/// A factor or fraction such as the accuracy target, the match factor or the point factor.
pub fn factor(s: &str) -> Result<f64, String> {
    float_in(s, 1e3, "a positive factor")
}

/// Threads or jobs run at once.
pub fn jobs(s: &str) -> Result<usize, String> {
    int_in(s, 1, 4096).map(|x| x as usize)
}

/// A count that must be at least 1 (steps, shards, repeats, restarts, widths …).
pub fn count(s: &str) -> Result<usize, String> {
    int_in(s, 1, 1_000_000_000).map(|x| x as usize)
}

/// Folds of a cross-validation: at least 2 (one fold leaves nothing to train on).
pub fn folds(s: &str) -> Result<usize, String> {
    int_in(s, 2, 100_000).map(|x| x as usize)
}

/// Retries of an unstable case: each halves dt, so 30 is already a factor of 10^9.
pub fn retries(s: &str) -> Result<u32, String> {
    int_in(s, 0, 30).map(|x| x as u32)
}

/// A memory size: bytes, or with a suffix K, M, G, T (powers of 1024), e.g. `8G`.
pub fn bytes(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let (num, mult) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => {
            let m = match c.to_ascii_uppercase() {
                'K' => 1u64 << 10,
                'M' => 1 << 20,
                'G' => 1 << 30,
                'T' => 1 << 40,
                _ => return Err(format!("`{s}`: the unit must be K, M, G or T, e.g. 8G")),
            };
            (&t[..i], m)
        }
        _ => (t, 1),
    };
    let x: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a memory size (e.g. 8G or 512M)"))?;
    let b = x * mult as f64;
    if x.is_finite() && b >= 1.0 && b <= (1u64 << 60) as f64 {
        Ok(b as u64)
    } else {
        Err(format!(
            "expected a memory size from 1 byte to 1024P, got {s}"
        ))
    }
}

/// The value of environment variable `name`, checked by `parse`; `None` if unset.
pub fn env<T>(name: &str, parse: fn(&str) -> Result<T, String>) -> anyhow::Result<Option<T>> {
    match std::env::var(name) {
        Ok(v) => parse(&v)
            .map(Some)
            .map_err(|e| anyhow::anyhow!("environment variable {name}=`{v}`: {e}")),
        Err(std::env::VarError::NotPresent) => Ok(None),
        Err(std::env::VarError::NotUnicode(_)) => {
            anyhow::bail!("environment variable {name} is not valid UTF-8")
        }
    }
}

/// `--max-memory`, for every command that builds cases.
#[derive(clap::Args, Debug, Clone)]
pub struct Memory {
    /// Largest estimated peak memory of one case (grid fields, and the implicit schemes'
    /// dense matrices), e.g. 8G or 512M; a larger case is refused before it allocates.
    /// Default: half the machine's RAM.
    #[arg(long, value_parser = bytes, value_name = "BYTES")]
    pub max_memory: Option<u64>,
}

impl Memory {
    /// Put the limit in force for this process.
    pub fn apply(&self) {
        if let Some(b) = self.max_memory {
            crate::scene::memory::set_limit(b);
        }
    }
}

/// The default of `--max-cases`.
pub const DEFAULT_MAX_CASES: usize = 10_000;

/// Size limits of commands that expand a sweep.
#[derive(clap::Args, Debug, Clone)]
pub struct Limits {
    /// Refuse a sweep of more cases than this (unless --force).
    #[arg(long, default_value_t = DEFAULT_MAX_CASES, value_parser = count)]
    pub max_cases: usize,
    /// Accept a sweep larger than --max-cases (`run`: also run into a folder that holds
    /// another campaign, replacing its manifest and summary).
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub memory: Memory,
}

impl Limits {
    /// Put the memory limit in force and refuse an oversized sweep.
    pub fn check(&self, sweep: &crate::campaign::sweep::Sweep) -> anyhow::Result<()> {
        self.memory.apply();
        Ok(sweep.check_size(self.max_cases, self.force)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_numbers_are_refused_and_good_ones_kept() {
        for bad in ["nan", "inf", "-inf", "-1", "0", "1e20", "x", ""] {
            assert!(seconds(bad).is_err(), "{bad}");
        }
        assert_eq!(seconds("2.5").unwrap(), 2.5);
        for bad in ["0", "-1", "5000", "1e30", "nan"] {
            assert!(jobs(bad).is_err(), "{bad}");
        }
        assert_eq!(jobs("4").unwrap(), 4);
        assert_eq!(retries("0").unwrap(), 0);
        assert!(folds("1").is_err());
        assert_eq!(bytes("8G").unwrap(), 8 << 30);
        assert_eq!(bytes("1000").unwrap(), 1000);
        for bad in ["nan", "inf", "-1", "0", "1e300", "3Q"] {
            assert!(bytes(bad).is_err(), "{bad}");
        }
    }
}
