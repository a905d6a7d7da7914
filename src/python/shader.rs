//! `eval_nodes`: a material's node program evaluated at given points (what the Blender
//! tests compare against Cycles' own evaluation of the same nodes).

use super::convert::{check_last_dim, f32_array, to_json};
use super::{guarded, to_pyerr};
use crate::scene::Material;
use crate::shader::{ShadePoint, Slot};
use glam::{Vec2, Vec3};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Evaluate the node program of `material` (a material dict with `nodes` and `inputs`) at
/// N points given by `uv` [N, 2] and optional `generated`, `object`, `normal`, `dpdu`,
/// `dpdv` [N, 3] (zero when absent; ∂p/∂u, ∂p/∂v give normal maps their tangent frame); returns {slot: float32 [N, 3]} for every slot the program drives
/// (raw values: not clamped to the BSDF's ranges; floats repeated over the 3 columns).
#[pyfunction]
/// `position`, `true_normal`, `tangent` [N, 3] and `object_info` (a dict as
/// `Scene.set_instance_info` takes, plus `location`) feed the Geometry and Object Info nodes;
/// `incoming`, `parametric` [N, 3] and `backfacing`, `pointiness`, `random_per_island` [N]
/// (backfacing: nonzero = true) the Geometry node's other outputs, `camera`, `window`
/// [N, 3] Texture Coordinate's Camera and Window (zero when absent; `incoming` is the
/// normal when absent).
#[pyo3(signature = (material, uv, generated=None, object=None, normal=None, dpdu=None, dpdv=None, position=None, true_normal=None, tangent=None, object_info=None, incoming=None, parametric=None, camera=None, window=None, backfacing=None, pointiness=None, random_per_island=None))]
#[allow(clippy::too_many_arguments)]
pub fn eval_nodes<'py>(
    py: Python<'py>,
    material: &Bound<'py, PyAny>,
    uv: &Bound<'py, PyAny>,
    generated: Option<&Bound<'py, PyAny>>,
    object: Option<&Bound<'py, PyAny>>,
    normal: Option<&Bound<'py, PyAny>>,
    dpdu: Option<&Bound<'py, PyAny>>,
    dpdv: Option<&Bound<'py, PyAny>>,
    position: Option<&Bound<'py, PyAny>>,
    true_normal: Option<&Bound<'py, PyAny>>,
    tangent: Option<&Bound<'py, PyAny>>,
    object_info: Option<&Bound<'py, PyAny>>,
    incoming: Option<&Bound<'py, PyAny>>,
    parametric: Option<&Bound<'py, PyAny>>,
    camera: Option<&Bound<'py, PyAny>>,
    window: Option<&Bound<'py, PyAny>>,
    backfacing: Option<&Bound<'py, PyAny>>,
    pointiness: Option<&Bound<'py, PyAny>>,
    random_per_island: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let v = to_json(material, "material")?;
    let (uv, shape) = f32_array(py, uv, "uv")?;
    check_last_dim(&shape, &[&[2]], "uv")?;
    let n = uv.len() / 2;
    // an optional per-point input of `dim` floats ([N, 3] or [N]), zero when absent
    let points = |a: Option<&Bound<'py, PyAny>>, what: &str, dim: usize| -> PyResult<Vec<f32>> {
        match a {
            None => Ok(vec![0.0; dim * n]),
            Some(a) => {
                let (x, s) = f32_array(py, a, what)?;
                if dim == 3 {
                    check_last_dim(&s, &[&[3]], what)?;
                }
                if x.len() != dim * n {
                    return Err(pyo3::exceptions::PyValueError::new_err(format!(
                        "{what}: {} points, uv has {n}",
                        x.len() / dim
                    )));
                }
                Ok(x)
            }
        }
    };
    let vec3 = |a, what| points(a, what, 3);
    let (g, o, nn) = (
        vec3(generated, "generated")?,
        vec3(object, "object")?,
        vec3(normal, "normal")?,
    );
    let (du, dv) = (vec3(dpdu, "dpdu")?, vec3(dpdv, "dpdv")?);
    let (pw, ng, tg) = (
        vec3(position, "position")?,
        vec3(true_normal, "true_normal")?,
        vec3(tangent, "tangent")?,
    );
    let (inc, par, cam, win) = (
        // toward the viewer: the normal when not given (as for surfels)
        match incoming {
            Some(_) => vec3(incoming, "incoming")?,
            None => nn.clone(),
        },
        vec3(parametric, "parametric")?,
        vec3(camera, "camera")?,
        vec3(window, "window")?,
    );
    let (back, point, island) = (
        points(backfacing, "backfacing", 1)?,
        points(pointiness, "pointiness", 1)?,
        points(random_per_island, "random_per_island", 1)?,
    );
    let info = match object_info {
        Some(d) => Some(to_json(d, "object_info")?),
        None => None,
    };
    let out = guarded("eval_nodes", || {
        let m = Material::from_dict("eval_nodes", &v).map_err(to_pyerr)?;
        let Some(p) = m.program else {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "material: has no node program ('nodes' and 'inputs')",
            ));
        };
        let at = |x: &[f32], i: usize| Vec3::new(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
        let oi = match &info {
            Some(v) => object_info_of(v).map_err(to_pyerr)?,
            None => Default::default(),
        };
        let mut cols: Vec<(Slot, Vec<f32>)> = Slot::ALL
            .iter()
            .filter(|s| p.program.has(**s))
            .map(|s| (*s, Vec::with_capacity(3 * n)))
            .collect();
        for i in 0..n {
            let sp = ShadePoint {
                uv: Vec2::new(uv[2 * i], uv[2 * i + 1]),
                generated: at(&g, i),
                object: at(&o, i),
                normal: at(&nn, i),
                dpdu: at(&du, i),
                dpdv: at(&dv, i),
                dodu: at(&du, i),
                dodv: at(&dv, i),
                position: at(&pw, i),
                true_normal: at(&ng, i),
                tangent: at(&tg, i),
                object_info: oi,
                incoming: at(&inc, i),
                parametric: at(&par, i),
                camera: at(&cam, i),
                window: at(&win, i),
                backfacing: back[i] != 0.0,
                pointiness: point[i],
                random_per_island: island[i],
                ..Default::default()
            };
            let r = p.program.eval(&sp, &[]);
            for (s, c) in cols.iter_mut() {
                c.extend_from_slice(&r[*s as usize].to_array());
            }
        }
        Ok(cols)
    })?;
    let d = PyDict::new(py);
    for (s, c) in out {
        let a = PyArray1::from_vec(py, c).reshape([n, 3])?;
        d.set_item(s.name(), a)?;
    }
    Ok(d)
}

/// An `object_info` dict: `Scene.set_instance_info`'s keys plus `location`.
fn object_info_of(
    v: &serde_json::Value,
) -> crate::Result<crate::shader::nodes::object_info::ObjectInfo> {
    let mut v = v.clone();
    let loc = v.as_object_mut().and_then(|m| m.remove("location"));
    let mut info = crate::scene::object_info::info_from_dict("eval_nodes object_info", &v)?;
    if let Some(l) = loc {
        let a: Vec<f32> = serde_json::from_value(l)
            .map_err(|_| crate::invalid!("object_info: 'location' must be [x, y, z]"))?;
        if a.len() != 3 {
            return Err(crate::invalid!("object_info: 'location' must be [x, y, z]"));
        }
        info.location = Vec3::new(a[0], a[1], a[2]);
    }
    Ok(info)
}
