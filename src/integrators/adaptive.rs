//! Per-pixel adaptive sampling for the pixel driver (as Cycles' adaptive sampling): after a
//! minimum of samples, a pixel stops once the estimated rel_mse of it and of its 8
//! neighbours (the film's half-buffer estimate, [`Film::pixel_errors`]) is at most the
//! threshold. The neighbourhood keeps a pixel whose own two halves agree by chance sampling
//! while the region around it is still noisy. A stopped pixel stays stopped, so the result
//! depends only on the samples, never on threads or timing.

use crate::film::Film;

/// Clear `active[i]` for every pixel of the crop whose 3×3 neighbourhood has an estimated
/// rel_mse ≤ `threshold` (pixels without an estimate yet stay active); returns how many are
/// still active.
pub fn update_active(film: &Film, active: &mut [bool], threshold: f64) -> usize {
    let Some(e) = film.pixel_errors() else {
        return active.iter().filter(|a| **a).count();
    };
    let (w, h) = (film.crop.w as usize, film.crop.h as usize);
    let mut still = 0;
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            if !active[i] {
                continue;
            }
            let mut worst = 0.0f64;
            for yy in y.saturating_sub(1)..(y + 2).min(h) {
                for xx in x.saturating_sub(1)..(x + 2).min(w) {
                    let v = e[yy * w + xx];
                    worst = if v.is_nan() {
                        f64::INFINITY
                    } else {
                        worst.max(v)
                    };
                    if worst.is_infinite() {
                        break;
                    }
                }
            }
            if worst <= threshold {
                active[i] = false;
            } else {
                still += 1;
            }
        }
    }
    still
}
