//! The micro-raster of one shading point: a hemicube in the shading frame
//! (local z = the normal), the top face `res`×`res` over z = 1 and four
//! half side faces `res`×`res/2` over x = ±1, y = ±1 (z ≥ 0). Each pixel
//! knows its exact solid angle and its exact cosine-weighted solid angle
//! ∫ cos θ dω (closed forms over the rectangle on the face plane), so
//! Σ Ω = 2π and Σ Ω cos = π; a pixel holds coverage-weighted radiance and
//! its coverage, clamped at 1, in depth layers (see [`Raster`]).

use glam::Vec3;

/// The five faces of the hemicube.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Face {
    Top,
    PosX,
    NegX,
    PosY,
    NegY,
}

pub const FACES: [Face; 5] = [Face::Top, Face::PosX, Face::NegX, Face::PosY, Face::NegY];

/// Solid angle of the rectangle [u0,u1]×[v0,v1] on a plane at unit distance.
pub fn rect_solid_angle(u0: f64, u1: f64, v0: f64, v1: f64) -> f64 {
    let f = |u: f64, v: f64| (u * v / (1.0 + u * u + v * v).sqrt()).atan();
    f(u1, v1) - f(u0, v1) - f(u1, v0) + f(u0, v0)
}

/// ∫ cos θ dω over the rectangle [u0,u1]×[v0,v1] of `face` (θ from local +z).
pub fn rect_cosine(face: Face, u0: f64, u1: f64, v0: f64, v1: f64) -> f64 {
    let f = |u: f64, v: f64| match face {
        // ∫∫ (1+u²+v²)^−2
        Face::Top => {
            let (a, b) = ((1.0 + u * u).sqrt(), (1.0 + v * v).sqrt());
            0.5 * (u / a * (v / a).atan() + v / b * (u / b).atan())
        }
        // ∫∫ v (1+u²+v²)^−2, v the height above the tangent plane
        _ => {
            let b = (1.0 + v * v).sqrt();
            -(u / b).atan() / (2.0 * b)
        }
    };
    f(u1, v1) - f(u0, v1) - f(u1, v0) + f(u0, v0)
}

/// Pixel geometry of a hemicube of resolution `res` (even).
#[derive(Clone, Debug)]
pub struct Layout {
    pub res: usize,
    /// Per pixel: unit direction of its centre (local frame), solid angle, cosine weight.
    pub dir: Vec<Vec3>,
    pub solid_angle: Vec<f32>,
    pub cosine: Vec<f32>,
}

impl Layout {
    pub fn new(res: usize) -> Layout {
        let res = res.max(2).div_ceil(2) * 2;
        let mut l = Layout {
            res,
            dir: Vec::new(),
            solid_angle: Vec::new(),
            cosine: Vec::new(),
        };
        let step = 2.0 / res as f64;
        for face in FACES {
            let (nu, nv, v_lo) = face_size(face, res);
            for j in 0..nv {
                for i in 0..nu {
                    let (u0, v0) = (-1.0 + i as f64 * step, v_lo + j as f64 * step);
                    let (u1, v1) = (u0 + step, v0 + step);
                    let (uc, vc) = (0.5 * (u0 + u1) as f32, 0.5 * (v0 + v1) as f32);
                    l.dir.push(face_dir(face, uc, vc).normalize());
                    l.solid_angle.push(rect_solid_angle(u0, u1, v0, v1) as f32);
                    l.cosine.push(rect_cosine(face, u0, u1, v0, v1) as f32);
                }
            }
        }
        l
    }

    pub fn len(&self) -> usize {
        self.dir.len()
    }

    pub fn is_empty(&self) -> bool {
        self.dir.is_empty()
    }

    /// Every pixel as (face, column i, row j, the face's columns, its rows, index).
    pub fn pixels(&self) -> impl Iterator<Item = (Face, usize, usize, usize, usize, usize)> + '_ {
        FACES.into_iter().flat_map(move |face| {
            let (nu, nv, _) = face_size(face, self.res);
            let base = self.face_start(face);
            (0..nv).flat_map(move |j| (0..nu).map(move |i| (face, i, j, nu, nv, base + j * nu + i)))
        })
    }

    /// First pixel index of `face`.
    pub fn face_start(&self, face: Face) -> usize {
        let r = self.res;
        match face {
            Face::Top => 0,
            Face::PosX => r * r,
            Face::NegX => r * r + r * r / 2,
            Face::PosY => r * r + r * r,
            Face::NegY => r * r + 3 * r * r / 2,
        }
    }
}

/// (columns, rows, lowest v) of a face.
pub fn face_size(face: Face, res: usize) -> (usize, usize, f64) {
    match face {
        Face::Top => (res, res, -1.0),
        _ => (res, res / 2, 0.0),
    }
}

