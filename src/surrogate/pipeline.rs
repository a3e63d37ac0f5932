//! Fit and cross-validate: k-fold (optionally repeated) cross-validation of the network and
//! of the smartcore baselines on the same folds, hidden layers chosen by nested CV when not
//! given (an inner k-fold inside each outer training fold, so the outer test fold never
//! influences the choice), then the final model trained on every row.

use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::SurrogateError;
use super::baselines::Baseline;
use super::cv::{Split, derive_seed, kfold, repeated_kfold};
use super::dataset::Dataset;
use super::metrics::{Metrics, mean_and_sd};
use super::model::{
    ArchitectureSelection, CvSummary, ScaledNetwork, SurrogateModel, TrainingMetadata,
};
use super::scaling::{Scaler, ScalingKind};
use super::train::TrainConfig;

// Tags of the seed streams (see `derive_seed`), so that outer folds, inner folds, baselines
// and the final model never share random numbers.
const STREAM_OUTER: u64 = 1;
const STREAM_INNER: u64 = 2;
const STREAM_BASELINE: u64 = 3;
const STREAM_FINAL: u64 = 4;

/// Hidden layers: given, or chosen among candidates by (nested) cross-validation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ArchitectureChoice {
    Fixed(Vec<usize>),
    Select(Vec<Vec<usize>>),
}

/// Default candidates for the nested choice: the thesis's 10 and 9-9-9 and neighbours.
pub fn default_candidates() -> Vec<Vec<usize>> {
    vec![vec![5], vec![10], vec![20], vec![9, 9], vec![9, 9, 9]]
}

/// Everything `fit_and_cross_validate` needs besides the data.
#[derive(Debug, Clone)]
pub struct FitOptions {
    /// Training settings (its `hidden` is replaced by the architecture choice, its `seed`
    /// by one derived per fold from `seed`).
    pub train: TrainConfig,
    pub architecture: ArchitectureChoice,
    pub scaling: ScalingKind,
    pub folds: usize,
    pub repeats: usize,
    /// Folds of the inner CV that chooses the architecture.
    pub inner_folds: usize,
    pub seed: u64,
    pub baselines: Vec<Baseline>,
    /// Nominal coverage of the prediction interval (k-fold spread, conformally calibrated).
    pub interval_level: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            train: TrainConfig::default(),
            architecture: ArchitectureChoice::Select(default_candidates()),
            scaling: ScalingKind::MinMax,
            folds: 5,
            repeats: 1,
            inner_folds: 4,
            seed: 1,
            baselines: super::baselines::ALL_BASELINES.to_vec(),
            interval_level: 0.9,
        }
    }
}

/// Metrics of one test fold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoldMetrics {
    pub repeat: usize,
    pub fold: usize,
    pub metrics: Metrics,
}

/// One model's CV result for one target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TargetCv {
    pub target: String,
    pub folds: Vec<FoldMetrics>,
    /// Pooled over every out-of-fold prediction of every repeat.
    pub overall: Metrics,
}

impl TargetCv {
    pub fn fold_r2_mean_sd(&self) -> Option<(f64, f64)> {
        mean_and_sd(self.folds.iter().map(|f| f.metrics.r2))
    }
}

/// One model's CV result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelCv {
    pub model: String,
    pub targets: Vec<TargetCv>,
    /// Out-of-fold predictions of the first repeat (`rows × targets`), for parity plots.
    #[serde(skip)]
    pub oof_first_repeat: DMatrix<f64>,
}

/// The outcome of a fit.
#[derive(Debug, Clone)]
pub struct FitOutcome {
    pub model: SurrogateModel,
    pub network_cv: ModelCv,
    pub baselines_cv: Vec<ModelCv>,
    /// Hidden layers chosen in each outer split (nested CV only), in split order.
    pub chosen_per_split: Vec<Vec<usize>>,
    /// Zero-inflated count targets: hurdle, Poisson and constant models on the same folds
    /// (see [`super::counts`]); empty when no target is such a count.
    pub count_cv: Vec<ModelCv>,
    /// Classifier of zero versus non-zero for each count target (accuracy out of fold).
    pub count_classifiers: Vec<super::counts::ClassifierScore>,
}

