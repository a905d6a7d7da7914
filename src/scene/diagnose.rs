//! Warnings that say why an image is black or odd, found in the scene description: no
//! camera, degenerate triangles, NaN/Inf normals and UVs, textures repaired at load,
//! lights of zero area or power, emission so strong that f32 overflows. (No emitters at
//! all is found after the build, by the render: emissive triangles count as lights.)
//! The CLI prints them, the report lists them (`warnings`), Blender shows them.

use super::{LightDesc, Mesh, Scene};
use glam::{Vec2, Vec3};

/// Radiance, intensity or irradiance above this overflows f32 on the way (a light's power
/// multiplies it by π, areas and 4π; a path's throughput by more).
pub const OVERFLOW: f32 = 1e30;

/// At most this many warnings of one kind name their object; the rest are summed up.
const NAMED: usize = 8;

impl Scene {
    /// See the module doc.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if self.camera.is_none() {
            w.push(
                "the scene has no camera: a default pinhole camera at the origin looking along -Z \
                 (40° horizontal field of view) was used"
                    .into(),
            );
        }
        let mut used = vec![false; self.meshes.len()];
        for i in &self.instances {
            used[i.mesh] = true;
        }
        let meshes = self
            .meshes
            .iter()
            .zip(&used)
            .filter(|(_, u)| **u)
            .map(|(m, _)| m);
        let mut per_kind: [Vec<String>; 3] = Default::default();
        for m in meshes {
            let (deg, normals, uvs) = (degenerate(m), bad_normals(m), bad_uvs(m));
            let name = &m.name;
            if deg > 0 {
                per_kind[0].push(format!(
                    "mesh \"{name}\": {deg} of {} triangles are degenerate (zero area) and were removed",
                    m.indices.len()
                ));
            }
            if normals > 0 {
                per_kind[1].push(format!(
                    "mesh \"{name}\": {normals} normals are NaN/Inf or zero; the geometric normal is used there"
                ));
            }
            if uvs > 0 {
                per_kind[2].push(format!(
                    "mesh \"{name}\": {uvs} UVs are NaN/Inf; textures read black there"
                ));
            }
        }
        for k in per_kind {
            let n = k.len();
            w.extend(k.into_iter().take(NAMED));
            if n > NAMED {
                w.push(format!("... and {} more meshes like these", n - NAMED));
            }
        }
        for t in &self.textures {
            if t.repaired_texels > 0 {
                w.push(format!(
                    "texture \"{}\": {} texel values were NaN/Inf or negative and were set to 0",
                    t.name, t.repaired_texels
                ));
            }
        }
        for (name, l) in &self.lights {
            if let Some(why) = light_problem(l) {
                w.push(format!("light \"{name}\": {why}"));
            }
        }
        for m in &self.materials {
            if m.emission.max_element() > OVERFLOW || !m.emission.is_finite() {
                w.push(format!(
                    "material \"{}\": emission {} is so strong that f32 overflows; samples through it \
                     become Inf and are dropped (counted in bad_samples)",
                    m.name, m.emission
                ));
            }
        }
        w
    }
}

fn degenerate(m: &Mesh) -> usize {
    m.indices
        .iter()
        .filter(|idx| {
            let [a, b, c] = idx.map(|i| m.positions[i as usize]);
            let area2 = (b - a).cross(c - a).length_squared();
            !(area2 > 0.0 && area2.is_finite())
        })
        .count()
}

fn bad_normals(m: &Mesh) -> usize {
    let bad = |n: &Vec3| !n.is_finite() || *n == Vec3::ZERO;
    match &m.normals {
        super::mesh::Attr::None => 0,
        super::mesh::Attr::PerVertex(v) => v.iter().filter(|n| bad(n)).count(),
        super::mesh::Attr::PerCorner(v) => v.iter().flatten().filter(|n| bad(n)).count(),
    }
}

fn bad_uvs(m: &Mesh) -> usize {
    let bad = |u: &Vec2| !u.is_finite();
    match &m.uvs {
        super::mesh::Attr::None => 0,
        super::mesh::Attr::PerVertex(v) => v.iter().filter(|u| bad(u)).count(),
        super::mesh::Attr::PerCorner(v) => v.iter().flatten().filter(|u| bad(u)).count(),
    }
}

/// Why a light gives no light, or too much for f32.
fn light_problem(l: &LightDesc) -> Option<String> {
    let (value, what) = match l {
        LightDesc::Point { intensity, .. } | LightDesc::Spot { intensity, .. } => {
            (*intensity, "intensity")
        }
        LightDesc::Sphere { radiance, .. }
        | LightDesc::Rect { radiance, .. }
        | LightDesc::Disk { radiance, .. } => (*radiance, "radiance"),
        LightDesc::Distant { irradiance, .. } => (*irradiance, "irradiance"),
    };
    let zero_area = match l {
        LightDesc::Rect { width, height, .. } => !(*width > 0.0 && *height > 0.0),
        LightDesc::Disk { radius, .. } => !(*radius > 0.0),
        _ => false,
    };
    if zero_area {
        Some("has zero area: it emits nothing".into())
    } else if !(value.max_element() > 0.0) {
        Some(format!("has zero power ({what} {value}): it emits nothing"))
    } else if value.max_element() > OVERFLOW || !value.is_finite() {
        Some(format!(
            "{what} {value} is so strong that f32 overflows; samples through it become Inf and \
             are dropped (counted in bad_samples)"
        ))
    } else {
        None
    }
}
