//! The importance of four tree nodes in one evaluation: the nodes are the four lanes of SSE
//! registers, so the chain of divisions and square roots of [`super::SpatialPicker`]'s bound
//! (distance, sphere angle, receiver and cone cosines) is paid once for four nodes. The walk
//! down the tree evaluates, at each inner node, its four grandchildren while it decides
//! between its two children (whose importance the level above computed): the evaluation
//! does not wait for the decision, so one level costs about one decision, not one
//! evaluation and a decision. Every lane operation is the scalar one (IEEE-exact `sqrtps`,
//! `divps`, the same products and sums in the same order, branches as selects), so the
//! values — the light choice and its probability — are bit for bit those of the scalar
//! [`super::SpatialPicker::importance`] (tested).

use glam::Vec3;

/// The share of importance a node keeps when its lights face away from x.
const CONE_FLOOR: f32 = super::CONE_FLOOR;

/// What [`importance4`] reads of four nodes, one a lane.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
pub(super) struct Lanes {
    cx: std::arch::x86_64::__m128,
    cy: std::arch::x86_64::__m128,
    cz: std::arch::x86_64::__m128,
    r2: std::arch::x86_64::__m128,
    ax: std::arch::x86_64::__m128,
    ay: std::arch::x86_64::__m128,
    az: std::arch::x86_64::__m128,
    intensity: std::arch::x86_64::__m128,
    cos_o: std::arch::x86_64::__m128,
    sin_o: std::arch::x86_64::__m128,
    /// All bits set where the child has an emitting cone (its `cos_spread` ≥ −1).
    bounded: std::arch::x86_64::__m128,
}

/// One node's data for [`Lanes::new`].
#[derive(Clone, Copy)]
pub(super) struct Child {
    pub centre: Vec3,
    pub radius2: f32,
    pub axis: Vec3,
    pub intensity: f32,
    pub cos_spread: f32,
}

#[cfg(target_arch = "x86_64")]
impl Lanes {
    pub(super) fn new([a, b, c, d]: [&Child; 4]) -> Lanes {
        use std::arch::x86_64::*;
        // SAFETY: SSE is part of the x86_64 baseline (every x86_64 processor has it)
        let lanes = |f: &dyn Fn(&Child) -> f32| unsafe { _mm_setr_ps(f(a), f(b), f(c), f(d)) };
        // the scalar bound's per-node constants, computed as it computes them
        let cos_o = |c: &Child| c.cos_spread.min(1.0);
        let sin_o = |c: &Child| (1.0 - cos_o(c) * cos_o(c)).max(0.0).sqrt();
        let mask = |c: &Child| {
            if c.cos_spread >= -1.0 {
                f32::from_bits(u32::MAX)
            } else {
                0.0
            }
        };
        Lanes {
            cx: lanes(&|c| c.centre.x),
            cy: lanes(&|c| c.centre.y),
            cz: lanes(&|c| c.centre.z),
            r2: lanes(&|c| c.radius2),
            ax: lanes(&|c| c.axis.x),
            ay: lanes(&|c| c.axis.y),
            az: lanes(&|c| c.axis.z),
            intensity: lanes(&|c| c.intensity),
            cos_o: lanes(&cos_o),
            sin_o: lanes(&sin_o),
            bounded: lanes(&mask),
        }
    }
}

/// The importance of the four nodes at `x` (receiver normal `n`): the scalar bound's value
/// for each, bit for bit.
#[cfg(target_arch = "x86_64")]
#[inline]
pub(super) fn importance4(c: &Lanes, x: Vec3, n: Vec3) -> [f32; 4] {
    // SAFETY: SSE and SSE2 are part of the x86_64 baseline (every x86_64 processor has them);
    // no memory is read through pointers
    unsafe { importance_lanes(c, x, n) }
}

#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "sse2")]
fn importance_lanes(c: &Lanes, x: Vec3, n: Vec3) -> [f32; 4] {
    use std::arch::x86_64::*;
    let (add, sub, mul, div) = (_mm_add_ps, _mm_sub_ps, _mm_mul_ps, _mm_div_ps);
    // f32::max / f32::min against a constant: `maxps`/`minps` with the constant second
    // (it is the result when the other operand is NaN, as for the scalar methods)
    let (max, min, sqrt) = (_mm_max_ps, _mm_min_ps, _mm_sqrt_ps);
    let select = |m: __m128, a: __m128, b: __m128| _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b));
    let one = _mm_set1_ps(1.0);
    let zero = _mm_setzero_ps();
    let floor = _mm_set1_ps(CONE_FLOOR);
    let tiny = _mm_set1_ps(1e-12);
    let (vx, vy, vz) = (
        sub(_mm_set1_ps(x.x), c.cx),
        sub(_mm_set1_ps(x.y), c.cy),
        sub(_mm_set1_ps(x.z), c.cz),
    );
    let d2 = add(add(mul(vx, vx), mul(vy, vy)), mul(vz, vz));
    let inside = _mm_cmple_ps(d2, c.r2);
    let near = div(c.intensity, max(c.r2, tiny));
    let inv_d = div(one, sqrt(d2));
    let sin_b = sqrt(div(c.r2, d2));
    let cos_b = sqrt(max(sub(one, mul(sin_b, sin_b)), zero));
    // the receiver
    let ndv = add(
        add(mul(_mm_set1_ps(n.x), vx), mul(_mm_set1_ps(n.y), vy)),
        mul(_mm_set1_ps(n.z), vz),
    );
    let abs = _mm_castsi128_ps(_mm_set1_epi32(0x7fff_ffff));
    let cos_i = min(mul(_mm_and_ps(ndv, abs), inv_d), one);
    let sin_i = sqrt(max(sub(one, mul(cos_i, cos_i)), zero));
    let recv_far = max(add(mul(cos_i, cos_b), mul(sin_i, sin_b)), floor);
    let recv = select(_mm_cmpge_ps(cos_i, cos_b), one, recv_far);
    // the emitting cone
    let vda = add(add(mul(vx, c.ax), mul(vy, c.ay)), mul(vz, c.az));
    let cos_w = min(max(mul(vda, inv_d), _mm_set1_ps(-1.0)), one);
    let sin_w = sqrt(max(sub(one, mul(cos_w, cos_w)), zero));
    let cos_ob = sub(mul(c.cos_o, cos_b), mul(c.sin_o, sin_b));
    let sin_ob = add(mul(c.sin_o, cos_b), mul(c.cos_o, sin_b));
    let full = _mm_or_ps(_mm_cmplt_ps(sin_ob, zero), _mm_cmpge_ps(cos_w, cos_ob));
    let cone_far = max(add(mul(cos_w, cos_ob), mul(sin_w, sin_ob)), floor);
    let cone = select(c.bounded, select(full, one, cone_far), one);
    let far = div(mul(mul(c.intensity, cone), recv), max(d2, tiny));
    let out = select(inside, near, far);
    let mut v = [0.0f32; 4];
    // SAFETY: `v` is 16 bytes, written unaligned
    unsafe { _mm_storeu_ps(v.as_mut_ptr(), out) };
    v
}
