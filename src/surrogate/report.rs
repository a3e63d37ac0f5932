//! The cross-validation table `ibsweep fit` prints (Markdown, so it pastes into a report):
//! one row per model and target with pooled out-of-fold standard R², the per-fold R² mean
//! and spread, the thesis's R² (eq. 6.4), MSE and MAE.

use super::metrics::Metrics;
use super::pipeline::{FitOutcome, ModelCv};

/// R² to 4 decimals, or 6 when it is that close to 1 (so 0.99996 does not print as 1).
fn opt(v: Option<f64>) -> String {
    v.map_or("n/a".into(), |x| {
        if x > 0.9999 && x < 1.0 {
            format!("{x:.6}")
        } else {
            format!("{x:.4}")
        }
    })
}

fn sci(v: f64) -> String {
    if v == 0.0 || (1e-3..1e4).contains(&v.abs()) {
        format!("{v:.4}")
    } else {
        format!("{v:.3e}")
    }
}

fn row(model: &ModelCv, out: &mut String) {
    for t in &model.targets {
        let m: &Metrics = &t.overall;
        let folds = t
            .fold_r2_mean_sd()
            .map_or("n/a".into(), |(mean, sd)| format!("{mean:.4} ± {sd:.4}"));
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            model.model,
            t.target,
            opt(m.r2),
            folds,
            opt(m.r2_thesis),
            sci(m.mse),
            sci(m.mae),
        ));
    }
}

/// The Markdown table of every model's CV metrics, network first.
pub fn cv_table(outcome: &FitOutcome) -> String {
    let mut out = String::from(
        "| model | target | R² (out-of-fold) | R² per fold (mean ± sd) | thesis R² (eq. 6.4) | \
            MSE | MAE |\n|---|---|---|---|---|---|---|\n",
    );
    row(&outcome.network_cv, &mut out);
    for b in &outcome.baselines_cv {
        row(b, &mut out);
    }
    for c in &outcome.count_cv {
        row(c, &mut out);
    }
    out
}

/// For zero-inflated count targets: the zero/non-zero classifier's accuracy and which model
/// (network, baselines, count models) has the lowest pooled out-of-fold MSE.
pub fn count_notes(outcome: &FitOutcome) -> String {
    let mut out = String::new();
    for c in &outcome.count_classifiers {
        out.push_str(&format!(
            "{}: {:.0} % of {} rows are 0 (a zero-inflated count): classifier of zero vs non-zero \
             {:.1} % correct out of fold (always the majority class: {:.1} %)\n",
            c.target,
            100.0 * c.zero_share,
            c.rows,
            100.0 * c.accuracy,
            100.0 * c.majority_accuracy
        ));
        let best = std::iter::once(&outcome.network_cv)
            .chain(&outcome.baselines_cv)
            .chain(&outcome.count_cv)
            .filter_map(|m| {
                m.targets
                    .iter()
                    .find(|t| t.target == c.target)
                    .map(|t| (m.model.as_str(), t.overall.mse))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((name, mse)) = best {
            out.push_str(&format!(
                "{}: lowest out-of-fold MSE: {name} ({})\n",
                c.target,
                sci(mse)
            ));
        }
    }
    out
}
