//! Compiling a node list into a flat program, and running it.

use super::nodes::{Default, NODE_COMMON_KEYS, Node, Params};
use super::{ShadePoint, Ty};
use crate::texture::Texture;
use crate::{Result, invalid};
use glam::Vec3;
use serde_json::Value;
use std::sync::Arc;

/// The BSDF inputs a program can drive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Slot {
    BaseColor,
    Roughness,
    Metallic,
    Alpha,
    /// The shading normal (world space).
    Normal,
    /// A Mix Shader's factor (mix materials).
    Fac,
    /// Emitted radiance, W/(m²·sr) (an Emission shader's Color × Strength).
    Emission,
}

impl Slot {
    pub const ALL: [Slot; 7] = [
        Slot::BaseColor,
        Slot::Roughness,
        Slot::Metallic,
        Slot::Alpha,
        Slot::Normal,
        Slot::Fac,
        Slot::Emission,
    ];
    pub fn name(self) -> &'static str {
        match self {
            Slot::BaseColor => "base_color",
            Slot::Roughness => "roughness",
            Slot::Metallic => "metallic",
            Slot::Alpha => "alpha",
            Slot::Normal => "normal",
            Slot::Fac => "fac",
            Slot::Emission => "emission",
        }
    }
    pub fn ty(self) -> Ty {
        match self {
            Slot::BaseColor | Slot::Emission => Ty::Color,
            Slot::Normal => Ty::Vector,
            _ => Ty::Float,
        }
    }
}

/// Where an op reads an input.
#[derive(Clone, Copy, Debug)]
enum Operand {
    Const(Vec3),
    Reg(u16),
    /// A colour register read as a float (luminance).
    Gray(u16),
    /// A vector register read as a float (mean).
    Mean(u16),
    Generated,
    Uv,
    Normal,
}

#[derive(Clone, Debug)]
struct Op {
    node: Node,
    /// First operand in `Program::operands`, and count.
    first: u32,
    count: u8,
    /// First output register, and the number of outputs.
    out: u16,
    n_out: u8,
    /// Outputs read later (bit mask).
    used: u32,
}

/// A compiled material program.
#[derive(Clone, Debug)]
pub struct Program {
    ops: Vec<Op>,
    operands: Vec<Operand>,
    registers: usize,
    slots: [Option<Operand>; Slot::ALL.len()],
    /// What it reads of a hit beyond the basics ([`Reads`]), found once at compile.
    reads: Reads,
}

/// What a program reads of a hit beyond UV, coordinates and normal.
#[derive(Clone, Copy, Debug, Default)]
struct Reads {
    /// Geometry / Object Info data, or Texture Coordinate's Camera / Window.
    geometry: bool,
    /// Geometry's Pointiness or Random Per Island (the mesh's derived attributes).
    mesh_attributes: bool,
    /// Light Path's Ray Length or depths.
    path: bool,
    /// The surface derivatives ∂p/∂u, ∂p/∂v (Normal Map, Bump).
    frame: bool,
    /// The shading normal or the view (incoming direction, back-facing).
    view: bool,
}

impl Reads {
    fn of(ops: &[Op], operands: &[Operand], slots: &[Option<Operand>]) -> Reads {
        use super::nodes::{geometry, view};
        let mut r = Reads {
            view: operands
                .iter()
                .chain(slots.iter().flatten())
                .any(|o| matches!(o, Operand::Normal)),
            ..<Reads as std::default::Default>::default()
        };
        for o in ops {
            match o.node {
                Node::Geometry => {
                    r.geometry = true;
                    r.view = true;
                    r.mesh_attributes |= o.used & geometry::GEOMETRY_MESH_BITS != 0;
                }
                Node::ObjectInfo { .. } => r.geometry = true,
                Node::TexCoord => {
                    r.geometry |= o.used & geometry::TEX_COORD_CAMERA_BITS != 0;
                    r.view |= o.used & geometry::TEX_COORD_VIEW_BITS != 0;
                }
                Node::Fresnel | Node::LayerWeight => r.view = true,
                Node::LightPath => r.path |= o.used & view::LIGHT_PATH_PATH_BITS != 0,
                Node::NormalMap { .. } | Node::Bump { .. } => {
                    r.frame = true;
                    r.view = true;
                }
                _ => {}
            }
        }
        // the Geometry outputs are filled together (the tangent reads the normal)
        r.view |= r.geometry;
        r
    }
}

