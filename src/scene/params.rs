//! Scene parameters: typed values with defaults from the scene's TOML, overrides from the
//! command line (`--set key=value`) or a sweep, and errors that name the field at fault.

use crate::error::ConfigError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;

/// One parameter value. The type of a parameter is fixed by its default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Value {
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
}

impl Value {
    /// The type name with its article, for messages ("an integer", "a number").
    pub fn a_type(&self) -> &'static str {
        match self {
            Value::Bool(_) => "a boolean",
            Value::Int(_) => "an integer",
            Value::Float(_) => "a number",
            Value::Str(_) => "a string",
        }
    }

    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Bool(_) => "boolean",
            Value::Int(_) => "integer",
            Value::Float(_) => "number",
            Value::Str(_) => "string",
        }
    }

    /// Convert a TOML value, refusing tables and arrays.
    pub fn from_toml(key: &str, v: &toml::Value) -> Result<Self, ConfigError> {
        Ok(match v {
            toml::Value::Boolean(b) => Value::Bool(*b),
            toml::Value::Integer(i) => Value::Int(*i),
            toml::Value::Float(f) => Value::Float(*f),
            toml::Value::String(s) => Value::Str(s.clone()),
            other => {
                return Err(ConfigError::invalid(
                    key,
                    format!(
                        "expected a number, integer, boolean or string, found {}",
                        other.type_str()
                    ),
                ));
            }
        })
    }

    /// Coerce `self` to the type of `default` (an integer is accepted for a number).
    pub fn coerce_like(self, key: &str, default: &Value) -> Result<Value, ConfigError> {
        match (default, self) {
            (Value::Float(_), Value::Int(i)) => Ok(Value::Float(i as f64)),
            (Value::Float(_), v @ Value::Float(_)) => Ok(v),
            (Value::Int(_), v @ Value::Int(_)) => Ok(v),
            (Value::Int(_), Value::Float(f)) if f.fract() == 0.0 && f.abs() < 9e15 => {
                Ok(Value::Int(f as i64))
            }
            (Value::Bool(_), v @ Value::Bool(_)) => Ok(v),
            (Value::Str(_), v @ Value::Str(_)) => Ok(v),
            (d, v) => Err(ConfigError::invalid(
                key,
                format!("expected {}, got {} `{}`", d.a_type(), v.a_type(), v),
            )),
        }
    }

    /// Parse command-line text as the type of `default`.
    pub fn parse_like(key: &str, text: &str, default: &Value) -> Result<Value, ConfigError> {
        let t = text.trim();
        let parsed = match default {
            Value::Float(_) => t
                .parse::<f64>()
                .ok()
                .filter(|f| f.is_finite())
                .map(Value::Float),
            Value::Int(_) => t
                .parse::<i64>()
                .ok()
                .or_else(|| {
                    t.parse::<f64>()
                        .ok()
                        // beyond 2^53 a float is no longer a whole count (and `as`
                        // would saturate 1e30 to i64::MAX)
                        .filter(|f| f.fract() == 0.0 && f.abs() < 9e15)
                        .map(|f| f as i64)
                })
                .map(Value::Int),
            Value::Bool(_) => match t {
                "true" | "yes" | "1" => Some(Value::Bool(true)),
                "false" | "no" | "0" => Some(Value::Bool(false)),
                _ => None,
            },
            Value::Str(_) => Some(Value::Str(t.to_string())),
        };
        parsed.ok_or_else(|| {
            let hint = match default {
                Value::Int(_) => " (a whole number below 9e15)",
                Value::Float(_) => " (a finite number)",
                _ => "",
            };
            ConfigError::invalid(
                key,
                format!("expected {}{hint}, got `{t}`", default.a_type()),
            )
        })
    }
}

impl From<f64> for Value {
    fn from(x: f64) -> Self {
        Value::Float(x)
    }
}

impl From<i64> for Value {
    fn from(i: i64) -> Self {
        Value::Int(i)
    }
}

impl From<usize> for Value {
    fn from(n: usize) -> Self {
        Value::Int(n as i64)
    }
}

impl From<bool> for Value {
    fn from(b: bool) -> Self {
        Value::Bool(b)
    }
}

impl From<&str> for Value {
    fn from(s: &str) -> Self {
        Value::Str(s.to_string())
    }
}

