//! Case identity: a stable hash of the scene name, its fully resolved parameters and the
//! solver's result-affecting version, so a changed definition never reuses old results.

use crate::scene::Params;
use sha2::{Digest, Sha256};

/// Bump whenever a change alters the numbers a case produces (scheme, observables, …).
pub const RESULT_VERSION: u32 = 3;

/// The case id: first 16 hex digits of SHA-256 over a canonical text of scene + params +
/// version. Parameters are a sorted map, so the text does not depend on input order.
pub fn case_id(scene: &str, params: &Params) -> String {
    let canonical = serde_json::json!({
        "scene": scene,
        "params": params,
        "result_version": RESULT_VERSION,
    });
    let digest = Sha256::digest(canonical.to_string().as_bytes());
    hex::encode(&digest[..8])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Value, scene};

    #[test]
    fn id_is_stable_and_changes_with_any_parameter() {
        let p = scene("membrane").unwrap().defaults;
        let a = case_id("membrane", &p);
        assert_eq!(a, case_id("membrane", &p.clone()));
        assert_eq!(a.len(), 16);
        let mut q = p.clone();
        q.0.insert("Kb".into(), Value::Float(0.25));
        assert_ne!(a, case_id("membrane", &q));
        assert_ne!(a, case_id("tethered_filament", &p));
    }
}