/// Register-file size for the stack-allocated fast path.
const SMALL: usize = 32;
/// Most registers a program may use.
const MAX_REGISTERS: usize = 1024;
/// The UV step of a Bump node's central differences.
const BUMP_DELTA: f32 = 1e-3;
/// Most inputs of a node.
const MAX_INPUTS: usize = 10;

/// A Bump node's UV steps: Filter Width × the pixel footprint along the surface (as Cycles'
/// ray-differential offsets), or a fixed 10⁻³ in UV where the footprint is unknown.
fn bump_steps(sp: &ShadePoint, filter_width: f32) -> (f32, f32) {
    let step = |dpd: Vec3| {
        let s = sp.footprint * filter_width.max(0.0) / dpd.length();
        if s.is_finite() && s > 0.0 {
            s.min(0.25)
        } else {
            BUMP_DELTA
        }
    };
    (step(sp.dpdu), step(sp.dpdv))
}

/// A link `[node, "output"]`, if `v` is one.
fn as_link(v: &Value) -> Option<(usize, &str)> {
    let a = v.as_array()?;
    if a.len() != 2 {
        return None;
    }
    Some((a[0].as_u64()? as usize, a[1].as_str()?))
}

fn constant(what: &str, key: &str, v: &Value) -> Result<Vec3> {
    let bad = || {
        invalid!("{what}: input '{key}' must be a number, [x, y, z] or a link [node, \"output\"]")
    };
    let c = match v {
        Value::Number(n) => Vec3::splat(n.as_f64().ok_or_else(bad)? as f32),
        Value::Bool(b) => Vec3::splat(*b as u8 as f32),
        Value::Array(a) if a.len() == 3 || a.len() == 4 => {
            let x: Vec<f32> = a
                .iter()
                .map(|x| x.as_f64().map(|x| x as f32))
                .collect::<Option<_>>()
                .ok_or_else(bad)?;
            Vec3::new(x[0], x[1], x[2])
        }
        _ => return Err(bad()),
    };
    if !c.is_finite() {
        return Err(invalid!("{what}: input '{key}' is not finite"));
    }
    Ok(c)
}

/// A parsed node before register allocation: a constant (Value / RGB) or an op.
enum Parsed {
    Const(Vec3),
    Op(Node, Vec<Option<Value>>),
}