/// The point (u, v) of a face's plane as a local direction (not normalised).
fn face_dir(face: Face, u: f32, v: f32) -> Vec3 {
    match face {
        Face::Top => Vec3::new(u, v, 1.0),
        Face::PosX => Vec3::new(1.0, u, v),
        Face::NegX => Vec3::new(-1.0, u, v),
        Face::PosY => Vec3::new(u, 1.0, v),
        Face::NegY => Vec3::new(u, -1.0, v),
    }
}

/// The face a local direction (z ≥ 0) falls on and its (u, v) there.
#[inline]
pub fn face_of(w: Vec3) -> (Face, f32, f32) {
    let (ax, ay) = (w.x.abs(), w.y.abs());
    if w.z >= ax && w.z >= ay {
        (Face::Top, w.x / w.z, w.y / w.z)
    } else if ax >= ay {
        let f = if w.x > 0.0 { Face::PosX } else { Face::NegX };
        (f, w.y / ax, w.z / ax)
    } else {
        let f = if w.y > 0.0 { Face::PosY } else { Face::NegY };
        (f, w.x / ay, w.z / ay)
    }
}

/// Splats are drawn with this many times their solid angle (side × √2): a surface's
/// splats then overlap and saturate the pixels they cover, and a pixel's value is the
/// coverage-weighted mean of its nearest layer, so the overlap is not counted twice.
pub const SPLAT_AREA: f32 = 2.0;

/// Where a fragment's element lies: its distance, a point and the normal of its plane
/// (any frame, the same for all fragments of a raster), and its thickness.
#[derive(Clone, Copy, Debug)]
pub struct Depth {
    pub z: f32,
    pub x: Vec3,
    pub n: Vec3,
    pub thickness: f32,
}

impl Depth {
    /// Do `self` and `o` lie on one surface (within each other's plane ± their thicknesses,
    /// normals within 60°)?
    #[inline]
    pub fn same_surface(&self, o: &Depth) -> bool {
        let off = (o.x - self.x).dot(self.n).abs();
        o.n.dot(self.n) > 0.5 && off <= o.thickness + self.thickness + 1e-4 * o.z
    }
}

/// Surfaces kept per pixel, nearest first; farther ones are summed into the last.
pub const LAYERS: usize = 3;

/// One surface of a pixel: where it is, Σ coverage, Σ coverage·radiance.
#[derive(Clone, Copy, Debug)]
pub struct Layer {
    pub at: Depth,
    pub c: f32,
    pub l: Vec3,
}

/// One shading point's raster. Per pixel up to [`LAYERS`] surfaces, nearest first. A
/// fragment within a surface's plane (± the thicknesses, normals within 60°) joins it,
/// whatever its depth within the pixel (an oblique floor spans many); otherwise it becomes
/// a surface of its own in depth order (past the last, it joins the last). Resolved, the
/// surfaces are composited front to back, each coverage clamped at 1 and each radiance
/// the coverage-weighted mean of its fragments.
#[derive(Clone, Debug)]
pub struct Raster {
    pub layers: Vec<[Option<Layer>; LAYERS]>,
    /// Resolved coverage-weighted radiance and coverage (after [`Raster::resolve`]).
    pub rgb: Vec<Vec3>,
    pub cov: Vec<f32>,
}

impl Raster {
    pub fn new(layout: &Layout) -> Raster {
        let n = layout.len();
        Raster {
            layers: vec![[None; LAYERS]; n],
            rgb: vec![Vec3::ZERO; n],
            cov: vec![0.0; n],
        }
    }

    pub fn clear(&mut self) {
        self.layers.fill([None; LAYERS]);
    }

    /// A fragment of coverage `c` and radiance `l` of an element at `f`, in pixel `k`.
    #[inline]
    pub fn add(&mut self, k: usize, (c, l): (f32, Vec3), f: Depth) {
        let px = &mut self.layers[k];
        if let Some(s) = px.iter_mut().flatten().find(|s| s.at.same_surface(&f)) {
            s.c += c;
            s.l += l * c;
            return;
        }
        let mut slot = LAYERS - 1;
        for (i, s) in px.iter_mut().enumerate() {
            match s {
                None => {
                    *s = Some(Layer { at: f, c, l: l * c });
                    return;
                }
                Some(s) if f.z < s.at.z => {
                    slot = i;
                    break;
                }
                Some(_) => {}
            }
        }
        let new = Layer { at: f, c, l: l * c };
        if slot == LAYERS - 1 && px[slot].is_some_and(|s| f.z >= s.at.z) {
            // farther than every kept surface: summed into the last
            let s = px[slot].as_mut().expect("checked");
            s.c += c;
            s.l += l * c;
            return;
        }
        // insert at `slot`, the last two merge if full
        if let (Some(a), Some(b)) = (px[LAYERS - 2], px[LAYERS - 1])
            && slot < LAYERS - 1
        {
            px[LAYERS - 1] = Some(Layer {
                at: a.at,
                c: a.c + b.c,
                l: a.l + b.l,
            });
            for i in (slot + 1..LAYERS - 1).rev() {
                px[i] = px[i - 1];
            }
        } else {
            for i in (slot + 1..LAYERS).rev() {
                px[i] = px[i - 1];
            }
        }
        px[slot] = Some(new);
    }

