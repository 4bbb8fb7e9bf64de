//! Pre-integrated skin: the diffusion profile integrated once, around a
//! ring, against the light's falloff, and looked up per pixel by N.L and
//! curvature. Penner and Borshukov, "Pre-Integrated Skin Shading" (GPU Pro
//! 2, 2011), and Penner's SIGGRAPH 2011 course talk.
//!
//! # The model
//!
//! A point on a surface of curvature κ = 1/r (1/mm) is taken to sit on a
//! ring of radius r, lit from a direction at angle θ to its normal
//! (cos θ = N.L). Light entering the ring at angle x from the point comes
//! out there weighted by the profile at the chord between them
//! (src/shading/profile.rs, six Gaussians of d'Eon and Luebke), so per channel
//!
//! D(θ, r) = ∫ f(cos(θ + x)) R(2r sin(|x|/2)) dx / ∫ R(2r sin(|x|/2)) dx,
//!
//! x over [-π, π], with f(μ) = max(μ, 0) (1 - F(max(μ, 0))) the irradiance
//! that gets in (Schlick's Fresnel, F0 = 0.028, as docs/MODEL.md has
//! it). The shader shades with A (1 - F_AVG) I c_L D(N.L, κ) in place of
//! the local model's A (1 - F_AVG) I c_L f(N.L): as κ → 0 the profile
//! shrinks to a point on the ring and D → f, so flat skin looks exactly as
//! in the local model, and where the surface bends the light wraps past
//! the terminator, red farthest (the red profile is the widest).
//!
//! What it fakes: every point is on a ring whose axis is normal to the
//! light (a sphere would spread over two directions, the ring spreads in
//! one); there is no shadowing and no detail from the normal map (Penner
//! blurs the normal per channel for that; this sample does not). Around a
//! ring the integral moves light and creates none (∫ D dθ = ∫ f dθ, checked
//! to 1e-9); over a sphere lit from one side, where the ring model is not
//! exact, it gives back up to 2.2 % more power than came in (red, at
//! [`KAPPA_MAX_PER_MM`], measured 2.23 %; 0.12 % at 0.1/mm), a test holds
//! it under 2.3 %.
//!
//! # The texture
//!
//! [`table`] is [`NOL_COLUMNS`] × [`KAPPA_ROWS`] RGBA8, rows of increasing
//! κ from the first (GL's t = 0) row; alpha is 255 and unused. Sample it
//! with LINEAR filtering, CLAMP_TO_EDGE, no mipmaps, at the coordinates
//! [`texture_coordinates`] gives, which put the first and last texel
//! centres on N.L = -1 and 1 and on κ = 0 and [`KAPPA_MAX_PER_MM`], so the
//! κ = 0 row is the local model itself:
//!
//! ```glsl
//! // NOL_COLUMNS, KAPPA_ROWS, KAPPA_MAX_PER_MM as in src/shading/preintegrated.rs
//! vec2 size = vec2(NOL_COLUMNS, KAPPA_ROWS);
//! // NoL = dot(N, L) unclamped: the table needs the dark side.
//! vec2 t = vec2(NoL * 0.5 + 0.5, clamp(kappa / KAPPA_MAX_PER_MM, 0.0, 1.0));
//! vec3 e = texture2D(preintegrated, (0.5 + (size - 1.0) * t) / size).rgb;
//! vec3 D = e * e; // stored as sqrt(D): see "Storage"
//! ```
//!
//! Curvatures past [`KAPPA_MAX_PER_MM`] clamp to its row.
//!
//! # Storage and size, measured
//!
//! Errors of the bilinear-sampled u8 table against [`evaluate`], in 8-bit
//! output steps (LSB) of what a user sees: exact sRGB encode of a mid-grey
//! albedo (sRGB 0.5, linear 0.214) × (1 - F_AVG) × D, at I = 1, unrounded,
//! over a grid five times finer than the texels both ways, all channels
//! (f64 on the CPU with exact filter weights; the `figures` test prints
//! them), max / RMS:
//!
//! | N.L × κ texels | D stored linear | √D stored (chosen) |
//! |----------------|-----------------|--------------------|
//! | 64 × 16        | 1.56 / 0.25     | 0.39 / 0.083       |
//! | 128 × 4        | 1.50 / 0.25     | 0.69 / 0.088       |
//! | 128 × 8        | 1.28 / 0.23     | 0.31 / 0.076       |
//! | **128 × 16**   | 1.28 / 0.24     | **0.31 / 0.077**   |
//! | 128 × 32       | 1.28 / 0.26     | 0.33 / 0.078       |
//! | 256 × 64       | 1.28 / 0.28     | 0.32 / 0.085       |
//!
//! Linear storage cannot get under 1.28 LSB at any size: its first step
//! above 0 is 1/255 of the light, which sRGB shows as more than one output
//! step in the shadow. √D spends its steps where the eye needs them, and
//! where D ∝ μ² (the terminator at κ = 0) √D is linear in N.L, so the
//! filter is exact there. From 128 × 8 up the error is the floor of the
//! table's own rounding, 0.31 LSB, under the 0.5 LSB that the final 8-bit
//! write rounds by anyway; 16 rows keep a margin over 8. Rows are linear in κ: at 128 × 16,
//! rows linear in √κ measured 0.32 / 0.077 and rows linear in κ² 0.95 /
//! 0.081. The error scales with HDR intensity I. GPUs filter with 8-bit
//! sub-texel weights, which these figures do not model.
//!
//! # Build
//!
//! [`table`] integrates each row exactly (see [`row`]) in 3 to 4 ms of CPU
//! (release, one thread, on the 2-core development machine under load; the
//! `time_table` test), [`evaluate`] per texel would take 60 ms. This file
//! uses nothing but src/shading/profile.rs, src/util/colour.rs and std,
//! so build.rs mounts the three to build the table at build time.