/// Metrics from every split's test-row predictions (`test rows × targets` each, in the
/// fitting space).
fn collect_cv(
    name: String,
    ds: &Dataset,
    splits: &[Split],
    predictions: &[DMatrix<f64>],
) -> ModelCv {
    let m = ds.targets.len();
    let mut oof = DMatrix::from_element(ds.rows(), m, f64::NAN);
    let mut targets = Vec::with_capacity(m);
    for (j, target) in ds.targets.iter().enumerate() {
        let mut folds = Vec::with_capacity(splits.len());
        let (mut all_t, mut all_p) = (Vec::new(), Vec::new());
        for (split, pred) in splits.iter().zip(predictions) {
            // Metrics in the target's own units, whatever space the model was fitted in.
            let t: Vec<f64> = split.test.iter().map(|&i| ds.y_original[(i, j)]).collect();
            let p: Vec<f64> = pred
                .column(j)
                .iter()
                .map(|&v| ds.to_original(j, v))
                .collect();
            if split.repeat == 0 {
                for (k, &i) in split.test.iter().enumerate() {
                    oof[(i, j)] = p[k];
                }
            }
            folds.push(FoldMetrics {
                repeat: split.repeat,
                fold: split.fold,
                metrics: Metrics::compute(&t, &p),
            });
            all_t.extend(t);
            all_p.extend(p);
        }
        targets.push(TargetCv {
            target: target.clone(),
            folds,
            overall: Metrics::compute(&all_t, &all_p),
        });
    }
    ModelCv {
        model: name,
        targets,
        oof_first_repeat: oof,
    }
}

/// Label of an architecture, e.g. "mlp 9-9-9".
pub fn architecture_label(hidden: &[usize]) -> String {
    let widths: Vec<String> = hidden.iter().map(|w| w.to_string()).collect();
    format!("mlp {}", widths.join("-"))
}

/// Train on rows `train` with `hidden` layers, predict rows `test`.
fn network_fit_predict(
    ds: &Dataset,
    train: &[usize],
    test: &[usize],
    hidden: &[usize],
    opts: &FitOptions,
    seed: u64,
) -> DMatrix<f64> {
    network_fit(ds, train, hidden, opts, seed).predict(&ds.x.select_rows(test))
}

fn network_fit(
    ds: &Dataset,
    train: &[usize],
    hidden: &[usize],
    opts: &FitOptions,
    seed: u64,
) -> ScaledNetwork {
    let (xt, yt) = ds.subset(train);
    let config = TrainConfig {
        hidden: hidden.to_vec(),
        seed,
        ..opts.train.clone()
    };
    ScaledNetwork::fit(&xt, &yt, opts.scaling, &config)
}

