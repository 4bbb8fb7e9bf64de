//! Beyond the paper (docs/MODEL.md, "Beyond the paper"): how light diffuses under the skin, the
//! specular lobe, translucency, and the HDR pipeline, as run-time settings.
//! Plain data and maths, no GL: the GPU side (src/gpu/programs/physical.rs,
//! src/gpu/programs/post.rs) reads these, the tests check them without a display.
//! docs/MODEL.md, "Beyond the paper", has the equations.

use crate::shading::{Model, Terms};

/// How light that enters the skin comes out again.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Diffusion {
    /// Not at all: the paper's two models, drawn by shaders/skin.frag.
    None,
    /// Penner's lookup of N.L against curvature (src/shading/preintegrated.rs): one
    /// pass, every context; the cheap tier.
    PreIntegrated,
    /// Jimenez et al.'s separable screen-space blur of the irradiance: three
    /// more passes and a float target.
    ScreenSpace,
    /// d'Eon and Luebke's texture-space diffusion: the irradiance drawn in
    /// UV space and blurred there with the profile's Gaussians, one by one;
    /// redrawn only when the light or the head moves. Float targets.
    TextureSpace,
}

/// Where the light's depth map casts shadows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shadows {
    Off,
    /// In the looks that diffuse (the default): the shadow's edge is where
    /// diffusion shows most.
    Diffusion,
    /// Also in `corrected`, then drawn by the physical program without
    /// diffusion. `paper` as printed has none.
    Always,
}

impl Shadows {
    pub const ALL: [Shadows; 3] = [Shadows::Off, Shadows::Diffusion, Shadows::Always];
    pub const NAMES: &'static str = "off, diffusion, always";

    pub fn name(self) -> &'static str {
        match self {
            Shadows::Off => "off",
            Shadows::Diffusion => "diffusion",
            Shadows::Always => "always",
        }
    }

    pub fn parse(s: &str) -> Option<Shadows> {
        Shadows::ALL.into_iter().find(|v| v.name() == s)
    }

    pub fn next(self) -> Shadows {
        Shadows::ALL[(self as usize + 1) % Shadows::ALL.len()]
    }

    /// Whether `look` casts shadows under this setting.
    pub fn in_look(self, look: Look) -> bool {
        !matches!(
            (self, look),
            (Shadows::Off, _) | (_, Look::Paper) | (Shadows::Diffusion, Look::Corrected)
        )
    }
}

/// The specular lobe of the diffusion techniques.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Specular {
    /// The `corrected` model's normalised Blinn-Phong.
    BlinnPhong,
    /// Kelemen and Szirmay-Kalos with a Beckmann distribution, as d'Eon and
    /// Luebke use it for skin (GPU Gems 3, ch. 14).
    Kelemen,
}

/// What the M key steps through: the paper's two models, then the
/// diffusion techniques (which shade with the `corrected` model's layers).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Look {
    Paper,
    Corrected,
    PreIntegrated,
    ScreenSpace,
    TextureSpace,
}

impl Look {
    pub const ALL: [Look; 5] = [
        Look::Paper,
        Look::Corrected,
        Look::PreIntegrated,
        Look::ScreenSpace,
        Look::TextureSpace,
    ];
    pub const NAMES: &'static str = "paper, corrected, preintegrated, sss, tsd";

    pub fn name(self) -> &'static str {
        match self {
            Look::Paper => "paper",
            Look::Corrected => "corrected",
            Look::PreIntegrated => "preintegrated",
            Look::ScreenSpace => "sss",
            Look::TextureSpace => "tsd",
        }
    }

    pub fn parse(s: &str) -> Option<Look> {
        Look::ALL.into_iter().find(|l| l.name() == s)
    }

    pub fn next(self) -> Look {
        Look::ALL[(self as usize + 1) % Look::ALL.len()]
    }

    /// The skin.frag model, and how the light diffuses.
    pub fn split(self) -> (Model, Diffusion) {
        match self {
            Look::Paper => (Model::Paper, Diffusion::None),
            Look::Corrected => (Model::Corrected, Diffusion::None),
            Look::PreIntegrated => (Model::Corrected, Diffusion::PreIntegrated),
            Look::ScreenSpace => (Model::Corrected, Diffusion::ScreenSpace),
            Look::TextureSpace => (Model::Corrected, Diffusion::TextureSpace),
        }
    }

    pub fn of(model: Model, diffusion: Diffusion) -> Look {
        match (model, diffusion) {
            (Model::Paper, _) => Look::Paper,
            (Model::Corrected, Diffusion::None) => Look::Corrected,
            (Model::Corrected, Diffusion::PreIntegrated) => Look::PreIntegrated,
            (Model::Corrected, Diffusion::ScreenSpace) => Look::ScreenSpace,
            (Model::Corrected, Diffusion::TextureSpace) => Look::TextureSpace,
        }
    }
}

