//! The raster of one pixel, for teaching: the camera ray through the pixel's
//! centre (lens centre), its first hit, and the gather there unfolded as an
//! image (radiance and coverage), put into the report.

use crate::point_cloud::debug::raster_image;
use crate::point_cloud::{GatherOptions, Gathers, Layout, PointCloud, Raster, gather};
use crate::scene::RayKind;
use crate::world::RenderScene;
use glam::Vec2;
use serde_json::{Value, json};

/// The report entry for pixel (x, y) (full frame, y from the top); Null if the camera ray
/// escapes.
pub fn raster_of_pixel(
    scene: &RenderScene,
    cloud: &PointCloud,
    layout: &Layout,
    (x, y): (u32, u32),
    opts: GatherOptions,
) -> Value {
    let film = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
    let (o, d) = scene.camera.generate_ray(film, Vec2::splat(0.5));
    let Some(si) = scene.intersect(o, d, f32::INFINITY, RayKind::Camera) else {
        return Value::Null;
    };
    let n = if si.ns.dot(d) > 0.0 { -si.ns } else { si.ns };
    let mut r = Raster::new(layout);
    let g = gather(cloud, layout, &mut r, (si.p, n), opts);
    let (size, radiance) = raster_image(layout, &r, false);
    let (_, coverage) = raster_image(layout, &r, true);
    json!({
        "pixel": [x, y],
        "size": size,
        "radiance": radiance,
        "coverage": coverage.iter().step_by(3).collect::<Vec<_>>(),
        "irradiance": g.e.to_array(),
        "occlusion": g.occlusion,
        "clusters": g.clusters,
        "disks": g.disks,
        "exact": g.exact,
        "gathers_radiance": opts.what == Gathers::Radiance,
    })
}