use crate::shading::profile;
use crate::util::colour::{f_schlick, F0_SKIN as F0};

/// Columns: N.L from -1 to 1, texel centres on both ends.
pub const NOL_COLUMNS: usize = 128;

/// Rows: κ from 0 to [`KAPPA_MAX_PER_MM`], linear, texel centres on both
/// ends.
pub const KAPPA_ROWS: usize = 16;

/// Largest curvature the table holds, 1/mm: a radius of 2 mm, the rim of
/// an ear (a nose is about 8 mm, 0.125/mm; a cheek 40 mm, 0.025/mm). Head
/// meshes with edges of about 3 mm at the median (the default head, the Lee
/// Perry-Smith scan at its real size) cannot resolve a tighter bend, so
/// larger estimates are mesh noise as often as skin; they clamp to this row. Between 0.5 and
/// 1/mm the look still changes (up to 11 LSB), so this is a choice, not a
/// saturation.
pub const KAPPA_MAX_PER_MM: f64 = 0.5;

/// Each Gaussian is cut where its chord passes this many standard
/// deviations: exp(-8²/2) = 1.3e-14 of its peak.
const CUTOFF_SIGMAS: f64 = 8.0;

/// Below this angular width of the widest Gaussian (σ κ, radians) the
/// surface is flat: D - f shrinks as (σ κ)², here under 1e-16, and the
/// quadrature's angles would underflow.
const FLAT_SIGMA_RADIANS: f64 = 1e-8;

/// [`evaluate`]'s quadrature: Gauss-Legendre of this order on panels of
/// [`PANEL_SIGMAS`] standard deviations (in angle, σ κ), split where f has
/// its kink. Measured against 32 nodes on 0.5σ panels over a 41 × 65 grid
/// of (κ ≤ 1/mm, N.L): 8 nodes on 2σ panels agree to 7e-10, 16 on 4σ to
/// 1.2e-12; the `quadrature_has_converged` test holds it to 1e-11.
const ORDER: usize = 16;
const PANEL_SIGMAS: f64 = 4.0;

/// [`row`]'s quadrature between its break points (which are dense: three
/// per column): Gauss-Legendre of this order, panels at most
/// [`ROW_PANEL_SIGMAS`] standard deviations. Agrees with [`evaluate`] to
/// 2.6e-12 (measured; the `rows_agree_with_evaluate` test holds 1e-10).
const ROW_ORDER: usize = 4;
const ROW_PANEL_SIGMAS: f64 = 1.0;

/// The share of the light that enters the skin,
/// f(μ) = max(μ, 0) (1 - F(max(μ, 0))): the local model's diffuse falloff.
pub fn falloff(nol: f64) -> f64 {
    let mu = nol.max(0.0);
    mu * (1.0 - f_schlick(mu))
}

/// Penner and Borshukov 2011: D(N.L, κ) per channel (linear, in [0, 1)),
/// the ring integral by adaptive Gauss-Legendre, to about 1e-12. N.L is
/// clamped to [-1, 1] and κ to ≥ 0 (1/mm); NaN counts as 0. κ = 0 is
/// [`falloff`] exactly.
pub fn evaluate(nol: f64, kappa_per_mm: f64) -> [f64; 3] {
    let mu = clean(nol).clamp(-1.0, 1.0);
    let kappa = clean(kappa_per_mm).max(0.0);
    if is_flat(kappa) {
        return [falloff(mu); 3];
    }
    integrate(mu, kappa, ORDER, PANEL_SIGMAS)
}

/// The ring integral behind [`evaluate`] with Gauss-Legendre of `order` on
/// panels of at most `panel_sigmas` standard deviations (in angle, σ κ).
fn integrate(mu: f64, kappa: f64, order: usize, panel_sigmas: f64) -> [f64; 3] {
    let theta = mu.acos();
    let gl = gauss_legendre(order);
    let (mut num, mut den) = ([0.0; 3], [0.0; 3]);
    for (i, g) in gaussians(kappa).iter().enumerate() {
        // f has its kink where cos(θ + x) = 0: split there so every piece
        // is smooth and Gauss-Legendre converges fast.
        let mut breaks = vec![-g.x_max, g.x_max];
        breaks.extend(
            kinks(theta)
                .into_iter()
                .filter(|&k| k > -g.x_max && k < g.x_max),
        );
        breaks.sort_by(f64::total_cmp);
        let (mut n_i, mut m_i) = (0.0, 0.0);
        for w in breaks.windows(2) {
            for (x, weight) in panel_nodes(w[0], w[1], panel_sigmas * g.sigma_x, &gl) {
                let k = weight * g.at(x);
                n_i += k * falloff((theta + x).cos());
                m_i += k;
            }
        }
        for c in 0..3 {
            num[c] += profile::WEIGHTS[c][i] * n_i;
            den[c] += profile::WEIGHTS[c][i] * m_i;
        }
    }
    [0, 1, 2].map(|c| num[c] / den[c])
}