/// Choose hidden layers among `candidates` by k-fold CV on `rows` only: the lowest mean
/// over targets of pooled out-of-fold MSE divided by the target's variance, both in the
/// fitting space (ties → the earlier, usually smaller, candidate).
fn select_architecture(
    ds: &Dataset,
    rows: &[usize],
    candidates: &[Vec<usize>],
    folds: usize,
    opts: &FitOptions,
    seed: u64,
) -> ArchitectureSelection {
    let folds = folds.clamp(2, rows.len());
    let inner = kfold(rows.len(), folds, derive_seed(seed, &[STREAM_INNER]));
    let scored: Vec<(Vec<usize>, f64)> = candidates
        .par_iter()
        .map(|hidden| {
            let m = ds.targets.len();
            let mut sse = vec![0.0; m];
            let mut targets: Vec<Vec<f64>> = vec![Vec::new(); m];
            for s in &inner {
                let train: Vec<usize> = s.train.iter().map(|&i| rows[i]).collect();
                let test: Vec<usize> = s.test.iter().map(|&i| rows[i]).collect();
                // The same seeds for every candidate, so they differ only in their architecture.
                let fold_seed = derive_seed(seed, &[STREAM_INNER, s.fold as u64]);
                let pred = network_fit_predict(ds, &train, &test, hidden, opts, fold_seed);
                for j in 0..m {
                    for (k, &i) in test.iter().enumerate() {
                        sse[j] += (pred[(k, j)] - ds.y[(i, j)]).powi(2);
                        targets[j].push(ds.y[(i, j)]);
                    }
                }
            }
            let score = (0..m)
                .map(|j| {
                    let n = targets[j].len() as f64;
                    let mean = targets[j].iter().sum::<f64>() / n;
                    let var = targets[j].iter().map(|t| (t - mean).powi(2)).sum::<f64>() / n;
                    sse[j] / n / var.max(f64::MIN_POSITIVE)
                })
                .sum::<f64>()
                / m as f64;
            (hidden.clone(), score)
        })
        .collect();
    let mut best = 0;
    for (i, (_, score)) in scored.iter().enumerate() {
        if *score < scored[best].1 {
            best = i;
        }
    }
    ArchitectureSelection {
        chosen: scored[best].0.clone(),
        candidates: scored,
        folds,
    }
}

/// Cross-validate the network (nested when the architecture is to be chosen) and the
/// baselines on the same splits, then train the final model on every row.
pub fn fit_and_cross_validate(
    ds: &Dataset,
    opts: &FitOptions,
) -> Result<FitOutcome, SurrogateError> {
    validate(ds, opts)?;
    let splits = repeated_kfold(ds.rows(), opts.folds, opts.repeats, opts.seed);
    let network = cross_validate_network(ds, opts, &splits);
    let interval = calibrate_interval(ds, &splits, &network, opts.interval_level);
    let network_label = match &opts.architecture {
        ArchitectureChoice::Fixed(h) => architecture_label(h),
        ArchitectureChoice::Select(_) => "mlp (nested CV)".to_string(),
    };
    let network_cv = collect_cv(network_label, ds, &splits, &network.predictions);
    let chosen_per_split = match opts.architecture {
        ArchitectureChoice::Fixed(_) => Vec::new(),
        ArchitectureChoice::Select(_) => network.chosen,
    };
    let baselines_cv = cross_validate_baselines(ds, opts, &splits)?;
    let cross_validation = cv_summaries(&network_cv, &baselines_cv);
    let model = final_model(ds, opts, cross_validation).with_ensemble(network.members, interval);
    let (count_cv, count_classifiers) = super::counts::cross_validate_counts(ds, &splits)?;
    Ok(FitOutcome {
        model,
        network_cv,
        baselines_cv,
        chosen_per_split,
        count_cv,
        count_classifiers,
    })
}

/// The options' errors, before any fitting: folds for the rows, repeats, candidates and
/// the interval's nominal coverage.
fn validate(ds: &Dataset, opts: &FitOptions) -> Result<(), SurrogateError> {
    ds.check_folds(opts.folds)?;
    if opts.repeats == 0 {
        return Err(SurrogateError::Config(
            "--repeats must be at least 1".into(),
        ));
    }
    if let ArchitectureChoice::Select(c) = &opts.architecture
        && c.is_empty()
    {
        return Err(SurrogateError::Config(
            "no candidate architectures to choose from".into(),
        ));
    }
    if !(opts.interval_level > 0.0 && opts.interval_level < 1.0) {
        return Err(SurrogateError::Config(format!(
            "--interval {}: the nominal coverage must lie strictly between 0 and 1, e.g. 0.9",
            opts.interval_level
        )));
    }
    Ok(())
}

