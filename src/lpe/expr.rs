//! Light-path expressions (Heckbert 1990, in OSL's camera-first form) compiled to a DFA.
//!
//! Syntax: letters C R T L B (events) and D G S (scatterings, see [`super::event`]); `.`
//! any vertex; `<X Y>` a vertex of event X and scattering Y (each a letter, `.` or a
//! `[…]` set); `[…]` a set of these, `[^…]` its complement; `*`, `+`, `?` repetition;
//! `|` alternatives; parentheses; spaces are ignored. `C D L` is direct diffuse light,
//! `C D .+ L` indirect, `C D S+ L` caustics on diffuse surfaces.
//!
//! The DFA runs as a path is built: one state per expression, stepped at every vertex, so
//! classifying a contribution costs one table lookup per expression and vertex.

use super::event::{ANY, N_SYMBOLS, Symbol, SymbolSet, letter};

/// A regular expression over vertex symbols.
#[derive(Clone, Debug)]
enum Ast {
    Atom(SymbolSet),
    Seq(Vec<Ast>),
    Alt(Vec<Ast>),
    Star(Box<Ast>),
    Plus(Box<Ast>),
    Optional(Box<Ast>),
}

struct Parser<'a> {
    chars: Vec<char>,
    pos: usize,
    src: &'a str,
}

impl Parser<'_> {
    fn peek(&mut self) -> Option<char> {
        while self.pos < self.chars.len() && self.chars[self.pos].is_whitespace() {
            self.pos += 1;
        }
        self.chars.get(self.pos).copied()
    }

    fn err(&self, what: &str) -> String {
        format!(
            "light-path expression '{}': {what} at character {}",
            self.src,
            self.pos + 1
        )
    }

    fn alt(&mut self) -> Result<Ast, String> {
        let mut alts = vec![self.seq()?];
        while self.peek() == Some('|') {
            self.pos += 1;
            alts.push(self.seq()?);
        }
        Ok(if alts.len() == 1 {
            alts.pop().unwrap()
        } else {
            Ast::Alt(alts)
        })
    }

    fn seq(&mut self) -> Result<Ast, String> {
        let mut items = Vec::new();
        while let Some(c) = self.peek() {
            if c == '|' || c == ')' {
                break;
            }
            let mut a = self.atom()?;
            while let Some(op) = self.peek() {
                a = match op {
                    '*' => Ast::Star(Box::new(a)),
                    '+' => Ast::Plus(Box::new(a)),
                    '?' => Ast::Optional(Box::new(a)),
                    _ => break,
                };
                self.pos += 1;
            }
            items.push(a);
        }
        if items.is_empty() {
            return Err(self.err("empty expression"));
        }
        Ok(Ast::Seq(items))
    }

    /// One symbol set: a letter, `.`, `<X Y>` or `[…]`.
    fn set(&mut self) -> Result<SymbolSet, String> {
        let c = self.peek().ok_or_else(|| self.err("unexpected end"))?;
        self.pos += 1;
        match c {
            '.' => Ok(ANY),
            '<' => {
                let t = self.set()?;
                let s = self.set()?;
                if self.peek() != Some('>') {
                    return Err(self.err("expected '>'"));
                }
                self.pos += 1;
                // an event set and a scattering set: the vertices in both (C, L and B have
                // no scattering: only `.` in the second place lets them through)
                Ok(t & s)
            }
            '[' => {
                let negate = self.peek() == Some('^');
                if negate {
                    self.pos += 1;
                }
                let mut m: SymbolSet = 0;
                loop {
                    match self.peek() {
                        Some(']') => {
                            self.pos += 1;
                            break;
                        }
                        None => return Err(self.err("expected ']'")),
                        Some(_) => m |= self.set()?,
                    }
                }
                Ok(if negate { ANY & !m } else { m })
            }
            c => letter(c).ok_or_else(|| {
                self.pos -= 1;
                self.err(&format!(
                    "unknown symbol '{c}' (events C R T L B, scatterings D G S, . [ ] < >)"
                ))
            }),
        }
    }

    fn atom(&mut self) -> Result<Ast, String> {
        match self.peek() {
            Some('(') => {
                self.pos += 1;
                let a = self.alt()?;
                if self.peek() != Some(')') {
                    return Err(self.err("expected ')'"));
                }
                self.pos += 1;
                Ok(a)
            }
            Some('*') | Some('+') | Some('?') => Err(self.err("nothing to repeat")),
            _ => Ok(Ast::Atom(self.set()?)),
        }
    }
}

