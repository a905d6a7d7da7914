//! A surface point where a ray stopped, and how rays leave it.

use crate::geometry::offset_point;
use glam::{Vec2, Vec3};

/// Which triangle of which instance a point lies on, and where (for node programs that
/// read object-space positions, generated coordinates, normals).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HitRef {
    pub instance: u32,
    pub prim: u32,
    pub b1: f32,
    pub b2: f32,
    /// The direction of the ray that found the point, octahedral-encoded (0: none, e.g.
    /// surfels): what view-dependent nodes (Fresnel, Layer Weight) read.
    pub dir: u32,
    /// The kind of that ray (index in [`crate::scene::RayKind::ALL`] + 1; 0: none): what
    /// the Light Path node reads.
    pub kind: u8,
    /// The ray's length to the point (from its origin, or from the last transparent surface
    /// it passed), and where the ray stands on its path (Light Path's depths, stamped by
    /// the method that traced the ray: [`Interaction::on_path`]; zero where none is known).
    pub length: f32,
    pub path: crate::shader::nodes::view::PathDepth,
}

impl HitRef {
    /// Not on a mesh (analytic light shapes, synthetic points).
    pub const NONE: HitRef = HitRef {
        instance: u32::MAX,
        prim: 0,
        b1: 0.0,
        b2: 0.0,
        dir: 0,
        kind: 0,
        length: 0.0,
        path: crate::shader::nodes::view::PathDepth {
            depth: 0,
            diffuse: 0,
            glossy: 0,
            transmission: 0,
            transparent: 0,
            singular: false,
        },
    };

    /// This point as a camera sees it from `eye` (a light vertex joined to the camera):
    /// a camera ray of that length, depths 0. The direction stays the hit's: the one the
    /// vertex's own frame was made valid for ([`crate::subpath::Vertex::seen_from`] has
    /// already set it toward the camera at a join), which the leaves of a mix must share
    /// (mix(X, X) = X under light tracing).
    pub fn seen_from(self, eye: Vec3, p: Vec3) -> HitRef {
        let w = p - eye;
        HitRef {
            kind: HitRef::encode_kind(crate::scene::RayKind::Camera),
            length: w.length(),
            path: Default::default(),
            ..self
        }
    }

    /// The ray kind encoded for [`HitRef::kind`].
    pub fn encode_kind(k: crate::scene::RayKind) -> u8 {
        crate::scene::RayKind::ALL
            .iter()
            .position(|x| *x == k)
            .map_or(0, |i| i as u8 + 1)
    }

    /// The kind of the ray that found the point (None without one).
    pub fn ray_kind(&self) -> Option<crate::scene::RayKind> {
        (self.kind as usize)
            .checked_sub(1)
            .and_then(|i| crate::scene::RayKind::ALL.get(i).copied())
    }

    /// Octahedral encoding of a unit direction (16 bits per axis; never 0).
    pub fn encode_dir(d: Vec3) -> u32 {
        let d = d / (d.x.abs() + d.y.abs() + d.z.abs());
        let (mut x, mut y) = (d.x, d.y);
        if d.z < 0.0 {
            (x, y) = (
                (1.0 - d.y.abs()) * d.x.signum(),
                (1.0 - d.x.abs()) * d.y.signum(),
            );
        }
        let q = |v: f32| ((v.clamp(-1.0, 1.0) * 0.5 + 0.5) * 65534.0).round() as u32 + 1;
        (q(x) << 16) | q(y)
    }

    /// The ray direction (None without one).
    pub fn ray_dir(&self) -> Option<Vec3> {
        if self.dir == 0 {
            return None;
        }
        let u = |q: u32| (q.saturating_sub(1) as f32 / 65534.0) * 2.0 - 1.0;
        let (x, y) = (u(self.dir >> 16), u(self.dir & 0xffff));
        let z = 1.0 - x.abs() - y.abs();
        let (x, y) = if z < 0.0 {
            ((1.0 - y.abs()) * x.signum(), (1.0 - x.abs()) * y.signum())
        } else {
            (x, y)
        };
        Vec3::new(x, y, z).try_normalize()
    }
}

/// A surface point where a ray stopped.
#[derive(Clone, Copy, Debug)]
pub struct Interaction {
    pub p: Vec3,
    pub t: f32,
    /// Unit geometric normal (front = counter-clockwise side).
    pub ng: Vec3,
    /// Unit shading normal, on the same side as `ng`.
    pub ns: Vec3,
    pub uv: Vec2,
    /// None for the analytic shape of a light (not a scattering surface).
    pub material: Option<u32>,
    /// The light this point emits as, if any.
    pub light: Option<u32>,
    /// Bound on the floating-point error of `p` (for ray offsets).
    pub err: f32,
    /// A holdout object seen by a camera ray: the path ends here in black and the pixel is
    /// transparent (other rays see the object as it is).
    pub holdout: bool,
    /// The triangle and barycentrics of the point.
    pub hit: HitRef,
}

impl Interaction {
    /// Stamp the path the ray that found this point belongs to (Light Path's depths); the
    /// ray's own transparent pass-throughs are added on. Once per hit.
    #[inline]
    pub fn on_path(&mut self, depth: crate::shader::nodes::view::PathDepth) {
        self.hit.path = depth.through(self.hit.path.transparent);
    }

    /// The transparent surfaces the ray passed before this point (counted only in scenes
    /// where some material reads the path; read it before [`Self::on_path`]).
    #[inline]
    pub fn passed(&self) -> u8 {
        self.hit.path.transparent
    }

    /// Ray origin for leaving toward `w` (offset to the side of `w`).
    #[inline]
    pub fn spawn(&self, w: Vec3) -> Vec3 {
        let n = if self.ng.dot(w) >= 0.0 {
            self.ng
        } else {
            -self.ng
        };
        offset_point(self.p, n, self.err)
    }
}