/// The network's cross-validation: held-out predictions and the architecture of each
/// split, and the first repeat's fold models (the ensemble kept in the model file).
struct NetworkCv {
    predictions: Vec<DMatrix<f64>>,
    chosen: Vec<Vec<usize>>,
    members: Vec<ScaledNetwork>,
}

/// The network on every split, one split per task; each split's seed depends only on its
/// position.
fn cross_validate_network(ds: &Dataset, opts: &FitOptions, splits: &[Split]) -> NetworkCv {
    let per_split: Vec<(DMatrix<f64>, Vec<usize>, ScaledNetwork)> = splits
        .par_iter()
        .map(|s| {
            let split_seed =
                derive_seed(opts.seed, &[STREAM_OUTER, s.repeat as u64, s.fold as u64]);
            let hidden = match &opts.architecture {
                ArchitectureChoice::Fixed(h) => h.clone(),
                ArchitectureChoice::Select(c) => {
                    select_architecture(ds, &s.train, c, opts.inner_folds, opts, split_seed).chosen
                }
            };
            let net = network_fit(ds, &s.train, &hidden, opts, split_seed);
            (net.predict(&ds.x.select_rows(&s.test)), hidden, net)
        })
        .collect();
    let mut cv = NetworkCv {
        predictions: Vec::with_capacity(splits.len()),
        chosen: Vec::with_capacity(splits.len()),
        members: Vec::new(),
    };
    for ((pred, hidden, net), s) in per_split.into_iter().zip(splits) {
        cv.predictions.push(pred);
        cv.chosen.push(hidden);
        if s.repeat == 0 {
            cv.members.push(net);
        }
    }
    cv
}

/// The prediction interval calibrated on the first repeat's out-of-fold predictions
/// against the ensemble's spread.
fn calibrate_interval(
    ds: &Dataset,
    splits: &[Split],
    network: &NetworkCv,
    level: f64,
) -> super::ensemble::IntervalCalibration {
    let mut oof = DMatrix::from_element(ds.rows(), ds.targets.len(), f64::NAN);
    let mut fold_of = vec![0usize; ds.rows()];
    for (s, pred) in splits
        .iter()
        .zip(&network.predictions)
        .filter(|(s, _)| s.repeat == 0)
    {
        for (k, &i) in s.test.iter().enumerate() {
            fold_of[i] = s.fold;
            oof.row_mut(i).copy_from(&pred.row(k));
        }
    }
    let (_, spread) = super::ensemble::mean_sd(&network.members, &ds.x);
    super::ensemble::calibrate(&ds.y, &oof, &spread, &fold_of, level)
}

/// Baselines on the same splits, inputs and target scaled on each training fold.
fn cross_validate_baselines(
    ds: &Dataset,
    opts: &FitOptions,
    splits: &[Split],
) -> Result<Vec<ModelCv>, SurrogateError> {
    let mut baselines_cv = Vec::with_capacity(opts.baselines.len());
    for &baseline in &opts.baselines {
        let predictions = splits
            .par_iter()
            .map(|s| baseline_fit_predict(ds, s, baseline, opts))
            .collect::<Result<Vec<_>, _>>()?;
        baselines_cv.push(collect_cv(
            baseline.name().to_string(),
            ds,
            splits,
            &predictions,
        ));
    }
    Ok(baselines_cv)
}

/// One summary row per model and target: overall metrics and the folds' R² mean and sd.
fn cv_summaries(network_cv: &ModelCv, baselines_cv: &[ModelCv]) -> Vec<CvSummary> {
    std::iter::once(network_cv)
        .chain(baselines_cv)
        .flat_map(|m| {
            m.targets.iter().map(|t| {
                let ms = t.fold_r2_mean_sd();
                CvSummary {
                    model: m.model.clone(),
                    target: t.target.clone(),
                    overall: t.overall,
                    fold_r2_mean: ms.map(|v| v.0),
                    fold_r2_sd: ms.map(|v| v.1),
                }
            })
        })
        .collect()
}