/// Where the shader samples the table for (N.L, κ), GL texture
/// coordinates in [0, 1]²: texel centres on the ends of both ranges.
pub fn texture_coordinates(nol: f64, kappa_per_mm: f64) -> [f64; 2] {
    let t = [
        clean(nol).clamp(-1.0, 1.0) * 0.5 + 0.5,
        (clean(kappa_per_mm) / KAPPA_MAX_PER_MM).clamp(0.0, 1.0),
    ];
    let size = [NOL_COLUMNS as f64, KAPPA_ROWS as f64];
    [0, 1].map(|a| (0.5 + (size[a] - 1.0) * t[a]) / size[a])
}

/// N.L of column `i` and κ (1/mm) of row `j`: the texel centres.
pub fn texel(i: usize, j: usize) -> (f64, f64) {
    (
        -1.0 + 2.0 * i as f64 / (NOL_COLUMNS - 1) as f64,
        KAPPA_MAX_PER_MM * j as f64 / (KAPPA_ROWS - 1) as f64,
    )
}

/// D stored as a byte: round(255 √D).
pub fn encode(d: f64) -> u8 {
    (clean(d).clamp(0.0, 1.0).sqrt() * 255.0).round() as u8
}

/// What the shader does with a filtered texel e in [0, 1]: D = e².
pub fn decode(e: f64) -> f64 {
    e * e
}

/// The texture: [`KAPPA_ROWS`] rows of [`NOL_COLUMNS`] RGBA8 texels,
/// row-major, κ = 0 first; RGB = [`encode`] of D, A = 255.
pub fn table() -> Vec<[u8; 4]> {
    (0..KAPPA_ROWS)
        .flat_map(|j| row(texel(0, j).1))
        .map(|d| [encode(d[0]), encode(d[1]), encode(d[2]), 255])
        .collect()
}

/// One row of the table, D at every column's N.L for curvature `kappa`,
/// agreeing with [`evaluate`] to 3e-12 at a seventeenth of its cost per
/// texel (3.5 against 60 ms of CPU for the whole table).
///
/// f is a polynomial in cos(θ + x) where it is lit, so its Fourier series
/// has 7 terms, f(cos φ) = Σ aₘ cos mφ (m = 0..6), and
/// cos m(θ + x) = cos mθ cos mx - sin mθ sin mx. Then
/// D(θ) = Σ aₘ (cos mθ Cₘ - sin mθ Sₘ) / C₀ with Cₘ, Sₘ the moments
/// ∫ R cos mx, ∫ R sin mx over the lit arc of θ, one or two intervals whose
/// ends are fixed by the column. So the kernel is integrated once per row,
/// cumulatively from -π over a grid holding every column's arc ends, and
/// each texel is a sum of differences of those cumulative moments.
pub fn row(kappa_per_mm: f64) -> Vec<[f64; 3]> {
    let kappa = clean(kappa_per_mm).max(0.0);
    let columns = (0..NOL_COLUMNS).map(|i| texel(i, 0).0);
    if is_flat(kappa) {
        return columns.map(|mu| [falloff(mu); 3]).collect();
    }
    let pi = std::f64::consts::PI;
    let gaussians = gaussians(kappa);
    let radius = 1.0 / kappa;
    let arcs: Vec<Arc> = columns.map(Arc::of).collect();

    // The grid: every arc end and each Gaussian's reach. Between two grid
    // points every Gaussian is either present or cut, and the panels are no
    // wider than ROW_PANEL_SIGMAS of the narrowest one present.
    let mut grid = vec![-pi, pi];
    for a in &arcs {
        grid.extend(a.ends());
    }
    for g in &gaussians {
        grid.extend([-g.x_max, g.x_max]);
    }
    grid.sort_by(f64::total_cmp);
    grid.dedup();

    // Cumulative moments per grid point and channel: cos mx for m = 0..6,
    // then sin mx for m = 1..6.
    type Moments = [[f64; 13]; 3];
    let gl = gauss_legendre(ROW_ORDER);
    let mut cumulative: Vec<Moments> = Vec::with_capacity(grid.len());
    let mut sum: Moments = [[0.0; 13]; 3];
    cumulative.push(sum);
    for w in grid.windows(2) {
        let (a, b) = (w[0], w[1]);
        let mid = 0.5 * (a + b);
        let reaches = gaussians.each_ref().map(|g| mid.abs() < g.x_max);
        let narrowest = (0..6)
            .filter(|&i| reaches[i])
            .map(|i| gaussians[i].sigma_x)
            .reduce(f64::min);
        if let Some(narrowest) = narrowest {
            for (x, weight) in panel_nodes(a, b, ROW_PANEL_SIGMAS * narrowest, &gl) {
                let (sh, ch) = (0.5 * x).sin_cos();
                let d = 2.0 * radius * sh;
                let mut k = [0.0; 3];
                for (i, g) in gaussians.iter().enumerate().filter(|&(i, _)| reaches[i]) {
                    let r = weight * g.at_chord(d);
                    for (k, w) in k.iter_mut().zip(&profile::WEIGHTS) {
                        *k += w[i] * r;
                    }
                }
                let (s1, c1) = (2.0 * sh * ch, 1.0 - 2.0 * sh * sh);
                let (mut sm, mut cm) = (0.0, 1.0);
                for m in 0..=6 {
                    for (sum, k) in sum.iter_mut().zip(k) {
                        sum[m] += k * cm;
                        if m > 0 {
                            sum[6 + m] += k * sm;
                        }
                    }
                    (sm, cm) = (sm * c1 + cm * s1, cm * c1 - sm * s1);
                }
            }
        }
        cumulative.push(sum);
    }

    let at = |x: f64| &cumulative[grid.partition_point(|&g| g < x)];
    let a = falloff_cosine_series();
    let total = cumulative[grid.len() - 1];
    arcs.iter()
        .map(|arc| {
            let harmonics: [(f64, f64); 7] =
                std::array::from_fn(|m| (m as f64 * arc.theta).sin_cos());
            let intervals = arc.intervals();
            [0, 1, 2].map(|c| {
                let mut lit = [0.0; 13];
                for &(lo, hi) in &intervals {
                    for (l, (h, s)) in lit.iter_mut().zip(at(hi)[c].iter().zip(&at(lo)[c])) {
                        *l += h - s;
                    }
                }
                let mut d = a[0] * lit[0];
                for (m, (s, co)) in harmonics.iter().enumerate().skip(1) {
                    d += a[m] * (co * lit[m] - s * lit[6 + m]);
                }
                (d / total[c][0]).max(0.0)
            })
        })
        .collect()
}