/// `x` if it is a finite number > 0, else an error naming `key`.
pub fn positive(key: &str, x: f64) -> Result<f64, ConfigError> {
    if x > 0.0 && x.is_finite() {
        Ok(x)
    } else {
        Err(ConfigError::invalid(
            key,
            format!("must be positive, got {x}"),
        ))
    }
}

/// `x` if it is a finite number ≥ 0, else an error naming `key`.
pub fn non_negative(key: &str, x: f64) -> Result<f64, ConfigError> {
    if x >= 0.0 && x.is_finite() {
        Ok(x)
    } else {
        Err(ConfigError::invalid(
            key,
            format!("must be zero or positive, got {x}"),
        ))
    }
}

/// A number's accepted range, checked whenever a scene reads it ([`check_range`]): values
/// outside it are refused at validation, naming the key, instead of running into a solver
/// breakdown (Re = 1e200 made the Stokes factorisation singular), a meaningless result
/// (angle = 1e300) or a filament the implicit solve cannot move (issue 36).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub key: &'static str,
    pub min: f64,
    pub max: f64,
    /// Why, for the message.
    pub why: &'static str,
}

/// The checked ranges (inclusive). Keys not listed need only be finite and within
/// ±[`NUMBER_MAX`]; the scenes' own checks (positive lengths, seeds …) still apply.
pub const RANGES: &[Range] = &[
    Range {
        key: "Re",
        min: 1e-6,
        max: 1e6,
        why: "the direct Stokes and Navier–Stokes solves are checked for ν = 1/Re within \
              1e-6 … 1e6; at Re = 1e200 the Stokes factorisation is singular",
    },
    Range {
        key: "angle",
        min: -360.0,
        max: 360.0,
        why: "an angle in degrees",
    },
    Range {
        key: "K",
        min: -1e6,
        max: 1e6,
        why: "a shear rate",
    },
    Range {
        key: "Ks",
        min: 0.0,
        max: 1e6,
        why: "stiffer links turn a free filament wrongly at 128×32: θ = −26° at t = 0.3 for \
              Ks = 1e7 against −8° for Ks ≤ 1e6",
    },
    Range {
        key: "Kb",
        min: 0.0,
        max: 1e3,
        why: "stiffer filaments freeze, θ staying at its initial value, or turn the wrong \
              way under the implicit and stokes schemes' linearisation: Kb = 1e4 at 128×32, \
              1e5 at 256×64",
    },
    Range {
        key: super::key::DT,
        min: 1e-9,
        max: 1e3,
        why: "a time step",
    },
    Range {
        key: "t_end",
        min: 0.0,
        max: 1e5,
        why: "an end time (at most 1e14 steps at the smallest dt)",
    },
    Range {
        key: "sample_dt",
        min: 0.0,
        max: 1e5,
        why: "a sampling interval",
    },
    Range {
        key: "cfl_max",
        min: 0.0,
        max: 10.0,
        why: "a CFL bound",
    },
    Range {
        key: "length_error_max",
        min: 0.0,
        max: 10.0,
        why: "a relative length error",
    },
];

/// Largest magnitude of a number without a [`Range`] of its own.
pub const NUMBER_MAX: f64 = 1e12;

/// Largest whole-number values (`frames` is a count of figure panels).
const COUNT_MAX: &[(&str, usize)] = &[("frames", 1000)];

/// `x` if it is finite and within the range of `key` ([`RANGES`], else ±[`NUMBER_MAX`]).
pub fn check_range(key: &str, x: f64) -> Result<f64, ConfigError> {
    if !x.is_finite() {
        return Err(ConfigError::invalid(
            key,
            format!("must be a finite number, got {x}"),
        ));
    }
    match RANGES.iter().find(|r| r.key == key) {
        Some(r) if !(r.min..=r.max).contains(&x) => Err(ConfigError::invalid(
            key,
            format!(
                "{} is outside the accepted range {} … {}: {}",
                short(x),
                short(r.min),
                short(r.max),
                r.why
            ),
        )),
        None if x.abs() > NUMBER_MAX => Err(ConfigError::invalid(
            key,
            format!(
                "{} is beyond ±{}, the largest magnitude accepted",
                short(x),
                short(NUMBER_MAX)
            ),
        )),
        _ => Ok(x),
    }
}

