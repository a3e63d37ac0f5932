//! `--filter` conditions on frames of each column type.

use super::*;
use crate::output::{Row, from_rows};

#[test]
fn filter_conditions_compare_by_column_type() {
    let t = from_rows(&[
        Row::new()
            .with("id", "a")
            .with("Kb", 0.1)
            .with("n", 3i64)
            .with("ok", true),
        Row::new()
            .with("id", "b")
            .with("Kb", 1.0)
            .with("n", 5i64)
            .with("ok", false),
        Row::new()
            .with("id", "c")
            .with("Kb", Option::<f64>::None)
            .with("n", 7i64)
            .with("ok", true),
    ])
    .unwrap();
    let ids = |conds: &[&str]| -> Vec<String> {
        let c: Vec<_> = conds.iter().map(|s| Condition::parse(s).unwrap()).collect();
        let df = filter(&t, &c).unwrap();
        crate::output::frame::str_values(&df, "id")
            .unwrap()
            .into_iter()
            .flatten()
            .collect()
    };
    assert_eq!(ids(&["Kb>=0.1"]), vec!["a", "b"], "a null Kb never passes");
    assert_eq!(ids(&["Kb<1"]), vec!["a"]);
    assert_eq!(ids(&["Kb!=1"]), vec!["a"], "a null is not unequal either");
    assert_eq!(ids(&["n!=5", "ok=true"]), vec!["a", "c"]);
    assert_eq!(ids(&["id=b"]), vec!["b"]);
    assert_eq!(ids(&["id>a"]), vec!["b", "c"], "text compares as text");
    assert_eq!(ids(&["n > 4", "n <= 7"]), vec!["b", "c"]);
    assert_eq!(ids(&["n=3.0"]), vec!["a"], "integers compare numerically");
    assert_eq!(ids(&[]), vec!["a", "b", "c"]);
    let parse = Condition::parse;
    assert_eq!(parse("a<=1").unwrap().op, CompareOp::Le);
    assert_eq!(parse("a==1").unwrap().op, CompareOp::Eq);
    assert!(parse("no operator").unwrap_err().contains("COLUMN=VALUE"));
    assert!(parse("=1").unwrap_err().contains("no column"));
    let bad = |c: &str| filter(&t, &[parse(c).unwrap()]).unwrap_err().to_string();
    assert!(bad("Kb=soft").contains("`Kb`"), "{}", bad("Kb=soft"));
    assert!(bad("ok<true").contains("`ok`"));
    let missing = bad("nope=1");
    assert!(
        missing.contains("`nope`") && missing.contains("id, Kb, n, ok"),
        "{missing}"
    );
}
