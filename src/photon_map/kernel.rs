//! Density-estimation kernels on the tangent disk of radius r, each
//! normalised so that its integral over the disk is 1 (units 1/m²).

use std::f32::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// Uniform: 1/(π r²).
    Box,
    /// Jensen's cone filter (k = 1): 3/(π r²) · (1 − d/r).
    Cone,
    /// Epanechnikov: 2/(π r²) · (1 − d²/r²).
    Epanechnikov,
}

impl Kernel {
    /// Weight of a photon at squared distance `d2` from the query, radius² `r2`.
    #[inline]
    pub fn weight(&self, d2: f32, r2: f32) -> f32 {
        if !(r2 > 0.0) || d2 > r2 {
            return 0.0;
        }
        let inv_area = 1.0 / (PI * r2);
        match self {
            Kernel::Box => inv_area,
            Kernel::Cone => 3.0 * inv_area * (1.0 - (d2 / r2).sqrt()),
            Kernel::Epanechnikov => 2.0 * inv_area * (1.0 - d2 / r2),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each kernel integrates to 1 over its disk (midpoint rule in rings).
    #[test]
    fn kernels_integrate_to_one() {
        for k in [Kernel::Box, Kernel::Cone, Kernel::Epanechnikov] {
            let (r, n) = (0.7f32, 20000);
            let mut s = 0.0f64;
            for i in 0..n {
                let d = (i as f32 + 0.5) / n as f32 * r;
                s += (k.weight(d * d, r * r) * 2.0 * PI * d * (r / n as f32)) as f64;
            }
            assert!((s - 1.0).abs() < 1e-3, "{k:?}: {s}");
        }
    }
}
