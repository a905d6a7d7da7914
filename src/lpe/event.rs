//! The alphabet of light-path expressions: what happens at each vertex of a path, read from
//! the camera (OSL's order: `C D L` is direct diffuse light). A vertex is one of nine
//! symbols; an expression's atom is a set of them (a bit mask).

/// One vertex of a path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Symbol {
    /// The camera (every path starts with it).
    Camera,
    /// A reflection (wi on wo's side) with its scattering.
    Reflect(Scatter),
    /// A transmission (wi across the surface) with its scattering.
    Transmit(Scatter),
    /// Emission of a light or an emissive surface.
    Light,
    /// The world: the environment and lights at infinity (the sun).
    Background,
}

/// How a vertex scatters: the lobe the path's direction was sampled from.
pub use crate::bsdf::Lobe as Scatter;

/// A set of symbols (bit `Symbol::index`).
pub type SymbolSet = u16;

pub const N_SYMBOLS: usize = 9;
pub const ANY: SymbolSet = (1 << N_SYMBOLS) - 1;

fn offset(s: Scatter) -> usize {
    match s {
        Scatter::Diffuse => 0,
        Scatter::Glossy => 1,
        Scatter::Singular => 2,
    }
}

impl Symbol {
    /// A scattering vertex: transmission when the direction crossed the surface.
    pub fn scatter(lobe: Scatter, crossed: bool) -> Symbol {
        if crossed {
            Symbol::Transmit(lobe)
        } else {
            Symbol::Reflect(lobe)
        }
    }

    pub fn index(self) -> usize {
        match self {
            Symbol::Camera => 0,
            Symbol::Reflect(s) => 1 + offset(s),
            Symbol::Transmit(s) => 4 + offset(s),
            Symbol::Light => 7,
            Symbol::Background => 8,
        }
    }

    pub fn bit(self) -> SymbolSet {
        1 << self.index()
    }
}

/// The symbols a letter of the expression language stands for: event types C R T L B
/// (any scattering), scattering types D G S (reflection or transmission).
pub fn letter(c: char) -> Option<SymbolSet> {
    let scatter = |s: Scatter| Symbol::Reflect(s).bit() | Symbol::Transmit(s).bit();
    let all = |f: fn(Scatter) -> Symbol| {
        f(Scatter::Diffuse).bit() | f(Scatter::Glossy).bit() | f(Scatter::Singular).bit()
    };
    Some(match c {
        'C' => Symbol::Camera.bit(),
        'R' => all(Symbol::Reflect),
        'T' => all(Symbol::Transmit),
        'L' => Symbol::Light.bit(),
        'B' => Symbol::Background.bit(),
        'D' => scatter(Scatter::Diffuse),
        'G' => scatter(Scatter::Glossy),
        'S' => scatter(Scatter::Singular),
        _ => return None,
    })
}
