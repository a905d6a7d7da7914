//! `mutation = veach`: Metropolis light transport over whole paths with Veach's mutations
//! (Veach & Guibas 1997; Veach 1997 ch. 11): the bidirectional mutation, the lens,
//! caustic and multi-chain perturbations, and large steps (fresh paths, so the chain is
//! ergodic), mixed by selection weights. The state is a path with its contribution and the
//! densities the bidirectional walks give each vertex ([`crate::subpath::path_space`]);
//! acceptance is min(1, f(y) T(y → x) / (f(x) T(x → y))) with T from those densities
//! ([`moves`]). Normalisation, chain starts and splatting are the primary-sample-space
//! chains': b from the multiplexed bootstrap (whose samples, drawn by importance, are
//! paths distributed ∝ f), refined per path length by the large steps' f / T (independent
//! unbiased samples of b_k, as Kelemen's large steps refine it), expected-value splats,
//! never clamped.
//!
//! Not built: light passes (an error says so), cameras other than pinhole and thin lens
//! (orthographic), pixel filters other than the one-pixel box, lights at infinity
//! (environment, distant/sun), whose vertices have no position — each refused with a
//! "not built yet" error. Lens and multi-chain perturbations need a pinhole (with a thin
//! lens they are null moves).

mod bidir;
mod caustic;
pub mod chain;
pub mod check;
mod lens;
pub mod moves;
pub mod path;
mod regenerate;
mod sampler;
mod trace;

use crate::scene::PixelFilter;
use crate::world::RenderScene;
use crate::{Error, Result};

/// Refuse what the path-space mutations do not handle yet.
pub fn supported(scene: &RenderScene, passes: bool) -> Result<()> {
    let not_built = |what: &str| {
        Err(Error::NotBuilt(format!(
            "mlt: mutation 'veach' with {what} is not built yet; use mutation 'mmlt' or 'pssmlt'"
        )))
    };
    if !scene.lights.infinite.is_empty() {
        return not_built("lights at infinity (environment, distant/sun)");
    }
    if scene.camera.is_delta_direction() {
        return not_built("an orthographic camera");
    }
    let f = &scene.film;
    if !(f.filter == PixelFilter::Box && f.filter_width == 1.0) {
        return not_built("a pixel filter other than the one-pixel box");
    }
    if passes {
        return not_built("light passes");
    }
    Ok(())
}
