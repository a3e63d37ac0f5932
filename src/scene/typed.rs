//! Typed views of [`Params`]: a scene declares its parameters once as a struct (field, type,
//! TOML key) with [`typed_params!`], and reads them all at once, each with the same
//! type errors as the string-keyed getters. The declared keys are what the scene test
//! compares with the scene's TOML file.

use super::params::Params;
use crate::error::ConfigError;

/// One value read from [`Params`] by key, its type deciding the getter.
pub trait ParamValue: Sized {
    fn read(p: &Params, key: &str) -> Result<Self, ConfigError>;
}

/// A number is read within its accepted range ([`super::params::check_range`]).
impl ParamValue for f64 {
    fn read(p: &Params, key: &str) -> Result<Self, ConfigError> {
        super::params::check_range(key, p.f64(key)?)
    }
}

impl ParamValue for usize {
    fn read(p: &Params, key: &str) -> Result<Self, ConfigError> {
        super::params::check_count(key, p.usize(key)?)
    }
}

impl ParamValue for bool {
    fn read(p: &Params, key: &str) -> Result<Self, ConfigError> {
        p.bool(key)
    }
}

impl ParamValue for String {
    fn read(p: &Params, key: &str) -> Result<Self, ConfigError> {
        p.str(key).map(str::to_string)
    }
}

/// A parameter that older case files may lack (read as `None` when absent).
impl<T: ParamValue> ParamValue for Option<T> {
    fn read(p: &Params, key: &str) -> Result<Self, ConfigError> {
        if p.contains(key) {
            T::read(p, key).map(Some)
        } else {
            Ok(None)
        }
    }
}

/// A struct of parameters read from [`Params`].
pub trait FromParams: Sized {
    /// Every TOML key the struct reads, nested parts included.
    fn keys() -> Vec<&'static str>;
    fn from_params(p: &Params) -> Result<Self, ConfigError>;
}

/// Declare a parameter struct: `field: Type = "Key",` lines (a literal or a constant key),
/// then optional `..part: Part,` lines for nested [`FromParams`] structs whose keys are read
/// from the same flat table.
#[macro_export]
macro_rules! typed_params {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $( $(#[$fmeta:meta])* $field:ident : $ty:ty = $key:expr, )*
            $( .. $part:ident : $pty:ty, )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Debug, PartialEq)]
        $vis struct $name {
            $( $(#[$fmeta])* pub $field: $ty, )*
            $( pub $part: $pty, )*
        }

        impl $crate::scene::typed::FromParams for $name {
            fn keys() -> Vec<&'static str> {
                #[allow(unused_mut)]
                let mut keys: Vec<&'static str> = vec![$($key),*];
                $( keys.extend(<$pty as $crate::scene::typed::FromParams>::keys()); )*
                keys
            }

            fn from_params(
                p: &$crate::scene::Params,
            ) -> Result<Self, $crate::error::ConfigError> {
                Ok(Self {
                    $( $field: <$ty as $crate::scene::typed::ParamValue>::read(p, $key)?, )*
                    $( $part: <$pty as $crate::scene::typed::FromParams>::from_params(p)?, )*
                })
            }
        }
    };
}
