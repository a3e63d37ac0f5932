//! Orbit classes of a free filament in shear flow (Stockie & Green 1998; thesis §4.3.2 and
//! Ch. 7), decided from the minimum exterior angle β over the run and, in the C range,
//! from whether the most bent shape has a curvature sign change (S-shape).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

/// β at or above this (degrees) is a rigid orbit (175°–180°).
pub const RIGID_MIN_BETA_DEG: f64 = 175.0;
/// β at or above this and below [`RIGID_MIN_BETA_DEG`] is springy (90°–175°).
pub const SPRINGY_MIN_BETA_DEG: f64 = 90.0;
/// β at or above this and below [`SPRINGY_MIN_BETA_DEG`] is a C- or S-shape (30°–90°);
/// below it the orbit is complex.
pub const C_SHAPE_MIN_BETA_DEG: f64 = 30.0;

/// Orbit class of a filament. Serialised (and displayed) as "rigid", "springy", "C", "S",
/// "complex".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum OrbitClass {
    /// min β ∈ [175°, 180°]: the filament tumbles essentially straight.
    #[serde(rename = "rigid")]
    Rigid,
    /// min β ∈ [90°, 175°): bends about its middle and recovers.
    #[serde(rename = "springy")]
    Springy,
    /// min β ∈ [30°, 90°), one-signed curvature at min β: the ends fold towards each other.
    #[serde(rename = "C")]
    CShape,
    /// min β ∈ [30°, 90°) with a curvature sign change along the shape at min β.
    #[serde(rename = "S")]
    SShape,
    /// min β < 30°: folded shapes beyond a C (also the verdict for a NaN β).
    #[serde(rename = "complex")]
    Complex,
}

impl OrbitClass {
    /// All classes, from stiffest to most deformed.
    pub const ALL: [OrbitClass; 5] = [
        OrbitClass::Rigid,
        OrbitClass::Springy,
        OrbitClass::CShape,
        OrbitClass::SShape,
        OrbitClass::Complex,
    ];

    /// Class from the minimum exterior angle over the run (degrees) and whether the shape
    /// at that minimum has a curvature sign change. The sign change matters only in the
    /// 30°–90° band (C vs S); each band includes its lower bound. NaN β → `Complex`.
    pub fn classify(min_beta_deg: f64, s_shape: bool) -> OrbitClass {
        if min_beta_deg >= RIGID_MIN_BETA_DEG {
            OrbitClass::Rigid
        } else if min_beta_deg >= SPRINGY_MIN_BETA_DEG {
            OrbitClass::Springy
        } else if min_beta_deg >= C_SHAPE_MIN_BETA_DEG {
            if s_shape {
                OrbitClass::SShape
            } else {
                OrbitClass::CShape
            }
        } else {
            OrbitClass::Complex
        }
    }

    /// The stored name: "rigid", "springy", "C", "S" or "complex".
    pub fn as_str(self) -> &'static str {
        match self {
            OrbitClass::Rigid => "rigid",
            OrbitClass::Springy => "springy",
            OrbitClass::CShape => "C",
            OrbitClass::SShape => "S",
            OrbitClass::Complex => "complex",
        }
    }
}

impl fmt::Display for OrbitClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for OrbitClass {
    type Err = String;

    /// Parses the names written by [`OrbitClass::as_str`] (exactly).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        OrbitClass::ALL
            .into_iter()
            .find(|c| c.as_str() == s)
            .ok_or_else(|| {
                format!("unknown orbit class {s:?}; expected rigid, springy, C, S or complex")
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observe::shape::{curvature_sign_change, exterior_angle_mid};
    use std::f64::consts::PI;

    #[test]
    fn bands_and_their_edges() {
        assert_eq!(OrbitClass::classify(180.0, false), OrbitClass::Rigid);
        assert_eq!(OrbitClass::classify(175.0, true), OrbitClass::Rigid);
        assert_eq!(OrbitClass::classify(174.9, false), OrbitClass::Springy);
        assert_eq!(OrbitClass::classify(90.0, true), OrbitClass::Springy);
        assert_eq!(OrbitClass::classify(89.9, false), OrbitClass::CShape);
        assert_eq!(OrbitClass::classify(30.0, true), OrbitClass::SShape);
        assert_eq!(OrbitClass::classify(29.9, true), OrbitClass::Complex);
        assert_eq!(OrbitClass::classify(f64::NAN, false), OrbitClass::Complex);
    }

    #[test]
    fn names_round_trip() {
        let names: Vec<&str> = OrbitClass::ALL.iter().map(|c| c.as_str()).collect();
        assert_eq!(names, ["rigid", "springy", "C", "S", "complex"]);
        for c in OrbitClass::ALL {
            assert_eq!(c.to_string().parse::<OrbitClass>(), Ok(c));
            let json = serde_json::to_string(&c).unwrap();
            assert_eq!(json, format!("\"{}\"", c.as_str()));
        }
        assert!("c".parse::<OrbitClass>().is_err());
    }

    #[test]
    fn arc_is_c_and_bent_sine_is_s() {
        let n = 81;
        // A C: circular arc of 240°, β = 60° (inscribed angle on the remaining 120° arc).
        let sweep = 4.0 * PI / 3.0;
        let arc: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let phi = PI / 2.0 + sweep / 2.0 - sweep * k as f64 / (n - 1) as f64;
                [phi.cos(), phi.sin()]
            })
            .collect();
        let beta_arc = exterior_angle_mid(&arc);
        assert!((beta_arc - 60.0).abs() < 1e-6, "β = {beta_arc}");
        let class_arc = OrbitClass::classify(beta_arc, curvature_sign_change(&arc));
        assert_eq!(class_arc, OrbitClass::CShape);
        // An incomplete S: curvature +6 over the first three quarters (a C body) and −6 over
        // the last quarter (a reverse hook), integrated from the tangent angle. β ≈ 53°.
        let ds = 1.0 / (n - 1) as f64;
        let mut s_like = vec![[0.0, 0.0]];
        let mut tangent_angle: f64 = 0.0;
        for k in 0..n - 1 {
            let s = (k as f64 + 0.5) * ds;
            tangent_angle += if s < 0.75 { 6.0 } else { -6.0 } * ds;
            let last: [f64; 2] = s_like[k];
            s_like.push([
                last[0] + ds * tangent_angle.cos(),
                last[1] + ds * tangent_angle.sin(),
            ]);
        }
        assert!(
            !curvature_sign_change(&s_like[..61]),
            "the C body alone is a C"
        );
        let beta_s = exterior_angle_mid(&s_like);
        assert!((30.0..90.0).contains(&beta_s), "β = {beta_s}");
        assert!(curvature_sign_change(&s_like));
        assert_eq!(
            OrbitClass::classify(beta_s, curvature_sign_change(&s_like)),
            OrbitClass::SShape
        );
    }
}
