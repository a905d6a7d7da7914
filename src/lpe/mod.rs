//! Light-path expressions and the light passes they define: the vertex alphabet
//! ([`event`]), expressions compiled to DFAs ([`expr`]), the built-in and user passes
//! ([`passes`]), and a camera path's classification as it is built ([`path`]).

pub mod event;
pub mod expr;
pub mod passes;
pub mod path;

pub use event::{Scatter, Symbol, Symbols};
pub use expr::Lpe;
pub use passes::{ColorClass, PassSet};
pub use path::PathPasses;
