//! The caustic perturbation (Veach 1997 §11.4.3) for paths ending (D | L) S+ D E — a
//! caustic seen directly: the direction leaving the last non-specular vertex z_a before
//! the specular chain is turned by an angle between θ1 and θ2 (log-uniform, uniform
//! azimuth), the chain is retraced (each specular vertex reflecting or transmitting as
//! before) to the diffuse vertex z_{k−1}, which is joined to the same lens point.

use super::moves::{Move, Proposal, Sizes};
use super::path::PathState;
use super::trace::{dir, perturb_direction, trace_role};
use crate::bsdf::Transport;
use crate::integrators::mlt::contribution::Frame;
use crate::sampling::hash::Pcg32;
use crate::scene::RayKind;
use crate::subpath::connect::spawn_toward;
use crate::subpath::visible;
use crate::transport::Stats;
use crate::world::RenderScene;

/// The vertex z_a whose direction is perturbed; None unless the path ends S+ D E.
pub fn structure(x: &PathState) -> Option<usize> {
    let z = &x.z;
    let k = x.segments();
    if k < 3 || z[k - 1].delta || !z[k - 2].delta {
        return None;
    }
    let mut a = k - 2;
    while a > 0 && z[a].delta {
        a -= 1;
    }
    Some(a)
}

pub fn propose(
    scene: &RenderScene,
    frame: &Frame,
    sz: &Sizes,
    x: &PathState,
    rng: &mut Pcg32,
    stats: &mut Stats,
) -> Proposal {
    let Some(a) = structure(x) else {
        return Proposal::NotApplicable;
    };
    let k = x.segments();
    let mut z = x.z.clone();
    let mut d = perturb_direction(dir(&x.z[a], &x.z[a + 1]), sz.angle, rng);
    let mut o = spawn_toward(&x.z[a], x.z[a].p + d);
    #[allow(clippy::needless_range_loop)] // z, x.z and the neighbours share the index
    for i in a + 1..k {
        let Some((v, si, next)) = trace_role(
            scene,
            (o, d),
            RayKind::Diffuse,
            &x.z[i],
            (&x.z[i - 1], &x.z[i + 1]),
            Transport::Importance,
        ) else {
            return Proposal::Failed;
        };
        z[i] = v;
        if let Some(w) = next {
            d = w;
            o = si.spawn(d);
        }
    }
    if !z[k - 1].connectible(scene) || !visible(scene, &z[k - 1], &z[k], None, stats) {
        return Proposal::Failed;
    }
    let y = PathState::new(scene, frame, z);
    if y.c.f == 0.0 {
        return Proposal::Failed;
    }
    Proposal::Moved {
        y,
        mv: Move::Caustic { a },
    }
}
