//! The surrogate module and the `fit` / `predict` commands: network derivatives against
//! finite differences, deterministic training, folds, metrics, data errors naming file and
//! column, the model file round trip, and the acceptance test (out-of-fold R² ≥ 0.99 on a
//! known smooth 3-input response with the thesis's 81 and 144 rows).

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;

use ibsweep::output::{frame, read_parquet, write_parquet};
use ibsweep::rng::SplitMix64;
use ibsweep::surrogate::cv::{kfold, repeated_kfold};
use ibsweep::surrogate::{
    Activation, ArchitectureChoice, Baseline, Dataset, FitOptions, InputSpec, Metrics, Mlp,
    Optimizer, ScalingKind, SurrogateError, SurrogateModel, TrainConfig, fit_and_cross_validate,
    train,
};
use nalgebra::{DMatrix, DVector};
use polars::prelude::{Column, DataFrame};

const BIN: &str = env!("CARGO_BIN_EXE_ibsweep");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ibsweep-surrogate-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn random_matrix(rows: usize, cols: usize, rng: &mut SplitMix64) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| rng.range(-1.0, 1.0))
}

// ---------------------------------------------------------------- derivatives

/// Backprop gradient of the MSE equals central differences for every activation, with two
/// hidden layers and two outputs (so every code path of `backward` is exercised).
#[test]
fn gradient_matches_finite_differences() {
    for activation in [Activation::Sigmoid, Activation::Tanh, Activation::Relu] {
        let mut rng = SplitMix64::new(7);
        let mut net = Mlp::new(3, &[5, 4], 2, activation, &mut rng);
        // Random biases too: with the zero initial biases a ReLU unit fed only by dead units
        // sits exactly on its kink, where finite differences see half the slope.
        net.set_parameters(&DVector::from_fn(net.parameter_count(), |_, _| {
            rng.range(-1.0, 1.0)
        }));
        let x = random_matrix(3, 6, &mut rng);
        let y = random_matrix(2, 6, &mut rng);
        let (_, grad) = net.mse_and_gradient(&x, &y);
        let theta = net.parameters();
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for p in 0..theta.len() {
            let mut plus = net.clone();
            let mut minus = net.clone();
            let mut tp = theta.clone();
            tp[p] += h;
            plus.set_parameters(&tp);
            let mut tm = theta.clone();
            tm[p] -= h;
            minus.set_parameters(&tm);
            let fd =
                (plus.mse_and_gradient(&x, &y).0 - minus.mse_and_gradient(&x, &y).0) / (2.0 * h);
            worst = worst.max((fd - grad[p]).abs() / (1.0 + fd.abs()));
        }
        assert!(
            worst < 1e-6,
            "{}: gradient vs finite differences, worst relative error {worst:e}",
            activation.name()
        );
    }
}

/// The residual Jacobian that Levenberg–Marquardt uses equals central differences of the
/// residuals, entry by entry.
#[test]
fn jacobian_matches_finite_differences() {
    for activation in [Activation::Sigmoid, Activation::Tanh, Activation::Relu] {
        let mut rng = SplitMix64::new(11);
        let mut net = Mlp::new(3, &[4, 3], 2, activation, &mut rng);
        net.set_parameters(&DVector::from_fn(net.parameter_count(), |_, _| {
            rng.range(-1.0, 1.0)
        }));
        let x = random_matrix(3, 5, &mut rng);
        let y = random_matrix(2, 5, &mut rng);
        let (r0, jac) = net.residuals_and_jacobian(&x, &y);
        assert_eq!(jac.shape(), (10, net.parameter_count()));
        let theta = net.parameters();
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        for p in 0..theta.len() {
            let mut plus = net.clone();
            let mut minus = net.clone();
            let mut tp = theta.clone();
            tp[p] += h;
            plus.set_parameters(&tp);
            let mut tm = theta.clone();
            tm[p] -= h;
            minus.set_parameters(&tm);
            let rp = plus.residuals_and_jacobian(&x, &y).0;
            let rm = minus.residuals_and_jacobian(&x, &y).0;
            let fd: DVector<f64> = (rp - rm) / (2.0 * h);
            for i in 0..r0.len() {
                worst = worst.max((fd[i] - jac[(i, p)]).abs());
            }
        }
        assert!(
            worst < 1e-7,
            "{}: Jacobian worst error {worst:e}",
            activation.name()
        );
    }
}