    /// Splat an element of solid angle `omega` seen along local direction `w` (z > 0): a
    /// square on the face plane of the same solid angle, its coverage spread over the
    /// pixels it overlaps (clipped to the face).
    pub fn splat(&mut self, layout: &Layout, w: Vec3, omega: f32, l: Vec3, depth: Depth) {
        let (face, u, v) = face_of(w);
        let t = 1.0 + u * u + v * v;
        let j = t * t.sqrt();
        let half = 0.5 * (SPLAT_AREA * omega * j).sqrt();
        let res = layout.res;
        let (nu, nv, v_lo) = face_size(face, res);
        let step = 2.0 / res as f32;
        let inv_area = 1.0 / (step * step);
        let v_lo = v_lo as f32;
        let (u0, u1) = ((u - half).max(-1.0), (u + half).min(1.0));
        let (v0, v1) = ((v - half).max(v_lo), (v + half).min(1.0));
        if u0 >= u1 || v0 >= v1 {
            return;
        }
        let i0 = (((u0 + 1.0) / step) as usize).min(nu - 1);
        let i1 = (((u1 + 1.0) / step) as usize).min(nu - 1);
        let j0 = (((v0 - v_lo) / step) as usize).min(nv - 1);
        let j1 = (((v1 - v_lo) / step) as usize).min(nv - 1);
        let base = layout.face_start(face);
        for jj in j0..=j1 {
            let pv0 = v_lo + jj as f32 * step;
            let ov = (v1.min(pv0 + step) - v0.max(pv0)).max(0.0);
            for ii in i0..=i1 {
                let pu0 = -1.0 + ii as f32 * step;
                let ou = (u1.min(pu0 + step) - u0.max(pu0)).max(0.0);
                let c = ou * ov * inv_area;
                if c > 0.0 {
                    self.add(base + jj * nu + ii, (c, l), depth);
                }
            }
        }
    }

    /// Draw a disk exactly: every pixel whose centre ray hits it (centre `c`, normal `n`,
    /// radius `r`, all local, seen from the origin; `n` faces the origin) is covered.
    pub fn disk_exact(&mut self, layout: &Layout, c: Vec3, n: Vec3, r: f32, l: Vec3, depth: Depth) {
        let cn = c.dot(n);
        let r2 = r * r;
        for (k, d) in layout.dir.iter().enumerate() {
            let dn = d.dot(n);
            if dn >= 0.0 {
                continue;
            }
            let t = cn / dn;
            if t > 0.0 && (*d * t - c).length_squared() < r2 {
                self.add(k, (1.0, l), Depth { z: t, ..depth });
            }
        }
    }

    /// Resolve the layers into `rgb` / `cov`; returns Σ cos-weighted radiance
    /// (irradiance) and Σ cos-weighted coverage / π (occlusion). A hole in a surface — a
    /// pixel whose front surface is not saturated while every neighbour on its face has the
    /// same surface in front — is closed (its front coverage set to 1): splats never
    /// tile exactly, and what lies behind a wall must not shine through the gaps; a
    /// silhouette pixel has a neighbour off the surface and keeps its coverage.
    pub fn resolve(&mut self, layout: &Layout) -> (Vec3, f32) {
        let mut e = Vec3::ZERO;
        let mut o = 0.0f32;
        for (_, i, j, nu, nv, k) in layout.pixels() {
            let px = self.layers[k];
            let mut closed = false;
            if let Some(f) = px[0]
                && f.c < 1.0
            {
                let nb = [
                    (i > 0).then(|| k - 1),
                    (i + 1 < nu).then(|| k + 1),
                    (j > 0).then(|| k - nu),
                    (j + 1 < nv).then(|| k + nu),
                ];
                closed = nb
                    .iter()
                    .flatten()
                    .all(|&q| self.layers[q][0].is_some_and(|g| g.at.same_surface(&f.at)));
            }
            let (mut cov, mut rgb) = (0.0f32, Vec3::ZERO);
            for (li, s) in px.iter().enumerate() {
                let Some(s) = s else { break };
                let c = if li == 0 && closed { 1.0 } else { s.c.min(1.0) };
                let take = c * (1.0 - cov);
                rgb += s.l / s.c.max(1e-30) * take;
                cov += take;
            }
            self.cov[k] = cov;
            self.rgb[k] = rgb;
            e += self.rgb[k] * layout.cosine[k];
            o += self.cov[k] * layout.cosine[k];
        }
        (e, (o / std::f32::consts::PI).min(1.0))
    }
}
