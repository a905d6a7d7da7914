//! The view- and mesh-derived data of a hit that Texture Coordinate (Camera, Window) and
//! Geometry (Parametric, Pointiness, Random Per Island) read; filled only for programs
//! that read geometry ([`crate::shader::Program::reads_geometry`]).

use super::{HitRef, RenderScene};
use crate::shader::ShadePoint;
use glam::Vec3;

impl RenderScene<'_> {
    /// Fill `sp`'s camera-space position, window coordinates, parametric coordinates,
    /// pointiness and island random (`sp.position` already set, world space).
    pub(super) fn hit_attributes(&self, sp: &mut ShadePoint, hit: HitRef) {
        let p = sp.position - self.camera.origin.as_vec3();
        sp.camera = self.camera.camera_space(p);
        sp.window = self.camera.window(p);
        sp.parametric = Vec3::new(1.0 - hit.b1 - hit.b2, hit.b1, 0.0);
        let inst = &self.accel.instances[hit.instance as usize];
        let mesh = &self.scene.meshes[inst.mesh];
        let t = hit.prim as usize;
        let m = mesh.material(t).min(self.materials.len() as u32 - 1) as usize;
        if !self.materials[m]
            .program
            .as_ref()
            .is_some_and(|p| p.program.reads_mesh_attributes())
        {
            return;
        }
        let d = mesh.derived();
        sp.random_per_island = d.island_random.get(t).copied().unwrap_or(0.0);
        let [a, b, c] = mesh.indices[t].map(|i| d.pointiness[i as usize]);
        sp.pointiness = a * (1.0 - hit.b1 - hit.b2) + b * hit.b1 + c * hit.b2;
    }
}

impl RenderScene<'_> {
    /// [`Self::bsdf_ref`] at a vertex of a camera path whose bounce counts are `depth`. The
    /// depths are on the hit already ([`super::Interaction::on_path`], stamped where the
    /// path traced its ray: [`crate::transport::PathState::intersect`]), so this is
    /// [`Self::bsdf_ref`]; kept for `pt`'s call.
    pub fn bsdf_ref_on_path(
        &self,
        si: &super::Interaction,
        _depth: crate::shader::nodes::view::PathDepth,
    ) -> Option<std::borrow::Cow<'_, crate::bsdf::Bsdf>> {
        self.bsdf_ref(si)
    }
}
