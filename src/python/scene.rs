//! `penumbra.Scene`: the scene being described, filled from Python.

use super::convert::{check_last_dim, f32_array, mat4, to_json, to_py, u32_array};
use super::{guarded, to_pyerr};
use crate::scene::{Mesh, Scene};
use crate::texture::Texture;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A scene being described: meshes (stored once), instances, materials,
/// lights, camera and environment. Dict keys: see README.
#[pyclass(name = "Scene", module = "penumbra._core")]
pub struct PyScene {
    pub(super) inner: Scene,
    /// Bumped by every edit but the camera's: a render session keeps its method caches
    /// while it stays the same.
    pub(super) version: u64,
}

/// An optional per-triangle or per-vertex array of one of the shapes `dims`.
fn optional_f32(
    py: Python<'_>,
    obj: Option<&Bound<'_, PyAny>>,
    dims: &[&[usize]],
    what: &str,
) -> PyResult<Option<Vec<f32>>> {
    match obj.filter(|n| !n.is_none()) {
        Some(n) => {
            let (v, s) = f32_array(py, n, what)?;
            check_last_dim(&s, dims, what)?;
            Ok(Some(v))
        }
        None => Ok(None),
    }
}

#[pymethods]
impl PyScene {
    #[new]
    fn new() -> Self {
        PyScene {
            inner: Scene::new(),
            version: 0,
        }
    }