/// What the shader reads for (N.L, κ): the table sampled as GL samples it
/// (bilinear, clamp to edge, texel centres at (i + 0.5) / size), decoded.
pub fn sample(table: &[[u8; 4]], nol: f64, kappa_per_mm: f64) -> [f64; 3] {
    let [u, v] = texture_coordinates(nol, kappa_per_mm);
    let s = (u * NOL_COLUMNS as f64 - 0.5).clamp(0.0, (NOL_COLUMNS - 1) as f64);
    let t = (v * KAPPA_ROWS as f64 - 0.5).clamp(0.0, (KAPPA_ROWS - 1) as f64);
    let (i0, j0) = (s.floor() as usize, t.floor() as usize);
    let (i1, j1) = ((i0 + 1).min(NOL_COLUMNS - 1), (j0 + 1).min(KAPPA_ROWS - 1));
    let (fs, ft) = (s - i0 as f64, t - j0 as f64);
    let at = |i: usize, j: usize, c: usize| table[j * NOL_COLUMNS + i][c] as f64 / 255.0;
    [0, 1, 2].map(|c| {
        let e = (at(i0, j0, c) * (1.0 - fs) + at(i1, j0, c) * fs) * (1.0 - ft)
            + (at(i0, j1, c) * (1.0 - fs) + at(i1, j1, c) * fs) * ft;
        decode(e)
    })
}

fn is_flat(kappa: f64) -> bool {
    let widest = profile::VARIANCES_MM2.iter().copied().fold(0.0, f64::max);
    kappa * widest.sqrt() < FLAT_SIGMA_RADIANS
}

fn clean(x: f64) -> f64 {
    if x.is_nan() {
        0.0
    } else {
        x
    }
}

/// One Gaussian of the profile seen around a ring of curvature κ.
struct Gaussian {
    variance: f64,
    radius: f64,
    /// Angle past which it is cut (π when it covers the whole ring).
    x_max: f64,
    /// Its standard deviation as an angle, capped at 1 rad, for panels.
    sigma_x: f64,
}

impl Gaussian {
    /// profile::radial's term, exp(-d²/2v)/(2πv), at chord d = 2r sin(|x|/2).
    fn at(&self, x: f64) -> f64 {
        self.at_chord(2.0 * self.radius * (0.5 * x).sin())
    }

    fn at_chord(&self, d: f64) -> f64 {
        (-d * d / (2.0 * self.variance)).exp() / (2.0 * std::f64::consts::PI * self.variance)
    }
}

fn gaussians(kappa: f64) -> [Gaussian; 6] {
    let radius = 1.0 / kappa;
    profile::VARIANCES_MM2.map(|variance| {
        let sigma = variance.sqrt();
        let reach = CUTOFF_SIGMAS * sigma / (2.0 * radius);
        Gaussian {
            variance,
            radius,
            x_max: if reach >= 1.0 {
                std::f64::consts::PI
            } else {
                2.0 * reach.asin()
            },
            sigma_x: (sigma * kappa).min(1.0),
        }
    })
}

