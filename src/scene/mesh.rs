//! Triangle meshes in their local space: flat arrays, validated on entry.

use crate::{Result, invalid};
use glam::{Vec2, Vec3};

/// Per-vertex or per-corner attribute.
#[derive(Clone, Debug)]
pub enum Attr<T> {
    None,
    PerVertex(Vec<T>),
    PerCorner(Vec<[T; 3]>),
}

impl<T: Copy> Attr<T> {
    /// The three corner values of triangle `t` with vertex indices `idx`.
    #[inline]
    pub fn corners(&self, t: usize, idx: [u32; 3]) -> Option<[T; 3]> {
        match self {
            Attr::None => None,
            Attr::PerVertex(v) => {
                Some([v[idx[0] as usize], v[idx[1] as usize], v[idx[2] as usize]])
            }
            Attr::PerCorner(c) => Some(c[t]),
        }
    }
    pub fn is_some(&self) -> bool {
        !matches!(self, Attr::None)
    }
}

#[derive(Clone, Debug)]
pub struct Mesh {
    pub name: String,
    pub positions: Vec<Vec3>,
    pub indices: Vec<[u32; 3]>,
    pub normals: Attr<Vec3>,
    pub uvs: Attr<Vec2>,
    /// Per-triangle material id (into the scene's materials); empty = all 0.
    pub material_ids: Vec<u32>,
    /// A colour attribute (vertex colours; node programs' Color Attribute), linear RGB.
    pub colors: Attr<Vec3>,
    /// The source's edges and vertex normals (empty: from the triangles), and what is
    /// derived from them ([`super::mesh_attributes`]).
    pub edges: Vec<[u32; 2]>,
    pub vertex_normals: Vec<Vec3>,
    pub derived: std::sync::OnceLock<super::mesh_attributes::Derived>,
}

impl Mesh {
    /// Attach a colour attribute: [V, 3] per vertex or [T, 3, 3] per corner (linear RGB).
    pub fn with_colors(mut self, colors: &[f32]) -> Result<Mesh> {
        let what = format!("mesh \"{}\"", self.name);
        let (nv, nt) = (self.positions.len(), self.indices.len());
        if let Some(i) = colors.iter().position(|x| !x.is_finite()) {
            return Err(invalid!("{what}: colour value {i} is not finite"));
        }
        let v3 = |c: &[f32]| Vec3::new(c[0], c[1], c[2]);
        self.colors = if colors.len() == nv * 3 {
            Attr::PerVertex(colors.chunks_exact(3).map(v3).collect())
        } else if colors.len() == nt * 9 {
            Attr::PerCorner(
                colors
                    .chunks_exact(9)
                    .map(|c| [v3(&c[0..3]), v3(&c[3..6]), v3(&c[6..9])])
                    .collect(),
            )
        } else {
            return Err(invalid!(
                "{what}: colors must be [V,3] = [{nv},3] or [T,3,3] = [{nt},3,3], got {} values",
                colors.len()
            ));
        };
        Ok(self)
    }

    /// Validate flat arrays (positions xyz…, indices abc…, normals/uvs either
    /// per vertex or per corner, judged by length).
    pub fn new(
        name: &str,
        positions: &[f32],
        indices: &[u32],
        normals: Option<&[f32]>,
        uvs: Option<&[f32]>,
        material_ids: Option<&[u32]>,
    ) -> Result<Mesh> {
        let what = format!("mesh \"{name}\"");
        if positions.len() % 3 != 0 {
            return Err(invalid!("{what}: positions must have shape [V, 3]"));
        }
        if indices.len() % 3 != 0 {
            return Err(invalid!("{what}: indices must have shape [T, 3]"));
        }
        let nv = positions.len() / 3;
        let nt = indices.len() / 3;
        if nt == 0 || nv == 0 {
            return Err(invalid!("{what}: is empty ({nv} vertices, {nt} triangles)"));
        }
        if let Some(i) = positions.iter().position(|x| !x.is_finite()) {
            return Err(invalid!(
                "{what}: position of vertex {} is not finite (NaN/Inf)",
                i / 3
            ));
        }
        if let Some(i) = indices.iter().position(|&i| i as usize >= nv) {
            return Err(invalid!(
                "{what}: index {} of triangle {} is out of range (mesh has {nv} vertices)",
                indices[i],
                i / 3
            ));
        }
        let pos: Vec<Vec3> = positions
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect();
        let idx: Vec<[u32; 3]> = indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let normals = match normals {
            None => Attr::None,
            Some(n) if n.len() == nv * 3 => Attr::PerVertex(
                n.chunks_exact(3)
                    .map(|c| Vec3::new(c[0], c[1], c[2]))
                    .collect(),
            ),
            Some(n) if n.len() == nt * 9 => Attr::PerCorner(
                n.chunks_exact(9)
                    .map(|c| {
                        [
                            Vec3::new(c[0], c[1], c[2]),
                            Vec3::new(c[3], c[4], c[5]),
                            Vec3::new(c[6], c[7], c[8]),
                        ]
                    })
                    .collect(),
            ),
            Some(n) => {
                return Err(invalid!(
                    "{what}: normals must be [V,3] = [{nv},3] or [T,3,3] = [{nt},3,3], got {} values",
                    n.len()
                ));
            }
        };
        let uvs = match uvs {
            None => Attr::None,
            Some(u) if u.len() == nv * 2 => {
                Attr::PerVertex(u.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect())
            }
            Some(u) if u.len() == nt * 6 => Attr::PerCorner(
                u.chunks_exact(6)
                    .map(|c| {
                        [
                            Vec2::new(c[0], c[1]),
                            Vec2::new(c[2], c[3]),
                            Vec2::new(c[4], c[5]),
                        ]
                    })
                    .collect(),
            ),
            Some(u) => {
                return Err(invalid!(
                    "{what}: uvs must be [V,2] = [{nv},2] or [T,3,2] = [{nt},3,2], got {} values",
                    u.len()
                ));
            }
        };
        let material_ids = match material_ids {
            None => Vec::new(),
            Some(m) if m.len() == nt => m.to_vec(),
            Some(m) => {
                return Err(invalid!(
                    "{what}: material_ids must have one entry per triangle ({nt}), got {}",
                    m.len()
                ));
            }
        };
        Ok(Mesh {
            name: name.to_string(),
            positions: pos,
            indices: idx,
            normals,
            uvs,
            material_ids,
            colors: Attr::None,
            edges: Vec::new(),
            vertex_normals: Vec::new(),
            derived: Default::default(),
        })
    }

    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    #[inline]
    pub fn material(&self, t: usize) -> u32 {
        self.material_ids.get(t).copied().unwrap_or(0)
    }
}
