//! Shader mixes: the material types `mix` (Blender's Mix Shader), `add` (Add Shader) and
//! `transparent` (Transparent BSDF).
//!
//! ```json
//! {"type": "mix", "fac": 0.3, "shaders": [{"type": "diffuse"}, {"type": "conductor"}]}
//! {"type": "mix", "shaders": [A, B], "nodes": [...], "inputs": {"fac": [3, "fac"]}}
//! {"type": "add", "shaders": [A, B]}
//! ```
//! `shaders` are material dicts of any type, mixes included (nested mixes flatten into one
//! [`crate::bsdf::Mix`]); a mix is (1 − fac)·A + fac·B, fac clamped to [0, 1] as Cycles
//! does; an add is A + B (not clamped: it may reflect more than it receives, as in Cycles).
//! A `transparent` leaf lets rays pass: its weight w in the mix makes the material a
//! cut-out of coverage 1 − w (stochastic, as `alpha`), the other leaves scaled by 1 / (1 − w)
//! where the ray stops, so the expected result is the mix. In a mix that emits (an emitter
//! stays opaque: light sampling knows nothing of coverage) the transparent share is instead
//! a delta leaf passing rays straight through, as Cycles' transparent closure: the emission
//! weighed by the rest, the surface's BSDF by the rest, the background by the share. Emission of the leaves is mixed
//! with the same weights; under a per-hit factor (or a leaf with per-point emission) the
//! mix emits per point ([`Closure::emission_at`], [`super::emission`]).
//!
//! A leaf whose program drives its `normal` (a Normal Map / Bump on one shader of the mix)
//! keeps that normal for itself: at a hit it is corrected for the view as a material's own
//! normal is ([`crate::shader::valid_normal`], with the leaf's validity), turned toward the
//! geometric normal's side and given to [`crate::bsdf::Mix::build_framed`] in the hit's
//! shading frame, so the leaf is evaluated about it while the other leaves keep the hit's
//! normal (every Cycles closure has its own N).

use super::Material;
use super::dict::Dict;
use crate::bsdf::{Bsdf, Dielectric, Frame, Ggx, Mix};
use crate::shader::{Program, ShadePoint, Slot};
use crate::texture::Texture;
use crate::{Result, invalid};
use glam::Vec3;
use serde_json::Value;
use std::sync::Arc;

/// Keys of a `mix` / `add` material.
pub const MIX_KEYS: &[&str] = &["type", "shaders", "fac", "nodes", "inputs"];
/// Keys of a `transparent` material.
pub const TRANSPARENT_KEYS: &[&str] = &["type"];

/// How a closure combines its two shaders.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Mix,
    Add,
    Transparent,
}

/// A mix / add of two materials, or a transparent leaf.
#[derive(Clone, Debug)]
pub struct Closure {
    pub kind: Kind,
    pub children: Vec<Material>,
    /// The constant factor (mix).
    pub fac: f32,
    /// A program driving `fac` per hit.
    pub program: Option<Program>,
    /// Some leaf (at any depth) has a program that drives its own normal.
    pub leaf_normals: bool,
    /// Some leaf (at any depth) has a program that reads Geometry / Object Info outputs
    /// (the shade point then computes them for the mix).
    pub leaf_geometry: bool,
    /// Some leaf emits (constant or per point): a transparent share is then a pass-through
    /// leaf, not cut-out coverage.
    pub emits: bool,
}

impl Kind {
    pub fn of(ty: &str) -> Option<Kind> {
        match ty {
            "mix" => Some(Kind::Mix),
            "add" => Some(Kind::Add),
            "transparent" => Some(Kind::Transparent),
            _ => None,
        }
    }
}

/// A leaf's weight in the flattened mix: BSDF leaves and the transparent share.
struct Weights {
    parts: Vec<(f32, Bsdf, Option<Vec3>)>,
    transparent: f32,
}

impl Closure {
    /// Does the closure change per hit (a driven factor, or a child with a program or texture)?
    pub fn is_dynamic(&self) -> bool {
        self.program.is_some() || self.children.iter().any(|c| !c.is_static())
    }

    /// The two weights at factor `fac`.
    fn weights(&self, fac: f32) -> [f32; 2] {
        match self.kind {
            Kind::Mix => {
                let f = if fac.is_finite() {
                    fac.clamp(0.0, 1.0)
                } else {
                    0.0
                };
                [1.0 - f, f]
            }
            Kind::Add | Kind::Transparent => [1.0, 1.0],
        }
    }

    /// The factor at `sp` (the constant without a program).
    fn fac_at(&self, sp: Option<&ShadePoint>, textures: &[Arc<Texture>]) -> f32 {
        match (&self.program, sp) {
            (Some(p), Some(sp)) => p.eval(sp, textures)[Slot::Fac as usize].x,
            _ => self.fac,
        }
    }

