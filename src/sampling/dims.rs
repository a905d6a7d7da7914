//! Every sampler dimension a method draws, allocated here: one table, so two
//! pieces of a path never read the same numbers by accident and a new method
//! sees what is taken. Dimensions are positions in a sample's stream
//! ([`super::Sampler::set_dimension`]); a block is reserved per bounce so a
//! bounce always reads the same dimensions whatever happened before it.

// --- a camera sample (every per-pixel method) ---
/// Film position within the pixel (2).
pub const FILM: u32 = 0;
/// Lens position (2).
pub const LENS: u32 = 2;
/// Dimensions of a camera sample; what follows belongs to the method.
pub const CAMERA: u32 = 4;

// --- one bounce of a camera path (`pt`, `ic`'s walk): a block of `BOUNCE` ---
/// Light choice (1), light point (2), BSDF lobe (1), direction (2), roulette (1).
pub const BOUNCE: u32 = 7;
/// Offsets within a bounce block.
pub const LIGHT_CHOICE: u32 = 0;
pub const LOBE: u32 = 3;

/// First dimension of bounce `depth` of a camera path whose bounces start at `dim0`.
#[inline]
pub fn bounce(dim0: u32, depth: i64) -> u32 {
    dim0 + BOUNCE * depth.min(1 << 20) as u32
}

// --- a cache record's hemisphere ray (`ic`, AO caching) ---
/// Its direction in the stratified cell (2); its walk's bounces follow.
pub const HEMISPHERE_RAY: u32 = 2;

// --- specular chains (photon methods' eye paths and final-gather rays) ---
/// Longest specular chain followed from the camera (and by final-gather rays).
pub const MAX_SPECULAR: usize = 32;
/// Per specular bounce: lobe (1), direction (2).
pub const SPECULAR_BOUNCE: u32 = 3;
/// Dimensions reserved for one whole specular chain.
pub const SPECULAR_CHAIN: u32 = SPECULAR_BOUNCE * (MAX_SPECULAR as u32 + 1);
/// Next-event estimation at the visible point after the chain (light choice, point: 3, one spare).
pub const VISIBLE_NEE: u32 = CAMERA + SPECULAR_CHAIN;
/// `pm`'s final-gather rays: ray `g` owns `GATHER_RAY` dimensions from
/// `GATHER + g · GATHER_RAY`: its lobe and direction (3, one spare), then its own chain.
pub const GATHER: u32 = VISIBLE_NEE + 4;
pub const GATHER_RAY: u32 = 4 + SPECULAR_CHAIN;
/// `vpl`'s bias-compensation rays (its camera path is a specular chain, then next-event
/// estimation at [`VISIBLE_NEE`]): compensation bounce `k` owns the [`BOUNCE`] block
/// `bounce(VPL_COMPENSATION, k)` (next-event estimation at the receiver it reached, then the
/// BSDF ray on, then the clamp-residual roulette). The same place as `pm`'s gather rays:
/// no method draws both.
pub const VPL_COMPENSATION: u32 = VISIBLE_NEE + 4;
/// Compensation bounces followed at most from one camera sample.
pub const VPL_MAX_COMPENSATION: i64 = 64;

// --- light paths and random walks (`lt`, `bdpt`, photons) ---
/// Start of a light path: light choice (1), position (2), direction (2).
pub const LIGHT_START: u32 = 5;
/// Per random-walk vertex: BSDF lobe (1), direction (2), roulette (1).
pub const WALK_VERTEX: u32 = 4;

/// First dimension of walk vertex `i` of a walk whose vertices start at `dim0`.
#[inline]
pub fn walk_vertex(dim0: u32, i: usize) -> u32 {
    dim0 + WALK_VERTEX * i.min(1 << 20) as u32
}

// --- streams of one bidirectional sample (`bdpt`, `lt`) ---
/// The light subpath's dimensions.
pub const LIGHT_SUBPATH: u32 = 1 << 20;
/// `lt`: its light subpath starts at 0; its connections to the camera (t = 1) take one
/// block per light vertex s from here.
pub const LT_CONNECTIONS: u32 = 1 << 20;
/// `bdpt`'s connections: t = 1 blocks from `BDPT_T1`, s = 1 blocks from `BDPT_S1` (4 per vertex).
pub const BDPT_S1: u32 = 2 << 20;
pub const BDPT_T1: u32 = 3 << 20;
/// Dimensions of one connection block.
pub const CONNECTION: u32 = 4;

// --- Metropolis (`mlt`): the chain's own choices, a stream of their own ---
/// Strategy choice (1: which (s, t) multiplexed MLT evaluates), pixel (2), one spare.
pub const MLT_CONTROL: u32 = 4 << 20;
/// Streams the primary-sample-space sampler interleaves (dimension >> 20: the camera
/// path, the light subpath, `bdpt`'s s = 1 and t = 1 connections, the chain's control).
pub const STREAMS: u32 = 5;

// The blocks do not overlap (checked when the crate compiles).
const _: () = assert!(CAMERA == LENS + 2);
const _: () = assert!(
    LOBE + 3 < BOUNCE,
    "lobe, direction (2) and roulette fit a bounce"
);
const _: () = assert!(VISIBLE_NEE >= CAMERA + SPECULAR_CHAIN);
const _: () = assert!(GATHER >= VISIBLE_NEE + 3 && GATHER_RAY >= 3 + SPECULAR_CHAIN);
// 4096 gather rays (the setting's maximum) stay below the bidirectional streams
const _: () = assert!(GATHER + 4096 * GATHER_RAY < LIGHT_SUBPATH);
const _: () =
    assert!(VPL_COMPENSATION + BOUNCE * (VPL_MAX_COMPENSATION as u32 + 1) < LIGHT_SUBPATH);
const _: () = assert!(LT_CONNECTIONS >= LIGHT_START + WALK_VERTEX * 4096);
const _: () = assert!(LIGHT_SUBPATH < BDPT_S1 && BDPT_S1 < BDPT_T1 && BDPT_T1 < MLT_CONTROL);
const _: () = assert!(MLT_CONTROL >> 20 == STREAMS - 1);
