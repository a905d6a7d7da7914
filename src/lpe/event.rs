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

impl Symbol {
    /// The symbol of [`Symbol::index`] `i` (None past the last).
    pub fn from_index(i: usize) -> Option<Symbol> {
        let scatter = [Scatter::Diffuse, Scatter::Glossy, Scatter::Singular];
        Some(match i {
            0 => Symbol::Camera,
            1..=3 => Symbol::Reflect(scatter[i - 1]),
            4..=6 => Symbol::Transmit(scatter[i - 4]),
            7 => Symbol::Light,
            8 => Symbol::Background,
            _ => return None,
        })
    }
}

/// Up to [`Symbols::KEEP`] vertex symbols packed in a `u64` (4 bits each) plus one flag bit:
/// a photon's path from its light, the most recent vertex first (the flag: it left a light
/// at infinity), or a camera path's specular chain in camera order. Longer paths keep their
/// most recent vertices (photons) or their first ones (chains).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Symbols(u64);

impl Symbols {
    /// Vertices kept.
    pub const KEEP: usize = 15;
    const FLAG: u64 = 1 << 63;
    const SLOTS: u64 = (1 << (4 * Self::KEEP)) - 1;

    /// None yet, with the flag set or not.
    pub fn new(flag: bool) -> Self {
        Symbols(if flag { Self::FLAG } else { 0 })
    }

    pub fn flag(self) -> bool {
        self.0 & Self::FLAG != 0
    }

    /// One more vertex in front of the others (a photon's newest vertex); the oldest drops
    /// out past [`Self::KEEP`].
    pub fn push_front(&mut self, s: Symbol) {
        let slots = ((self.0 & Self::SLOTS) << 4 | (s.index() as u64 + 1)) & Self::SLOTS;
        self.0 = (self.0 & Self::FLAG) | slots;
    }

    /// One more vertex after the others (a chain's next vertex), if there is room.
    pub fn push_back(&mut self, s: Symbol) {
        let n = self.len();
        if n < Self::KEEP {
            self.0 |= (s.index() as u64 + 1) << (4 * n);
        }
    }

    pub fn len(self) -> usize {
        (0..Self::KEEP)
            .take_while(|&i| (self.0 >> (4 * i)) & 15 != 0)
            .count()
    }

    pub fn is_empty(self) -> bool {
        self.0 & 15 == 0
    }

    /// The vertices, front first.
    pub fn iter(self) -> impl Iterator<Item = Symbol> {
        (0..Self::KEEP)
            .map(move |i| ((self.0 >> (4 * i)) & 15) as usize)
            .take_while(|&v| v != 0)
            .filter_map(|v| Symbol::from_index(v - 1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symbols_pack_and_unpack() {
        let (d, g, s) = (
            Symbol::Reflect(Scatter::Diffuse),
            Symbol::Reflect(Scatter::Glossy),
            Symbol::Transmit(Scatter::Singular),
        );
        let mut h = Symbols::new(true);
        for x in [d, g, s] {
            h.push_front(x);
        }
        assert!(h.flag());
        assert_eq!(h.iter().collect::<Vec<_>>(), vec![s, g, d]);
        let mut c = Symbols::new(false);
        for x in [d, g, s] {
            c.push_back(x);
        }
        assert_eq!(c.iter().collect::<Vec<_>>(), vec![d, g, s]);
        let mut long = Symbols::new(false);
        for _ in 0..20 {
            long.push_front(d);
        }
        long.push_front(g);
        assert_eq!(long.len(), Symbols::KEEP);
        assert_eq!(long.iter().next(), Some(g));
        for i in 0..9 {
            assert_eq!(Symbol::from_index(i).map(|s| s.index()), Some(i));
        }
    }
}