// ---------------------------------------------------------------- training

fn sine_data(n: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let x = DMatrix::from_fn(1, n, |_, j| j as f64 / (n - 1) as f64);
    let y = x.map(|v| (2.0 * std::f64::consts::PI * v).sin() * 0.5 + 0.5);
    (x, y)
}

/// Both optimisers fit one period of a sine (scaled to [0, 1]) to a small error; a net that
/// had not learnt it would have MSE ≈ 0.125 (the variance).
#[test]
fn levenberg_marquardt_and_adam_fit_a_sine() {
    let (x, y) = sine_data(40);
    for (optimizer, tol) in [
        (Optimizer::LevenbergMarquardt, 1e-4),
        (Optimizer::Adam, 2e-3),
    ] {
        let config = TrainConfig {
            hidden: vec![8],
            activation: Activation::Tanh,
            optimizer,
            validation_fraction: 0.0,
            restarts: 1,
            seed: 3,
            ..TrainConfig::default()
        };
        let (net, report) = train(&x, &y, &config);
        let mse = (net.predict(&x) - &y).norm_squared() / y.len() as f64;
        assert_eq!(report.optimizer, optimizer);
        assert!(
            mse < tol,
            "{optimizer:?}: MSE {mse:e} ≥ {tol:e} ({report:?})"
        );
        assert!((report.train_mse - mse).abs() < 1e-12);
    }
}

/// Same seed → bitwise the same network; another seed → a different one. The validation
/// split holds out 15 % of the rows and the kept epoch is one that was run.
#[test]
fn training_is_deterministic_per_seed() {
    let (x, y) = sine_data(40);
    let config = TrainConfig {
        hidden: vec![6],
        seed: 42,
        ..TrainConfig::default()
    };
    let (a, ra) = train(&x, &y, &config);
    let (b, rb) = train(&x, &y, &config);
    assert_eq!(a.parameters(), b.parameters());
    assert_eq!(ra, rb);
    let (c, _) = train(
        &x,
        &y,
        &TrainConfig {
            seed: 43,
            ..config.clone()
        },
    );
    assert_ne!(a.parameters(), c.parameters());
    assert_eq!(ra.validation_rows, 6);
    assert_eq!(ra.train_rows, 34);
    assert!(ra.validation_mse.is_some());
    assert!(ra.best_epoch <= ra.epochs);
    // `Auto` picks LM for this small net and Adam past the parameter limit.
    assert_eq!(ra.optimizer, Optimizer::LevenbergMarquardt);
    assert_eq!(config.resolved_optimizer(10_000), Optimizer::Adam);
}

// ---------------------------------------------------------------- folds and metrics

#[test]
fn kfold_puts_every_row_in_exactly_one_test_fold() {
    let splits = kfold(23, 5, 9);
    assert_eq!(splits.len(), 5);
    let mut seen = [0; 23];
    for s in &splits {
        assert!(
            s.test.len() == 4 || s.test.len() == 5,
            "fold sizes {}",
            s.test.len()
        );
        assert_eq!(s.train.len() + s.test.len(), 23);
        for &i in &s.test {
            seen[i] += 1;
            assert!(!s.train.contains(&i));
        }
    }
    assert!(seen.iter().all(|&c| c == 1));
    assert_eq!(kfold(23, 5, 9), splits, "same seed, same folds");
    let repeated = repeated_kfold(23, 5, 3, 9);
    assert_eq!(repeated.len(), 15);
    assert_ne!(repeated[0].test, repeated[5].test, "each repeat reshuffles");
    assert_eq!(repeated[10].repeat, 2);
}

/// Predicting the mean everywhere: standard R² is 0 but the thesis's R² (eq. 6.4) is
/// 1 − var/(mean² + var), here 0.99 — the inflation the issue warns about.
#[test]
fn thesis_r2_flatters_a_model_that_predicts_the_mean() {
    let targets = [9.0, 11.0, 9.0, 11.0];
    let mean = [10.0; 4];
    let m = Metrics::compute(&targets, &mean);
    assert!(m.r2.unwrap().abs() < 1e-12);
    assert!((m.r2_thesis.unwrap() - (1.0 - 4.0 / 404.0)).abs() < 1e-12);
    assert!((m.mse - 1.0).abs() < 1e-12);
    assert!((m.mae - 1.0).abs() < 1e-12);
    let perfect = Metrics::compute(&targets, &targets);
    assert_eq!(perfect.r2, Some(1.0));
    assert_eq!(Metrics::compute(&[2.0, 2.0], &[1.0, 3.0]).r2, None);
}

