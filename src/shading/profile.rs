//! The skin's diffusion profile as a sum of six Gaussians, after d'Eon and
//! Luebke, "Advanced Techniques for Realistic Real-Time Skin Rendering"
//! (GPU Gems 3, ch. 14, table 14-1): variances in mm² and per-channel
//! weights. The groundwork of the diffusion techniques beyond the paper
//! (docs/MODEL.md, "Beyond the paper"): plain maths, no GL.

/// Variances of the six Gaussians, mm².
pub const VARIANCES_MM2: [f64; 6] = [0.0064, 0.0484, 0.187, 0.567, 1.99, 7.41];
/// Weights per channel (red, green, blue); each channel's weights sum to 1.
pub const WEIGHTS: [[f64; 6]; 3] = [
    [0.233, 0.100, 0.118, 0.113, 0.358, 0.078],
    [0.455, 0.336, 0.198, 0.007, 0.004, 0.0],
    [0.649, 0.344, 0.0, 0.007, 0.0, 0.0],
];
/// Kernels reach three standard deviations of the widest Gaussian.
pub const KERNEL_SIGMAS: f64 = 3.0;
/// The separable kernels' tap counts the sample builds (Jimenez et al. use
/// 11 to 25 on consoles and PCs); screen-space scattering's setting.
pub const KERNEL_SAMPLE_COUNTS: [usize; 3] = [11, 17, 25];

/// The widest reach of the profile, mm.
pub fn radius_mm() -> f64 {
    KERNEL_SIGMAS * VARIANCES_MM2[5].sqrt()
}

/// The radial profile R(r) per channel, 1/mm²: a sum of normalised 2-D
/// Gaussians G(v, r) = exp(-r² / 2v) / (2π v).
pub fn radial(r_mm: f64) -> [f64; 3] {
    let g = |v: f64| (-r_mm * r_mm / (2.0 * v)).exp() / (2.0 * std::f64::consts::PI * v);
    WEIGHTS.map(|w| w.iter().zip(VARIANCES_MM2).map(|(w, v)| w * g(v)).sum())
}

/// The profile along one axis, 1/mm: the sum of normalised 1-D Gaussians,
/// what a separable (Jimenez et al.) blur applies in each of its two passes.
pub fn along_axis(x_mm: f64) -> [f64; 3] {
    let g = |v: f64| (-x_mm * x_mm / (2.0 * v)).exp() / (2.0 * std::f64::consts::PI * v).sqrt();
    WEIGHTS.map(|w| w.iter().zip(VARIANCES_MM2).map(|(w, v)| w * g(v)).sum())
}

/// Transmittance through `d_mm` of tissue, T(d) = Σ wᵢ exp(-d² / 2vᵢ):
/// Jimenez et al. 2010's sum of the profile's Gaussians at the distance the
/// light crossed, each scaled to 1 at d = 0, with the variances of this
/// profile's own convention, G(v, r) = exp(-r² / 2v) / 2πv. (Jimenez's
/// shader writes exp(-d² / vᵢ) with d scaled by an artist's factor; in real
/// millimetres that halves each variance: red through 2 mm would pass 9.3 %
/// instead of 19.4 %.) 1 at d = 0.
pub fn transmittance(d_mm: f64) -> [f64; 3] {
    WEIGHTS.map(|w| {
        w.iter()
            .zip(VARIANCES_MM2)
            .map(|(w, v)| w * (-d_mm * d_mm / (2.0 * v)).exp())
            .sum()
    })
}

/// One tap of a 1-D kernel: offset in mm and per-channel weight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tap {
    pub offset_mm: f64,
    pub weight: [f64; 3],
}

/// A separable kernel of `samples` taps (odd, at least 3) over
/// ±[`radius_mm`]. Taps crowd toward the centre (offset ∝ t², t uniform in
/// [-1, 1]), where the narrow Gaussians need them. Each tap stands for the
/// span halfway to its neighbours, and weighs the profile's mass over that
/// span: each Gaussian integrated exactly (through erf), not sampled at the
/// tap, since the narrow ones change many times over within one span. The
/// end taps also take the mass beyond the kernel's reach, so each channel
/// sums to 1 and a blur neither brightens nor darkens.
pub fn kernel(samples: usize) -> Vec<Tap> {
    let n = samples.max(3) | 1;
    let half = (n / 2) as f64;
    let offsets: Vec<f64> = (0..n)
        .map(|i| {
            let t = (i as f64 - half) / half;
            radius_mm() * t * t.abs()
        })
        .collect();
    let mut taps: Vec<Tap> = (0..n)
        .map(|i| {
            let lo = if i == 0 {
                f64::NEG_INFINITY
            } else {
                0.5 * (offsets[i - 1] + offsets[i])
            };
            let hi = if i + 1 == n {
                f64::INFINITY
            } else {
                0.5 * (offsets[i] + offsets[i + 1])
            };
            Tap {
                offset_mm: offsets[i],
                weight: mass_along_axis(lo, hi),
            }
        })
        .collect();
    // Mirror the positive side, so rounding cannot make the kernel lean.
    for i in 0..n / 2 {
        taps[i].weight = taps[n - 1 - i].weight;
    }
    // The masses add up to 1 already; this removes the rounding.
    for c in 0..3 {
        let sum: f64 = taps.iter().map(|t| t.weight[c]).sum();
        for t in &mut taps {
            t.weight[c] /= sum;
        }
    }
    taps
}