/// Thompson NFA: per state, its ε-moves and one optional symbol-set move.
#[derive(Default)]
struct Nfa {
    eps: Vec<Vec<usize>>,
    mv: Vec<Option<(SymbolSet, usize)>>,
}

impl Nfa {
    fn state(&mut self) -> usize {
        self.eps.push(Vec::new());
        self.mv.push(None);
        self.eps.len() - 1
    }

    /// Build `a` between new states; returns (start, end).
    fn build(&mut self, a: &Ast) -> (usize, usize) {
        match a {
            Ast::Atom(m) => {
                let (s, e) = (self.state(), self.state());
                self.mv[s] = Some((*m, e));
                (s, e)
            }
            Ast::Seq(items) => {
                let s = self.state();
                let mut cur = s;
                for it in items {
                    let (a, b) = self.build(it);
                    self.eps[cur].push(a);
                    cur = b;
                }
                (s, cur)
            }
            Ast::Alt(alts) => {
                let (s, e) = (self.state(), self.state());
                for it in alts {
                    let (a, b) = self.build(it);
                    self.eps[s].push(a);
                    self.eps[b].push(e);
                }
                (s, e)
            }
            Ast::Star(x) | Ast::Plus(x) | Ast::Optional(x) => {
                let (s, e) = (self.state(), self.state());
                let (xs, xe) = self.build(x);
                self.eps[s].push(xs);
                self.eps[xe].push(e);
                if !matches!(a, Ast::Plus(_)) {
                    self.eps[s].push(e); // zero times
                }
                if !matches!(a, Ast::Optional(_)) {
                    self.eps[xe].push(xs); // again
                }
                (s, e)
            }
        }
    }

    fn closure(&self, set: &mut [bool]) {
        let mut stack: Vec<usize> = (0..set.len()).filter(|&i| set[i]).collect();
        while let Some(i) = stack.pop() {
            for &j in &self.eps[i] {
                if !set[j] {
                    set[j] = true;
                    stack.push(j);
                }
            }
        }
    }
}

/// A compiled expression: state 0 is dead (nothing can match any more).
#[derive(Clone, Debug)]
pub struct Lpe {
    next: Vec<[u16; N_SYMBOLS]>,
    accept: Vec<bool>,
}

/// Largest DFA accepted (an expression needing more is refused).
const MAX_STATES: usize = 4096;

impl Lpe {
    pub fn parse(src: &str) -> Result<Lpe, String> {
        let mut p = Parser {
            chars: src.chars().collect(),
            pos: 0,
            src,
        };
        let ast = p.alt()?;
        if p.peek().is_some() {
            return Err(p.err("unexpected character"));
        }
        let mut nfa = Nfa::default();
        let (s, e) = nfa.build(&ast);
        // subset construction; DFA state 0 = the empty set (dead)
        let n = nfa.eps.len();
        let mut sets: Vec<Vec<bool>> = vec![vec![false; n]];
        let mut start = vec![false; n];
        start[s] = true;
        nfa.closure(&mut start);
        sets.push(start);
        let mut next: Vec<[u16; N_SYMBOLS]> = vec![[0; N_SYMBOLS]];
        let mut k = 1;
        while k < sets.len() {
            let mut row = [0u16; N_SYMBOLS];
            for (sym, slot) in row.iter_mut().enumerate() {
                let mut to = vec![false; n];
                for (i, on) in sets[k].iter().enumerate() {
                    if let (true, Some((m, j))) = (*on, nfa.mv[i])
                        && m & (1 << sym) != 0
                    {
                        to[j] = true;
                    }
                }
                nfa.closure(&mut to);
                let id = match sets.iter().position(|x| *x == to) {
                    Some(id) => id,
                    None => {
                        if sets.len() >= MAX_STATES {
                            return Err(format!(
                                "light-path expression '{src}' is too complex (over {MAX_STATES} states)"
                            ));
                        }
                        sets.push(to);
                        sets.len() - 1
                    }
                };
                *slot = id as u16;
            }
            next.push(row);
            k += 1;
        }
        let accept = sets.iter().map(|x| x[e]).collect();
        Ok(Lpe { next, accept })
    }