/// The angles x in (-π, π) where cos(θ + x) = 0, for θ in [0, π].
fn kinks(theta: f64) -> [f64; 3] {
    let pi = std::f64::consts::PI;
    [-0.5 * pi - theta, 0.5 * pi - theta, 1.5 * pi - theta]
}

/// The lit arc of a column: x in [-π, π] with cos(θ + x) > 0, which is
/// [max(-π/2 - θ, -π), π/2 - θ], and also [3π/2 - θ, π] when θ > π/2.
struct Arc {
    theta: f64,
}

impl Arc {
    fn of(nol: f64) -> Arc {
        Arc { theta: nol.acos() }
    }

    fn ends(&self) -> Vec<f64> {
        self.intervals()
            .into_iter()
            .flat_map(|(a, b)| [a, b])
            .collect()
    }

    fn intervals(&self) -> Vec<(f64, f64)> {
        let pi = std::f64::consts::PI;
        let [a, b, c] = kinks(self.theta);
        let mut v = vec![(a.max(-pi), b)];
        if c < pi {
            v.push((c, pi));
        }
        v
    }
}

/// The coefficients aₘ of f(cos φ) = Σ aₘ cos mφ for cos φ ≥ 0:
/// f(μ) = (1 - F0) (μ - μ (1 - μ)⁵) = (1 - F0) Σₙ C(5, n) (-1)ⁿ⁺¹ μⁿ⁺¹
/// (n = 1..5), and cosᵖ φ = 2⁻ᵖ Σₖ C(p, k) cos((p - 2k) φ).
fn falloff_cosine_series() -> [f64; 7] {
    let binomial = |n: u32, k: u32| (1..=k).fold(1.0, |b, i| b * (n + 1 - i) as f64 / i as f64);
    let mut a = [0.0; 7];
    for n in 1..=5u32 {
        let p = n + 1;
        let coefficient = (1.0 - F0) * binomial(5, n) * if n % 2 == 1 { 1.0 } else { -1.0 };
        for k in 0..=p {
            let m = (p as i32 - 2 * k as i32).unsigned_abs() as usize;
            a[m] += coefficient * binomial(p, k) / 2f64.powi(p as i32);
        }
    }
    a
}

/// Gauss-Legendre nodes and weights on [-1, 1], by Newton's method on the
/// Legendre recurrence (Abramowitz and Stegun 25.4.29).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut slope = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let k = k as f64;
                    (p0, p1) = (p1, ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k);
                }
                let (p_n, p_prev) = if n == 1 { (x, 1.0) } else { (p1, p0) };
                slope = n as f64 * (x * p_n - p_prev) / (x * x - 1.0);
                let dx = p_n / slope;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * slope * slope))
        })
        .collect()
}