/// `x` as written by a person: plainly between 1e-3 and 1e4 (and 0), else as `1e6`.
fn short(x: f64) -> String {
    if x == 0.0 || (1e-3..1e4).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `n` if it is within the limit of `key`, if it has one.
pub fn check_count(key: &str, n: usize) -> Result<usize, ConfigError> {
    match COUNT_MAX.iter().find(|(k, _)| *k == key) {
        Some((_, max)) if n > *max => Err(ConfigError::invalid(
            key,
            format!("{n} is more than the {max} accepted"),
        )),
        _ => Ok(n),
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Bool(b) => write!(f, "{b}"),
            Value::Int(i) => write!(f, "{i}"),
            Value::Float(x) => write!(f, "{x}"),
            Value::Str(s) => write!(f, "{s}"),
        }
    }
}

/// A full set of resolved parameters (every key of the scene, defaults filled in).
/// Ordered, so hashing and printing are stable.
///
/// The map is private: a value enters through the scene's defaults or a checked setter
/// ([`Params::set`], [`Params::apply_text`], [`Params::apply_values`]), which refuse unknown
/// keys and keep each key's type, so a typo cannot add a parameter nothing reads.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Params(BTreeMap<String, Value>);

impl Params {
    /// The defaults of a scene (the registry's constructor: it defines which keys exist).
    pub(crate) fn from_defaults(values: BTreeMap<String, Value>) -> Self {
        Params(values)
    }

    fn require(&self, key: &str) -> Result<&Value, ConfigError> {
        self.0
            .get(key)
            .ok_or_else(|| ConfigError::invalid(key, "missing parameter (scene bug)"))
    }

    /// The value of `key`, if this scene has it.
    pub fn get(&self, key: &str) -> Option<&Value> {
        self.0.get(key)
    }

    /// Whether this scene has the parameter `key`.
    pub fn contains(&self, key: &str) -> bool {
        self.0.contains_key(key)
    }

    /// Every parameter, sorted by key.
    pub fn iter(&self) -> impl Iterator<Item = (&String, &Value)> {
        self.0.iter()
    }

    /// The keys, sorted.
    pub fn keys(&self) -> impl Iterator<Item = &String> {
        self.0.keys()
    }

    /// The map itself (read-only), e.g. to pass as typed overrides.
    pub fn values(&self) -> &BTreeMap<String, Value> {
        &self.0
    }

    /// Set one known parameter, coerced to its type (an integer is accepted for a number);
    /// an unknown key or a wrong type is refused, naming the key.
    pub fn set(&mut self, key: &str, value: impl Into<Value>) -> Result<(), ConfigError> {
        let default = self.known(key)?;
        let value = value.into().coerce_like(key, default)?;
        self.0.insert(key.to_string(), value);
        Ok(())
    }

    /// A copy without `key` (the case id leaves parameters at their neutral value out).
    pub fn without(&self, key: &str) -> Params {
        let mut q = self.clone();
        q.0.remove(key);
        q
    }

    pub fn f64(&self, key: &str) -> Result<f64, ConfigError> {
        match self.require(key)? {
            Value::Float(x) => Ok(*x),
            Value::Int(i) => Ok(*i as f64),
            v => Err(ConfigError::invalid(
                key,
                format!("expected a number, found {}", v.type_name()),
            )),
        }
    }

    pub fn usize(&self, key: &str) -> Result<usize, ConfigError> {
        match self.require(key)? {
            Value::Int(i) if *i >= 0 => Ok(*i as usize),
            v => Err(ConfigError::invalid(
                key,
                format!("expected a non-negative integer, found `{v}`"),
            )),
        }
    }

    pub fn bool(&self, key: &str) -> Result<bool, ConfigError> {
        match self.require(key)? {
            Value::Bool(b) => Ok(*b),
            v => Err(ConfigError::invalid(
                key,
                format!("expected true or false, found `{v}`"),
            )),
        }
    }

    pub fn str(&self, key: &str) -> Result<&str, ConfigError> {
        match self.require(key)? {
            Value::Str(s) => Ok(s),
            v => Err(ConfigError::invalid(
                key,
                format!("expected a string, found `{v}`"),
            )),
        }
    }