    /// The state before any vertex.
    pub fn start(&self) -> u16 {
        1
    }

    #[inline]
    pub fn step(&self, state: u16, s: Symbol) -> u16 {
        self.next[state as usize][s.index()]
    }

    #[inline]
    pub fn accepts(&self, state: u16) -> bool {
        self.accept[state as usize]
    }

    /// Whether the whole path (camera first) matches.
    pub fn matches(&self, path: &[Symbol]) -> bool {
        let st = path.iter().fold(self.start(), |st, &s| self.step(st, s));
        self.accepts(st)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lpe::event::Scatter::{Diffuse as D, Glossy as G, Singular as S};

    const C: Symbol = Symbol::Camera;
    const L: Symbol = Symbol::Light;
    const B: Symbol = Symbol::Background;
    fn r(s: crate::lpe::Scatter) -> Symbol {
        Symbol::Reflect(s)
    }
    fn t(s: crate::lpe::Scatter) -> Symbol {
        Symbol::Transmit(s)
    }

    /// Labelled paths and the expressions they reach (as OSL's accumulator tests).
    #[test]
    fn expression_table() {
        let paths: &[(&str, &[Symbol])] = &[
            ("CL", &[C, L]),
            ("CB", &[C, B]),
            ("CDL", &[C, r(D), L]),
            ("CDB", &[C, r(D), B]),
            ("CDDL", &[C, r(D), r(D), L]),
            ("CGL", &[C, r(G), L]),
            ("CTSL", &[C, t(S), L]),
            ("CDSL", &[C, r(D), t(S), L]),
            ("CDSSL", &[C, r(D), t(S), t(S), L]),
            ("CSDSL", &[C, r(S), r(D), t(S), L]),
            ("CGDL", &[C, r(G), r(D), L]),
        ];
        let table: &[(&str, &[&str])] = &[
            ("C L", &["CL"]),
            ("C B", &["CB"]),
            ("C D [LB]", &["CDL", "CDB"]),
            ("C D .+ [LB]", &["CDDL", "CDSL", "CDSSL"]),
            ("C D D+ L", &["CDDL"]),
            ("C D S+ L", &["CDSL", "CDSSL"]),
            ("C .* S D S .* L", &["CSDSL"]),
            ("C <R [GS]> .* [LB]", &["CGL", "CSDSL", "CGDL"]),
            ("C <T .> L", &["CTSL"]),
            ("C <. D> [LB]", &["CDL", "CDB"]),
            ("<C .> <. S>* L", &["CL", "CTSL"]),
            ("C [^D]+ L", &["CGL", "CTSL"]),
            ("C (D | G) L", &["CDL", "CGL"]),
            ("C D? L", &["CL", "CDL"]),
            (
                "C .* L",
                &[
                    "CL", "CDL", "CDDL", "CGL", "CTSL", "CDSL", "CDSSL", "CSDSL", "CGDL",
                ],
            ),
        ];
        for (expr, want) in table {
            let e = Lpe::parse(expr).unwrap();
            let got: Vec<&str> = paths
                .iter()
                .filter(|(_, p)| e.matches(p))
                .map(|(n, _)| *n)
                .collect();
            assert_eq!(&got, want, "expression {expr}");
        }
    }

    #[test]
    fn bad_expressions_are_named() {
        for (bad, what) in [
            ("C D X", "unknown symbol 'X'"),
            ("C (D L", "expected ')'"),
            ("C [D L", "expected ']'"),
            ("", "empty expression"),
            ("* L", "nothing to repeat"),
            ("C <R D L", "expected '>'"),
        ] {
            let e = Lpe::parse(bad).unwrap_err();
            assert!(
                e.contains(what) && e.contains(&format!("'{bad}'")),
                "{bad}: {e}"
            );
        }
    }
}
