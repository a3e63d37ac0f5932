//! Case identity: a stable hash of the scene name, its fully resolved parameters and the
//! solver's result-affecting version, so a changed definition never reuses old results.

use crate::scene::numerics::SIGMA_ABSENT;
use crate::scene::{Params, Value, key};

/// Parameters newer than [`RESULT_VERSION`] 3, with the value that reproduces the results
/// from before they existed (`thickness = 0`: a line of IB points; `thickness_stiffness`
/// 0.25, the satellite springs' factor before it was a parameter; `kernel_sigma = 0`, the
/// 4-point kernels' value; `inextensible = false`, the links on their springs;
/// `bending_trapezoid = false`, the thesis's interior bending sum; `bend_filter = 0`, the
/// links' directions left as they are).
const NEUTRAL_LATER: [(&str, Value); 6] = [
    ("thickness", Value::Float(0.0)),
    ("thickness_stiffness", Value::Float(0.25)),
    (key::KERNEL_SIGMA, Value::Float(SIGMA_ABSENT)),
    ("inextensible", Value::Bool(false)),
    ("bending_trapezoid", Value::Bool(false)),
    ("bend_filter", Value::Float(0.0)),
];
use sha2::{Digest, Sha256};

/// Bump whenever a change alters the numbers a case produces (scheme, observables, …).
pub const RESULT_VERSION: u32 = 3;

/// The case id: first 16 hex digits of SHA-256 over a canonical text of scene + params +
/// version. Parameters are a sorted map, so the text does not depend on input order.
pub fn case_id(scene: &str, params: &Params) -> String {
    // Parameters added after campaigns already existed are left out at their neutral value,
    // so those campaigns keep their ids (and results) when the definition has not changed.
    let mut params = params.clone();
    // `point_spacing` only chooses N when N = 0 (scene::parts::resolve_points); with N given
    // the points are N, so cases that pin N keep the ids they had before the rule existed
    if params.get("N").is_none_or(|n| *n != Value::Int(0)) {
        params = params.without("point_spacing");
    }
    // likewise `contact_gap` only sets the range when `contact_range = 0`
    if params
        .get("contact_range")
        .is_none_or(|r| *r != Value::Float(0.0))
    {
        params = params.without("contact_gap");
    }
    for (key, neutral) in NEUTRAL_LATER {
        if params.get(key) == Some(&neutral) {
            params = params.without(key);
        }
    }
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
    use crate::scene::scene;

    #[test]
    fn id_is_stable_and_changes_with_any_parameter() {
        let p = scene("membrane").unwrap().defaults;
        let a = case_id("membrane", &p);
        assert_eq!(a, case_id("membrane", &p.clone()));
        assert_eq!(a.len(), 16);
        let mut q = p.clone();
        q.set("Kb", 0.25).unwrap();
        assert_ne!(a, case_id("membrane", &q));
        assert_ne!(a, case_id("tethered_filament", &p));
    }

    /// With N given, `point_spacing` (which only chooses N when N = 0) is not part of the id.
    #[test]
    fn point_spacing_is_not_part_of_an_explicit_n_id() {
        let mut q = scene("two_filaments_shear").unwrap().defaults;
        assert_eq!(q.usize("N").unwrap(), 26);
        let id = case_id("two_filaments_shear", &q);
        q.set("point_spacing", 0.5).unwrap();
        assert_eq!(id, case_id("two_filaments_shear", &q));
        q.set("N", 0usize).unwrap();
        assert_ne!(id, case_id("two_filaments_shear", &q));
    }

    /// `inextensible = false` (every case before the constraint) and `bending_trapezoid =
    /// false` (every case before the end terms) keep the old id; true is a different case.
    #[test]
    fn later_switches_off_keep_the_old_id() {
        let p = scene("free_filament_shear").unwrap().defaults;
        let id = case_id("free_filament_shear", &p);
        for key in ["inextensible", "bending_trapezoid"] {
            assert_eq!(p.get(key), Some(&Value::Bool(false)), "{key}");
            assert_eq!(id, case_id("free_filament_shear", &p.without(key)), "{key}");
            let mut on = p.clone();
            on.set(key, true).unwrap();
            assert_ne!(id, case_id("free_filament_shear", &on), "{key}");
        }
    }

    /// `bend_filter = 0` (every case before the bend filter) keeps the old id; 4 is a
    /// different case.
    #[test]
    fn bend_filter_off_keeps_the_old_id() {
        let p = scene("two_filaments_shear").unwrap().defaults;
        assert_eq!(p.get("bend_filter"), Some(&Value::Float(0.0)));
        let id = case_id("two_filaments_shear", &p);
        assert_eq!(
            id,
            case_id("two_filaments_shear", &p.without("bend_filter"))
        );
        let mut on = p.clone();
        on.set("bend_filter", 4.0).unwrap();
        assert_ne!(id, case_id("two_filaments_shear", &on));
    }

    /// `thickness = 0` hashes as if the key did not exist (ids from before it stay valid);
    /// any other thickness is a different case.
    #[test]
    fn neutral_thickness_keeps_the_old_id() {
        let p = scene("free_filament_shear").unwrap().defaults;
        assert_eq!(p.get("thickness"), Some(&Value::Float(0.0)));
        let old = p.without("thickness");
        assert_eq!(
            case_id("free_filament_shear", &p),
            case_id("free_filament_shear", &old)
        );
        let mut thick = p.clone();
        thick.set("thickness", 0.02).unwrap();
        assert_ne!(
            case_id("free_filament_shear", &p),
            case_id("free_filament_shear", &thick)
        );
    }
}