    /// Flatten into weighted leaves: `leaf` gives a child's own BSDF (static, or at the hit).
    fn collect(
        &self,
        w: f32,
        sp: Option<&ShadePoint>,
        textures: &[Arc<Texture>],
        leaf: &dyn Fn(&Material) -> Bsdf,
        out: &mut Weights,
    ) {
        if self.kind == Kind::Transparent {
            out.transparent += w;
            return;
        }
        let ws = self.weights(self.fac_at(sp, textures));
        for (c, wc) in self.children.iter().zip(ws) {
            let wc = w * wc;
            if !(wc > 0.0) {
                continue;
            }
            match &c.closure {
                Some(cl) => cl.collect(wc, sp, textures, leaf, out),
                None => {
                    let n = sp.and_then(|sp| leaf_normal(c, sp, textures));
                    out.parts.push((wc, leaf(c), n))
                }
            }
        }
    }

    /// (BSDF where the ray stops, coverage): the leaves scaled by 1 / coverage.
    fn resolve(
        &self,
        sp: Option<&ShadePoint>,
        textures: &[Arc<Texture>],
        leaf: &dyn Fn(&Material) -> Bsdf,
    ) -> (Bsdf, f32) {
        let mut w = Weights {
            parts: Vec::new(),
            transparent: 0.0,
        };
        self.collect(1.0, sp, textures, leaf, &mut w);
        if self.emits && w.transparent > 0.0 {
            // an emitter stays opaque (its light sampling knows nothing of coverage): its
            // transparent share lets rays straight through as a delta leaf instead, as
            // Cycles' transparent closure does, beside its emission weighed by the rest
            let mut parts = w.parts;
            parts.push((w.transparent, pass_through(), None));
            return (Mix::build_framed(parts), 1.0);
        }
        let coverage = (1.0 - w.transparent).clamp(0.0, 1.0);
        let scale = if coverage > 0.0 { 1.0 / coverage } else { 0.0 };
        let parts = w.parts.into_iter().map(|(x, b, n)| (x * scale, b, n));
        (Mix::build_framed(parts), coverage)
    }

    /// The static BSDF and coverage (a driven factor taken at its constant value).
    pub fn static_bsdf(&self) -> (Bsdf, f32) {
        self.resolve(None, &[], &|m| m.bsdf.clone())
    }

    /// The BSDF at a hit; `leaf` gives a child's BSDF there.
    pub fn bsdf_at(
        &self,
        sp: &ShadePoint,
        textures: &[Arc<Texture>],
        leaf: &dyn Fn(&Material) -> Bsdf,
    ) -> Bsdf {
        self.resolve(Some(sp), textures, leaf).0
    }

    /// The coverage at a hit.
    pub fn coverage_at(&self, sp: &ShadePoint, textures: &[Arc<Texture>]) -> f32 {
        (1.0 - self.transparent_share(Some(sp), textures, 1.0)).clamp(0.0, 1.0)
    }

    fn transparent_share(&self, sp: Option<&ShadePoint>, textures: &[Arc<Texture>], w: f32) -> f32 {
        if self.kind == Kind::Transparent {
            return w;
        }
        let ws = self.weights(self.fac_at(sp, textures));
        self.children
            .iter()
            .zip(ws)
            .filter_map(|(c, wc)| {
                c.closure
                    .as_ref()
                    .map(|cl| cl.transparent_share(sp, textures, w * wc))
            })
            .sum()
    }

    /// Whether some leaf is transparent.
    pub fn has_transparent(&self) -> bool {
        self.kind == Kind::Transparent
            || self
                .children
                .iter()
                .any(|c| c.closure.as_ref().is_some_and(|cl| cl.has_transparent()))
    }

    /// Whether the mixed emission changes per point: a per-hit factor over an emissive leaf,
    /// or a leaf whose own emission a program drives.
    pub fn has_shaded_emission(&self) -> bool {
        self.children.iter().any(|c| c.has_shaded_emission())
            || (self.program.is_some() && self.children.iter().any(|c| c.is_emissive()))
    }

    /// The mixed emission at `sp`: each leaf's emission there times its weight at the
    /// factor there (Cycles weighs the emission closure as any other).
    pub fn emission_at(&self, sp: &ShadePoint, textures: &[Arc<Texture>]) -> Vec3 {
        let ws = self.weights(self.fac_at(Some(sp), textures));
        self.children
            .iter()
            .zip(ws)
            .filter(|(_, w)| *w > 0.0)
            .map(|(c, w)| w * c.emission_at(sp, textures))
            .fold(Vec3::ZERO, |a, x| a + x)
    }

    /// The mixed emission (constant weights).
    fn emission(&self) -> Vec3 {
        let ws = self.weights(self.fac);
        self.children
            .iter()
            .zip(ws)
            .map(|(c, w)| w * c.emission)
            .fold(Vec3::ZERO, |a, x| a + x)
    }
}

