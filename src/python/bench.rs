//! `RayBench`: ray casting over the renderer's own two-level structure, for
//! the benchmarks (benches/).

use super::convert::{check_last_dim, f32_array, u32_array};
use super::to_pyerr;
use crate::geometry::accel::{Accel, RenderInstance};
use crate::scene::Mesh;
use glam::{DMat4, DVec3, Vec3};
use numpy::PyArray1;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::time::Instant;

/// Ray-casting benchmark harness over the renderer's own two-level structure
/// (one identity instance; or `transforms`, N local-to-world 4×4 matrices:
/// N instances of the mesh sharing one BVH under the TLAS, or with `flatten`
/// N transformed copies baked into one BVH).
#[pyclass(module = "penumbra._core")]
pub struct RayBench {
    accel: Accel,
    #[pyo3(get)]
    build_seconds: f64,
    #[pyo3(get)]
    bvh_bytes: usize,
    #[pyo3(get)]
    triangle_count: usize,
}

#[pymethods]
impl RayBench {
    #[new]
    #[pyo3(signature = (positions, indices, transforms=None, flatten=false))]
    fn new(
        py: Python<'_>,
        positions: &Bound<'_, PyAny>,
        indices: &Bound<'_, PyAny>,
        transforms: Option<&Bound<'_, PyAny>>,
        flatten: bool,
    ) -> PyResult<Self> {
        let (p, ps) = f32_array(py, positions, "positions")?;
        check_last_dim(&ps, &[&[3]], "positions")?;
        let (i, is) = u32_array(py, indices, "indices")?;
        check_last_dim(&is, &[&[3]], "indices")?;
        let mesh = Mesh::new("bench", &p, &i, None, None, None).map_err(to_pyerr)?;
        let mats = match transforms {
            None => vec![DMat4::IDENTITY],
            Some(t) => {
                let (m, ms) = f32_array(py, t, "transforms")?;
                if ms.len() != 3 || ms[1] != 4 || ms[2] != 4 || ms[0] == 0 {
                    return Err(PyValueError::new_err(
                        "transforms must have shape (N, 4, 4), N >= 1",
                    ));
                }
                m.chunks(16)
                    .map(|c| {
                        let a: [f64; 16] = std::array::from_fn(|i| c[i] as f64);
                        DMat4::from_cols_array(&a).transpose()
                    })
                    .collect()
            }
        };
        let triangle_count = mesh.triangle_count() * mats.len();
        let meshes = if flatten {
            vec![mesh; mats.len()]
        } else {
            vec![mesh]
        };
        let instances = (mats.iter().enumerate())
            .map(|(i, m)| RenderInstance::new(if flatten { i } else { 0 }, *m, DVec3::ZERO))
            .collect();
        let (accel, build_seconds) = py.detach(|| {
            let t = Instant::now();
            let accel = Accel::new(&meshes, instances);
            (accel, t.elapsed().as_secs_f64())
        });
        let bvh_bytes = accel.bytes();
        Ok(RayBench {
            accel,
            build_seconds,
            bvh_bytes,
            triangle_count,
        })
    }

    /// Trace rays; returns (t f32[N] (inf = miss), prim u32[N] (2^32-1 = miss), seconds).
    /// With `occlusion`, t is 0 for blocked and inf for free rays.
    #[pyo3(signature = (origins, directions, occlusion=false, threads=0))]
    fn trace<'py>(
        &self,
        py: Python<'py>,
        origins: &Bound<'py, PyAny>,
        directions: &Bound<'py, PyAny>,
        occlusion: bool,
        threads: usize,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, f64)> {
        let (o, os) = f32_array(py, origins, "origins")?;
        let (d, ds) = f32_array(py, directions, "directions")?;
        check_last_dim(&os, &[&[3]], "origins")?;
        if os != ds {
            return Err(PyValueError::new_err(
                "origins and directions must have the same shape",
            ));
        }
        let n = os[0];
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let (t, prim, secs) = py.detach(|| {
            let mut t = vec![f32::INFINITY; n];
            let mut prim = vec![u32::MAX; n];
            let start = Instant::now();
            pool.install(|| {
                t.par_chunks_mut(4096)
                    .zip(prim.par_chunks_mut(4096))
                    .enumerate()
                    .for_each(|(c, (tc, pc))| {
                        for k in 0..tc.len() {
                            let i = c * 4096 + k;
                            let org = Vec3::new(o[3 * i], o[3 * i + 1], o[3 * i + 2]);
                            let dir = Vec3::new(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
                            if occlusion {
                                if self.accel.occluded(org, dir, f32::INFINITY) {
                                    tc[k] = 0.0;
                                    pc[k] = 0;
                                }
                            } else if let Some(h) = self.accel.intersect(org, dir, f32::INFINITY) {
                                tc[k] = h.t;
                                pc[k] = h.prim;
                            }
                        }
                    });
            });
            (t, prim, start.elapsed().as_secs_f64())
        });
        Ok((
            PyArray1::from_vec(py, t).into_any(),
            PyArray1::from_vec(py, prim).into_any(),
            secs,
        ))
    }
}
