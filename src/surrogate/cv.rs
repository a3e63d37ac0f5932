//! Cross-validation splits: k-fold and repeated k-fold over shuffled row indices, each
//! shuffle drawn from a seed so every run (and every model compared on it) sees the same
//! folds.

use crate::rng::SplitMix64;

/// One train/test split of the rows.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Split {
    pub repeat: usize,
    pub fold: usize,
    pub train: Vec<usize>,
    pub test: Vec<usize>,
}

/// A seed derived from a base seed and a path of indices (repeat, fold, restart, …), so that
/// each piece of work has its own stream without correlations between neighbours.
pub fn derive_seed(base: u64, path: &[u64]) -> u64 {
    let mut state = base;
    for &p in path {
        let mut rng = SplitMix64::new(state ^ p.wrapping_mul(0xD1B5_4A32_D192_ED03));
        state = rng.next_u64();
    }
    state
}

/// Fisher–Yates shuffle of 0..n.
pub fn shuffled(n: usize, seed: u64) -> Vec<usize> {
    let mut rng = SplitMix64::new(seed);
    let mut idx: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = rng.below(i + 1);
        idx.swap(i, j);
    }
    idx
}

/// k-fold splits of `n` rows: the shuffled rows cut into `k` folds whose sizes differ by at
/// most one; every row is in exactly one test fold. Test and train lists are sorted.
pub fn kfold(n: usize, k: usize, seed: u64) -> Vec<Split> {
    assert!(
        k >= 2 && k <= n,
        "k-fold needs 2 ≤ k ≤ n (k = {k}, n = {n})"
    );
    let order = shuffled(n, seed);
    let mut splits = Vec::with_capacity(k);
    let mut start = 0;
    for fold in 0..k {
        let size = n / k + usize::from(fold < n % k);
        let mut test: Vec<usize> = order[start..start + size].to_vec();
        test.sort_unstable();
        let mut train: Vec<usize> = order[..start]
            .iter()
            .chain(&order[start + size..])
            .copied()
            .collect();
        train.sort_unstable();
        splits.push(Split {
            repeat: 0,
            fold,
            train,
            test,
        });
        start += size;
    }
    splits
}

/// `repeats` independent k-fold partitions (a different shuffle each).
pub fn repeated_kfold(n: usize, k: usize, repeats: usize, seed: u64) -> Vec<Split> {
    (0..repeats)
        .flat_map(|r| {
            kfold(n, k, derive_seed(seed, &[r as u64]))
                .into_iter()
                .map(move |mut s| {
                    s.repeat = r;
                    s
                })
        })
        .collect()
}