/// Nodes and weights over [a, b], in equal panels no longer than `panel`.
fn panel_nodes(
    a: f64,
    b: f64,
    panel: f64,
    gl: &[(f64, f64)],
) -> impl Iterator<Item = (f64, f64)> + '_ {
    let panels = ((b - a) / panel).ceil().max(1.0) as usize;
    let h = (b - a) / panels as f64;
    (0..panels).flat_map(move |p| {
        let centre = a + (p as f64 + 0.5) * h;
        gl.iter()
            .map(move |&(t, w)| (centre + 0.5 * h * t, 0.5 * h * w))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials() {
        for n in [1, 2, 4, 8, 16] {
            let q = gauss_legendre(n);
            let s: f64 = q.iter().map(|(_, w)| w).sum();
            assert!((s - 2.0).abs() < 1e-13, "{n} {s}");
            let deg = 2 * n - 2;
            let i: f64 = q.iter().map(|(x, w)| w * x.powi(deg as i32)).sum();
            assert!((i - 2.0 / (deg + 1) as f64).abs() < 1e-13, "{n} {i}");
        }
    }

    #[test]
    fn the_cosine_series_is_the_falloff() {
        let a = falloff_cosine_series();
        for k in 0..=100 {
            let phi = 0.5 * std::f64::consts::PI * k as f64 / 100.0;
            let series: f64 = (0..7).map(|m| a[m] * (m as f64 * phi).cos()).sum();
            assert!((series - falloff(phi.cos())).abs() < 1e-14, "{phi}");
        }
    }

    /// What a user sees, in 8-bit output steps: exact sRGB of a mid-grey
    /// albedo (sRGB 0.5) × (1 - F_AVG) × D, unrounded.
    fn seen_lsb(d: f64) -> f64 {
        use crate::util::colour::{linear_to_srgb, srgb_to_linear, F_AVG};
        255.0 * linear_to_srgb(srgb_to_linear(0.5) * (1.0 - F_AVG) * d.max(0.0))
    }

    /// Max and RMS of the sampled table against [`evaluate`], LSB, over a
    /// grid `sub` times finer than the texels, all channels.
    fn table_error(
        sub: usize,
        sampled: impl Fn(f64, f64) -> [f64; 3],
        w: usize,
        h: usize,
        kappa_of: impl Fn(f64) -> f64,
    ) -> (f64, f64) {
        let (mut max, mut sum2, mut n) = (0.0f64, 0.0, 0.0);
        for j in 0..=(h - 1) * sub {
            let kappa = kappa_of(j as f64 / ((h - 1) * sub) as f64);
            for i in 0..=(w - 1) * sub {
                let nol = -1.0 + 2.0 * i as f64 / ((w - 1) * sub) as f64;
                let (e, s) = (evaluate(nol, kappa), sampled(nol, kappa));
                for c in 0..3 {
                    let err = seen_lsb(e[c]) - seen_lsb(s[c]);
                    max = max.max(err.abs());
                    sum2 += err * err;
                    n += 1.0;
                }
            }
        }
        (max, (sum2 / n).sqrt())
    }

    /// ∫ D dμ over N.L in [-1, 1] by the midpoint rule: the power a sphere
    /// of curvature κ takes from a distant light, over 2π r².
    fn sphere_power(kappa: f64) -> [f64; 3] {
        let n = 2000;
        let mut p = [0.0; 3];
        for j in 0..n {
            let d = evaluate(-1.0 + 2.0 * (j as f64 + 0.5) / n as f64, kappa);
            for c in 0..3 {
                p[c] += d[c] * 2.0 / n as f64;
            }
        }
        p
    }

    #[test]
    fn the_integral_matches_a_brute_force_one_over_profile_radial() {
        // Midpoint rule over the whole ring with profile::radial itself,
        // independent of the per-Gaussian split; fine enough (2e4 steps)
        // to resolve the narrowest Gaussian at these curvatures.
        let steps = 20_000;
        for kappa in [0.1, 0.3, KAPPA_MAX_PER_MM, 2.0] {
            for nol in [-0.3, -0.05, 0.0, 0.1, 0.5, 0.9] {
                let (mut num, mut den) = ([0.0; 3], [0.0; 3]);
                let theta = f64::acos(nol);
                for k in 0..steps {
                    let x = std::f64::consts::PI * (-1.0 + 2.0 * (k as f64 + 0.5) / steps as f64);
                    let r = profile::radial(2.0 / kappa * (0.5 * x).abs().sin());
                    for c in 0..3 {
                        num[c] += r[c] * falloff((theta + x).cos());
                        den[c] += r[c];
                    }
                }
                let e = evaluate(nol, kappa);
                for c in 0..3 {
                    let brute = num[c] / den[c];
                    assert!(
                        (e[c] - brute).abs() < 1e-7,
                        "κ {kappa} N.L {nol} channel {c}: {} vs {brute}",
                        e[c]
                    );
                }
            }
        }
    }

    #[test]
    fn quadrature_has_converged() {
        // ORDER and PANEL_SIGMAS against twice the order on an eighth of
        // the panel, around the terminator and at both ends of κ.
        let fine = |nol: f64, kappa: f64| integrate(nol, kappa, 2 * ORDER, PANEL_SIGMAS / 8.0);
        for kappa in [1e-3, 0.02, 0.1, 0.25, KAPPA_MAX_PER_MM] {
            for nol in [-0.2, -0.01, 0.0, 0.003, 0.2, 0.99] {
                let (a, b) = (evaluate(nol, kappa), fine(nol, kappa));
                for c in 0..3 {
                    assert!(
                        (a[c] - b[c]).abs() < 1e-11,
                        "κ {kappa} N.L {nol}: {a:?} {b:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn rows_agree_with_evaluate() {
        let mut worst = 0.0f64;
        for j in [1, 2, 5, 12, KAPPA_ROWS - 1] {
            let kappa = texel(0, j).1;
            for (i, d) in row(kappa).iter().enumerate() {
                let e = evaluate(texel(i, j).0, kappa);
                for c in 0..3 {
                    worst = worst.max((d[c] - e[c]).abs());
                }
            }
        }
        // Measured 2.6e-12.
        assert!(worst < 1e-10, "{worst:e}");
    }

    #[test]
    fn flat_skin_is_the_local_model() {
        // κ = 0 is the local model by definition, and its limit is too:
        // D - f shrinks as κ² (the profile's angular width squared).
        for (i, d) in row(0.0).iter().enumerate() {
            assert_eq!(*d, [falloff(texel(i, 0).0); 3]);
        }
        for (kappa, tolerance) in [(1e-2, 2e-4), (1e-3, 2e-6), (1e-4, 2e-8)] {
            for k in 0..=200 {
                let nol = -1.0 + k as f64 / 100.0;
                let d = evaluate(nol, kappa);
                for c in 0..3 {
                    assert!(
                        (d[c] - falloff(nol)).abs() < tolerance,
                        "κ {kappa} N.L {nol}: {d:?} vs {}",
                        falloff(nol)
                    );
                }
            }
        }
        let t = table();
        for i in 0..NOL_COLUMNS {
            let nol = texel(i, 0).0;
            let s = sample(&t, nol, 0.0);
            for s in s {
                // The u8 rounding of √D: half a step of 1/255.
                assert!((s.sqrt() - falloff(nol).sqrt()).abs() <= 0.5 / 255.0 + 1e-12);
            }
        }
    }

    #[test]
    fn each_channel_rises_with_nol() {
        for j in 0..KAPPA_ROWS {
            let r = row(texel(0, j).1);
            for w in r.windows(2) {
                for c in 0..3 {
                    assert!(w[1][c] >= w[0][c], "row {j}: {w:?}");
                }
            }
        }
        for kappa in [0.01, 0.07, 0.33, 1.0] {
            let mut last = [0.0; 3];
            for k in 0..=400 {
                let d = evaluate(-1.0 + k as f64 / 200.0, kappa);
                for c in 0..3 {
                    assert!(d[c] >= last[c] - 1e-15, "κ {kappa}: {d:?} after {last:?}");
                }
                last = d;
            }
        }
    }

    #[test]
    fn light_wraps_past_the_terminator_red_farthest() {
        for nol in [-0.02, -0.05, -0.1] {
            let d = evaluate(nol, KAPPA_MAX_PER_MM);
            assert!(d[0] > d[1] && d[1] > d[2] && d[2] > 0.0, "N.L {nol}: {d:?}");
        }
        let t = table();
        let s = sample(&t, -0.05, KAPPA_MAX_PER_MM);
        assert!(s[0] > s[1] && s[1] > s[2] && s[2] > 0.0, "{s:?}");
        assert_eq!(sample(&t, -0.05, 0.0), [0.0; 3]);
    }

    #[test]
    fn diffusion_moves_light_and_creates_little() {
        // Around the ring the integral is a normalised convolution, so the
        // power over the circle is kept to quadrature error.
        let n = 2000;
        let ring = |kappa: f64| {
            let mut p = [0.0; 3];
            for j in 0..n {
                let theta = std::f64::consts::PI * (j as f64 + 0.5) / n as f64;
                let d = evaluate(theta.cos(), kappa);
                for c in 0..3 {
                    p[c] += d[c] / n as f64;
                }
            }
            p
        };
        let flat = ring(0.0);
        for kappa in [0.1, KAPPA_MAX_PER_MM] {
            let p = ring(kappa);
            for c in 0..3 {
                assert!(
                    (p[c] / flat[c] - 1.0).abs() < 1e-9,
                    "ring κ {kappa}: {p:?} {flat:?}"
                );
            }
        }
        // Over a sphere the ring model is an approximation: measured
        // +2.23 % (red), +0.37 % (green), +0.19 % (blue) at κ = 0.5/mm,
        // +0.12 % red at 0.1/mm; never less power than came in.
        let flat = sphere_power(0.0);
        for (kappa, tolerance) in [(0.1, 0.0013), (KAPPA_MAX_PER_MM, 0.023)] {
            let p = sphere_power(kappa);
            for c in 0..3 {
                let gain = p[c] / flat[c] - 1.0;
                assert!(
                    (-1e-9..tolerance).contains(&gain),
                    "sphere κ {kappa} channel {c}: {gain}"
                );
            }
        }
    }

    #[test]
    fn finite_everywhere_even_out_of_range() {
        let nols = [
            -1.0,
            -1.0 + 1e-12,
            -0.5,
            0.0,
            1e-300,
            0.5,
            1.0 - 1e-12,
            1.0,
            -2.0,
            2.0,
            f64::NAN,
            f64::INFINITY,
        ];
        let kappas = [
            0.0,
            1e-300,
            1e-9,
            0.25,
            KAPPA_MAX_PER_MM,
            10.0,
            1e9,
            f64::INFINITY,
            f64::NAN,
            -1.0,
        ];
        for nol in nols {
            for kappa in kappas {
                let d = evaluate(nol, kappa);
                assert!(
                    d.iter().all(|d| d.is_finite() && (0.0..1.0).contains(d)),
                    "N.L {nol} κ {kappa}: {d:?}"
                );
                let uv = texture_coordinates(nol, kappa);
                assert!(uv.iter().all(|t| (0.0..=1.0).contains(t)), "{uv:?}");
            }
        }
        for kappa in kappas {
            let r = row(kappa);
            assert_eq!(r.len(), NOL_COLUMNS);
            assert!(
                r.iter()
                    .flatten()
                    .all(|d| d.is_finite() && (0.0..1.0).contains(d)),
                "κ {kappa}"
            );
        }
        assert_eq!(table().len(), NOL_COLUMNS * KAPPA_ROWS);
    }

    /// [`table_error`] of the table the sample ships, on a grid `fine`
    /// times its texels.
    fn shipped_table_error(fine: usize) -> (f64, f64) {
        let t = table();
        table_error(
            fine,
            |nol, kappa| sample(&t, nol, kappa),
            NOL_COLUMNS,
            KAPPA_ROWS,
            |v| v * KAPPA_MAX_PER_MM,
        )
    }

    #[test]
    fn the_u8_table_is_within_its_measured_error() {
        // Measured on this grid (3 × the texels): 0.312 LSB max, 0.079 RMS
        // (the module docs give the finer grid's 0.31 / 0.077). The bound
        // leaves room for a rounding flip where libm differs in the last bit.
        let (max, rms) = shipped_table_error(3);
        assert!(max < 0.32 && rms < 0.081, "max {max} LSB, rms {rms} LSB");
    }

    #[test]
    #[ignore = "prints the figures in the module docs; minutes, in release"]
    fn figures() {
        type Map = fn(f64) -> f64;
        let spacings: [(&str, Map, Map); 3] = [
            ("linear", |v| v, |t| t),
            ("sqrt", |v| v * v, |t| t.sqrt()),
            ("squared", |v| v.sqrt(), |t| t * t),
        ];
        // Every spacing at the chosen size, linear spacing at the others.
        let sizes = [
            (64, 16),
            (128, 4),
            (128, 8),
            (128, 16),
            (128, 32),
            (256, 64),
        ];
        for (w, h) in sizes {
            for (name, kappa_of, v_of) in spacings {
                if name != "linear" && (w, h) != (NOL_COLUMNS, KAPPA_ROWS) {
                    continue;
                }
                for sqrt_storage in [false, true] {
                    let enc = |d: f64| {
                        ((if sqrt_storage { d.sqrt() } else { d }).clamp(0.0, 1.0) * 255.0).round()
                            / 255.0
                    };
                    let texels: Vec<[f64; 3]> = (0..h)
                        .flat_map(|j| {
                            let kappa = KAPPA_MAX_PER_MM * kappa_of(j as f64 / (h - 1) as f64);
                            (0..w).map(move |i| {
                                evaluate(-1.0 + 2.0 * i as f64 / (w - 1) as f64, kappa).map(enc)
                            })
                        })
                        .collect();
                    let sampled = |nol: f64, kappa: f64| {
                        let s = (w - 1) as f64 * (nol * 0.5 + 0.5);
                        let t = (h - 1) as f64 * v_of((kappa / KAPPA_MAX_PER_MM).clamp(0.0, 1.0));
                        let (i0, j0) = (
                            (s.floor() as usize).min(w - 2),
                            (t.floor() as usize).min(h - 2),
                        );
                        let (fs, ft) = (s - i0 as f64, t - j0 as f64);
                        let at = |i: usize, j: usize, c: usize| texels[j * w + i][c];
                        [0, 1, 2].map(|c| {
                            let e = (at(i0, j0, c) * (1.0 - fs) + at(i0 + 1, j0, c) * fs)
                                * (1.0 - ft)
                                + (at(i0, j0 + 1, c) * (1.0 - fs) + at(i0 + 1, j0 + 1, c) * fs)
                                    * ft;
                            if sqrt_storage {
                                e * e
                            } else {
                                e
                            }
                        })
                    };
                    let (max, rms) =
                        table_error(5, sampled, w, h, |v| KAPPA_MAX_PER_MM * kappa_of(v));
                    println!(
                        "{w} x {h}, κ rows {name}, storage {}: max {max:.2} LSB, rms {rms:.3} LSB",
                        if sqrt_storage { "sqrt" } else { "linear" }
                    );
                }
            }
        }
        let (max, rms) = shipped_table_error(5);
        println!("table(): max {max:.3} LSB, rms {rms:.3} LSB");
        let flat = sphere_power(0.0);
        for kappa in [0.01, 0.1, 0.25, KAPPA_MAX_PER_MM, 1.0] {
            let p = sphere_power(kappa);
            println!(
                "sphere power at κ {kappa}: {:?} of flat",
                [0, 1, 2].map(|c| p[c] / flat[c])
            );
        }
        for kappa in [0.75, 1.0, 2.0] {
            let mut worst = 0.0f64;
            for k in 0..=400 {
                let nol = -1.0 + k as f64 / 200.0;
                let (a, b) = (evaluate(nol, kappa), evaluate(nol, KAPPA_MAX_PER_MM));
                for c in 0..3 {
                    worst = worst.max((seen_lsb(a[c]) - seen_lsb(b[c])).abs());
                }
            }
            println!("κ {kappa} against the last row: up to {worst:.1} LSB");
        }
    }

    #[test]
    #[ignore = "timing: run alone, in release"]
    fn time_table() {
        let median = |f: &dyn Fn()| {
            let mut wall = Vec::new();
            let mut cpu = Vec::new();
            for _ in 0..11 {
                let (t0, c0) = (
                    std::time::Instant::now(),
                    crate::util::clock::thread_cpu_ms(),
                );
                f();
                wall.push(t0.elapsed().as_secs_f64() * 1e3);
                cpu.push(crate::util::clock::thread_cpu_ms() - c0);
            }
            wall.sort_by(f64::total_cmp);
            cpu.sort_by(f64::total_cmp);
            (wall[5], cpu[5])
        };
        let (wall, cpu) = median(&|| {
            std::hint::black_box(table());
        });
        println!("table(): median of 11: {wall:.2} ms wall, {cpu:.2} ms on CPU");
        let (wall, cpu) = median(&|| {
            for j in 0..KAPPA_ROWS {
                for i in 0..NOL_COLUMNS {
                    let (nol, kappa) = texel(i, j);
                    std::hint::black_box(evaluate(nol, kappa));
                }
            }
        });
        println!("evaluate() per texel: median of 11: {wall:.1} ms wall, {cpu:.1} ms on CPU");
    }
}