impl Program {
    /// Compile `nodes` (a list of node dicts) and `inputs` (slot name → constant or link)
    /// of the material `what` (for errors); `slots` are the inputs this material type has.
    pub fn compile(
        what: &str,
        nodes: &Value,
        inputs: &Value,
        slots: &[Slot],
        n_textures: usize,
    ) -> Result<Program> {
        let list = nodes
            .as_array()
            .ok_or_else(|| invalid!("{what}: 'nodes' must be a list of node dicts"))?;
        let mut parsed = Vec::with_capacity(list.len());
        for (k, n) in list.iter().enumerate() {
            let obj = n
                .as_object()
                .ok_or_else(|| invalid!("{what}: node {k} must be a dict"))?;
            let ty = obj
                .get("type")
                .and_then(Value::as_str)
                .ok_or_else(|| invalid!("{what}: node {k} needs a 'type' (a string)"))?;
            let label = match obj.get("name").and_then(Value::as_str) {
                Some(name) => format!("{what}: node {k} ({ty} \"{name}\")"),
                None => format!("{what}: node {k} ({ty})"),
            };
            let p = Params { what: &label, v: n };
            let (node, keys): (Option<Node>, &[&str]) = match ty {
                "value" | "rgb" => (None, &["value"]),
                _ => {
                    let (node, keys) = Node::parse(ty, &p, n_textures)?;
                    (Some(node), keys)
                }
            };
            for key in obj.keys() {
                if !NODE_COMMON_KEYS.contains(&key.as_str()) && !keys.contains(&key.as_str()) {
                    return Err(invalid!("{label}: unknown key '{key}'"));
                }
            }
            let ins = obj.get("inputs").unwrap_or(&Value::Null);
            let ins_map = match ins {
                Value::Null => serde_json::Map::new(),
                Value::Object(m) => m.clone(),
                _ => return Err(invalid!("{label}: 'inputs' must be a dict")),
            };
            parsed.push(match node {
                None => {
                    if !ins_map.is_empty() {
                        return Err(invalid!("{label}: has no inputs"));
                    }
                    let v = obj
                        .get("value")
                        .ok_or_else(|| invalid!("{label}: needs 'value'"))?;
                    Parsed::Const(constant(&label, "value", v)?)
                }
                Some(node) => {
                    let spec = node.inputs();
                    for key in ins_map.keys() {
                        if !spec.iter().any(|s| s.name == key) {
                            let names: Vec<&str> = spec.iter().map(|s| s.name).collect();
                            return Err(invalid!(
                                "{label}: '{key}' is not an input (inputs: {})",
                                names.join(", ")
                            ));
                        }
                    }
                    let vals = spec.iter().map(|s| ins_map.get(s.name).cloned()).collect();
                    Parsed::Op(node, vals)
                }
            });
        }
        // which outputs are read: from the slots backwards through the links
        let out_index = |k: usize, name: &str, label: &str| -> Result<(usize, Ty)> {
            match parsed.get(k) {
                None => Err(invalid!("{label}: links to node {k}, which does not exist")),
                Some(Parsed::Const(_)) => Ok((0, Ty::Color)),
                Some(Parsed::Op(node, _)) => node
                    .outputs()
                    .iter()
                    .position(|(n, _)| n.split('|').any(|a| a == name))
                    .map(|i| (i, node.outputs()[i].1))
                    .ok_or_else(|| {
                        let names: Vec<&str> = node.outputs().iter().map(|o| o.0).collect();
                        invalid!(
                            "{label}: node {k} has no output '{name}' (outputs: {})",
                            names.join(", ")
                        )
                    }),
            }
        };
        let slot_map = match inputs {
            Value::Object(m) => m.clone(),
            Value::Null => serde_json::Map::new(),
            _ => return Err(invalid!("{what}: 'inputs' must be a dict")),
        };
        for key in slot_map.keys() {
            if !slots.iter().any(|s| s.name() == key) {
                let names: Vec<&str> = slots.iter().map(|s| s.name()).collect();
                return Err(invalid!(
                    "{what}: 'inputs' key '{key}' is not a program input of this material (one of: {})",
                    names.join(", ")
                ));
            }
        }
        let mut used = vec![0u32; parsed.len()];
        for v in slot_map.values() {
            if let Some((k, name)) = as_link(v) {
                let (o, _) = out_index(k, name, what)?;
                used[k] |= 1 << o;
            }
        }
        for k in (0..parsed.len()).rev() {
            if used[k] == 0 {
                continue;
            }
            if let Parsed::Op(_, vals) = &parsed[k] {
                for v in vals.iter().flatten() {
                    if let Some((j, name)) = as_link(v) {
                        if j >= k {
                            return Err(invalid!(
                                "{what}: node {k} links to node {j}: a link must point to an earlier node"
                            ));
                        }
                        let (o, _) = out_index(j, name, what)?;
                        used[j] |= 1 << o;
                    }
                }
            }
        }
        // registers for the outputs of live ops; emit in order
        let mut base = vec![0u16; parsed.len()];
        let mut registers = 0usize;
        let mut ops = Vec::new();
        let mut operands = Vec::new();
        let resolve =
            |v: &Value, want: Ty, label: &str, key: &str, base: &[u16]| -> Result<Operand> {
                match as_link(v) {
                    Some((j, name)) => {
                        let (o, ty) = out_index(j, name, label)?;
                        Ok(match &parsed[j] {
                            Parsed::Const(c) => Operand::Const(match want {
                                Ty::Float if c.x == c.y && c.y == c.z => Vec3::splat(c.x),
                                Ty::Float => {
                                    Vec3::splat(0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z)
                                }
                                _ => *c,
                            }),
                            Parsed::Op(..) => {
                                let r = base[j] + o as u16;
                                match (ty, want) {
                                    (Ty::Color, Ty::Float) => Operand::Gray(r),
                                    (Ty::Vector, Ty::Float) => Operand::Mean(r),
                                    _ => Operand::Reg(r),
                                }
                            }
                        })
                    }
                    None => {
                        let c = constant(label, key, v)?;
                        Ok(Operand::Const(match want {
                            Ty::Float => Vec3::splat(c.x),
                            _ => c,
                        }))
                    }
                }
            };
        for k in 0..parsed.len() {
            let Parsed::Op(node, vals) = &parsed[k] else {
                continue;
            };
            if used[k] == 0 {
                continue;
            }
            base[k] = registers as u16;
            registers += node.outputs().len();
            if registers > MAX_REGISTERS {
                return Err(invalid!("{what}: the node program is too large"));
            }
            let label = format!("{what}: node {k}");
            let first = operands.len() as u32;
            let spec = node.inputs();
            debug_assert!(spec.len() <= MAX_INPUTS);
            for (s, v) in spec.iter().zip(vals) {
                operands.push(match v {
                    Some(v) => resolve(v, s.ty, &label, s.name, &base)?,
                    None => match s.default {
                        Default::Const(c) => Operand::Const(c),
                        Default::Generated => Operand::Generated,
                        Default::Uv => Operand::Uv,
                        Default::Normal => Operand::Normal,
                    },
                });
            }
            ops.push(Op {
                node: node.clone(),
                first,
                count: spec.len() as u8,
                out: base[k],
                n_out: node.outputs().len() as u8,
                used: used[k],
            });
        }
        let mut slots_out = [None; Slot::ALL.len()];
        for (i, s) in Slot::ALL.iter().enumerate() {
            if let Some(v) = slot_map.get(s.name()) {
                slots_out[i] = Some(resolve(v, s.ty(), what, s.name(), &base)?);
            }
        }
        Ok(Program {
            reads: Reads::of(&ops, &operands, &slots_out),
            ops,
            operands,
            registers,
            slots: slots_out,
        })
    }

