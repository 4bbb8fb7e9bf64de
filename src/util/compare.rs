//! Comparing two 8-bit images, pixel by pixel, and drawing where they
//! differ: the one comparison the accuracy report, the benchmark and the
//! golden-image tests share; and resolving a supersampled frame to the
//! size compared.

/// The difference of two images over the pixels compared, channel by
/// channel (red, green, blue; alpha is ignored).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Diff {
    /// Largest channel difference of each pixel, LSB; 0 where not compared.
    pub worst: Vec<u8>,
    /// Pixels compared.
    pub pixels: usize,
    /// Sums over the compared channels: of squared and of absolute
    /// differences.
    pub sum_sq: f64,
    pub sum_abs: f64,
    /// Largest channel difference, LSB.
    pub max: u8,
}

impl Diff {
    /// `a` against `b`, both `channels` (3 or 4) bytes a pixel, over the
    /// pixels where `compared` says so (all of them without one).
    pub fn of(a: &[u8], b: &[u8], channels: usize, compared: Option<&[bool]>) -> Diff {
        let n = a.len().min(b.len()) / channels;
        let mut d = Diff {
            worst: vec![0; n],
            ..Diff::default()
        };
        for i in 0..n {
            if compared.is_some_and(|m| !m.get(i).copied().unwrap_or(false)) {
                continue;
            }
            let mut worst = 0u8;
            for c in 0..3 {
                let x = a[i * channels + c].abs_diff(b[i * channels + c]);
                d.sum_sq += (x as f64) * (x as f64);
                d.sum_abs += x as f64;
                worst = worst.max(x);
            }
            d.worst[i] = worst;
            d.max = d.max.max(worst);
            d.pixels += 1;
        }
        d
    }

    /// Channels compared.
    pub fn channels(&self) -> usize {
        3 * self.pixels
    }

    /// Root mean square over the compared channels, LSB.
    pub fn rmse(&self) -> f64 {
        match self.channels() {
            0 => 0.0,
            n => (self.sum_sq / n as f64).sqrt(),
        }
    }

    /// Mean absolute difference over the compared channels, LSB.
    pub fn mean_abs(&self) -> f64 {
        match self.channels() {
            0 => 0.0,
            n => self.sum_abs / n as f64,
        }
    }

    /// Share (0 to 1) of the compared pixels whose largest channel
    /// difference exceeds `lsb`.
    pub fn share_over(&self, lsb: u8) -> f64 {
        if self.pixels == 0 {
            return 0.0;
        }
        self.worst.iter().filter(|&&w| w > lsb).count() as f64 / self.pixels as f64
    }

    /// The part (0 to 1) of the squared error that the pixels whose largest
    /// channel difference exceeds `lsb` hold: how much of the RMSE a few
    /// pixels carry. `a`, `b` and `channels` are what [`Diff::of`] compared;
    /// only those pixels are read again (0 with no error).
    pub fn squared_share_over(&self, a: &[u8], b: &[u8], channels: usize, lsb: u8) -> f64 {
        if self.sum_sq <= 0.0 {
            return 0.0;
        }
        let large: f64 = (self.worst.iter().enumerate())
            .filter(|&(_, &w)| w > lsb)
            .map(|(i, _)| {
                (0..3)
                    .map(|c| (a[i * channels + c] as f64 - b[i * channels + c] as f64).powi(2))
                    .sum::<f64>()
            })
            .sum();
        large / self.sum_sq
    }
}

/// Root mean square of 255 (a - b) over the pixels where `compared` is
/// true, per RGB channel and over all three: [`Diff::rmse`] for colours in
/// [0, 1] that no 8-bit target has rounded, in LSB.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UnroundedRmse {
    pub all: f64,
    pub rgb: [f64; 3],
}

pub fn rmse_unrounded(a: &[[f32; 3]], b: &[[f32; 3]], compared: &[bool]) -> UnroundedRmse {
    let (mut sum_sq, mut pixels) = ([0.0f64; 3], 0usize);
    for ((pa, pb), _) in a.iter().zip(b).zip(compared).filter(|(_, &m)| m) {
        for c in 0..3 {
            sum_sq[c] += (255.0 * (pa[c] as f64 - pb[c] as f64)).powi(2);
        }
        pixels += 1;
    }
    if pixels == 0 {
        return UnroundedRmse::default();
    }
    let n = pixels as f64;
    UnroundedRmse {
        all: (sum_sq.iter().sum::<f64>() / (3.0 * n)).sqrt(),
        rgb: sum_sq.map(|s| (s / n).sqrt()),
    }
}