/// How much of a tap's own colour screen-space scattering's blur keeps
/// across a view-depth difference of `depth_difference_mm` (the CPU mirror
/// of shaders/sss_blur.frag's SSS_FOLLOW_SURFACE_MM; the rest is the
/// centre's colour), following the surface as Jimenez et al. 2015 do: 1 on
/// the same depth, falling linearly to 0 at the profile's reach (three
/// standard deviations of its widest Gaussian): a depth step as deep as the
/// kernel is wide is another surface.
pub fn sss_follow_surface(depth_difference_mm: f32) -> f32 {
    let reach = crate::shading::profile::radius_mm() as f32;
    1.0 - (depth_difference_mm.abs() / reach).clamp(0.0, 1.0)
}

/// The separable blur's tap counts the G key cycles through.
pub const SSS_SAMPLE_COUNTS: [usize; 3] = crate::shading::profile::KERNEL_SAMPLE_COUNTS;
/// 11: with each tap the Gaussians' mass over its span, 11 taps are within
/// 0.03 LSB RMSE of 17 and 25 against the diffusion reference and the
/// cheapest of the three (docs/PERFORMANCE.md, "Beyond the paper").
pub const DEFAULT_SSS_SAMPLES: usize = 11;

/// Exposure in stops: each step of the [ and ] keys, and the range.
pub const EXPOSURE_STEP_EV: f32 = 0.5;
pub const EXPOSURE_RANGE_EV: f32 = 8.0;
/// Light intensity: a factor on the light colour. 1 is the paper's LDR
/// light; with the HDR pipeline it may go well above. Each press of . or ,
/// multiplies or divides by the step.
pub const LIGHT_INTENSITY_STEP: f32 = 1.25;
pub const LIGHT_INTENSITY_RANGE: (f32, f32) = (1.0 / 16.0, 64.0);
/// No exposure change by default: the fitted ACES curve already keeps the
/// mid-tones near the LDR models' (0.18 maps to 0.27) and rolls the
/// highlights off, which is what the brighter HDR light needs.
pub const DEFAULT_EXPOSURE_EV: f32 = 0.0;

/// Everything beyond the paper the user can switch at run time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Technique {
    pub specular: Specular,
    /// Light through thin parts: ears, nostrils (Jimenez et al. 2010).
    pub translucency: bool,
    /// Render into a float target and tone map last; off, the colour is
    /// clamped to [0, 1] as in the paper.
    pub hdr: bool,
    /// With `hdr`: ACES's filmic curve (true) or a clamp to [0, 1].
    pub aces: bool,
    pub exposure_ev: f32,
    pub light_intensity: f32,
    pub sss_samples: usize,
    pub shadows: Shadows,
    /// The paper's look through its exact shader even where the fast path
    /// (layers baked at load) would draw the same image ([`paper_path`]).
    pub exact: bool,
}

impl Default for Technique {
    fn default() -> Self {
        Technique {
            specular: Specular::BlinnPhong,
            shadows: Shadows::Diffusion,
            translucency: true,
            hdr: false,
            aces: true,
            exposure_ev: DEFAULT_EXPOSURE_EV,
            light_intensity: 1.0,
            sss_samples: DEFAULT_SSS_SAMPLES,
            exact: false,
        }
    }
}

