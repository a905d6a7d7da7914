//! The light passes a render writes: Blender's (Cycles' definitions, Blender 5.0's names, so
//! the compositor's usual `(Dir + Ind) × Col` set-ups work), the lecture's path classes, and
//! the user's own expressions, each a compiled [`Lpe`].

use super::event::{Scatter, Symbol};
use super::expr::Lpe;

/// Which surface colour a pass is divided by (Cycles stores Direct/Indirect light passes
/// divided by their Color pass), or none.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorClass {
    Diffuse,
    Glossy,
    Transmission,
}

/// The classes' colour pass names, in [`ColorClass`] order.
pub const COLOR_PASSES: [&str; 3] = ["DiffCol", "GlossCol", "TransCol"];

impl ColorClass {
    pub fn index(self) -> usize {
        match self {
            ColorClass::Diffuse => 0,
            ColorClass::Glossy => 1,
            ColorClass::Transmission => 2,
        }
    }

    /// The class of a path's first scattering vertex.
    pub fn of(s: Symbol) -> Option<ColorClass> {
        match s {
            Symbol::Reflect(Scatter::Diffuse) | Symbol::Transmit(Scatter::Diffuse) => {
                Some(ColorClass::Diffuse)
            }
            Symbol::Reflect(_) => Some(ColorClass::Glossy),
            Symbol::Transmit(_) => Some(ColorClass::Transmission),
            _ => None,
        }
    }
}

/// Blender's light passes: (name, expression, colour it is divided by). `[LB]`: lights,
/// emissive surfaces and the world alike; a mirror counts as glossy, as in Cycles.
pub const BLENDER: &[(&str, &str, Option<ColorClass>)] = &[
    ("DiffDir", "C D [LB]", Some(ColorClass::Diffuse)),
    ("DiffInd", "C D .+ [LB]", Some(ColorClass::Diffuse)),
    ("GlossDir", "C <R [GS]> [LB]", Some(ColorClass::Glossy)),
    ("GlossInd", "C <R [GS]> .+ [LB]", Some(ColorClass::Glossy)),
    (
        "TransDir",
        "C <T [GS]> [LB]",
        Some(ColorClass::Transmission),
    ),
    (
        "TransInd",
        "C <T [GS]> .+ [LB]",
        Some(ColorClass::Transmission),
    ),
    ("Emit", "C L", None),
    ("Env", "C B", None),
];

/// The lecture's path classes (Heckbert's light-first form in the comment).
pub const LECTURE: &[(&str, &str)] = &[
    ("lpe_direct", "C D [LB]"),              // L D E
    ("lpe_indirect_diffuse", "C D D+ [LB]"), // L D D+ E
    ("lpe_caustics", "C D S+ [LB]"),         // L S+ D E
    ("lpe_sds", "C .* S D S .* [LB]"),       // L .* S D S .* E: photon methods only
];

/// At most this many passes per render (the path keeps one DFA state per pass).
pub const MAX_PASSES: usize = 32;

/// The compiled passes of one render.
#[derive(Clone, Debug, Default)]
pub struct PassSet {
    pub names: Vec<String>,
    pub exprs: Vec<Lpe>,
    /// The colour each pass is divided by (Blender's Direct / Indirect passes).
    pub color: Vec<Option<ColorClass>>,
    /// Whether the colour passes are written (with Blender's passes).
    pub colors: bool,
}

impl PassSet {
    /// Blender's passes (and their colours) if `blender`, the lecture's classes if `lecture`,
    /// then the user's `(name, expression)` pairs.
    pub fn new(blender: bool, lecture: bool, user: &[(String, String)]) -> Result<PassSet, String> {
        let mut set = PassSet {
            colors: blender,
            ..Default::default()
        };
        let mut add = |name: &str, src: &str, color: Option<ColorClass>| -> Result<(), String> {
            if set.names.iter().any(|n| n == name) || COLOR_PASSES.contains(&name) && blender {
                return Err(format!("light pass '{name}' is defined twice"));
            }
            if name.is_empty() || name.contains(['.', ' ']) {
                return Err(format!(
                    "light pass name '{name}' must be non-empty, without '.' or spaces"
                ));
            }
            set.exprs.push(Lpe::parse(src)?);
            set.names.push(name.to_string());
            set.color.push(color);
            Ok(())
        };
        if blender {
            for (n, e, c) in BLENDER {
                add(n, e, *c)?;
            }
        }
        if lecture {
            for (n, e) in LECTURE {
                add(n, e, None)?;
            }
        }
        for (n, e) in user {
            add(n, e, None)?;
        }
        if set.names.len() > MAX_PASSES {
            return Err(format!(
                "{} light passes asked for: at most {MAX_PASSES}",
                set.names.len()
            ));
        }
        Ok(set)
    }

    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    pub fn len(&self) -> usize {
        self.names.len()
    }
}
