//! Voronoi Texture, F1 and F2 features in 2D and 3D with Euclidean, Manhattan and
//! Chebychev distances, fractal octaves and normalisation (Cycles `voronoi.h`): feature
//! points jittered by a hash of their lattice cell.

use super::hash::{int2_to_float2, int3_to_float3};
use glam::{IVec3, Vec3};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feature {
    F1,
    F2,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    Euclidean,
    Manhattan,
    Chebychev,
}

impl Feature {
    pub fn parse(s: &str) -> Option<Feature> {
        match s.to_ascii_lowercase().as_str() {
            "f1" => Some(Feature::F1),
            "f2" => Some(Feature::F2),
            _ => None,
        }
    }
}

impl Metric {
    pub fn parse(s: &str) -> Option<Metric> {
        match s.to_ascii_lowercase().as_str() {
            "euclidean" => Some(Metric::Euclidean),
            "manhattan" => Some(Metric::Manhattan),
            "chebychev" => Some(Metric::Chebychev),
            _ => None,
        }
    }
    fn distance(self, a: Vec3, b: Vec3) -> f32 {
        let d = (a - b).abs();
        match self {
            Metric::Euclidean => d.length(),
            Metric::Manhattan => d.element_sum(),
            Metric::Chebychev => d.max_element(),
        }
    }

    /// A monotone stand-in for [`Self::distance`] to compare cells by: the squared length
    /// for Euclidean (√ is monotone and correctly rounded, so the nearest cells are the
    /// same; [`Self::distance_of_key`] gives the distance), the distance itself otherwise.
    #[inline]
    fn key(self, a: Vec3, b: Vec3) -> f32 {
        match self {
            Metric::Euclidean => (a - b).length_squared(),
            _ => self.distance(a, b),
        }
    }

    #[inline]
    fn distance_of_key(self, k: f32) -> f32 {
        match self {
            Metric::Euclidean => k.sqrt(),
            _ => k,
        }
    }
}

pub struct VoronoiParams {
    pub feature: Feature,
    pub metric: Metric,
    pub dims: u8,
    pub scale: f32,
    pub detail: f32,
    pub roughness: f32,
    pub lacunarity: f32,
    pub randomness: f32,
    pub normalize: bool,
}

#[derive(Clone, Copy, Default)]
pub struct Cell {
    pub distance: f32,
    pub color: Vec3,
    pub position: Vec3,
}

/// The cell's colour hash (and 3D jitter): 2D cells hash as (x, y, 0).
#[inline]
fn jitter(cell: IVec3) -> Vec3 {
    int3_to_float3(cell)
}

fn octave(v: &VoronoiParams, coord: Vec3) -> Cell {
    let flat = v.dims == 2;
    let coord = if flat {
        coord.truncate().extend(0.0)
    } else {
        coord
    };
    let cell_f = coord.floor();
    let local = coord - cell_f;
    let cell = cell_f.as_ivec3();
    let zr = if flat { 0..=0 } else { -1..=1 };
    let (mut d1, mut d2) = (f32::MAX, f32::MAX);
    let (mut o1, mut o2) = (IVec3::ZERO, IVec3::ZERO);
    let (mut p1, mut p2) = (Vec3::ZERO, Vec3::ZERO);
    for k in zr {
        for j in -1..=1 {
            for i in -1..=1 {
                let off = IVec3::new(i, j, k);
                let c = cell + off;
                let h = if flat {
                    int2_to_float2(c.x, c.y).extend(0.0)
                } else {
                    jitter(c)
                };
                let pp = off.as_vec3() + h * v.randomness;
                let d = v.metric.key(pp, local);
                if d < d1 {
                    (d2, o2, p2) = (d1, o1, p1);
                    (d1, o1, p1) = (d, off, pp);
                } else if d < d2 {
                    (d2, o2, p2) = (d, off, pp);
                }
            }
        }
    }
    let (d, o, p) = match v.feature {
        Feature::F1 => (d1, o1, p1),
        Feature::F2 => (d2, o2, p2),
    };
    Cell {
        distance: v.metric.distance_of_key(d),
        color: jitter(cell + o),
        position: p + cell_f,
    }
}

/// (distance, colour, position) at `coord` (already multiplied by the scale).
pub fn voronoi(v: &VoronoiParams, coord: Vec3) -> Cell {
    let r = 0.5 + 0.5 * v.randomness;
    let corner = if v.dims == 2 {
        Vec3::new(r, r, 0.0)
    } else {
        Vec3::splat(r)
    };
    let f2 = if v.feature == Feature::F2 { 2.0 } else { 1.0 };
    let max_distance = v.metric.distance(Vec3::ZERO, corner) * f2;
    let mut amplitude = 1.0;
    let mut max_amplitude = 0.0;
    let mut scale = 1.0;
    let mut out = Cell::default();
    let zero_input = v.detail == 0.0 || v.roughness == 0.0;
    let lerp3 = |a: Vec3, b: Vec3, t: f32| a + (b - a) * t;
    for i in 0..=(v.detail.ceil() as i32) {
        let oc = octave(v, coord * scale);
        if zero_input {
            max_amplitude = 1.0;
            out = oc;
            break;
        }
        if i as f32 <= v.detail {
            max_amplitude += amplitude;
            out.distance += oc.distance * amplitude;
            out.color += oc.color * amplitude;
            out.position = lerp3(out.position, oc.position / scale, amplitude);
            scale *= v.lacunarity;
            amplitude *= v.roughness;
        } else {
            let rem = v.detail - v.detail.floor();
            if rem != 0.0 {
                max_amplitude += (amplitude) * rem;
                out.distance += oc.distance * amplitude * rem;
                out.color += oc.color * amplitude * rem;
                out.position = lerp3(
                    out.position,
                    lerp3(out.position, oc.position / scale, amplitude),
                    rem,
                );
            }
        }
    }
    if v.normalize {
        out.distance /= max_amplitude * max_distance;
        out.color /= max_amplitude;
    }
    out.position = if v.scale != 0.0 {
        out.position / v.scale
    } else {
        Vec3::ZERO
    };
    out
}
