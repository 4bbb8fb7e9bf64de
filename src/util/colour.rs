//! Colour and Fresnel facts that every part of the sample shares: the sRGB
//! transfer functions both ways and Schlick's Fresnel with skin's F0, each
//! as the shaders compute it (shaders/skin_common.glsl), once; the shaders'
//! sRGB encode is a fit to the exact curve here ([`SRGB_ENCODE_FIT`]).
//!
//! Generic over [`Scalar`] so that the f64 reference, its fp16 emulation,
//! the f32 texture bakers and the build script all call the same code; only
//! `std`, so build.rs can mount this file.

use std::ops::{Add, Div, Mul, Sub};

/// What these functions need of a number type.
pub trait Scalar:
    Copy
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
{
    /// A constant, rounded to this type.
    fn of(x: f64) -> Self;
    fn powf(self, p: Self) -> Self;
}

impl Scalar for f64 {
    fn of(x: f64) -> f64 {
        x
    }
    fn powf(self, p: f64) -> f64 {
        f64::powf(self, p)
    }
}

impl Scalar for f32 {
    fn of(x: f64) -> f32 {
        x as f32
    }
    fn powf(self, p: f32) -> f32 {
        f32::powf(self, p)
    }
}

/// Schlick's F0 for skin: ((n - 1) / (n + 1))² = 0.028 for a refractive
/// index n = 1.4 (d'Eon and Luebke, GPU Gems 3 ch. 14). The shaders'
/// `F0_SKIN`.
pub const F0_SKIN: f64 = 0.028;

/// `x^p` for p > 0, and its limit 0 where x is not positive (GLSL leaves
/// pow undefined for x < 0): skin_common.glsl `pow_safe` for the positive
/// powers used here.
fn pow_positive<T: Scalar>(x: T, p: T) -> T {
    if x > T::of(0.0) {
        x.powf(p)
    } else {
        T::of(0.0)
    }
}

/// IEC 61966-2-1 sRGB decoding of an encoded value in [0, 1].
pub fn srgb_to_linear<T: Scalar>(encoded: T) -> T {
    if encoded <= T::of(0.04045) {
        encoded / T::of(12.92)
    } else {
        pow_positive((encoded + T::of(0.055)) / T::of(1.055), T::of(2.4))
    }
}

/// IEC 61966-2-1 sRGB encoding of a linear value in [0, 1].
pub fn linear_to_srgb<T: Scalar>(linear: T) -> T {
    if linear <= T::of(0.0031308) {
        linear * T::of(12.92)
    } else {
        T::of(1.055) * pow_positive(linear, T::of(1.0 / 2.4)) - T::of(0.055)
    }
}

/// The shaders' sRGB encode above the knee (skin_common.glsl
/// `linear_to_srgb`): 1.055 x^(1/2.4) - 0.055 fitted as
/// a sqrt(x) + b x^(1/4) + c x^(1/8) + d x, three square roots where the
/// exact curve needs a pow, which llvmpipe computes as an exp2 of a log2.
/// Weighted least squares on (0.0031308, 1] with the weights summing to 1
/// (exact at 1), refined towards minimax; its error there is under 0.012
/// of an 8-bit step in f32 (tested below).
pub const SRGB_ENCODE_FIT: [f32; 4] = [0.6426715, 0.71184194, -0.33677137, -0.017742071];

/// [`linear_to_srgb`] as the shaders compute it, in f32.
pub fn linear_to_srgb_fit(linear: f32) -> f32 {
    if linear <= 0.0031308 {
        return linear.max(0.0) * 12.92;
    }
    let [a, b, c, d] = SRGB_ENCODE_FIT;
    let r2 = linear.sqrt();
    let r4 = r2.sqrt();
    let r8 = r4.sqrt();
    (a * r2 + b * r4 + c * r8 + d * linear).min(1.0)
}

