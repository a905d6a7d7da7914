//! The sampler interface every method draws its numbers through, and the
//! per-pixel generator: a pure function of (pixel, sample index, dimension,
//! seed). A primary-sample-space sampler (Metropolis) implements [`Sampler`]
//! too, so any method written against the trait runs under it.

use super::hash::{mix32, mix64, u32_to_unit};
use super::sobol::{owen_scramble_reversed, sobol_reversed};
use glam::Vec2;

/// Which point set the dimensions come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SamplerKind {
    /// Owen-scrambled Sobol, padded in groups of four dimensions by shuffling
    /// the sample index per (pixel, group).
    Sobol,
    /// Independent uniform values from a hash of (pixel, index, dimension, seed).
    Independent,
}

/// A stream of numbers in [0, 1) addressed by dimension: methods jump to the
/// block of dimensions a bounce owns ([`super::dims`]) and draw from it.
pub trait Sampler {
    /// Jump to a fixed dimension (so each bounce uses a fixed layout).
    fn set_dimension(&mut self, dim: u32);
    /// The dimension the next value comes from.
    fn dimension(&self) -> u32;
    /// The value of the current dimension; moves to the next one.
    fn next_1d(&mut self) -> f32;
    #[inline]
    fn next_2d(&mut self) -> Vec2 {
        let a = self.next_1d();
        let b = self.next_1d();
        Vec2::new(a, b)
    }
}

/// The per-dimension part of the scramble seed of `dim` (hashed once, see [`DIM_HASH`]).
const fn dim_hash_of(dim: u32) -> u32 {
    mix32(dim.wrapping_mul(0x85eb_ca6b) ^ 0x1b87_3593)
}

/// The per-group part of the index shuffle's seed of 4-dimension group `group`.
const fn group_hash_of(group: u32) -> u32 {
    mix32(group.wrapping_mul(0x9e37_79b9) ^ 0x68e3_1da4)
}

/// Dimensions whose hash is tabulated (deeper ones are hashed on the fly: same values).
const TABLE_DIMS: usize = 512;

/// The table of `dim_hash_of` (`groups` false) or `group_hash_of` (true).
const fn hash_table<const N: usize>(groups: bool) -> [u32; N] {
    let mut t = [0u32; N];
    let mut i = 0;
    while i < N {
        t[i] = if groups {
            group_hash_of(i as u32)
        } else {
            dim_hash_of(i as u32)
        };
        i += 1;
    }
    t
}

/// `dim_hash_of` of the first dimensions: one hash per value less in the hot loop.
static DIM_HASH: [u32; TABLE_DIMS] = hash_table(false);

/// `group_hash_of` of the first groups.
static GROUP_HASH: [u32; TABLE_DIMS / 4] = hash_table(true);

#[inline(always)]
fn dim_hash(dim: u32) -> u32 {
    match DIM_HASH.get(dim as usize) {
        Some(&h) => h,
        None => dim_hash_of(dim),
    }
}

#[inline(always)]
fn group_hash(group: u32) -> u32 {
    match GROUP_HASH.get(group as usize) {
        Some(&h) => h,
        None => group_hash_of(group),
    }
}

/// Seed offset of the error estimate's second half (see [`PixelSampler::for_half`]).
const SECOND_HALF_SEED: u64 = 0x2545_f491_4f6c_dd1d;

/// Draws consecutive dimensions for one sample of one pixel (or one light path).
#[derive(Clone, Debug)]
pub struct PixelSampler {
    kind: SamplerKind,
    /// Hash of (seed, pixel): everything per dimension derives from it.
    key: u64,
    index: u32,
    /// `index.reverse_bits()`: the scrambles work in bit-reversed coordinates.
    index_reversed: u32,
    dim: u32,
    /// The 4-dimension group whose values `group_values` holds (u32::MAX: none yet).
    group: u32,
    /// The four values of `group`, computed together when the stream enters it: four
    /// independent hash chains the processor overlaps, where one value at a time is one
    /// serial chain per call.
    group_values: [f32; 4],
}

