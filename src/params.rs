//! One source of truth for method settings: each method's parameters are one
//! struct declared with [`method_params!`]; its doc comments, defaults and
//! ranges become `methods()` (CLI help, Python API, Blender panels), and the
//! same declaration parses and validates a settings dict.

use crate::{Result, invalid};
use serde_json::{Map, Value, json};

/// Description of one parameter, as `methods()` lists it.
#[derive(Clone, Debug)]
pub struct ParamSpec {
    pub name: &'static str,
    pub ty: &'static str,
    pub default: Value,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub doc: String,
}

impl ParamSpec {
    pub fn to_json(&self) -> Value {
        json!({"name": self.name, "type": self.ty, "default": self.default,
               "min": self.min, "max": self.max, "doc": self.doc})
    }
}

/// Types a parameter may have.
pub trait ParamType: Sized + Clone {
    const NAME: &'static str;
    fn to_value(&self) -> Value;
    fn from_value(v: &Value) -> Option<Self>;
    fn as_f64(&self) -> Option<f64>;
}

impl ParamType for i64 {
    const NAME: &'static str = "int";
    fn to_value(&self) -> Value {
        json!(self)
    }
    fn from_value(v: &Value) -> Option<Self> {
        v.as_i64()
            .or_else(|| v.as_f64().filter(|f| f.fract() == 0.0).map(|f| f as i64))
    }
    fn as_f64(&self) -> Option<f64> {
        Some(*self as f64)
    }
}

impl ParamType for f64 {
    const NAME: &'static str = "float";
    fn to_value(&self) -> Value {
        json!(self)
    }
    fn from_value(v: &Value) -> Option<Self> {
        v.as_f64().filter(|f| f.is_finite())
    }
    fn as_f64(&self) -> Option<f64> {
        Some(*self)
    }
}

impl ParamType for bool {
    const NAME: &'static str = "bool";
    fn to_value(&self) -> Value {
        json!(self)
    }
    fn from_value(v: &Value) -> Option<Self> {
        v.as_bool()
    }
    fn as_f64(&self) -> Option<f64> {
        None
    }
}

impl ParamType for String {
    /// A choice or a path; the method validates the value (and names the setting).
    const NAME: &'static str = "string";
    fn to_value(&self) -> Value {
        json!(self)
    }
    fn from_value(v: &Value) -> Option<Self> {
        v.as_str().map(str::to_string)
    }
    fn as_f64(&self) -> Option<f64> {
        None
    }
}

/// Check one value against its spec; used by the generated `from_settings`.
pub fn read_param<T: ParamType>(method: &str, spec: &ParamSpec, v: &Value) -> Result<T> {
    let x = T::from_value(v).ok_or_else(|| {
        invalid!(
            "{method}: setting '{}' must be of type {}, got {v}",
            spec.name,
            T::NAME
        )
    })?;
    if let Some(f) = x.as_f64() {
        if spec.min.is_some_and(|m| f < m) || spec.max.is_some_and(|m| f > m) {
            return Err(invalid!(
                "{method}: setting '{}' = {f} is out of range [{}, {}]",
                spec.name,
                spec.min.map_or("-inf".into(), |m| m.to_string()),
                spec.max.map_or("inf".into(), |m| m.to_string())
            ));
        }
    }
    Ok(x)
}

/// Reject keys that are not parameters of the method.
pub fn check_keys(method: &str, settings: &Map<String, Value>, specs: &[ParamSpec]) -> Result<()> {
    for k in settings.keys() {
        if !specs.iter().any(|s| s.name == k) {
            let valid: Vec<&str> = specs.iter().map(|s| s.name).collect();
            return Err(invalid!(
                "{method}: unknown setting '{k}' (valid: {})",
                if valid.is_empty() {
                    "none".to_string()
                } else {
                    valid.join(", ")
                }
            ));
        }
    }
    Ok(())
}

/// Declare a method's parameter struct:
/// ```
/// use penumbra::method_params;
/// method_params! {
///     /// Path tracing.
///     pub struct PtParams {
///         /// Maximum path length.
///         max_depth: i64 = -1, [Some(-1.0), Some(1024.0)];
///     }
/// }
/// assert_eq!(PtParams::default().max_depth, -1);
/// assert_eq!(PtParams::specs()[0].doc, "Maximum path length.");
/// ```
#[macro_export]
macro_rules! method_params {
    (
        $(#[doc = $sdoc:literal])*
        pub struct $name:ident {
            $(
                $(#[doc = $doc:literal])*
                $field:ident : $ty:ty = $default:expr, [$min:expr, $max:expr];
            )*
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive(Clone, Debug, PartialEq)]
        pub struct $name {
            $( $(#[doc = $doc])* pub $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> Self {
                $name { $( $field: $default, )* }
            }
        }

        impl $name {
            pub fn specs() -> Vec<$crate::params::ParamSpec> {
                vec![$(
                    $crate::params::ParamSpec {
                        name: stringify!($field),
                        ty: <$ty as $crate::params::ParamType>::NAME,
                        default: <$ty as $crate::params::ParamType>::to_value(&$default),
                        min: $min,
                        max: $max,
                        doc: [$($doc),*].iter().map(|s: &&str| s.trim()).collect::<Vec<_>>().join(" "),
                    },
                )*]
            }

            pub fn from_settings(method: &str, s: &serde_json::Map<String, serde_json::Value>) -> $crate::Result<Self> {
                let specs = Self::specs();
                $crate::params::check_keys(method, s, &specs)?;
                #[allow(unused_mut)]
                let mut p = Self::default();
                #[allow(unused_variables)]
                let mut i = 0;
                $(
                    if let Some(v) = s.get(stringify!($field)) {
                        p.$field = $crate::params::read_param::<$ty>(method, &specs[i], v)?;
                    }
                    i += 1;
                )*
                let _ = i;
                Ok(p)
            }

            pub fn to_json(&self) -> serde_json::Value {
                #[allow(unused_mut)]
                let mut m = serde_json::Map::new();
                $( m.insert(stringify!($field).into(), <$ty as $crate::params::ParamType>::to_value(&self.$field)); )*
                serde_json::Value::Object(m)
            }
        }
    };
}
