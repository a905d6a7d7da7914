//! Four f32 lanes: SSE2 on x86_64 (always present there), plain arrays
//! elsewhere. Only what the triangle packets and the node test need; every
//! operation is the IEEE one lane by lane (no fused multiply-add, true
//! division), so a lane computes exactly what the scalar code computes.

#[cfg(target_arch = "x86_64")]
mod imp {
    use std::arch::x86_64::*;

    #[derive(Clone, Copy)]
    #[repr(transparent)]
    pub struct F4(__m128);

    /// A lane mask (all bits set in a true lane).
    #[derive(Clone, Copy)]
    #[repr(transparent)]
    pub struct M4(__m128);

    // SAFETY (whole module): SSE2 is part of the x86_64 baseline, so these
    // intrinsics are always available; loads and stores go through
    // references of the right size.
    impl F4 {
        #[inline(always)]
        pub fn splat(x: f32) -> F4 {
            F4(unsafe { _mm_set1_ps(x) })
        }
        #[inline(always)]
        pub fn load(a: &[f32; 4]) -> F4 {
            F4(unsafe { _mm_loadu_ps(a.as_ptr()) })
        }
        #[inline(always)]
        pub fn store(self, a: &mut [f32; 4]) {
            unsafe { _mm_storeu_ps(a.as_mut_ptr(), self.0) }
        }
        /// Eight bytes (`u64`, little endian) as two lane groups: bytes 0–3, 4–7.
        #[inline(always)]
        pub fn from_bytes8(b: u64) -> (F4, F4) {
            unsafe {
                let v = _mm_cvtsi64_si128(b as i64);
                let z = _mm_setzero_si128();
                let w = _mm_unpacklo_epi8(v, z);
                (
                    F4(_mm_cvtepi32_ps(_mm_unpacklo_epi16(w, z))),
                    F4(_mm_cvtepi32_ps(_mm_unpackhi_epi16(w, z))),
                )
            }
        }
        /// Lane-wise `if self > b { self } else { b }`: a NaN in `self` yields `b`.
        #[inline(always)]
        pub fn max(self, b: F4) -> F4 {
            F4(unsafe { _mm_max_ps(self.0, b.0) })
        }
        /// Lane-wise `if self < b { self } else { b }`: a NaN in `self` yields `b`.
        #[inline(always)]
        pub fn min(self, b: F4) -> F4 {
            F4(unsafe { _mm_min_ps(self.0, b.0) })
        }
        #[inline(always)]
        pub fn lt(self, b: F4) -> M4 {
            M4(unsafe { _mm_cmplt_ps(self.0, b.0) })
        }
        #[inline(always)]
        pub fn gt(self, b: F4) -> M4 {
            M4(unsafe { _mm_cmpgt_ps(self.0, b.0) })
        }
        #[inline(always)]
        pub fn le(self, b: F4) -> M4 {
            M4(unsafe { _mm_cmple_ps(self.0, b.0) })
        }
        #[inline(always)]
        pub fn eq(self, b: F4) -> M4 {
            M4(unsafe { _mm_cmpeq_ps(self.0, b.0) })
        }
    }

    impl M4 {
        #[inline(always)]
        pub fn or(self, b: M4) -> M4 {
            M4(unsafe { _mm_or_ps(self.0, b.0) })
        }
        #[inline(always)]
        pub fn and(self, b: M4) -> M4 {
            M4(unsafe { _mm_and_ps(self.0, b.0) })
        }
        /// `self & !b`.
        #[inline(always)]
        pub fn and_not(self, b: M4) -> M4 {
            M4(unsafe { _mm_andnot_ps(b.0, self.0) })
        }
        /// Bit i set for a true lane i.
        #[inline(always)]
        pub fn bits(self) -> u32 {
            unsafe { _mm_movemask_ps(self.0) as u32 }
        }
    }

    macro_rules! binop {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl std::ops::$tr for F4 {
                type Output = F4;
                #[inline(always)]
                fn $f(self, b: F4) -> F4 {
                    F4(unsafe { $intr(self.0, b.0) })
                }
            }
        };
    }
    binop!(Add, add, _mm_add_ps);
    binop!(Sub, sub, _mm_sub_ps);
    binop!(Mul, mul, _mm_mul_ps);
    binop!(Div, div, _mm_div_ps);
}