/// Pixels of an RGBA8 image that differ from `background` by more than
/// `tolerance` in some channel: the head, against a cleared target.
pub fn not_background(rgba: &[u8], background: [u8; 3], tolerance: u8) -> Vec<bool> {
    rgba.chunks(4)
        .map(|p| (0..3).any(|c| p[c].abs_diff(background[c]) > tolerance))
        .collect()
}

/// A heat map of per-pixel errors in LSB, `width` x `height` in the rows'
/// own order, as RGBA8 in the same order: black 0, blue up to 0.5 LSB,
/// green up to 1, yellow up to 2, red above 2, magenta for NaN or infinity;
/// grey where `mask` is false (not compared).
pub fn heat_map(width: u32, height: u32, err: &[f64], mask: &[bool]) -> Vec<u8> {
    let n = (width * height) as usize;
    let mut out = Vec::with_capacity(n * 4);
    for i in 0..n {
        let e = err[i];
        let c = if !mask[i] {
            [40, 40, 40]
        } else if !e.is_finite() {
            [255, 0, 255]
        } else if e == 0.0 {
            [0, 0, 0]
        } else if e <= 0.5 {
            [0, 0, (80.0 + 175.0 * e / 0.5) as u8]
        } else if e <= 1.0 {
            [0, 200, 60]
        } else if e <= 2.0 {
            [255, 220, 0]
        } else {
            [255, 0, 0]
        };
        out.extend_from_slice(&[c[0], c[1], c[2], 255]);
    }
    out
}

/// A frame drawn `factor` times larger in each direction (`width` x
/// `height`, `channels` values a pixel), resolved to the compared size by
/// the mean of each `factor` x `factor` block, as a supersampled target
/// resolves: each pixel the mean over its area, not the value at its
/// centre. Rows in either order; a partial block at the edge is dropped.
pub fn resolve(data: &[f32], channels: usize, width: u32, height: u32, factor: u32) -> Vec<f32> {
    let (w, h, f) = (width as usize, height as usize, factor.max(1) as usize);
    let (ow, oh) = (w / f, h / f);
    let mut out = vec![0.0f32; ow * oh * channels];
    for y in 0..oh * f {
        for x in 0..ow * f {
            let (src, dst) = ((y * w + x) * channels, ((y / f) * ow + x / f) * channels);
            for c in 0..channels {
                out[dst + c] += data[src + c];
            }
        }
    }
    let n = (f * f) as f32;
    out.iter_mut().for_each(|v| *v /= n);
    out
}

/// [`resolve`] of an RGBA8 frame, each mean rounded to the nearest level
/// (what an 8-bit resolve target stores).
pub fn resolve_rgba8(rgba: &[u8], width: u32, height: u32, factor: u32) -> Vec<u8> {
    let data: Vec<f32> = rgba.iter().map(|&b| b as f32).collect();
    let out = resolve(&data, 4, width, height, factor);
    out.iter()
        .map(|v| v.round().clamp(0.0, 255.0) as u8)
        .collect()
}