// ---------------------------------------------------------------- synthetic data

/// A smooth 3-input response on the unit cube, like the flow-rate ratio's dependence on
/// (L, Hy, log Kb): a quadratic, a sine, a tanh step in the third input and an interaction.
fn response(u1: f64, u2: f64, u3: f64) -> f64 {
    1.0 + 0.8 * u1 * u1
        + 0.6 * (3.0 * u2).sin()
        + 0.5 * (4.0 * (u3 - 0.5)).tanh()
        + 0.6 * u1 * u2 * (4.0 * u3).cos()
}

/// Position of each grid value in [0, 1] (by index, so a log-spaced axis is uniform in u).
fn unit(values: &[f64]) -> Vec<f64> {
    (0..values.len())
        .map(|i| i as f64 / (values.len() - 1).max(1) as f64)
        .collect()
}

/// A grid table of `a × b × c` with target `y = response` of the grid positions; `noise`
/// replaces y by standard normal noise.
fn grid_table(a: &[f64], b: &[f64], c: &[f64], noise: bool) -> DataFrame {
    let (mut ca, mut cb, mut cc, mut y) = (vec![], vec![], vec![], vec![]);
    let mut rng = SplitMix64::new(5);
    let (ua, ub, uc) = (unit(a), unit(b), unit(c));
    for (i, &x1) in a.iter().enumerate() {
        for (j, &x2) in b.iter().enumerate() {
            for (k, &x3) in c.iter().enumerate() {
                ca.push(x1);
                cb.push(x2);
                cc.push(x3);
                y.push(if noise {
                    rng.normal()
                } else {
                    response(ua[i], ub[j], uc[k])
                });
            }
        }
    }
    polars::df!(
        "a" => ca,
        "b" => cb,
        "c" => cc,
        "y" => y,
    )
    .unwrap()
}

fn logspace(e0: f64, e1: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 10f64.powf(e0 + (e1 - e0) * i as f64 / (n - 1) as f64))
        .collect()
}

fn inputs(log_c: bool) -> Vec<InputSpec> {
    vec![
        InputSpec {
            name: "a".into(),
            log: false,
        },
        InputSpec {
            name: "b".into(),
            log: false,
        },
        InputSpec {
            name: "c".into(),
            log: log_c,
        },
    ]
}

fn fixed_opts(hidden: &[usize], baselines: Vec<Baseline>) -> FitOptions {
    FitOptions {
        architecture: ArchitectureChoice::Fixed(hidden.to_vec()),
        baselines,
        ..FitOptions::default()
    }
}

/// Acceptance (issue 5): 81 rows (3 × 3 × 9, the membrane campaign's shape) with the
/// thesis's 3-10-1 net, and 144 rows (3 × 3 × 16, the two-filament campaign's) with 3-9-9-9-1:
/// out-of-fold standard R² ≥ 0.99 in 5-fold CV. A linear model on the same folds stays
/// well below, so the response is not trivially easy.
#[test]
fn acceptance_out_of_fold_r2_on_81_and_144_rows() {
    let cases = [
        (
            grid_table(
                &[0.75, 1.0, 1.25],
                &[0.25, 0.5, 0.75],
                &logspace(-1.0, 1.0, 9),
                false,
            ),
            vec![10],
        ),
        (
            grid_table(
                &[0.1, 0.2, 0.3],
                &[0.3, 0.5, 0.7],
                &logspace(-3.6, 0.0, 16),
                false,
            ),
            vec![9, 9, 9],
        ),
    ];
    for (table, hidden) in cases {
        let ds =
            Dataset::from_frame(&table, "synthetic", &inputs(true), &["y".into()], false).unwrap();
        let t0 = std::time::Instant::now();
        let outcome =
            fit_and_cross_validate(&ds, &fixed_opts(&hidden, vec![Baseline::Linear])).unwrap();
        eprintln!(
            "{:.2} s; final {:?}",
            t0.elapsed().as_secs_f64(),
            outcome.model.training.report
        );
        let mlp = &outcome.network_cv.targets[0];
        let r2 = mlp.overall.r2.unwrap();
        let linear = outcome.baselines_cv[0].targets[0].overall.r2.unwrap();
        eprintln!(
            "{} rows, {hidden:?}: out-of-fold R² {r2:.5}, linear {linear:.4}",
            ds.rows()
        );
        assert!(
            r2 >= 0.99,
            "{} rows, {hidden:?}: out-of-fold R² {r2} < 0.99",
            ds.rows()
        );
        assert!(
            linear < 0.95,
            "linear baseline R² {linear}: the test response is too easy"
        );
        assert_eq!(
            mlp.overall.n,
            ds.rows(),
            "every row predicted once out of fold"
        );
        assert_eq!(mlp.folds.len(), 5);
        assert!(
            mlp.overall.r2_thesis.unwrap() >= r2,
            "positive targets: thesis R² ≥ R²"
        );
        assert!(
            outcome
                .network_cv
                .oof_first_repeat
                .iter()
                .all(|v| v.is_finite())
        );
    }
}