#[cfg(not(target_arch = "x86_64"))]
mod imp {
    #[derive(Clone, Copy)]
    pub struct F4([f32; 4]);

    #[derive(Clone, Copy)]
    pub struct M4([bool; 4]);

    #[inline(always)]
    fn map(a: [f32; 4], b: [f32; 4], f: impl Fn(f32, f32) -> f32) -> [f32; 4] {
        [f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])]
    }
    #[inline(always)]
    fn cmp(a: [f32; 4], b: [f32; 4], f: impl Fn(f32, f32) -> bool) -> M4 {
        M4([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])])
    }

    impl F4 {
        #[inline(always)]
        pub fn splat(x: f32) -> F4 {
            F4([x; 4])
        }
        #[inline(always)]
        pub fn load(a: &[f32; 4]) -> F4 {
            F4(*a)
        }
        #[inline(always)]
        pub fn store(self, a: &mut [f32; 4]) {
            *a = self.0
        }
        #[inline(always)]
        pub fn from_bytes8(b: u64) -> (F4, F4) {
            let x = b.to_le_bytes().map(|v| v as f32);
            (F4([x[0], x[1], x[2], x[3]]), F4([x[4], x[5], x[6], x[7]]))
        }
        #[inline(always)]
        pub fn max(self, b: F4) -> F4 {
            F4(map(self.0, b.0, |x, y| if x > y { x } else { y }))
        }
        #[inline(always)]
        pub fn min(self, b: F4) -> F4 {
            F4(map(self.0, b.0, |x, y| if x < y { x } else { y }))
        }
        #[inline(always)]
        pub fn lt(self, b: F4) -> M4 {
            cmp(self.0, b.0, |x, y| x < y)
        }
        #[inline(always)]
        pub fn gt(self, b: F4) -> M4 {
            cmp(self.0, b.0, |x, y| x > y)
        }
        #[inline(always)]
        pub fn le(self, b: F4) -> M4 {
            cmp(self.0, b.0, |x, y| x <= y)
        }
        #[inline(always)]
        pub fn eq(self, b: F4) -> M4 {
            cmp(self.0, b.0, |x, y| x == y)
        }
    }

    impl M4 {
        #[inline(always)]
        pub fn or(self, b: M4) -> M4 {
            M4(std::array::from_fn(|i| self.0[i] | b.0[i]))
        }
        #[inline(always)]
        pub fn and(self, b: M4) -> M4 {
            M4(std::array::from_fn(|i| self.0[i] & b.0[i]))
        }
        #[inline(always)]
        pub fn and_not(self, b: M4) -> M4 {
            M4(std::array::from_fn(|i| self.0[i] & !b.0[i]))
        }
        #[inline(always)]
        pub fn bits(self) -> u32 {
            (0..4).map(|i| (self.0[i] as u32) << i).sum()
        }
    }

    macro_rules! binop {
        ($tr:ident, $f:ident, $op:tt) => {
            impl std::ops::$tr for F4 {
                type Output = F4;
                #[inline(always)]
                fn $f(self, b: F4) -> F4 {
                    F4(map(self.0, b.0, |x, y| x $op y))
                }
            }
        };
    }
    binop!(Add, add, +);
    binop!(Sub, sub, -);
    binop!(Mul, mul, *);
    binop!(Div, div, /);
}

pub use imp::F4;

/// Ask for the cache line holding `p` (no effect where unsupported).
#[inline(always)]
pub fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch never faults, whatever the address.
    unsafe {
        std::arch::x86_64::_mm_prefetch(p as *const i8, std::arch::x86_64::_MM_HINT_T0)
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// Prefetch every cache line of the `T` at `p` (a loop of constant length:
/// unrolled), which need not be valid (a prefetch never faults): no bounds check for an index about to be used.
#[inline(always)]
pub fn prefetch_lines<T>(p: *const T) {
    let a = p as *const u8;
    let n = std::mem::size_of::<T>();
    let mut off = 0;
    while off < n {
        prefetch(a.wrapping_add(off));
        off += 64;
    }
    // the last byte's line, unless lines and `T` line up (a constant)
    if !(std::mem::align_of::<T>() % 64 == 0 && n % 64 == 0) {
        prefetch(a.wrapping_add(n - 1));
    }
}