    /// A number that must be > 0.
    pub fn positive(&self, key: &str) -> Result<f64, ConfigError> {
        positive(key, self.f64(key)?)
    }

    /// A number that must be ≥ 0.
    pub fn non_negative(&self, key: &str) -> Result<f64, ConfigError> {
        non_negative(key, self.f64(key)?)
    }

    /// One of the allowed strings.
    pub fn choice<'a>(&'a self, key: &str, allowed: &[&str]) -> Result<&'a str, ConfigError> {
        let s = self.str(key)?;
        if allowed.contains(&s) {
            Ok(s)
        } else {
            Err(ConfigError::invalid(
                key,
                format!("`{s}` is not one of {}", allowed.join(", ")),
            ))
        }
    }

    /// Apply `key=value` overrides; unknown keys are refused with the list of known ones.
    /// A key given twice is refused (as `predict` does): silently keeping the last would hide
    /// a typo.
    pub fn apply_text(&mut self, sets: &[String]) -> Result<(), ConfigError> {
        let mut given: BTreeMap<&str, &str> = BTreeMap::new();
        for s in sets {
            let (k, v) = s.split_once('=').ok_or_else(|| {
                ConfigError::invalid(s.as_str(), "expected key=value (e.g. --set Kb=0.01)")
            })?;
            let k = k.trim();
            if let Some(first) = given.insert(k, s) {
                return Err(ConfigError::invalid(
                    k,
                    format!("given twice (--set {first} and --set {s}); give it once"),
                ));
            }
            let default = self.known(k)?.clone();
            let value = Value::parse_like(k, v, &default)?;
            self.0.insert(k.to_string(), value);
        }
        Ok(())
    }

    /// Apply typed overrides (from a case or sweep file).
    pub fn apply_values(&mut self, values: &BTreeMap<String, Value>) -> Result<(), ConfigError> {
        for (k, v) in values {
            let default = self.known(k)?.clone();
            let value = v.clone().coerce_like(k, &default)?;
            self.0.insert(k.clone(), value);
        }
        Ok(())
    }

    fn known(&self, k: &str) -> Result<&Value, ConfigError> {
        self.0.get(k).ok_or_else(|| {
            let keys: Vec<&str> = self.0.keys().map(|s| s.as_str()).collect();
            ConfigError::invalid(
                k,
                format!("unknown parameter; this scene has: {}", keys.join(", ")),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Params {
        let mut m = BTreeMap::new();
        m.insert("Kb".to_string(), Value::Float(1.0));
        m.insert("nx".to_string(), Value::Int(512));
        m.insert("scheme".to_string(), Value::Str("explicit".into()));
        m.insert("advection".to_string(), Value::Bool(true));
        Params(m)
    }

    #[test]
    fn overrides_follow_the_default_type() {
        let mut p = sample();
        p.apply_text(&["Kb=0.01".into(), "nx=256".into(), "advection=false".into()])
            .unwrap();
        assert_eq!(p.f64("Kb").unwrap(), 0.01);
        assert_eq!(p.usize("nx").unwrap(), 256);
        assert!(!p.bool("advection").unwrap());
    }

    #[test]
    fn unknown_key_and_wrong_type_name_the_field() {
        let mut p = sample();
        let e = p.apply_text(&["Kbb=1".into()]).unwrap_err();
        assert_eq!(e.field, "Kbb");
        assert!(e.message.contains("Kb"), "{e}");
        let e = p.apply_text(&["nx=abc".into()]).unwrap_err();
        assert_eq!(e.field, "nx");
        assert!(e.message.contains("integer"), "{e}");
        let e = p.apply_text(&["Kb".into()]).unwrap_err();
        assert!(e.message.contains("key=value"), "{e}");
        // nothing changed by the failed overrides
        assert_eq!(p, sample());
    }

    #[test]
    fn typed_overrides_coerce_integers_to_numbers_only() {
        let mut p = sample();
        let mut m = BTreeMap::new();
        m.insert("Kb".to_string(), Value::Int(2));
        p.apply_values(&m).unwrap();
        assert_eq!(p.f64("Kb").unwrap(), 2.0);
        let mut m = BTreeMap::new();
        m.insert("scheme".to_string(), Value::Float(1.5));
        assert!(p.apply_values(&m).is_err());
    }
}