/// Out-of-fold R² cannot be earned by memorising: on pure noise it is far from 1 for the
/// network and for every baseline (a leak of test rows into training would show here).
#[test]
fn noise_target_gets_no_out_of_fold_skill() {
    let table = grid_table(
        &[0.75, 1.0, 1.25],
        &[0.25, 0.5, 0.75],
        &logspace(-1.0, 1.0, 9),
        true,
    );
    let ds = Dataset::from_frame(&table, "noise", &inputs(true), &["y".into()], false).unwrap();
    let outcome = fit_and_cross_validate(
        &ds,
        &fixed_opts(&[10], ibsweep::surrogate::ALL_BASELINES.to_vec()),
    )
    .unwrap();
    let r2 = outcome.network_cv.targets[0].overall.r2.unwrap();
    assert!(r2 < 0.3, "network R² {r2} on noise");
    for b in &outcome.baselines_cv {
        let r2 = b.targets[0].overall.r2.unwrap();
        assert!(r2 < 0.3, "{} R² {r2} on noise", b.model);
    }
    // In-sample (training rows) the same network looks better than out of fold.
    assert!(outcome.model.training.in_sample[0].r2.unwrap() > r2);
}

/// Nested CV picks the architecture inside each outer training fold and records it; the
/// final model's architecture is one of the candidates, and two targets train one
/// two-output network.
#[test]
fn nested_cv_chooses_among_candidates_and_fits_two_targets() {
    let mut table = grid_table(
        &[0.75, 1.0, 1.25],
        &[0.25, 0.5, 0.75],
        &logspace(-1.0, 1.0, 5),
        false,
    );
    let y = frame::f64_values(&table, "y").unwrap().to_vec();
    let y2: Vec<f64> = y.iter().map(|v| 2.0 - v * v).collect();
    table.with_column(Column::new("y2".into(), y2)).unwrap();
    let ds = Dataset::from_frame(
        &table,
        "t",
        &inputs(true),
        &["y".into(), "y2".into()],
        false,
    )
    .unwrap();
    let candidates = vec![vec![2], vec![8]];
    let opts = FitOptions {
        architecture: ArchitectureChoice::Select(candidates.clone()),
        folds: 3,
        inner_folds: 3,
        baselines: vec![],
        train: TrainConfig {
            restarts: 1,
            ..TrainConfig::default()
        },
        ..FitOptions::default()
    };
    let outcome = fit_and_cross_validate(&ds, &opts).unwrap();
    assert_eq!(outcome.chosen_per_split.len(), 3);
    assert!(
        outcome
            .chosen_per_split
            .iter()
            .all(|h| candidates.contains(h))
    );
    let sel = outcome
        .model
        .training
        .architecture_selection
        .as_ref()
        .unwrap();
    assert_eq!(sel.candidates.len(), 2);
    assert!(candidates.contains(&sel.chosen));
    assert_eq!(outcome.model.architecture.hidden, sel.chosen);
    assert_eq!(outcome.model.architecture.outputs, 2);
    assert_eq!(outcome.network_cv.targets.len(), 2);
    // The same call again gives the same numbers (deterministic per seed, across threads).
    let again = fit_and_cross_validate(&ds, &opts).unwrap();
    assert_eq!(again.network_cv.targets, outcome.network_cv.targets);
}

// ---------------------------------------------------------------- model file