/// The 1-D profile's mass between `lo_mm` and `hi_mm` per channel: each
/// Gaussian's share of the interval, Φ(hi / σ) − Φ(lo / σ).
pub fn mass_along_axis(lo_mm: f64, hi_mm: f64) -> [f64; 3] {
    let share = |v: f64| normal_cdf(hi_mm / v.sqrt()) - normal_cdf(lo_mm / v.sqrt());
    let shares = VARIANCES_MM2.map(share);
    WEIGHTS.map(|w| w.iter().zip(shares).map(|(w, s)| w * s).sum())
}

/// The standard normal distribution's cumulative probability at `x`.
pub fn normal_cdf(x: f64) -> f64 {
    if x == f64::INFINITY {
        return 1.0;
    }
    if x == f64::NEG_INFINITY {
        return 0.0;
    }
    let e = erfc(x.abs() / std::f64::consts::SQRT_2) * 0.5;
    if x >= 0.0 {
        1.0 - e
    } else {
        e
    }
}

/// The complementary error function for x >= 0, by the Chebyshev fit of
/// Press et al., "Numerical Recipes" (2nd ed., section 6.2, erfcc):
/// relative error under 1.2e-7 everywhere.
fn erfc(x: f64) -> f64 {
    const C: [f64; 10] = [
        -1.26551223,
        1.00002368,
        0.37409196,
        0.09678418,
        -0.18628806,
        0.27886807,
        -1.13520398,
        1.48851587,
        -0.82215223,
        0.17087277,
    ];
    let t = 1.0 / (1.0 + 0.5 * x);
    let poly = C.iter().rev().fold(0.0, |acc, &c| acc * t + c);
    t * (-x * x + poly).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_channel_weighs_one() {
        for w in WEIGHTS {
            assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        assert_eq!(
            transmittance(0.0).map(|t| (t - 1.0).abs() < 1e-12),
            [true; 3]
        );
    }

    #[test]
    fn the_radial_profile_integrates_to_one_and_red_reaches_farthest() {
        // ∫ R(r) 2π r dr by the midpoint rule to 10 standard deviations.
        let (steps, end) = (200_000, 10.0 * VARIANCES_MM2[5].sqrt());
        let dr = end / steps as f64;
        let mut total = [0.0; 3];
        for k in 0..steps {
            let r = (k as f64 + 0.5) * dr;
            let p = radial(r);
            for c in 0..3 {
                total[c] += p[c] * 2.0 * std::f64::consts::PI * r * dr;
            }
        }
        for t in total {
            assert!((t - 1.0).abs() < 1e-6, "{total:?}");
        }
        let far = radial(3.0);
        assert!(far[0] > far[1] && far[1] > far[2]);
        let t = transmittance(2.0);
        assert!(
            t[0] > t[1] && t[1] > t[2],
            "back-lit thin tissue glows red: {t:?}"
        );
        // The variances' own convention: red through 2 mm passes 19.4 %.
        assert!((t[0] - 0.194).abs() < 5e-4, "{t:?}");
    }

    #[test]
    fn each_tap_weighs_the_profile_mass_of_its_span() {
        // Against the midpoint rule over each tap's span (and the tails for
        // the end taps), fine enough for the narrowest Gaussian.
        let integral = |lo: f64, hi: f64| {
            let steps = 20_000;
            let dx = (hi - lo) / steps as f64;
            let mut m = [0.0; 3];
            for k in 0..steps {
                let p = along_axis(lo + (k as f64 + 0.5) * dx);
                for c in 0..3 {
                    m[c] += p[c] * dx;
                }
            }
            m
        };
        let reach = 12.0 * VARIANCES_MM2[5].sqrt();
        for n in [11, 17, 25] {
            let k = kernel(n);
            for i in 0..n {
                let lo = if i == 0 {
                    -reach
                } else {
                    0.5 * (k[i - 1].offset_mm + k[i].offset_mm)
                };
                let hi = if i + 1 == n {
                    reach
                } else {
                    0.5 * (k[i].offset_mm + k[i + 1].offset_mm)
                };
                let m = integral(lo, hi);
                for (c, (&w, &exact)) in k[i].weight.iter().zip(&m).enumerate() {
                    assert!(
                        (w - exact).abs() < 2e-6,
                        "{n} taps, tap {i}, channel {c}: {w} vs {exact}"
                    );
                }
            }
        }
        // The 11-tap red kernel's centre: the profile's value times the
        // span would give 0.425; the mass over the span is 0.368.
        let centre = kernel(11)[5].weight[0];
        assert!((centre - 0.368).abs() < 1e-3, "{centre}");
        assert!((normal_cdf(1.0) - 0.841_344_746).abs() < 1e-7);
    }

    #[test]
    fn kernels_sum_to_one_per_channel_and_are_symmetric() {
        for n in [11, 17, 25] {
            let k = kernel(n);
            assert_eq!(k.len(), n);
            for c in 0..3 {
                let s: f64 = k.iter().map(|t| t.weight[c]).sum();
                assert!((s - 1.0).abs() < 1e-12, "{n} taps, channel {c}: {s}");
                assert!(k.iter().all(|t| t.weight[c] >= 0.0));
            }
            for i in 0..n {
                let (a, b) = (k[i], k[n - 1 - i]);
                assert!((a.offset_mm + b.offset_mm).abs() < 1e-12);
                assert_eq!(a.weight, b.weight);
            }
            assert_eq!(k[n / 2].offset_mm, 0.0);
            assert!((k[n - 1].offset_mm - radius_mm()).abs() < 1e-12);
        }
    }
}
