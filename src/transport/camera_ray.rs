//! The camera ray of one sample: a film position drawn from the pixel filter
//! ([`dims::FILM`], the scene's film: a box of one pixel by default) and a lens position ([`dims::LENS`]).

use crate::film::filter::filter_offset;
use crate::sampling::{Sampler, dims};
use crate::scene::PixelFilter;
use crate::world::RenderScene;
use glam::{Vec2, Vec3};

/// A sample's camera ray and where on the film it starts.
#[derive(Clone, Copy, Debug)]
pub struct CameraRay {
    /// Full-frame film position (pixels).
    pub film: Vec2,
    pub o: Vec3,
    pub d: Vec3,
}

/// The camera ray through pixel corner `px` (full frame) + the sample's jitter; leaves the
/// sampler at [`dims::CAMERA`].
#[inline]
pub fn camera_ray(scene: &RenderScene, px: Vec2, sampler: &mut impl Sampler) -> CameraRay {
    sampler.set_dimension(dims::FILM);
    let u = sampler.next_2d();
    let f = &scene.film;
    let film = if f.filter == PixelFilter::Box && f.filter_width == 1.0 {
        px + u
    } else {
        px + Vec2::splat(0.5) + filter_offset(f.filter, f.filter_width, u)
    };
    let lens = sampler.next_2d();
    let (o, d) = scene.camera.generate_ray(film, lens);
    CameraRay { film, o, d }
}