/// Save → load → the same predictions; named inputs go through the saved log transform and
/// scaling; a missing or unknown input is refused by name.
#[test]
fn model_file_round_trip_and_named_prediction() {
    let table = grid_table(
        &[0.75, 1.0, 1.25],
        &[0.25, 0.5, 0.75],
        &logspace(-1.0, 1.0, 5),
        false,
    );
    let ds = Dataset::from_frame(&table, "t", &inputs(true), &["y".into()], false).unwrap();
    let opts = FitOptions {
        folds: 3,
        scaling: ScalingKind::Standard,
        ..fixed_opts(&[6], vec![])
    };
    let outcome = fit_and_cross_validate(&ds, &opts).unwrap();
    let dir = tmp("roundtrip");
    let path = dir.join("m.json");
    outcome.model.save(&path).unwrap();
    let loaded = SurrogateModel::load(&path).unwrap();
    let frame = table.clone();
    let before = outcome.model.predict_table(&frame, "t").unwrap();
    let after = loaded.predict_table(&frame, "t").unwrap();
    // serde_json without its `float_roundtrip` feature may parse a printed f64 one ulp off,
    // so the loaded weights agree to rounding, not bitwise.
    let worst = (&before - &after).amax();
    assert!(
        worst <= 1e-13,
        "loaded model predicts {worst:e} away from the saved one"
    );
    assert_eq!(loaded.training.cv_folds, 3);
    assert_eq!(loaded.input_scaling.kind, ScalingKind::Standard);
    let named: BTreeMap<String, f64> = [
        ("a".to_string(), 1.0),
        ("b".to_string(), 0.5),
        ("c".to_string(), 1.0),
    ]
    .into();
    let one = loaded.predict_named(&named).unwrap();
    let (a, b, c) = (
        frame::f64_values(&table, "a").unwrap(),
        frame::f64_values(&table, "b").unwrap(),
        frame::f64_values(&table, "c").unwrap(),
    );
    let row = (0..table.height())
        .find(|&i| a[i] == 1.0 && b[i] == 0.5 && c[i] == 1.0)
        .unwrap();
    assert!((one[0] - after[(row, 0)]).abs() < 1e-12);
    assert!(loaded.extrapolations(&[2.0, 0.5, 1.0])[0].starts_with("a = 2"));
    let mut missing = named.clone();
    missing.remove("c");
    let err = loaded.predict_named(&missing).unwrap_err().to_string();
    assert!(err.contains("missing input `c`"), "{err}");
    let mut unknown = named.clone();
    unknown.insert("K".into(), 3.0);
    let err = loaded.predict_named(&unknown).unwrap_err().to_string();
    assert!(err.contains("`K` is not an input"), "{err}");
    let mut bad_log = named;
    bad_log.insert("c".into(), -1.0);
    assert!(
        loaded
            .predict_named(&bad_log)
            .unwrap_err()
            .to_string()
            .contains("not positive")
    );
    std::fs::write(dir.join("bad.json"), "{\"format\": 3}").unwrap();
    let err = SurrogateModel::load(&dir.join("bad.json"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("bad.json"), "{err}");
}

// ---------------------------------------------------------------- data errors

#[test]
fn bad_input_errors_name_the_file_and_column() {
    let base = grid_table(
        &[0.75, 1.0, 1.25],
        &[0.25, 0.5, 0.75],
        &logspace(-1.0, 1.0, 5),
        false,
    );
    let target = ["y".to_string()];
    let err = |t: &DataFrame, specs: &[InputSpec], targets: &[String]| {
        Dataset::from_frame(t, "runs/x/summary.parquet", specs, targets, false)
            .unwrap_err()
            .to_string()
    };
    // Missing column.
    let mut specs = inputs(false);
    specs[1].name = "Hy".into();
    let e = err(&base, &specs, &target);
    assert!(
        e.contains("runs/x/summary.parquet") && e.contains("no column `Hy`"),
        "{e}"
    );
    // Non-numeric column.
    let mut t = grid_table(
        &[0.75, 1.0, 1.25],
        &[0.25, 0.5, 0.75],
        &logspace(-1.0, 1.0, 5),
        false,
    );
    t.with_column(Column::new("status".into(), vec!["done"; 45]))
        .unwrap();
    let e = err(&t, &inputs(false), &["status".into()]);
    assert!(e.contains("column `status` is not numeric"), "{e}");
    // NaN target, unless rows with a missing target are dropped.
    let mut y = frame::f64_values(&base, "y").unwrap().to_vec();
    y[7] = f64::NAN;
    let mut t = base.clone();
    let _ = t.drop_in_place("y");
    t.with_column(Column::new("y".into(), y)).unwrap();
    let e = err(&t, &inputs(false), &target);
    assert!(
        e.contains("column `y`, row 7") && e.contains("missing"),
        "{e}"
    );
    let dropped = Dataset::from_frame(&t, "f", &inputs(false), &target, true).unwrap();
    assert_eq!(
        (dropped.rows(), dropped.dropped_rows.clone()),
        (44, vec![7])
    );
    // Log of a non-positive input.
    let mut c = frame::f64_values(&base, "c").unwrap().to_vec();
    c[3] = 0.0;
    let mut t = base.clone();
    let _ = t.drop_in_place("c");
    t.with_column(Column::new("c".into(), c)).unwrap();
    let e = err(&t, &inputs(true), &target);
    assert!(
        e.contains("column `c`, row 3") && e.contains("not positive"),
        "{e}"
    );
    // Constant target (a degenerate campaign result, e.g. no tumbling anywhere).
    let mut t = base.clone();
    t.with_column(Column::new("zero".into(), vec![0.0; 45]))
        .unwrap();
    let e = err(&t, &inputs(false), &["zero".into()]);
    assert!(e.contains("`zero` is 0 in all 45 rows"), "{e}");
    // Too few rows for the folds.
    let small = grid_table(&[0.75, 1.0], &[0.25, 0.5], &[1.0, 2.0], false);
    let ds = Dataset::from_frame(&small, "small.parquet", &inputs(false), &target, false).unwrap();
    let e = fit_and_cross_validate(&ds, &fixed_opts(&[3], vec![])).unwrap_err();
    assert!(
        matches!(
            e,
            SurrogateError::TooFewRows {
                rows: 8,
                folds: 5,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string().contains("small.parquet: 8 usable rows"),
        "{e}"
    );
}

// ---------------------------------------------------------------- commands

/// `ibsweep fit` prints the CV table with the network and every baseline and writes the
/// model and the parity plot; `predict --set` and `predict --table` use the model; a
/// missing column is reported with the file name.
#[test]
fn fit_and_predict_commands() {
    let dir = tmp("cli");
    let mut table = grid_table(
        &[0.75, 1.0, 1.25],
        &[0.25, 0.5, 0.75],
        &logspace(-1.0, 1.0, 5),
        false,
    );
    // One failed case, as in a campaign summary; `--filter status=done` leaves it out.
    let mut status = vec!["done"; 45];
    status[0] = "unstable";
    table
        .with_column(Column::new("status".into(), status))
        .unwrap();
    let table_path = dir.join("summary.parquet");
    write_parquet(&table, &table_path).unwrap();
    let model = dir.join("model.json");
    let out = Command::new(BIN)
        .args([
            "fit",
            "--table",
            table_path.to_str().unwrap(),
            "--inputs",
            "a,b,c",
        ])
        .args([
            "--target",
            "y",
            "--arch",
            "6",
            "--folds",
            "3",
            "--log-inputs",
            "c",
        ])
        .args(["--filter", "status=done", "--out", model.to_str().unwrap()])
        .args(["--oof-out", dir.join("oof.csv").to_str().unwrap()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.starts_with("44 rows of"), "{stdout}");
    for name in [
        "mlp 6",
        "linear",
        "ridge",
        "random_forest",
        "knn",
        "svr",
        "thesis R²",
    ] {
        assert!(stdout.contains(name), "`{name}` missing from:\n{stdout}");
    }
    assert!(model.is_file());
    let png = std::fs::read(dir.join("model.parity.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let oof = std::fs::read_to_string(dir.join("oof.csv")).unwrap();
    let header = oof.lines().next().unwrap();
    assert!(
        header.starts_with("source_row,a,b,c,y,y_oof,y_oof_linear"),
        "{header}"
    );
    assert_eq!(
        oof.lines().count(),
        1 + 44,
        "header + the 44 rows that passed the filter"
    );

    let out = Command::new(BIN)
        .args(["predict", "--model", model.to_str().unwrap()])
        .args(["--set", "a=1.0", "--set", "b=0.5", "--set", "c=1.0"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    let mut lines = stdout.lines();
    let value: f64 = lines
        .next()
        .unwrap()
        .strip_prefix("y = ")
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (value - response(0.5, 0.5, 0.5)).abs() < 0.1,
        "predicted {value}"
    );
    // the second line: the k-fold ensemble's mean and an interval around it
    let interval = lines.next().unwrap_or_default();
    let nums: Vec<f64> = interval
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
        .filter_map(|w| w.parse().ok())
        .collect();
    assert!(interval.starts_with("y: ensemble mean"), "{stdout}");
    let (mean, lo, hi) = (nums[0], nums[2], nums[3]);
    assert!(lo < mean && mean < hi, "{interval}");

    let predicted = dir.join("pred.parquet");
    let out = Command::new(BIN)
        .args(["predict", "--model", model.to_str().unwrap()])
        .args([
            "--table",
            table_path.to_str().unwrap(),
            "--out",
            predicted.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let back = read_parquet(&predicted).unwrap();
    assert_eq!(frame::f64_values(&back, "y_pred").unwrap().len(), 45);
    assert_eq!(
        frame::f64_values(&back, "a").unwrap(),
        frame::f64_values(&table, "a").unwrap()
    );

    let out = Command::new(BIN)
        .args([
            "fit",
            "--table",
            table_path.to_str().unwrap(),
            "--inputs",
            "a,b,K",
        ])
        .args([
            "--target",
            "y",
            "--out",
            dir.join("x.json").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("summary.parquet") && stderr.contains("no column `K`"),
        "{stderr}"
    );
}

/// `--log-targets`: the network is fitted to ln(target), but CV metrics, out-of-fold values
/// and predictions are in the target's units; a non-positive target is refused by row.
#[test]
fn log_target_is_fitted_in_log_space_and_reported_in_units() {
    let mut table = grid_table(
        &[0.75, 1.0, 1.25],
        &[0.25, 0.5, 0.75],
        &logspace(-1.0, 1.0, 5),
        false,
    );
    let y = frame::f64_values(&table, "y").unwrap().to_vec();
    let wide: Vec<f64> = y.iter().map(|v| (3.0 * v).exp()).collect();
    table
        .with_column(Column::new("wide".into(), wide.clone()))
        .unwrap();
    let ds = Dataset::from_frame(&table, "t", &inputs(true), &["wide".into()], false)
        .unwrap()
        .with_log_targets(&["wide".into()])
        .unwrap();
    assert!((ds.y[(4, 0)] - wide[4].ln()).abs() < 1e-12);
    let opts = FitOptions {
        folds: 3,
        ..fixed_opts(&[6], vec![Baseline::Knn])
    };
    let outcome = fit_and_cross_validate(&ds, &opts).unwrap();
    for cv in [&outcome.network_cv, &outcome.baselines_cv[0]] {
        let oof: Vec<f64> = cv.oof_first_repeat.column(0).iter().copied().collect();
        assert!(
            oof.iter().all(|&p| p > 0.0),
            "{}: exp of a log fit is positive",
            cv.model
        );
        // The same metrics as recomputed in units (up to summation order: folds vs rows).
        let (got, want) = (cv.targets[0].overall, Metrics::compute(&wide, &oof));
        assert!(
            (got.mse / want.mse - 1.0).abs() < 1e-12,
            "{}: {got:?} vs {want:?}",
            cv.model
        );
        assert!((got.r2.unwrap() - want.r2.unwrap()).abs() < 1e-12);
    }
    assert_eq!(outcome.model.log_targets, vec![true]);
    let row = [1.0, 0.5, 1.0];
    let named: BTreeMap<String, f64> = ["a", "b", "c"]
        .iter()
        .zip(row)
        .map(|(n, v)| (n.to_string(), v))
        .collect();
    let predicted = outcome.model.predict_named(&named).unwrap()[0];
    let truth = (3.0 * response(0.5, 0.5, 0.5)).exp();
    assert!(
        (predicted / truth - 1.0).abs() < 0.1,
        "{predicted} vs {truth}"
    );

    let mut bad = wide;
    bad[9] = -1.0;
    table.with_column(Column::new("bad".into(), bad)).unwrap();
    let err = Dataset::from_frame(&table, "t.parquet", &inputs(true), &["bad".into()], false)
        .unwrap()
        .with_log_targets(&["bad".into()])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("t.parquet: column `bad`, row 9") && err.contains("not positive"),
        "{err}"
    );
}