impl PixelSampler {
    /// `pixel` is any stable id (pixel index in the full frame, or a light-path
    /// chunk id); `index` is the sample number within that pixel.
    pub fn new(kind: SamplerKind, pixel: u64, index: u32, seed: u64) -> Self {
        let key =
            mix64(mix64(seed ^ 0x5851_f42d_4c95_7f2d) ^ pixel.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        PixelSampler {
            kind,
            key,
            index,
            index_reversed: index.reverse_bits(),
            dim: 0,
            group: u32::MAX,
            group_values: [0.0; 4],
        }
    }

    /// The sampler of sample `index` of a pixel (or of light path `index` of a stream) whose
    /// result goes to the error estimate's half `index & 1`. With `split` (and Sobol) each
    /// half draws its own Owen-scrambled sequence — sample `index >> 1` under a seed of its
    /// own — so the halves are independent and their difference measures the image's
    /// variance; without, one sequence runs over all samples (lower error, but the two
    /// halves stratify each other and their difference overestimates it). Independent
    /// samples are independent halves already and are not changed.
    pub fn for_half(kind: SamplerKind, pixel: u64, index: u32, seed: u64, split: bool) -> Self {
        if split && kind == SamplerKind::Sobol {
            let seed = if index & 1 == 1 {
                seed ^ SECOND_HALF_SEED
            } else {
                seed
            };
            Self::new(kind, pixel, index >> 1, seed)
        } else {
            Self::new(kind, pixel, index, seed)
        }
    }

    /// The value of dimension `dim` for this sample.
    #[inline]
    pub fn value(&self, dim: u32) -> f32 {
        match self.kind {
            SamplerKind::Independent => {
                let h = mix64(
                    self.key
                        ^ ((self.index as u64) << 32 | dim as u64)
                            .wrapping_mul(0xd6e8_feb8_6659_fd93),
                );
                u32_to_unit((h >> 32) as u32)
            }
            SamplerKind::Sobol => self.sobol_value(dim, self.shuffled_index(dim / 4)),
        }
    }

    /// The group's Owen-scrambled sample index, bit-reversed.
    #[inline]
    fn shuffled_index(&self, group: u32) -> u32 {
        let shuffle = mix32(self.key as u32 ^ group_hash(group));
        owen_scramble_reversed(self.index_reversed, shuffle)
    }

    /// The scrambled Sobol value of `dim` at the (bit-reversed) shuffled index:
    /// Owen scrambling and the index shuffle are computed in bit-reversed
    /// coordinates, so only the final value is reversed back (the same bits
    /// as reversing around each step).
    #[inline]
    fn sobol_value(&self, dim: u32, shuffled_reversed: u32) -> f32 {
        let x_reversed = sobol_reversed(shuffled_reversed, (dim % 4) as usize);
        let scramble = mix32((self.key >> 32) as u32 ^ dim_hash(dim));
        u32_to_unit(owen_scramble_reversed(x_reversed, scramble).reverse_bits())
    }

    /// The four values of group `group` ([`Self::sobol_value`] of its dimensions, the same
    /// bits), each step over all four before the next.
    #[inline]
    fn sobol_group(&self, group: u32) -> [f32; 4] {
        let index = self.shuffled_index(group);
        let key = (self.key >> 32) as u32;
        let dim0 = group.wrapping_mul(4);
        let x: [u32; 4] = std::array::from_fn(|j| sobol_reversed(index, j));
        let scramble: [u32; 4] =
            std::array::from_fn(|j| mix32(key ^ dim_hash(dim0.wrapping_add(j as u32))));
        std::array::from_fn(|j| {
            u32_to_unit(owen_scramble_reversed(x[j], scramble[j]).reverse_bits())
        })
    }
}

impl Sampler for PixelSampler {
    #[inline]
    fn set_dimension(&mut self, dim: u32) {
        self.dim = dim;
    }

    #[inline]
    fn dimension(&self) -> u32 {
        self.dim
    }

    #[inline]
    fn next_1d(&mut self) -> f32 {
        let dim = self.dim;
        self.dim += 1;
        match self.kind {
            SamplerKind::Independent => self.value(dim),
            SamplerKind::Sobol => {
                let group = dim / 4;
                if self.group != group {
                    self.group = group;
                    self.group_values = self.sobol_group(group);
                }
                self.group_values[(dim % 4) as usize]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A group's values computed together are the values one at a time.
    #[test]
    fn group_values_are_the_single_values() {
        for (pixel, index) in [(0u64, 0u32), (17, 3), (123_456, 1001), (u64::MAX, u32::MAX)] {
            let mut s = PixelSampler::new(SamplerKind::Sobol, pixel, index, 42);
            for dim in (0..(TABLE_DIMS as u32 + 40)).chain([1 << 20, (3 << 20) + 5]) {
                s.set_dimension(dim);
                let v = s.next_1d();
                assert_eq!(v.to_bits(), s.value(dim).to_bits(), "dim {dim}");
            }
        }
    }

    /// The tables hold the same hashes as the formulas (the samples are unchanged).
    #[test]
    fn hash_tables_match_the_formulas() {
        for d in 0..(TABLE_DIMS as u32 + 64) {
            assert_eq!(
                dim_hash(d),
                mix32(d.wrapping_mul(0x85eb_ca6b) ^ 0x1b87_3593)
            );
            assert_eq!(
                group_hash(d),
                mix32(d.wrapping_mul(0x9e37_79b9) ^ 0x68e3_1da4)
            );
        }
    }
}