/// [`resolve`] of an RGB float frame.
pub fn resolve_rgb(rgb: &[[f32; 3]], width: u32, height: u32, factor: u32) -> Vec<[f32; 3]> {
    let data: Vec<f32> = rgb.iter().flatten().copied().collect();
    let out = resolve(&data, 3, width, height, factor);
    out.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_unrounded_rmse_counts_fractions_of_a_step_over_the_compared_pixels() {
        let q = 0.25 / 255.0;
        let a = [[0.5, 0.5, 0.5], [0.5, 0.5, 0.5], [0.0, 0.0, 0.0]];
        let b = [
            [0.5 + q, 0.5 - q, 0.5],
            [0.5, 0.5, 0.5 + 2.0 * q],
            [1.0, 1.0, 1.0],
        ];
        let rmse = rmse_unrounded(&a, &b, &[true, true, false]);
        // Squares 1/16, 1/16 and 1/4, one in each channel, over two pixels;
        // the third pixel is not compared.
        // The inputs are f32: a quarter step is exact to about 1e-5 LSB.
        let close = |x: f64, y: f64| (x - y).abs() < 1e-4;
        assert!(close(rmse.all, (0.375f64 / 6.0).sqrt()), "{rmse:?}");
        assert!(close(rmse.rgb[0], (1.0f64 / 32.0).sqrt()), "{rmse:?}");
        assert!(close(rmse.rgb[2], (1.0f64 / 8.0).sqrt()), "{rmse:?}");
        let none = rmse_unrounded(&a, &b, &[false; 3]);
        assert_eq!(none, UnroundedRmse::default());
    }

    #[test]
    fn the_large_errors_share_is_their_part_of_the_compared_squared_error() {
        let a = [0, 0, 0, 255, 0, 0, 0, 255, 0, 0, 0, 255];
        let b = [6, 0, 0, 255, 1, 1, 0, 255, 9, 9, 9, 255];
        // The third pixel is not compared: it is in neither sum.
        let d = Diff::of(&a, &b, 4, Some(&[true, true, false]));
        assert_eq!(d.squared_share_over(&a, &b, 4, 4), 36.0 / 38.0);
        assert_eq!(d.squared_share_over(&a, &b, 4, 6), 0.0);
        let same = Diff::of(&a, &a, 4, None);
        assert_eq!(same.squared_share_over(&a, &a, 4, 4), 0.0);
    }

    #[test]
    fn a_resolve_is_the_mean_of_each_block() {
        // 4 x 2 RGBA8 pixels to 2 x 1: the left block's red 0, 10, 20, 31
        // is 15.25, stored 15; the right block is flat.
        let mut rgba = vec![0u8; 4 * 2 * 4];
        for (i, r) in [0u8, 10, 200, 200, 20, 31, 200, 200].iter().enumerate() {
            rgba[4 * i] = *r;
            rgba[4 * i + 3] = 255;
        }
        let out = resolve_rgba8(&rgba, 4, 2, 2);
        assert_eq!(out, vec![15, 0, 0, 255, 200, 0, 0, 255]);
        let rgb = [
            [0.0, 1.0, 0.5],
            [1.0, 1.0, 0.5],
            [0.0, 0.0, 0.5],
            [1.0, 0.0, 0.5],
        ];
        assert_eq!(resolve_rgb(&rgb, 2, 2, 2), vec![[0.5, 0.5, 0.5]]);
        // A factor of 1 changes nothing; an odd edge is dropped.
        assert_eq!(resolve_rgb(&rgb, 2, 2, 1), rgb.to_vec());
        assert_eq!(resolve(&[1.0, 2.0, 3.0], 1, 3, 1, 2).len(), 0);
    }

    #[test]
    fn identical_images_do_not_differ() {
        let a = [10, 20, 30, 255, 40, 50, 60, 255];
        let d = Diff::of(&a, &a, 4, None);
        assert_eq!((d.pixels, d.max, d.rmse(), d.mean_abs()), (2, 0, 0.0, 0.0));
        assert_eq!(d.share_over(0), 0.0);
    }

    #[test]
    fn the_mask_limits_what_is_compared() {
        let a = [0, 0, 0, 255, 0, 0, 0, 255];
        let b = [3, 0, 0, 255, 100, 100, 100, 255];
        let d = Diff::of(&a, &b, 4, Some(&[true, false]));
        assert_eq!((d.pixels, d.max, d.worst.clone()), (1, 3, vec![3, 0]));
        assert!((d.rmse() - 3.0f64.sqrt()).abs() < 1e-12);
        assert_eq!(d.mean_abs(), 1.0);
        assert_eq!(d.share_over(2), 1.0);
    }

    #[test]
    fn heat_map_colours_follow_the_error() {
        let heat = heat_map(
            2,
            2,
            &[0.0, 0.25, f64::NAN, 5.0],
            &[true, true, true, false],
        );
        assert_eq!(&heat[0..4], &[0, 0, 0, 255]);
        assert_eq!(heat[6], 167);
        assert_eq!(&heat[8..12], &[255, 0, 255, 255]);
        assert_eq!(&heat[12..16], &[40, 40, 40, 255]);
    }
}
