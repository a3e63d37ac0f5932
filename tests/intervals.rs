//! Honest surrogates: prediction intervals that cover what they claim on fresh data, a model
//! file without the ensemble still loads, and count models for mostly-zero targets beat a
//! constant out of fold.

use ibsweep::output::frame;
use ibsweep::rng::SplitMix64;
use ibsweep::surrogate::{
    ArchitectureChoice, Dataset, FitOptions, InputSpec, SurrogateModel, TrainConfig,
    fit_and_cross_validate,
};
use polars::prelude::DataFrame;

fn inputs() -> Vec<InputSpec> {
    ["a", "b"]
        .iter()
        .map(|n| InputSpec {
            name: n.to_string(),
            log: false,
        })
        .collect()
}

fn opts(hidden: &[usize]) -> FitOptions {
    FitOptions {
        architecture: ArchitectureChoice::Fixed(hidden.to_vec()),
        baselines: vec![],
        train: TrainConfig {
            restarts: 1,
            ..TrainConfig::default()
        },
        ..FitOptions::default()
    }
}

const NOISE: f64 = 0.1;

fn smooth(a: f64, b: f64) -> f64 {
    (2.0 * std::f64::consts::PI * a).sin() * (0.5 + b)
}

fn noisy_table(n: usize, seed: u64) -> DataFrame {
    let mut rng = SplitMix64::new(seed);
    let (mut a, mut b, mut y) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..n {
        let (x1, x2) = (rng.uniform(), rng.uniform());
        a.push(x1);
        b.push(x2);
        y.push(smooth(x1, x2) + NOISE * rng.normal());
    }
    polars::df!(
        "a" => a,
        "b" => b,
        "y" => y,
    )
    .unwrap()
}

/// Nominal 90 %: the measured out-of-fold coverage and the coverage of 1000 fresh noisy
/// points both lie within 0.90 ± 0.06 (binomial sd at n = 1000 is 0.0095; the rest of the band
/// allows for the ensemble mean being a slightly better centre than a single fold model).
#[test]
fn interval_coverage_on_fresh_noisy_data_is_near_nominal() {
    let table = noisy_table(200, 3);
    let ds = Dataset::from_frame(&table, "noisy", &inputs(), &["y".to_string()], false).unwrap();
    let outcome = fit_and_cross_validate(&ds, &opts(&[10])).unwrap();
    let model = &outcome.model;
    let iv = model.interval.as_ref().expect("fit stores an interval");
    assert_eq!(model.ensemble.len(), 5, "one network per fold");
    let oof = iv.oof_coverage[0];
    assert!((oof - 0.9).abs() <= 0.06, "out-of-fold coverage {oof}");

    let fresh = noisy_table(1000, 99);
    let raw = model.raw_table(&fresh, "fresh").unwrap();
    let rows = model.predict_interval_raw(&raw, "fresh").unwrap().unwrap();
    let y = frame::f64_values(&fresh, "y").unwrap();
    let inside = rows
        .iter()
        .zip(&y)
        .filter(|(r, t)| r[0].lower <= **t && **t <= r[0].upper)
        .count() as f64
        / y.len() as f64;
    eprintln!("nominal 0.90: out-of-fold coverage {oof:.3}, fresh-data coverage {inside:.3}");
    assert!((inside - 0.9).abs() <= 0.06, "fresh-data coverage {inside}");
    // not trivially wide: the mean width stays within a few noise widths (±1.645σ is 0.33)
    let width = rows.iter().map(|r| r[0].upper - r[0].lower).sum::<f64>() / rows.len() as f64;
    assert!(width < 4.0 * 2.0 * 1.645 * NOISE, "mean width {width}");

    // the file keeps what predict needs; a file without it (older ibsweep) still loads
    let dir = std::env::temp_dir().join(format!("ibsweep-intervals-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("m.json");
    model.save(&path).unwrap();
    let back = SurrogateModel::load(&path).unwrap();
    let again = back.predict_interval_raw(&raw, "fresh").unwrap().unwrap();
    assert_eq!(
        again[7][0], rows[7][0],
        "the saved ensemble predicts the same"
    );
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    json.as_object_mut().unwrap().remove("ensemble");
    json.as_object_mut().unwrap().remove("interval");
    let old = dir.join("old.json");
    std::fs::write(&old, json.to_string()).unwrap();
    let old_model = SurrogateModel::load(&old).unwrap();
    assert!(old_model.predict_interval_raw(&raw, "x").unwrap().is_none());
    assert_eq!(
        old_model.predict_raw(&raw, "x").unwrap(),
        model.predict_raw(&raw, "x").unwrap()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn poisson(rng: &mut SplitMix64, mean: f64) -> f64 {
    // Knuth's product of uniforms (means here are below 20)
    let limit = (-mean).exp();
    let (mut k, mut p) = (0.0, 1.0);
    loop {
        p *= rng.uniform();
        if p <= limit {
            return k;
        }
        k += 1.0;
    }
}

/// 150 rows, 0 wherever a < 0.6 (60 % zeros), Poisson with rate exp(0.5 + 1.5 b) elsewhere:
/// the shape of the tumbling count (no tumbling below an onset, more half-turns above).
#[test]
fn count_models_beat_a_constant_out_of_fold_on_zero_inflated_counts() {
    let mut rng = SplitMix64::new(5);
    let (mut a, mut b, mut y) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..150 {
        let (x1, x2) = (rng.uniform(), rng.uniform());
        a.push(x1);
        b.push(x2);
        y.push(if x1 < 0.6 {
            0.0
        } else {
            poisson(&mut rng, (0.5 + 1.5 * x2).exp())
        });
    }
    let t = polars::df!(
        "a" => a,
        "b" => b,
        "n" => y.iter().map(|v| *v as i64).collect::<Vec<i64>>(),
    )
    .unwrap();
    let ds = Dataset::from_frame(&t, "counts", &inputs(), &["n".to_string()], false).unwrap();
    let outcome = fit_and_cross_validate(&ds, &opts(&[5])).unwrap();
    let mse = |name: &str| {
        outcome
            .count_cv
            .iter()
            .find(|m| m.model.starts_with(name))
            .unwrap_or_else(|| panic!("no count model `{name}`"))
            .targets[0]
            .overall
            .mse
    };
    let (constant, poisson, hurdle) = (mse("constant"), mse("poisson"), mse("hurdle"));
    eprintln!(
        "out-of-fold MSE: constant {constant:.3}, poisson {poisson:.3}, hurdle {hurdle:.3}, \
            network {:.3}",
        outcome.network_cv.targets[0].overall.mse
    );
    assert!(
        hurdle < 0.6 * constant,
        "hurdle {hurdle} vs constant {constant}"
    );
    assert!(
        poisson < 0.8 * constant,
        "poisson {poisson} vs constant {constant}"
    );
    let c = &outcome.count_classifiers[0];
    assert!((c.zero_share - 0.6).abs() < 0.1, "{c:?}");
    assert!(
        c.accuracy > c.majority_accuracy + 0.2,
        "classifier {c:?} should beat always guessing the majority"
    );
    // a continuous target gets no count models
    let smooth = noisy_table(40, 1);
    let ds = Dataset::from_frame(&smooth, "noisy", &inputs(), &["y".to_string()], false).unwrap();
    let outcome = fit_and_cross_validate(&ds, &opts(&[3])).unwrap();
    assert!(outcome.count_cv.is_empty() && outcome.count_classifiers.is_empty());
}