/// Leaf `c`'s own shading normal at `sp`, in the hit's shading frame (None: its program
/// drives no normal, or the shade point has no geometric normal). The hit's normal is the
/// one the intersection gives a mix: the interpolated normal on the geometric side.
fn leaf_normal(c: &Material, sp: &ShadePoint, textures: &[Arc<Texture>]) -> Option<Vec3> {
    let prog = c.program.as_ref()?;
    let n = prog.normal(sp, textures)?;
    let ng = sp.true_normal;
    if ng == Vec3::ZERO {
        return None;
    }
    let ns = if sp.normal.is_finite() && sp.normal != Vec3::ZERO {
        if sp.normal.dot(ng) < 0.0 {
            -sp.normal
        } else {
            sp.normal
        }
    } else {
        ng
    };
    let n = crate::shader::valid_normal(ng, sp.incoming, n, prog.validity());
    let n = if n.dot(ng) < 0.0 { -n } else { n };
    Frame::from_normal(ns).to_local(n).try_normalize()
}

/// What a transparent share of an emitter becomes: a straight pass-through (a smooth,
/// thin-walled interface of index 1 and white tint: transmittance 1 along −wo, nothing
/// reflected).
fn pass_through() -> Bsdf {
    Bsdf::Dielectric(Dielectric::new(
        1.0,
        Ggx::from_roughness(0.0, 0.0),
        true,
        crate::Rgb::ONE,
    ))
}

/// Whether a leaf of `children` (at any depth) has a program that drives its normal.
fn any_leaf_normal(children: &[Material]) -> bool {
    children.iter().any(|c| match &c.closure {
        Some(cl) => cl.leaf_normals,
        None => c
            .program
            .as_ref()
            .is_some_and(|p| p.program.has(Slot::Normal)),
    })
}

/// Whether a leaf of `children` (at any depth) has a program that reads Geometry outputs.
fn any_leaf_geometry(children: &[Material]) -> bool {
    children.iter().any(|c| match &c.closure {
        Some(cl) => cl.leaf_geometry,
        None => c
            .program
            .as_ref()
            .is_some_and(|p| p.program.reads_geometry()),
    })
}

/// A `mix`, `add` or `transparent` material.
pub fn from_dict(name: &str, v: &Value, kind: Kind) -> Result<Material> {
    let what = format!("material \"{name}\"");
    let keys = if kind == Kind::Transparent {
        TRANSPARENT_KEYS
    } else {
        MIX_KEYS
    };
    if let Some(map) = v.as_object() {
        for k in map.keys() {
            if !keys.contains(&k.as_str()) {
                return Err(invalid!(
                    "{what}: key '{k}' does not apply to a {} material (valid keys: {})",
                    v.get("type").and_then(Value::as_str).unwrap_or("?"),
                    keys.join(", ")
                ));
            }
        }
    }
    let d = Dict::new(what.clone(), v, keys)?;
    let mut children = Vec::new();
    if kind != Kind::Transparent {
        let Some(list) = v.get("shaders").and_then(Value::as_array) else {
            return Err(d.err("shaders", "must be a list of two material dicts"));
        };
        if list.len() != 2 {
            return Err(d.err(
                "shaders",
                &format!("must be a list of two material dicts, got {}", list.len()),
            ));
        }
        for (i, c) in list.iter().enumerate() {
            let m = Material::from_dict(&format!("{name}/shader {i}"), c)?;
            if m.closure.is_none() && (m.alpha < 1.0 || m.alpha_texture.is_some() || m.is_cutout())
            {
                return Err(invalid!(
                    "{what}: shader {i} has an alpha (cut-outs inside a mix are not built yet; mix with a transparent shader instead)"
                ));
            }
            children.push(m);
        }
    }
    let fac = if kind == Kind::Mix {
        d.f32_or("fac", 0.5)?
    } else {
        if v.get("fac").is_some() {
            return Err(d.err("fac", "applies to a mix material only"));
        }
        0.0
    };
    let program = match (v.get("nodes"), v.get("inputs")) {
        (None, None) => None,
        (nodes, inputs) => {
            if kind != Kind::Mix {
                return Err(invalid!(
                    "{what}: 'nodes' / 'inputs' apply to a mix material only"
                ));
            }
            let empty = Value::Array(vec![]);
            let p = Program::compile(
                &what,
                nodes.unwrap_or(&empty),
                inputs.unwrap_or(&Value::Null),
                &[Slot::Fac],
                usize::MAX,
            )?;
            p.has(Slot::Fac).then_some(p)
        }
    };
    let closure = Closure {
        kind,
        leaf_normals: any_leaf_normal(&children),
        leaf_geometry: any_leaf_geometry(&children),
        emits: children.iter().any(|c| c.is_emissive()),
        children,
        fac,
        program,
    };
    let emission = closure.emission();
    let (bsdf, alpha) = closure.static_bsdf();
    let mut m = Material::default_diffuse();
    m.name = name.to_string();
    m.bsdf = bsdf;
    m.alpha = if closure.program.is_some() {
        1.0
    } else {
        alpha
    };
    m.emission = emission;
    m.emission_two_sided = closure.children.iter().any(|c| c.emission_two_sided);
    m.closure = Some(Arc::new(closure));
    Ok(m)
}
