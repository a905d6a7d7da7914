//! One source of truth for method settings: each method's parameters are one
//! struct declared with [`method_params!`]; its doc comments, defaults and
//! ranges become `methods()` (CLI help, Python API, Blender panels), and the
//! same declaration parses and validates a settings dict.
//!
//! A parameter is an int (`i64`), a float (`f64`), a bool, a string (a path)
//! or a **choice**: a small Rust enum whose names are declared in the
//! method's `method_params!` block (see the macro); the specs list the names
//! (`"type": "choice"`, `"choices"`, `"choice_docs"`), settings give a name,
//! and the struct holds the enum, which the integrator `match`es on.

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
    /// For a choice: its names and their docs, in declaration order (empty otherwise).
    pub choices: Vec<(&'static str, String)>,
}

impl ParamSpec {
    pub fn to_json(&self) -> Value {
        let mut v = json!({"name": self.name, "type": self.ty, "default": self.default,
               "min": self.min, "max": self.max, "doc": self.doc});
        if !self.choices.is_empty() {
            v["choices"] = json!(self.choices.iter().map(|c| c.0).collect::<Vec<_>>());
            v["choice_docs"] = json!(self.choices.iter().map(|c| &c.1).collect::<Vec<_>>());
        }
        v
    }
}

/// Types a parameter may have.
pub trait ParamType: Sized + Clone {
    const NAME: &'static str;
    fn to_value(&self) -> Value;
    fn from_value(v: &Value) -> Option<Self>;
    fn as_f64(&self) -> Option<f64>;
    /// A choice's names and docs (declaration order); empty for other types.
    fn choices() -> Vec<(&'static str, String)> {
        Vec::new()
    }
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

/// A choice parameter: a field-less enum whose names are declared in a
/// `method_params!` block, which implements this trait (and [`ParamType`])
/// for it. A setting gives the name; the 0-based index into the declared
/// list is accepted too (backward compatibility: `pm`'s `kernel` was the
/// integer 0 box, 1 cone, 2 Epanechnikov).
pub trait Choice: Copy + PartialEq + 'static {
    /// (name, doc lines, value), in declaration order.
    const OPTIONS: &'static [(&'static str, &'static [&'static str], Self)];

    /// The declared name of this value.
    fn choice_name(&self) -> &'static str {
        Self::OPTIONS
            .iter()
            .find(|o| o.2 == *self)
            .map_or("?", |o| o.0)
    }

    /// The value of a declared name.
    fn from_name(name: &str) -> Option<Self> {
        Self::OPTIONS.iter().find(|o| o.0 == name).map(|o| o.2)
    }
}

/// `ParamType::to_value` of a choice: its name.
pub fn choice_to_value<T: Choice>(x: &T) -> Value {
    json!(x.choice_name())
}

/// `ParamType::from_value` of a choice: a declared name, or its index.
pub fn choice_from_value<T: Choice>(v: &Value) -> Option<T> {
    if let Some(s) = v.as_str() {
        return T::from_name(s);
    }
    let i = v.as_u64().or_else(|| {
        v.as_f64()
            .filter(|f| f.fract() == 0.0 && *f >= 0.0)
            .map(|f| f as u64)
    })?;
    T::OPTIONS.get(usize::try_from(i).ok()?).map(|o| o.2)
}

/// `ParamType::choices` of a choice.
pub fn choice_specs<T: Choice>() -> Vec<(&'static str, String)> {
    T::OPTIONS.iter().map(|o| (o.0, join_doc(o.1))).collect()
}

/// Doc-comment lines as one line.
pub fn join_doc(lines: &[&str]) -> String {
    lines.iter().map(|s| s.trim()).collect::<Vec<_>>().join(" ")
}

