//! Image comparison for snapshot tests: a per-pixel tolerance plus a bound
//! on the fraction of pixels allowed to exceed it.
//!
//! Software rasterisers differ slightly between drivers (lavapipe and
//! llvmpipe: ±1 in about 0.01 % of pixels plus a few edge pixels by more),
//! so goldens are compared with a tolerance, never byte for byte.

/// Tolerances of a comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Largest per-channel difference (0–255) that still counts as equal.
    pub per_pixel: u8,
    /// Largest fraction of pixels (0–1) allowed to differ by more.
    pub max_fraction: f64,
}

/// The outcome of comparing two images.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// Pixels whose largest channel difference exceeds the tolerance.
    pub differing: usize,
    /// All pixels.
    pub total: usize,
    /// Largest channel difference anywhere.
    pub max_difference: u8,
}

impl Comparison {
    /// Fraction of differing pixels.
    pub fn fraction(&self) -> f64 {
        self.differing as f64 / self.total.max(1) as f64
    }

    /// Whether the comparison passes `tolerance`.
    pub fn passes(&self, tolerance: &Tolerance) -> bool {
        self.fraction() <= tolerance.max_fraction
    }
}

/// Compare two RGBA8 images of the same size; `None` when sizes differ.
pub fn compare(a: &[u8], b: &[u8], tolerance: &Tolerance) -> Option<Comparison> {
    if a.len() != b.len() || !a.len().is_multiple_of(4) {
        return None;
    }
    let mut differing = 0;
    let mut max_difference = 0u8;
    for (pa, pb) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        let d = pa.iter().zip(pb).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0);
        max_difference = max_difference.max(d);
        if d > tolerance.per_pixel {
            differing += 1;
        }
    }
    Some(Comparison { differing, total: a.len() / 4, max_difference })
}

/// A visual diff: the expected image dimmed, with pixels beyond the
/// tolerance in red (brighter for larger differences).
pub fn diff_image(a: &[u8], b: &[u8], tolerance: &Tolerance) -> Vec<u8> {
    let mut out = Vec::with_capacity(a.len());
    for (pa, pb) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        let d = pa.iter().zip(pb).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0);
        if d > tolerance.per_pixel {
            out.extend_from_slice(&[128u8.saturating_add(d / 2), 0, 0, 255]);
        } else {
            let grey = ((u16::from(pb[0]) + u16::from(pb[1]) + u16::from(pb[2])) / 9) as u8;
            out.extend_from_slice(&[grey, grey, grey, 255]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const TOL: Tolerance = Tolerance { per_pixel: 8, max_fraction: 0.01 };

    #[test]
    fn identical_and_slightly_different_images_pass() {
        let a = vec![100u8; 4 * 100];
        let mut b = a.clone();
        b[0] = 108;
        let c = compare(&a, &b, &TOL).unwrap();
        assert_eq!((c.differing, c.max_difference), (0, 8));
        assert!(c.passes(&TOL));
    }

    #[test]
    fn large_changes_fail() {
        let a = vec![100u8; 4 * 100];
        let mut b = a.clone();
        for px in b.chunks_exact_mut(4).take(2) {
            px[1] = 200;
        }
        let c = compare(&a, &b, &TOL).unwrap();
        assert_eq!(c.differing, 2);
        assert!(!c.passes(&TOL));
        assert!(compare(&a, &b[..8], &TOL).is_none());
        let d = diff_image(&a, &b, &TOL);
        assert_eq!(&d[..4], &[178, 0, 0, 255]);
    }
}