/// The 8-bit code nearest to the sRGB encoding of `linear` (clamped to
/// [0, 1]).
pub fn linear_to_srgb8(linear: f64) -> u8 {
    (linear_to_srgb(linear.clamp(0.0, 1.0)) * 255.0).round() as u8
}

/// Schlick 1994, "An Inexpensive BRDF Model for Physically-based
/// Rendering": F(mu) = F0 + (1 - F0)(1 - mu)^5 with skin's F0, mu = the
/// cosine between the light (or view) and the half vector, clamped to
/// [0, 1]. skin_common.glsl `F_Schlick`.
pub fn f_schlick<T: Scalar>(mu: T) -> T {
    let f0 = T::of(F0_SKIN);
    let one = T::of(1.0);
    let mu = if mu < T::of(0.0) {
        T::of(0.0)
    } else if mu > one {
        one
    } else {
        mu
    };
    f0 + (one - f0) * pow_positive(one - mu, T::of(5.0))
}

/// Schlick's F averaged over the hemisphere, cosine-weighted:
/// 2 ∫ F(mu) mu dmu = F0 + (1 - F0) / 21. skin_common.glsl `F_AVG`.
pub const F_AVG: f64 = F0_SKIN + (1.0 - F0_SKIN) / 21.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips_and_meets_at_the_knee() {
        for i in 0..=255 {
            let e = i as f64 / 255.0;
            assert!((linear_to_srgb(srgb_to_linear(e)) - e).abs() < 1e-12, "{i}");
            assert_eq!(linear_to_srgb8(srgb_to_linear(e)), i as u8);
        }
        // The two pieces of the curve meet (to the standard's rounding).
        let knee = 0.04045;
        let hi = ((knee + 0.055) / 1.055f64).powf(2.4);
        assert!((srgb_to_linear(knee) - hi).abs() < 1e-7);
        assert_eq!(srgb_to_linear(0.5f32), srgb_to_linear(0.5f64) as f32);
    }

    #[test]
    fn the_shaders_srgb_encode_is_within_an_eightieth_of_a_step() {
        let n = 1_000_000;
        let worst = (0..=n)
            .map(|k| {
                let x = k as f64 / n as f64;
                let fit = linear_to_srgb_fit(x as f32) as f64;
                (fit - linear_to_srgb(x)).abs() * 255.0
            })
            .fold(0.0, f64::max);
        assert!(worst < 0.012, "{worst} of an 8-bit step");
        assert!(linear_to_srgb_fit(1.0) <= 1.0 && linear_to_srgb_fit(1.0) > 1.0 - 1e-6);
        // Continuous at the knee to well under a step.
        let knee = 0.0031308f32;
        let [a, b, c, d] = SRGB_ENCODE_FIT;
        let above =
            a * knee.sqrt() + b * knee.sqrt().sqrt() + c * knee.sqrt().sqrt().sqrt() + d * knee;
        assert!((above - knee * 12.92).abs() * 255.0 < 0.012);
    }

    #[test]
    fn the_shaders_hold_the_same_fit() {
        let [a, b, c, d] = SRGB_ENCODE_FIT;
        let line = format!("const vec4 SRGB_ENCODE_FIT = vec4({a:?}, {b:?}, {c:?}, {d:?});");
        assert!(crate::shading::glsl::SKIN_COMMON.contains(&line), "{line}");
    }

    #[test]
    fn schlick_spans_f0_to_one_and_its_mean_is_the_integral() {
        assert_eq!(f_schlick(1.0), F0_SKIN);
        assert_eq!(f_schlick(0.0), 1.0);
        assert_eq!(f_schlick(-2.0), 1.0);
        let n = 100_000;
        let mean: f64 = (0..n)
            .map(|k| {
                let mu = (k as f64 + 0.5) / n as f64;
                2.0 * f_schlick(mu) * mu / n as f64
            })
            .sum();
        assert!((mean - F_AVG).abs() < 1e-9, "{mean} vs {F_AVG}");
    }
}