/// Which shader draws the paper's look.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PaperPath {
    /// The layers baked at load into two textures (src/shading/bake.rs):
    /// the same sum in another order, within 1 LSB RMSE of the exact path
    /// (the bench's `fast` row, tests/shortcuts.rs).
    Fast,
    /// The paper's shader as written, with the specular early out.
    Exact,
}

impl PaperPath {
    pub fn name(self) -> &'static str {
        match self {
            PaperPath::Fast => "fast",
            PaperPath::Exact => "exact",
        }
    }
}

/// The path that draws the paper's look: the fast one unless `--exact` asks
/// otherwise, or the bake does not hold: it is made for the paper's
/// material and light colour with every term on, so a term switched off or
/// a light intensity other than 1 runs the exact shader.
pub fn paper_path(t: &Technique, terms: Terms) -> PaperPath {
    if t.exact || terms != Terms::ALL_ON || t.light_intensity != 1.0 {
        PaperPath::Exact
    } else {
        PaperPath::Fast
    }
}

impl Technique {
    pub fn step_exposure(&mut self, steps: f32) {
        let ev = self.exposure_ev + steps * EXPOSURE_STEP_EV;
        self.exposure_ev = ev.clamp(-EXPOSURE_RANGE_EV, EXPOSURE_RANGE_EV);
    }

    pub fn step_intensity(&mut self, steps: f32) {
        let (lo, hi) = LIGHT_INTENSITY_RANGE;
        self.light_intensity =
            (self.light_intensity * LIGHT_INTENSITY_STEP.powf(steps)).clamp(lo, hi);
    }

    pub fn next_sss_samples(&mut self) {
        let i = SSS_SAMPLE_COUNTS
            .iter()
            .position(|&n| n == self.sss_samples)
            .map_or(0, |i| (i + 1) % SSS_SAMPLE_COUNTS.len());
        self.sss_samples = SSS_SAMPLE_COUNTS[i];
    }

    /// The exposure as a factor on linear colour.
    pub fn exposure_scale(&self) -> f32 {
        self.exposure_ev.exp2()
    }
}

/// What the context can do for these techniques, and what runs instead
/// where it cannot (the fallbacks README and docs/MODEL.md state).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Capabilities {
    /// An RGBA16F colour attachment is complete: GL 3.3, and WebGL2 with
    /// EXT_color_buffer_float. WebGL1 has none.
    pub float_targets: bool,
    /// A depth-only target renders, so the light has a depth map: shadows
    /// (GL, WebGL2, and WebGL1 with WEBGL_depth_texture).
    pub depth_map: bool,
}

/// The look and settings that actually run: screen-space scattering needs
/// a float target (its blur carries irradiance and depth, both beyond 1),
/// so without one it falls back to the pre-integrated lookup; the HDR
/// pipeline falls back to the clamped LDR output; without a depth map
/// there are no shadows.
pub fn effective(look: Look, t: Technique, caps: Capabilities) -> (Look, Technique) {
    let mut t = t;
    if !caps.depth_map {
        t.shadows = Shadows::Off;
    }
    if caps.float_targets {
        return (look, t);
    }
    let look = match look {
        Look::ScreenSpace | Look::TextureSpace => Look::PreIntegrated,
        l => l,
    };
    (look, Technique { hdr: false, ..t })
}

pub use crate::shading::glsl::ACES_SATURATES;

/// Narkowicz 2015, "ACES Filmic Tone Mapping Curve": a fit of the ACES
/// reference rendering and output transforms' tone curve, per channel, on
/// exposed linear colour; the CPU mirror of shaders/tonemap.frag.
pub fn aces_fitted(x: f32) -> f32 {
    const A: f32 = 2.51;
    const B: f32 = 0.03;
    const C: f32 = 2.43;
    const D: f32 = 0.59;
    const E: f32 = 0.14;
    // Past ACES_SATURATES the curve is 1 after the clamp; capping the input
    // there keeps x² from overflowing to inf / inf = NaN.
    let x = x.clamp(0.0, ACES_SATURATES);
    ((x * (A * x + B)) / (x * (C * x + D) + E)).clamp(0.0, 1.0)
}

