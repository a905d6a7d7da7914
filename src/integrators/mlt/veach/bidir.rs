//! Veach's bidirectional mutation (Veach & Guibas 1997; Veach 1997 §11.4.2) and the
//! large step: delete a subpath (mostly short ones, [`deletion_pmf`]) and regenerate it
//! from both ends with a random split between a light walk and a camera walk; the large
//! step deletes everything and draws a fresh path of a uniform length, as one `bdpt`
//! strategy chosen uniformly would.

use super::moves::{Move, Proposal, Sizes, addition_pmf, addition_range, deletion_pmf};
use super::path::PathState;
use super::regenerate::{Gap, regenerate};
use crate::integrators::mlt::contribution::Frame;
use crate::sampling::hash::Pcg32;
use crate::transport::Stats;
use crate::world::RenderScene;

/// Draw from a pmf over `range` by inversion.
fn draw(range: std::ops::RangeInclusive<usize>, pmf: impl Fn(usize) -> f64, u: f64) -> usize {
    let mut acc = 0.0;
    let last = *range.end();
    for x in range {
        acc += pmf(x);
        if u < acc {
            return x;
        }
    }
    last
}

pub fn propose(
    scene: &RenderScene,
    frame: &Frame,
    sz: &Sizes,
    x: &PathState,
    rng: &mut Pcg32,
    stats: &mut Stats,
) -> Proposal {
    let k = x.segments();
    let e = draw(1..=k + 1, |e| deletion_pmf(e, k), rng.next_f64());
    let l = (rng.next_f32() * (k + 3 - e) as f32) as isize - 1;
    let l = l.min((k + 1 - e) as isize);
    let m = (l + e as isize) as usize;
    let range = addition_range(e, k, sz.max_depth);
    if range.is_empty() {
        return Proposal::NotApplicable;
    }
    let added = draw(
        range,
        |a| addition_pmf(a, e, k, sz.max_depth),
        rng.next_f64(),
    );
    let n = added - 1;
    let s = ((rng.next_f32() * (n + 1) as f32) as usize).min(n);
    let g = Gap { l, m, s, t: n - s };
    let Some(z) = regenerate(scene, frame, &x.z, g, rng, stats) else {
        return Proposal::Failed;
    };
    let y = PathState::new(scene, frame, z);
    if y.c.f == 0.0 {
        return Proposal::Failed;
    }
    Proposal::Moved {
        y,
        mv: Move::Bidirectional { l, m, added },
    }
}

/// The large step's path length: uniform in 1 … max_depth.
pub fn large_step_length(sz: &Sizes, rng: &mut Pcg32) -> usize {
    1 + ((rng.next_f32() * sz.max_depth as f32) as usize).min(sz.max_depth - 1)
}

/// A fresh path of `k` segments ([`large_step_length`]), the split (s light-walk vertices,
/// the rest from the camera, at least the lens) uniform.
pub fn large_step(
    scene: &RenderScene,
    frame: &Frame,
    k: usize,
    rng: &mut Pcg32,
    stats: &mut Stats,
) -> Proposal {
    let n = k + 1;
    let s = ((rng.next_f32() * n as f32) as usize).min(n - 1);
    let g = Gap {
        l: -1,
        m: 0,
        s,
        t: n - s,
    };
    let Some(z) = regenerate(scene, frame, &[], g, rng, stats) else {
        return Proposal::Failed;
    };
    let y = PathState::new(scene, frame, z);
    if y.c.f == 0.0 {
        return Proposal::Failed;
    }
    Proposal::Moved { y, mv: Move::Large }
}