/// Check one value against its spec; used by the generated `from_settings`.
pub fn read_param<T: ParamType>(method: &str, spec: &ParamSpec, v: &Value) -> Result<T> {
    let x = T::from_value(v).ok_or_else(|| {
        let names = T::choices();
        if !names.is_empty() {
            let names: Vec<&str> = names.iter().map(|c| c.0).collect();
            return invalid!(
                "{method}: setting '{}' = {v} is not one of {} (or an index 0-{})",
                spec.name,
                names.join(", "),
                names.len() - 1
            );
        }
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

/// Declare a method's parameter struct. Each field is
/// `name: Type = default, [min, max];` (ints, floats, bools, strings) or,
/// for a **choice**, `name: Enum = Enum::Variant, { "name" => Enum::Variant, ... };`
/// which lists the enum's names (each with its own doc comment) and
/// implements [`Choice`] and [`ParamType`] for the enum. A field-less enum
/// (`Clone, Copy, Debug, PartialEq`) is declared as a choice once; another
/// method may reuse it as `name: Enum = Enum::Variant, [None, None];`.
/// ```
/// use penumbra::method_params;
/// #[derive(Clone, Copy, Debug, PartialEq)]
/// pub enum Filter { Box, Tent }
/// method_params! {
///     /// Path tracing.
///     pub struct PtParams {
///         /// Maximum path length.
///         max_depth: i64 = -1, [Some(-1.0), Some(1024.0)];
///         /// Pixel filter.
///         filter: Filter = Filter::Tent, {
///             /// Uniform over the pixel.
///             "box" => Filter::Box,
///             /// Linear falloff.
///             "tent" => Filter::Tent,
///         };
///     }
/// }
/// assert_eq!(PtParams::default().max_depth, -1);
/// assert_eq!(PtParams::specs()[0].doc, "Maximum path length.");
/// let spec = PtParams::specs()[1].to_json();
/// assert_eq!(spec["type"], "choice");
/// assert_eq!(spec["default"], "tent");
/// assert_eq!(spec["choices"], serde_json::json!(["box", "tent"]));
/// let s = serde_json::json!({"filter": "box"});
/// let p = PtParams::from_settings("pt", s.as_object().unwrap()).unwrap();
/// assert_eq!(p.filter, Filter::Box);
/// ```
#[macro_export]
macro_rules! method_params {
    (
        $(#[doc = $sdoc:literal])*
        pub struct $name:ident {
            $(
                $(#[doc = $doc:literal])*
                $field:ident : $ty:ty = $default:expr, $extra:tt;
            )*
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive(Clone, Debug, PartialEq)]
        pub struct $name {
            $( $(#[doc = $doc])* pub $field: $ty, )*
        }

        $( $crate::__param_choice!($ty, $extra); )*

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
                        min: $crate::__param_bound!(min $extra),
                        max: $crate::__param_bound!(max $extra),
                        doc: $crate::params::join_doc(&[$($doc),*]),
                        choices: <$ty as $crate::params::ParamType>::choices(),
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

/// `method_params!`'s range of a field: `[min, max]`, none for a choice.
#[doc(hidden)]
#[macro_export]
macro_rules! __param_bound {
    (min [$min:expr, $max:expr]) => {
        $min
    };
    (max [$min:expr, $max:expr]) => {
        $max
    };
    ($which:ident { $($t:tt)* }) => {
        None
    };
}

/// `method_params!`'s choice declaration: implements [`Choice`] and
/// [`ParamType`] for the enum (nothing for a `[min, max]` field).
#[doc(hidden)]
#[macro_export]
macro_rules! __param_choice {
    ($ty:ty, [$($t:tt)*]) => {};
    ($ty:ty, { $( $(#[doc = $odoc:literal])* $oname:literal => $ovalue:path ),+ $(,)? }) => {
        impl $crate::params::Choice for $ty {
            const OPTIONS: &'static [(&'static str, &'static [&'static str], Self)] =
                &[$( ($oname, &[$($odoc),*], $ovalue) ),+];
        }

        impl $crate::params::ParamType for $ty {
            const NAME: &'static str = "choice";
            fn to_value(&self) -> serde_json::Value {
                $crate::params::choice_to_value(self)
            }
            fn from_value(v: &serde_json::Value) -> Option<Self> {
                $crate::params::choice_from_value(v)
            }
            fn as_f64(&self) -> Option<f64> {
                None
            }
            fn choices() -> Vec<(&'static str, String)> {
                $crate::params::choice_specs::<Self>()
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use serde_json::{Value, json};

    #[derive(Clone, Copy, Debug, PartialEq)]
    pub enum Shape {
        Round,
        Square,
        Star,
    }

    crate::method_params! {
        /// A test method.
        pub struct TestParams {
            /// Count.
            n: i64 = 3, [Some(0.0), Some(10.0)];
            /// The shape.
            shape: Shape = Shape::Square, {
                /// A disk.
                "round" => Shape::Round,
                /// A square.
                "square" => Shape::Square,
                "star" => Shape::Star,
            };
        }
    }

    fn parse(v: Value) -> crate::Result<TestParams> {
        TestParams::from_settings("test", v.as_object().unwrap())
    }

    #[test]
    fn choice_spec_lists_names_docs_and_default_by_name() {
        let spec = TestParams::specs()[1].to_json();
        assert_eq!(spec["type"], "choice");
        assert_eq!(spec["default"], "square");
        assert_eq!(spec["choices"], json!(["round", "square", "star"]));
        assert_eq!(spec["choice_docs"], json!(["A disk.", "A square.", ""]));
        assert_eq!(spec["min"], Value::Null);
        assert!(TestParams::specs()[0].to_json().get("choices").is_none());
        assert_eq!(TestParams::default().to_json()["shape"], "square");
    }

    #[test]
    fn choice_accepts_names_and_indices() {
        assert_eq!(parse(json!({})).unwrap().shape, Shape::Square);
        assert_eq!(parse(json!({"shape": "star"})).unwrap().shape, Shape::Star);
        assert_eq!(parse(json!({"shape": 0})).unwrap().shape, Shape::Round);
        assert_eq!(parse(json!({"shape": 2.0})).unwrap().shape, Shape::Star);
    }

    #[test]
    fn bad_choice_names_method_setting_value_and_choices() {
        for bad in [
            json!("hexagon"),
            json!(3),
            json!(-1),
            json!(true),
            json!(1.5),
            json!("Round"),
        ] {
            let e = parse(json!({ "shape": bad.clone() }))
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("test")
                    && e.contains("'shape'")
                    && e.contains(&bad.to_string())
                    && e.contains("round, square, star"),
                "{e}"
            );
        }
    }
}