/// Screen-space scattering measures its kernel in millimetres on the
/// surface: at view depth `z_mm`, one millimetre spans this fraction of the
/// viewport's height (the perspective of src/scene/camera.rs).
pub fn viewport_fraction_per_mm(z_mm: f32, fov_y_rad: f32) -> f32 {
    1.0 / (2.0 * z_mm.max(f32::MIN_POSITIVE) * (0.5 * fov_y_rad).tan())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_blur_follows_the_surface_smoothly_out_to_the_profiles_reach() {
        let reach = crate::shading::profile::radius_mm() as f32;
        assert_eq!(sss_follow_surface(0.0), 1.0);
        assert_eq!(sss_follow_surface(reach), 0.0);
        assert_eq!(sss_follow_surface(-3.0 * reach), 0.0);
        // No step anywhere: a depth difference of a tenth of a millimetre
        // changes the weight by a tenth of a millimetre's share.
        let mut last = 1.0;
        for i in 1..=1000 {
            let d = reach * i as f32 / 1000.0;
            let w = sss_follow_surface(d);
            assert_eq!(w, sss_follow_surface(-d));
            assert!(w <= last && last - w <= 1.5e-3, "{d} mm: {w} after {last}");
            last = w;
        }
    }

    /// The blur's spread along a slope and its bleed across a step, with
    /// the soft weight against a hard cut at the same reach (keep 1 below
    /// it, 0 past it), for the default 11-tap red kernel: the red channel
    /// spreads farthest. The figures are docs/MODEL.md's table (sss).
    #[test]
    fn soft_follow_surface_against_a_hard_cut_on_slopes_and_steps() {
        use crate::shading::profile;
        let reach = profile::radius_mm() as f32;
        let hard = |dz: f32| if dz.abs() < reach { 1.0 } else { 0.0 };
        let taps = profile::kernel(DEFAULT_SSS_SAMPLES);
        // The second moment of the blur that reaches a pixel on a surface
        // turned `deg` from the view, as a share of the facing surface's:
        // a tap x mm across the screen lies x tan(deg) deeper.
        let spread = |follow: &dyn Fn(f32) -> f32, deg: f32| -> f32 {
            let t = deg.to_radians().tan();
            let m = |f: &dyn Fn(f32) -> f32| -> f32 {
                taps.iter()
                    .map(|k| {
                        let x = k.offset_mm as f32;
                        k.weight[0] as f32 * f(x * t) * x * x
                    })
                    .sum()
            };
            m(follow) / m(&|_| 1.0)
        };
        let soft = |dz: f32| sss_follow_surface(dz);
        // What it should keep: a tap x mm across the screen lies x / cos
        // along the slope, so the profile there is the facing one narrowed
        // by cos, its second moment by cos².
        for (deg, want_hard, want_soft) in [(45.0f32, 0.947, 0.609), (70.0, 0.735, 0.179)] {
            let ideal = deg.to_radians().cos().powi(2);
            let (h, s) = (spread(&hard, deg), spread(&soft, deg));
            eprintln!("{deg}°: ideal {ideal:.3}, hard cut {h:.3}, soft weight {s:.3}");
            assert!((h - want_hard).abs() < 1e-3 && (s - want_soft).abs() < 1e-3);
            assert!((s - ideal).abs() < (h - ideal).abs());
        }
        // A step of a few mm (an eyelid over the eye, the lips): the hard
        // cut lets the far side through whole, the soft weight in part; a
        // silhouette's step as deep as the kernel's reach: neither.
        for (dz, want_soft) in [(1.0, 0.878), (3.0, 0.633), (6.0, 0.265)] {
            assert_eq!(hard(dz), 1.0);
            assert!((soft(dz) - want_soft).abs() < 1e-3, "{dz} mm: {}", soft(dz));
        }
        assert_eq!((hard(reach), soft(reach)), (0.0, 0.0));
        assert_eq!((hard(40.0), soft(40.0)), (0.0, 0.0));
    }

    #[test]
    fn looks_round_trip_and_cycle() {
        for l in Look::ALL {
            assert_eq!(Look::parse(l.name()), Some(l));
            let (m, d) = l.split();
            assert_eq!(Look::of(m, d), l);
        }
        assert_eq!(Look::ScreenSpace.next(), Look::TextureSpace);
        assert_eq!(Look::TextureSpace.next(), Look::Paper);
        for name in Look::NAMES.split(", ") {
            assert!(Look::parse(name).is_some(), "{name}");
        }
    }

    #[test]
    fn settings_stay_in_range() {
        let mut t = Technique::default();
        for _ in 0..100 {
            t.step_exposure(1.0);
            t.step_intensity(1.0);
        }
        assert_eq!(t.exposure_ev, EXPOSURE_RANGE_EV);
        assert_eq!(t.light_intensity, LIGHT_INTENSITY_RANGE.1);
        for _ in 0..200 {
            t.step_exposure(-1.0);
            t.step_intensity(-1.0);
        }
        assert_eq!(t.exposure_ev, -EXPOSURE_RANGE_EV);
        assert_eq!(t.light_intensity, LIGHT_INTENSITY_RANGE.0);
        let mut seen = vec![];
        for _ in 0..SSS_SAMPLE_COUNTS.len() {
            t.next_sss_samples();
            seen.push(t.sss_samples);
        }
        seen.sort();
        assert_eq!(seen, SSS_SAMPLE_COUNTS);
    }

    #[test]
    fn without_float_targets_sss_falls_back_and_hdr_turns_off() {
        let t = Technique {
            hdr: true,
            ..Technique::default()
        };
        let none = Capabilities {
            float_targets: false,
            depth_map: false,
        };
        let (l, e) = effective(Look::ScreenSpace, t, none);
        assert_eq!(l, Look::PreIntegrated);
        assert!(!e.hdr);
        assert_eq!(e.shadows, Shadows::Off);
        let all = Capabilities {
            float_targets: true,
            depth_map: true,
        };
        assert_eq!(effective(Look::ScreenSpace, t, all), (Look::ScreenSpace, t));
    }

    #[test]
    fn a_depth_map_without_float_targets_keeps_the_fallbacks_shadows() {
        let t = Technique::default();
        let webgl1 = Capabilities {
            float_targets: false,
            depth_map: true,
        };
        let (l, e) = effective(Look::TextureSpace, t, webgl1);
        assert_eq!(l, Look::PreIntegrated);
        assert_eq!(e.shadows, t.shadows);
        assert!(e.shadows.in_look(l));
        let no_depth = Capabilities {
            float_targets: true,
            depth_map: false,
        };
        let (l, e) = effective(Look::TextureSpace, t, no_depth);
        assert_eq!(l, Look::TextureSpace);
        assert_eq!(e.shadows, Shadows::Off);
    }

    #[test]
    fn aces_fit_is_monotone_bounded_and_finite() {
        let mut last = 0.0;
        for i in 0..10_000 {
            let x = i as f32 * 0.01;
            let y = aces_fitted(x);
            assert!(y.is_finite() && (0.0..=1.0).contains(&y));
            assert!(y >= last, "{x}");
            last = y;
        }
        assert_eq!(aces_fitted(0.0), 0.0);
        assert_eq!(aces_fitted(-1.0), 0.0);
        assert_eq!(aces_fitted(1e30), 1.0);
        assert_eq!(aces_fitted(f32::INFINITY), 1.0);
        assert_eq!(aces_fitted(f32::NAN.max(0.0)), 0.0);
        // The fit's published shape: mid-grey 0.18 maps near 0.27, 1 near 0.8.
        assert!((aces_fitted(0.18) - 0.267).abs() < 0.01);
        assert!((aces_fitted(1.0) - 0.804).abs() < 0.01);
    }

    #[test]
    fn a_millimetre_spans_less_of_the_view_farther_away() {
        let f = viewport_fraction_per_mm(560.0, crate::scene::camera::FOV_Y_RAD);
        // 35 degrees vertical at 560 mm: the view is 353 mm tall.
        assert!((1.0 / f - 353.2).abs() < 0.5, "{}", 1.0 / f);
        assert!(viewport_fraction_per_mm(1120.0, 0.611) < f);
        assert!(viewport_fraction_per_mm(0.0, 0.611).is_finite());
    }
}
