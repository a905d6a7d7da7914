//! The first four dimensions of the Sobol sequence (Joe–Kuo direction numbers)
//! and Owen scrambling by hashing (Burley 2020, "Practical Hash-based Owen
//! Scrambling"). Written from the papers.

/// (s, a, m_1..m_s) for Sobol dimensions 1..3; dimension 0 is van der Corput.
const PRIMITIVES: [(u32, u32, [u32; 3]); 3] =
    [(1, 0, [1, 0, 0]), (2, 1, [1, 3, 0]), (3, 1, [1, 3, 1])];

const fn build_matrices() -> [[u32; 32]; 4] {
    let mut v = [[0u32; 32]; 4];
    let mut k = 0;
    while k < 32 {
        v[0][k] = 1u32 << (31 - k);
        k += 1;
    }
    let mut d = 1;
    while d < 4 {
        let (s, a, m) = PRIMITIVES[d - 1];
        let s = s as usize;
        let mut k = 0;
        while k < 32 {
            if k < s {
                v[d][k] = m[k] << (31 - k);
            } else {
                let mut x = v[d][k - s] ^ (v[d][k - s] >> s);
                let mut j = 1;
                while j < s {
                    if (a >> (s - 1 - j)) & 1 == 1 {
                        x ^= v[d][k - j];
                    }
                    j += 1;
                }
                v[d][k] = x;
            }
            k += 1;
        }
        d += 1;
    }
    v
}

static MATRICES: [[u32; 32]; 4] = build_matrices();

/// The generator matrix applied byte by byte: TABLES[dim][byte][value]. With
/// `reversed`, in bit-reversed coordinates on both sides: bit j of the
/// reversed index selects the reversed column 31 − j.
const fn build_tables(reversed: bool) -> [[[u32; 256]; 4]; 4] {
    let m = build_matrices();
    let mut t = [[[0u32; 256]; 4]; 4];
    let mut d = 0;
    while d < 4 {
        let mut b = 0;
        while b < 4 {
            let mut v = 0;
            while v < 256 {
                let mut x = 0u32;
                let mut k = 0;
                while k < 8 {
                    if (v >> k) & 1 == 1 {
                        x ^= if reversed {
                            m[d][31 - (8 * b + k)].reverse_bits()
                        } else {
                            m[d][8 * b + k]
                        };
                    }
                    k += 1;
                }
                t[d][b][v] = x;
                v += 1;
            }
            b += 1;
        }
        d += 1;
    }
    t
}

static TABLES: [[[u32; 256]; 4]; 4] = build_tables(false);

static REVERSED_TABLES: [[[u32; 256]; 4]; 4] = build_tables(true);

/// `sobol(y.reverse_bits(), dim).reverse_bits()` without the two reversals
/// (the map is linear over GF(2), so it has tables of its own).
#[inline]
pub fn sobol_reversed(y: u32, dim: usize) -> u32 {
    let t = &REVERSED_TABLES[dim];
    t[0][(y & 0xff) as usize]
        ^ t[1][((y >> 8) & 0xff) as usize]
        ^ t[2][((y >> 16) & 0xff) as usize]
        ^ t[3][(y >> 24) as usize]
}

/// The `index`-th point of Sobol dimension `dim` (< 4), as 32 fixed-point bits.
#[inline]
pub fn sobol(index: u32, dim: usize) -> u32 {
    let t = &TABLES[dim];
    t[0][(index & 0xff) as usize]
        ^ t[1][((index >> 8) & 0xff) as usize]
        ^ t[2][((index >> 16) & 0xff) as usize]
        ^ t[3][(index >> 24) as usize]
}

/// Reference implementation (bit by bit), for tests.
pub fn sobol_reference(mut index: u32, dim: usize) -> u32 {
    let m = &MATRICES[dim];
    let mut x = 0u32;
    let mut k = 0;
    while index != 0 {
        if index & 1 == 1 {
            x ^= m[k];
        }
        index >>= 1;
        k += 1;
    }
    x
}

/// Laine–Karras style hash that only lets higher bits depend on lower ones.
#[inline]
fn lk_permutation(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// [`owen_scramble`] in bit-reversed coordinates:
/// `owen_scramble(x, s) == owen_scramble_reversed(x.reverse_bits(), s).reverse_bits()`.
#[inline]
pub fn owen_scramble_reversed(x_reversed: u32, seed: u32) -> u32 {
    lk_permutation(x_reversed, seed)
}

/// Nested uniform (Owen) scramble of a 32-bit fixed-point value.
#[inline]
pub fn owen_scramble(x: u32, seed: u32) -> u32 {
    lk_permutation(x.reverse_bits(), seed).reverse_bits()
}
