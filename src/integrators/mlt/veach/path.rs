//! The chain's state in path space: a whole path z₀ (light) … z_k (lens), its measurement
//! contribution (the unweighted product of emission, BSDFs, geometry and importance, in
//! the chains' units: a crop pixel's value is N · E[contribution to it] for a film point
//! drawn uniformly over the N crop pixels), the scalar f the chain is proportional to (its
//! luminance), the film position and crop pixel it lands in, and the densities with which
//! the bidirectional walks sample each vertex from either end.

use crate::cache::record::LUMINANCE;
use crate::integrators::mlt::contribution::{Contribution, Frame};
use crate::subpath::Vertex;
use crate::subpath::path_space::{Densities, contribution};
use crate::world::RenderScene;
use glam::Vec2;

#[derive(Clone, Debug, Default)]
pub struct PathState {
    /// z₀ on a light … z_k on the lens.
    pub z: Vec<Vertex>,
    pub dens: Densities,
    /// The path's one item (crop pixel, contribution) and f (0: not a path the chain may
    /// move to).
    pub c: Contribution,
    /// Full-frame film position.
    pub film: Vec2,
}

impl PathState {
    /// Evaluate the path `z` (its edges already known to be unoccluded).
    pub fn new(scene: &RenderScene, frame: &Frame, z: Vec<Vertex>) -> PathState {
        let mut s = PathState {
            z,
            ..PathState::default()
        };
        s.evaluate(scene, frame);
        s
    }

    pub fn segments(&self) -> usize {
        self.z.len().saturating_sub(1)
    }

    fn evaluate(&mut self, scene: &RenderScene, frame: &Frame) {
        self.c.items.clear();
        self.c.f = 0.0;
        let n = self.z.len();
        if n < 2 {
            return;
        }
        let scale = frame.splat_factor();
        let (lens, prev) = (&self.z[n - 1], &self.z[n - 2]);
        let Some((film, _)) = scene
            .camera
            .film_position(lens.p, (prev.p - lens.p).normalize())
        else {
            return;
        };
        self.film = film;
        let Some(pixel) = frame.crop_index(film) else {
            return;
        };
        let v = contribution(scene, &self.z, scale);
        let f = v.dot(LUMINANCE);
        if !(f.is_finite() && f > 0.0) {
            return;
        }
        Densities::compute(scene, &self.z, scale, &mut self.dens);
        self.c.items.push((pixel, v));
        self.c.f = f;
    }
}