/// The final model: architecture chosen by CV on all rows if asked, trained on all rows,
/// with its training metadata (`cross_validation` included).
fn final_model(
    ds: &Dataset,
    opts: &FitOptions,
    cross_validation: Vec<CvSummary>,
) -> SurrogateModel {
    let all: Vec<usize> = (0..ds.rows()).collect();
    let final_seed = derive_seed(opts.seed, &[STREAM_FINAL]);
    let (hidden, selection) = match &opts.architecture {
        ArchitectureChoice::Fixed(h) => (h.clone(), None),
        ArchitectureChoice::Select(c) => {
            let sel = select_architecture(ds, &all, c, opts.folds, opts, final_seed);
            (sel.chosen.clone(), Some(sel))
        }
    };
    let config = TrainConfig {
        hidden: hidden.clone(),
        seed: final_seed,
        ..opts.train.clone()
    };
    let fitted = ScaledNetwork::fit(&ds.x, &ds.y, opts.scaling, &config);
    let in_sample = in_sample_metrics(ds, &fitted);
    let training = TrainingMetadata {
        source: ds.source.clone(),
        rows: ds.rows(),
        dropped_rows: ds.dropped_rows.clone(),
        report: fitted.report.clone(),
        config,
        architecture_selection: selection,
        cv_folds: opts.folds,
        cv_repeats: opts.repeats,
        cv_seed: opts.seed,
        cross_validation,
        in_sample,
        ibsweep_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: crate::provenance::git_commit().to_string(),
        created_unix: crate::provenance::unix_now(),
    };
    SurrogateModel::new(
        ds.inputs.clone(),
        ds.targets.clone(),
        ds.log_targets.clone(),
        ds.input_ranges.clone(),
        fitted,
        training,
    )
}

/// The fitted model's metrics on its own training rows, per target, in original units.
fn in_sample_metrics(ds: &Dataset, fitted: &ScaledNetwork) -> Vec<Metrics> {
    let pred = fitted.predict(&ds.x);
    (0..ds.targets.len())
        .map(|j| {
            let t: Vec<f64> = ds.y_original.column(j).iter().copied().collect();
            let p: Vec<f64> = pred
                .column(j)
                .iter()
                .map(|&v| ds.to_original(j, v))
                .collect();
            Metrics::compute(&t, &p)
        })
        .collect()
}

/// One baseline on one split: every target separately, scaled like the network's data.
fn baseline_fit_predict(
    ds: &Dataset,
    split: &Split,
    baseline: Baseline,
    opts: &FitOptions,
) -> Result<DMatrix<f64>, SurrogateError> {
    let (xt, yt) = ds.subset(&split.train);
    let cols = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
        m.column_iter()
            .map(|c| c.iter().copied().collect())
            .collect()
    };
    let xs = Scaler::fit(opts.scaling, &cols(&xt));
    let ys = Scaler::fit(opts.scaling, &cols(&yt));
    let scale = |m: &DMatrix<f64>| {
        DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| xs.transform(j, m[(i, j)]))
    };
    let x_train = scale(&xt);
    let x_test = scale(&ds.x.select_rows(&split.test));
    let mut out = DMatrix::zeros(split.test.len(), ds.targets.len());
    for j in 0..ds.targets.len() {
        let y: Vec<f64> = yt.column(j).iter().map(|&v| ys.transform(j, v)).collect();
        let seed = derive_seed(
            opts.seed,
            &[STREAM_BASELINE, split.repeat as u64, split.fold as u64],
        );
        let pred = baseline
            .fit_predict(&x_train, &y, &x_test, seed)
            .map_err(|message| SurrogateError::Baseline {
                name: baseline.name().to_string(),
                message,
            })?;
        for (k, p) in pred.into_iter().enumerate() {
            out[(k, j)] = ys.inverse(j, p);
        }
    }
    Ok(out)
}
