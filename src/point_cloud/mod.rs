//! The point cloud of point-based global illumination (`pbgi`): surfels over
//! every diffuse surface with their direct light ([`surfel`], [`light`]), an
//! octree of clusters with spherical-harmonic area and power ([`octree`],
//! [`sh`]), gathering by micro-rasterisation into a hemicube ([`gather`],
//! [`raster`]), bounces by gathering at the surfels themselves ([`bounce`]),
//! and the debug views ([`debug`]). A shared structure like [`crate::cache`]:
//! methods call it, it calls the transport services.

pub mod bounce;
pub mod debug;
pub mod gather;
pub mod light;
pub mod octree;
pub mod raster;
pub mod sh;
pub mod surfel;

use crate::world::RenderScene;
pub use gather::{GatherOptions, Gathered, Gathers, gather};
pub use octree::Octree;
pub use raster::{Layout, Raster};
pub use surfel::{Density, Surfel};

pub struct PointCloud {
    pub surfels: Vec<Surfel>,
    pub octree: Octree,
}

impl PointCloud {
    /// Sample the surfels of `scene` and build the octree (radiance zero until lit).
    pub fn sample(scene: &RenderScene, density: Density, seed: u64) -> PointCloud {
        let mut surfels = surfel::sample(scene, density, seed);
        let octree = Octree::build(&mut surfels);
        PointCloud { surfels, octree }
    }

    /// A cloud of given surfels (tests, teaching).
    pub fn from_surfels(mut surfels: Vec<Surfel>) -> PointCloud {
        let octree = Octree::build(&mut surfels);
        PointCloud { surfels, octree }
    }

    /// The octree's power after the surfels' radiance changed.
    pub fn refresh(&mut self) {
        self.octree.update_power(&self.surfels);
    }

    pub fn bytes(&self) -> usize {
        self.surfels.len() * std::mem::size_of::<Surfel>() + self.octree.bytes()
    }

    /// Σ area · luminance of the radiance (the cloud's outgoing power / π).
    pub fn power(&self) -> f64 {
        self.surfels
            .iter()
            .map(|s| (s.area * s.radiance.dot(crate::cache::record::LUMINANCE)) as f64)
            .sum()
    }
}