    /// Add a mesh in its local space; returns its id (use it in `add_instance`). `colors`: a
    /// colour attribute, linear RGB [V, 3] or [T, 3, 3] (node programs' `color_attribute`).
    #[pyo3(signature = (name, positions, indices, *, normals=None, uvs=None, material_ids=None, colors=None))]
    #[allow(clippy::too_many_arguments)]
    fn add_mesh(
        &mut self,
        py: Python<'_>,
        name: &str,
        positions: &Bound<'_, PyAny>,
        indices: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        uvs: Option<&Bound<'_, PyAny>>,
        material_ids: Option<&Bound<'_, PyAny>>,
        colors: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<usize> {
        self.version += 1;
        let what = format!("mesh \"{name}\"");
        let (p, ps) = f32_array(py, positions, &format!("{what}: positions"))?;
        check_last_dim(&ps, &[&[3]], &format!("{what}: positions"))?;
        let (i, is) = u32_array(py, indices, &format!("{what}: indices"))?;
        check_last_dim(&is, &[&[3]], &format!("{what}: indices"))?;
        let n = optional_f32(py, normals, &[&[3], &[3, 3]], &format!("{what}: normals"))?;
        let u = optional_f32(py, uvs, &[&[2], &[3, 2]], &format!("{what}: uvs"))?;
        let col = optional_f32(py, colors, &[&[3], &[3, 3]], &format!("{what}: colors"))?;
        let m = match material_ids.filter(|n| !n.is_none()) {
            Some(n) => Some(u32_array(py, n, &format!("{what}: material_ids"))?.0),
            None => None,
        };
        guarded("add_mesh", || {
            let mut mesh = Mesh::new(name, &p, &i, n.as_deref(), u.as_deref(), m.as_deref())
                .map_err(to_pyerr)?;
            if let Some(c) = col.as_deref() {
                mesh = mesh.with_colors(c).map_err(to_pyerr)?;
            }
            Ok(self.inner.add_mesh(mesh))
        })
    }

    /// Place mesh `mesh_id` with a 4x4 local→world transform (p' = M @ p, f64);
    /// `visibility`: a dict of `camera`, `diffuse`, `glossy`, `transmission`, `shadow`,
    /// `holdout` booleans (missing: visible, no holdout).
    #[pyo3(signature = (mesh_id, transform, name=None, visibility=None))]
    fn add_instance(
        &mut self,
        py: Python<'_>,
        mesh_id: usize,
        transform: &Bound<'_, PyAny>,
        name: Option<&str>,
        visibility: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<usize> {
        self.version += 1;
        let name = name
            .map(str::to_string)
            .unwrap_or_else(|| format!("instance{}", self.inner.instances.len()));
        let what = format!("instance \"{name}\"");
        let m = mat4(py, transform, &what)?;
        let vis = match visibility.filter(|v| !v.is_none()) {
            Some(v) => Some(to_json(v, &what)?),
            None => None,
        };
        guarded("add_instance", || {
            let id = self
                .inner
                .add_instance(mesh_id, m, &name)
                .map_err(to_pyerr)?;
            if let Some(v) = &vis {
                self.inner
                    .set_instance_visibility(id, v)
                    .map_err(to_pyerr)?;
            }
            Ok(id)
        })
    }

    /// Object Info data of instance `instance_id`: a dict of `color` ([r, g, b]), `alpha`,
    /// `pass_index`, `random` (in [0, 1]).
    fn set_instance_info(&mut self, instance_id: usize, info: &Bound<'_, PyAny>) -> PyResult<()> {
        self.version += 1;
        let v = to_json(info, &format!("instance {instance_id} info"))?;
        guarded("set_instance_info", || {
            self.inner
                .set_instance_info(instance_id, &v)
                .map_err(to_pyerr)
        })
    }

    /// Move instance `instance_id` (4x4 local→world, f64); its mesh is not touched.
    fn set_instance_transform(
        &mut self,
        py: Python<'_>,
        instance_id: usize,
        transform: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        self.version += 1;
        let m = mat4(py, transform, &format!("instance {instance_id}"))?;
        guarded("set_instance_transform", || {
            self.inner
                .set_instance_transform(instance_id, m)
                .map_err(to_pyerr)
        })
    }

    /// Replace light `light_id` from a light dict (as `add_light` takes).
    fn set_light(&mut self, light_id: usize, params: &Bound<'_, PyAny>) -> PyResult<()> {
        self.version += 1;
        let v = to_json(params, &format!("light {light_id}"))?;
        guarded("set_light", || {
            self.inner.set_light(light_id, &v).map_err(to_pyerr)
        })
    }

    /// Replace material `material_id` from a material dict (as `add_material` takes).
    fn set_material(&mut self, material_id: usize, params: &Bound<'_, PyAny>) -> PyResult<()> {
        self.version += 1;
        let v = to_json(params, &format!("material {material_id}"))?;
        guarded("set_material", || {
            self.inner.set_material(material_id, &v).map_err(to_pyerr)
        })
    }

    /// Mesh `mesh_id`'s source edges [E, 2] (vertex pairs, in the source's order) and
    /// optionally its vertex normals [V, 3]: what the Geometry node's Random Per Island and
    /// Pointiness are computed from, as Cycles does from Blender's mesh (without them: the
    /// triangles' edges and angle-weighted normals).
    #[pyo3(signature = (mesh_id, edges, vertex_normals=None))]
    fn set_mesh_edges(
        &mut self,
        py: Python<'_>,
        mesh_id: usize,
        edges: &Bound<'_, PyAny>,
        vertex_normals: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        self.version += 1;
        let what = format!("mesh {mesh_id}");
        let (e, es) = u32_array(py, edges, &format!("{what}: edges"))?;
        check_last_dim(&es, &[&[2]], &format!("{what}: edges"))?;
        let n = optional_f32(
            py,
            vertex_normals,
            &[&[3]],
            &format!("{what}: vertex_normals"),
        )?;
        guarded("set_mesh_edges", || {
            self.inner
                .set_mesh_edges(mesh_id, &e, n.as_deref())
                .map_err(to_pyerr)
        })
    }

    /// The film: `transparent` (escaped camera rays give alpha 0), `filter` ("box",
    /// "blackman_harris"), `filter_width` (pixels).
    fn set_film(&mut self, params: &Bound<'_, PyAny>) -> PyResult<()> {
        self.version += 1;
        let v = to_json(params, "film")?;
        guarded("set_film", || self.inner.set_film(&v).map_err(to_pyerr))
    }

    /// Add an image texture: linear float pixels [H, W] or [H, W, C] (C ≤ 4),
    /// row 0 at the top; `wrap` repeat / clamp / mirror. Returns its id.
    #[pyo3(signature = (name, pixels, *, wrap="repeat"))]
    fn add_texture(
        &mut self,
        py: Python<'_>,
        name: &str,
        pixels: &Bound<'_, PyAny>,
        wrap: &str,
    ) -> PyResult<usize> {
        self.version += 1;
        let what = format!("texture \"{name}\"");
        let (v, shape) = f32_array(py, pixels, &what)?;
        let (h, w, c) = match shape.as_slice() {
            [h, w] => (*h, *w, 1),
            [h, w, c] => (*h, *w, *c),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "{what}: pixels must be [H, W] or [H, W, C], got {shape:?}"
                )));
            }
        };
        guarded("add_texture", || {
            let t = Texture::new(name, w, h, c, v, wrap).map_err(to_pyerr)?;
            Ok(self.inner.add_texture(t))
        })
    }

    fn add_material(&mut self, name: &str, params: &Bound<'_, PyAny>) -> PyResult<usize> {
        self.version += 1;
        let v = to_json(params, &format!("material \"{name}\""))?;
        guarded("add_material", || {
            self.inner.add_material(name, &v).map_err(to_pyerr)
        })
    }

    fn add_light(&mut self, name: &str, params: &Bound<'_, PyAny>) -> PyResult<usize> {
        self.version += 1;
        let v = to_json(params, &format!("light \"{name}\""))?;
        guarded("add_light", || {
            self.inner.add_light(name, &v).map_err(to_pyerr)
        })
    }

    fn set_camera(&mut self, params: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = to_json(params, "camera")?;
        guarded("set_camera", || self.inner.set_camera(&v).map_err(to_pyerr))
    }

    fn set_environment(&mut self, params: &Bound<'_, PyAny>) -> PyResult<()> {
        self.version += 1;
        let v = to_json(params, "environment")?;
        guarded("set_environment", || {
            self.inner.set_environment(&v).map_err(to_pyerr)
        })
    }

    /// Counts: meshes, triangles, instances, materials, lights, camera, environment.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.info())
    }

    /// What the engine finds in the scene (built as for a `width` x `height` render): the
    /// report's `analysis` and `skipped`, and the method `-m auto` would choose (`auto`).
    #[pyo3(signature = (width=64, height=64))]
    fn analysis<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyAny>> {
        let scene = &self.inner;
        let v = py.detach(|| {
            guarded("analysis", || {
                scene.validate().map_err(to_pyerr)?;
                let rs = crate::world::RenderScene::build(scene, width.max(1), height.max(1));
                let (id, why) = crate::render::auto::choose(&rs);
                Ok(serde_json::json!({
                    "analysis": rs.analysis(),
                    "skipped": rs.skipped(),
                    "auto": {"chosen": id, "why": why},
                }))
            })
        })?;
        to_py(py, &v)
    }

    fn __repr__(&self) -> String {
        format!("<penumbra.Scene {}>", self.inner.info())
    }
}