    /// The texture ids its image nodes read.
    pub fn textures(&self) -> impl Iterator<Item = usize> + '_ {
        self.ops.iter().filter_map(|o| match o.node {
            Node::Image { texture } => Some(texture),
            _ => None,
        })
    }

    /// Whether it reads the Geometry / Object Info data of a hit (world position, true
    /// normal, tangent, object data), which the renderer then fills in.
    pub fn reads_geometry(&self) -> bool {
        self.reads.geometry
    }

    /// Whether it reads the surface derivatives (a normal map or bump: their tangent
    /// frame and steps).
    pub fn reads_frame(&self) -> bool {
        self.reads.frame
    }

    /// Whether it reads the shading normal or the view (incoming direction, back-facing).
    pub fn reads_view(&self) -> bool {
        self.reads.view
    }

    /// Whether it reads Geometry's Pointiness or Random Per Island.
    pub fn reads_mesh_attributes(&self) -> bool {
        self.reads.mesh_attributes
    }

    /// Whether it reads Light Path's Ray Length or depths (then it is evaluated per path
    /// vertex where a method knows them, [`crate::world::RenderScene::bsdf_ref_on_path`]).
    pub fn reads_path(&self) -> bool {
        self.reads.path
    }

    /// Whether the program drives `slot`.
    pub fn has(&self, slot: Slot) -> bool {
        self.slots[slot as usize].is_some()
    }

    /// The value of `slot` when it is a constant (the same at every point), else None.
    pub fn slot_constant(&self, slot: Slot) -> Option<Vec3> {
        match self.slots[slot as usize] {
            Some(Operand::Const(c)) => Some(c),
            _ => None,
        }
    }

    /// Stop driving `slot` (its constant moved elsewhere).
    pub fn clear(&mut self, slot: Slot) {
        self.slots[slot as usize] = None;
    }

    /// Number of ops (after dead-node removal).
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// Run the program at `sp`: the value of every slot (unset slots are zero; floats in `.x`).
    pub fn eval(&self, sp: &ShadePoint, textures: &[Arc<Texture>]) -> [Vec3; Slot::ALL.len()] {
        if self.registers <= SMALL {
            let mut regs = [Vec3::ZERO; SMALL];
            self.run(sp, textures, &mut regs)
        } else {
            let mut regs = vec![Vec3::ZERO; self.registers];
            self.run(sp, textures, &mut regs)
        }
    }

    #[inline]
    fn load(op: Operand, regs: &[Vec3], sp: &ShadePoint) -> Vec3 {
        match op {
            Operand::Const(c) => c,
            Operand::Reg(r) => regs[r as usize],
            Operand::Gray(r) => {
                let c = regs[r as usize];
                Vec3::splat(0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z)
            }
            Operand::Mean(r) => Vec3::splat(regs[r as usize].element_sum() / 3.0),
            Operand::Generated => sp.generated,
            Operand::Uv => sp.uv.extend(0.0),
            Operand::Normal => sp.normal,
        }
    }

    fn run(
        &self,
        sp: &ShadePoint,
        textures: &[Arc<Texture>],
        regs: &mut [Vec3],
    ) -> [Vec3; Slot::ALL.len()] {
        self.run_ops(self.ops.len(), sp, textures, regs);
        self.slots
            .map(|s| s.map_or(Vec3::ZERO, |o| Self::load(o, regs, sp)))
    }

    /// The height a Bump op (op `k`, height operand `h`) reads at `sp` shifted by (du, dv):
    /// the ops before it run again at the shifted point.
    fn height_at(
        &self,
        k: usize,
        h: Operand,
        sp: &ShadePoint,
        du: f32,
        dv: f32,
        textures: &[Arc<Texture>],
    ) -> f32 {
        let q = sp.shifted(du, dv);
        let mut regs = vec![Vec3::ZERO; self.registers];
        self.run_ops(k, &q, textures, &mut regs);
        Self::load(h, &regs, &q).x
    }

    /// Run ops[..end] at `sp`.
    fn run_ops(&self, end: usize, sp: &ShadePoint, textures: &[Arc<Texture>], regs: &mut [Vec3]) {
        let mut x = [Vec3::ZERO; MAX_INPUTS];
        for (k, op) in self.ops[..end].iter().enumerate() {
            if let Node::Bump { invert } = op.node {
                let ins = &self.operands[op.first as usize..op.first as usize + op.count as usize];
                for (xi, o) in x.iter_mut().zip(ins) {
                    *xi = Self::load(*o, regs, sp);
                }
                let h = ins[2];
                let linked = !matches!(h, Operand::Const(_));
                let n = if linked {
                    let (du, dv) = bump_steps(sp, x[4].x);
                    let dhdu = (self.height_at(k, h, sp, du, 0.0, textures)
                        - self.height_at(k, h, sp, -du, 0.0, textures))
                        / (2.0 * du);
                    let dhdv = (self.height_at(k, h, sp, 0.0, dv, textures)
                        - self.height_at(k, h, sp, 0.0, -dv, textures))
                        / (2.0 * dv);
                    super::nodes::normal::bump(x[0].x, x[1].x, invert, dhdu, dhdv, x[3], sp)
                } else {
                    x[3]
                };
                regs[op.out as usize] = n;
                continue;
            }
            let ins = &self.operands[op.first as usize..op.first as usize + op.count as usize];
            for (xi, o) in x.iter_mut().zip(ins) {
                *xi = Self::load(*o, regs, sp);
            }
            let n = op.n_out as usize;
            let out = op.out as usize;
            let (_, rest) = regs.split_at_mut(out);
            op.node
                .eval(&x[..ins.len()], sp, textures, op.used, &mut rest[..n]);
        }
    }
}
