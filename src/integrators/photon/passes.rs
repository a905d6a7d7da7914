//! Light passes of the photon methods: a camera path's passes after its specular chain, a
//! photon's share of them at the point that reads it (the photon remembers its path), and a
//! next-event estimate's. `ppm`/`sppm` read photons at their visible points, `pm` at its
//! visible point (caustic map) and where its final-gather rays land (global map).

use crate::Rgb;
use crate::bsdf::Lobe;
use crate::film::passes::PassSample;
use crate::lpe::{PathPasses, Symbol};
use crate::photon_map::trace::Photon;
use crate::transport::passes::end_of;
use crate::transport::{ShadingPoint, VisiblePoint};

/// Add photon `ph`'s contribution `c` (f·Φ, weighted as the estimate weighs it) at the point
/// `vp` to the passes it belongs to: the path `base` that reached `vp`, the point itself
/// (split between its diffuse lobe and the rest by their shares of f toward the photon, as
/// `pt` splits its first vertex), the photon's own vertices back to its light, and the light.
pub fn photon_passes(
    base: PathPasses<'_>,
    vp: &VisiblePoint,
    ph: &Photon,
    c: Rgb,
    out: &mut PassSample,
) {
    let x = ShadingPoint::new(&vp.si, &vp.bsdf, -vp.wo);
    let wi = x.frame.to_local(ph.wi);
    let end = end_of(ph.history.flag());
    let crossed = x.wo.z * wi.z < 0.0;
    let parts = if crossed {
        [
            (Symbol::Transmit(Lobe::Glossy), c),
            (Symbol::Transmit(Lobe::Glossy), Rgb::ZERO),
        ]
    } else {
        let share = vp.bsdf.diffuse_share(x.wo, vp.bsdf.eval(x.wo, wi));
        [
            (Symbol::Reflect(Lobe::Diffuse), c * share),
            (Symbol::Reflect(Lobe::Glossy), c * (Rgb::ONE - share)),
        ]
    };
    for (sym, v) in parts {
        if v == Rgb::ZERO {
            continue;
        }
        let mut p = base;
        p.scatter(sym);
        // vertices older than the history keeps count as diffuse
        let kept = ph.history.len();
        for s in ph.history.iter() {
            p.scatter(s);
        }
        for _ in kept..ph.bounces as usize {
            p.scatter(Symbol::Reflect(Lobe::Diffuse));
        }
        p.add(end, v, out);
    }
}
