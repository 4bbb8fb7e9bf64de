//! GLSL sources, written once and given a version header at run time.
//!
//! The shaders in `shaders/` are written in GLSL ES 1.00 style with four
//! macros (`IN`, `OUT`, `FRAG_COLOR`, `texture2D`) that the header defines for
//! each dialect. This file makes no GL calls and uses nothing else of the
//! crate: build.rs includes it to validate every dialect with glslangValidator.

/// The GLSL dialects the sample emits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dialect {
    /// GLSL ES 1.00: WebGL1, GLES2 and desktop compatibility contexts.
    Es100,
    /// GLSL ES 3.00: WebGL2 and GLES3.
    Es300,
    /// GLSL 3.30: desktop core profiles.
    Core330,
}

impl Dialect {
    pub const ALL: [Dialect; 3] = [Dialect::Es100, Dialect::Es300, Dialect::Core330];

    pub fn name(self) -> &'static str {
        match self {
            Dialect::Es100 => "100",
            Dialect::Es300 => "300 es",
            Dialect::Core330 => "330",
        }
    }

    pub fn parse(s: &str) -> Option<Dialect> {
        match s {
            "100" => Some(Dialect::Es100),
            "300es" | "300 es" => Some(Dialect::Es300),
            "330" => Some(Dialect::Core330),
            _ => None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    Vertex,
    Fragment,
}

pub const SKIN_COMMON: &str = include_str!("../../shaders/skin_common.glsl");
pub const SKIN_VERT: &str = include_str!("../../shaders/skin.vert");
pub const SKIN_MODELS: &str = include_str!("../../shaders/skin_models.glsl");
pub const SKIN_FRAG: &str = include_str!("../../shaders/skin.frag");
pub const MARKER_VERT: &str = include_str!("../../shaders/marker.vert");
pub const MARKER_FRAG: &str = include_str!("../../shaders/marker.frag");
pub const HUD_VERT: &str = include_str!("../../shaders/hud.vert");
pub const HUD_FRAG: &str = include_str!("../../shaders/hud.frag");
pub const PROBE_VERT: &str = include_str!("../../shaders/probe.vert");
pub const PROBE_FRAG: &str = include_str!("../../shaders/probe.frag");
pub const PROBE_PHYSICAL_FRAG: &str = include_str!("../../shaders/probe_physical.frag");
pub const CAPTURE_FRAG: &str = include_str!("../../shaders/capture.frag");
pub const FLAT_FRAG: &str = include_str!("../../shaders/flat.frag");
pub const UNLIT_FRAG: &str = include_str!("../../shaders/unlit.frag");
pub const BLINN_FRAG: &str = include_str!("../../shaders/blinn.frag");
pub const SKIN_PHYSICAL: &str = include_str!("../../shaders/skin_physical.glsl");
pub const TONEMAP_GLSL: &str = include_str!("../../shaders/tonemap.glsl");
pub const SKIN_PHYSICAL_FRAG: &str = include_str!("../../shaders/skin_physical.frag");
pub const POST_VERT: &str = include_str!("../../shaders/post.vert");
pub const SSS_BLUR_FRAG: &str = include_str!("../../shaders/sss_blur.frag");
pub const TONEMAP_FRAG: &str = include_str!("../../shaders/tonemap.frag");
pub const UV_BLUR_FRAG: &str = include_str!("../../shaders/uv_blur.frag");
pub const UV_GEOMETRY_FRAG: &str = include_str!("../../shaders/uv_geometry.frag");
pub const SHADOW_FRAG: &str = include_str!("../../shaders/shadow.frag");

/// The version line and the dialect macros. `highp` everywhere precision
/// qualifiers exist, samplers included: GLSL ES 1.00 leaves samplers at lowp
/// unless told, and on llvmpipe that ran the texture maths 2.1-2.3x slower.
fn header(dialect: Dialect, stage: Stage) -> &'static str {
    match (dialect, stage) {
        (Dialect::Es100, Stage::Vertex) => {
            "#version 100\nprecision highp float;\n#define IN attribute\n#define OUT varying\n"
        }
        (Dialect::Es100, Stage::Fragment) => {
            "#version 100\nprecision highp float;\nprecision highp sampler2D;\n\
             #define IN varying\n#define FRAG_COLOR gl_FragColor\n"
        }
        (Dialect::Es300, Stage::Vertex) => {
            "#version 300 es\nprecision highp float;\n#define IN in\n#define OUT out\n\
             #define texture2D texture\n"
        }
        (Dialect::Es300, Stage::Fragment) => {
            "#version 300 es\nprecision highp float;\nprecision highp sampler2D;\n\
             #define IN in\nout vec4 frag_color;\n#define FRAG_COLOR frag_color\n\
             #define texture2D texture\n"
        }
        (Dialect::Core330, Stage::Vertex) => {
            "#version 330 core\n#define IN in\n#define OUT out\n#define texture2D texture\n"
        }
        (Dialect::Core330, Stage::Fragment) => {
            "#version 330 core\n#define IN in\nout vec4 frag_color;\n\
             #define FRAG_COLOR frag_color\n#define texture2D texture\n"
        }
    }
}

/// One shader stage's full source: header, `#define NAME VALUE` lines, then
/// the parts in order (shared code first).
pub fn assemble(
    dialect: Dialect,
    stage: Stage,
    defines: &[(&str, String)],
    parts: &[&str],
) -> String {
    let mut s = String::from(header(dialect, stage));
    for (name, value) in defines {
        s.push_str("#define ");
        s.push_str(name);
        s.push(' ');
        s.push_str(value);
        s.push('\n');
    }
    for part in parts {
        s.push_str(part);
        s.push('\n');
    }
    s
}

/// A float as a GLSL literal: always with a decimal point or exponent, and
/// enough digits to round-trip the f32.
pub fn float_literal(x: f32) -> String {
    let s = format!("{x:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

/// The `#define` that selects each shading model in skin.frag.
pub const SKIN_MODEL_DEFINES: [&str; 2] = ["MODEL_PAPER", "MODEL_CORRECTED"];

/// Numbers the skin shaders take as `#define`s, owned by the Rust modules
/// that also use them on the CPU (so the two cannot drift apart).
#[derive(Clone, Copy, Debug)]
pub struct SkinConstants {
    /// How many times the noise texture repeats across the UV square.
    pub noise_tiling: f32,
    /// The noise texture's mean value, in [0, 1].
    pub noise_mean: f32,
    /// Below this squared length a vector has no direction.
    pub min_length_squared: f32,
}

/// The skin program's vertex and fragment sources for one model define:
/// the full shader, no permutation switch set.
pub fn skin_sources(dialect: Dialect, model_define: &str, k: &SkinConstants) -> (String, String) {
    skin_permutation_sources(dialect, model_define, &[], k)
}

/// The skin program with permutation switches (shaders/skin.frag and
/// skin_models.glsl say what each compiles out), given as `#define`s with
/// their values. No switch gives exactly [`skin_sources`].
pub fn skin_permutation_sources(
    dialect: Dialect,
    model_define: &str,
    switches: &[(&str, String)],
    k: &SkinConstants,
) -> (String, String) {
    let mut defines = vec![
        (model_define, "1".to_string()),
        ("NOISE_TILING", float_literal(k.noise_tiling)),
        ("NOISE_MEAN", float_literal(k.noise_mean)),
        ("MIN_LENGTH_SQUARED", float_literal(k.min_length_squared)),
    ];
    defines.extend(switches.iter().map(|(n, v)| (*n, v.clone())));
    (
        assemble(dialect, Stage::Vertex, &defines, &[SKIN_COMMON, SKIN_VERT]),
        assemble(
            dialect,
            Stage::Fragment,
            &defines,
            &[SKIN_COMMON, SKIN_MODELS, SKIN_FRAG],
        ),
    )
}

/// The switches that take a value other than 1, and the defines the baked
/// path needs beside its switch (the scales of the two baked textures).
pub const LIGHT_COLOR_FIXED_WHITE: &str = "vec3(1.0, 1.0, 1.0)";
pub const BAKE_SCALE_DEFINES: [&str; 2] = ["BAKE_K_SCALE", "BAKE_Z_SCALE"];

/// The paper model's permutations the sample builds: (name, switches).
/// Each is built only where it is used (src/gpu/programs/skin.rs), and all are
/// validated by build.rs through [`all_programs`].
pub const PAPER_PERMUTATIONS: &[(&str, &[&str])] = &[
    ("full", &[]),
    ("no-normal-map", &["NO_NORMAL_MAP"]),
    ("no-noise", &["NO_NOISE"]),
    ("no-ambient", &["NO_AMBIENT"]),
    ("light-fixed", &["LIGHT_COLOR_FIXED"]),
    ("early-out", &["SPECULAR_EARLY_OUT"]),
    ("early-out-flat", &["SPECULAR_EARLY_OUT", "NO_NORMAL_MAP"]),
    ("baked-linear8", &["BAKED_LAYERS", "BAKED_LINEAR"]),
    ("fast", &["BAKED_LAYERS"]),
];

/// A permutation's switches as `#define`s. `bake_scales` are the baked
/// textures' scales (src/shading/bake.rs), used by the BAKED_LAYERS permutations.
pub fn permutation_defines(
    switches: &[&'static str],
    bake_scales: [f32; 2],
) -> Vec<(&'static str, String)> {
    let mut out = Vec::new();
    for &sw in switches {
        let value = match sw {
            "LIGHT_COLOR_FIXED" => LIGHT_COLOR_FIXED_WHITE.to_string(),
            _ => "1".to_string(),
        };
        out.push((sw, value));
        if sw == "BAKED_LAYERS" {
            for (name, v) in BAKE_SCALE_DEFINES.iter().zip(bake_scales) {
                out.push((*name, float_literal(v)));
            }
        }
    }
    out
}

/// The benchmark's baseline programs (src/tools/bench/gpu.rs): name and fragment
/// stage; they share the skin program's vertex stage and mesh.
pub const BASELINES: [(&str, &str); 3] = [
    ("flat", FLAT_FRAG),
    ("unlit", UNLIT_FRAG),
    ("blinn", BLINN_FRAG),
];

/// A baseline's vertex and fragment sources.
pub fn baseline_sources(dialect: Dialect, frag: &str, k: &SkinConstants) -> (String, String) {
    let defines = [
        ("NOISE_TILING", float_literal(k.noise_tiling)),
        ("NOISE_MEAN", float_literal(k.noise_mean)),
        ("MIN_LENGTH_SQUARED", float_literal(k.min_length_squared)),
    ];
    (
        assemble(dialect, Stage::Vertex, &defines, &[SKIN_COMMON, SKIN_VERT]),
        assemble(dialect, Stage::Fragment, &defines, &[SKIN_COMMON, frag]),
    )
}

/// The skin shader's `#define`s without a model: the numbers it takes.
fn constant_defines(k: &SkinConstants) -> [(&'static str, String); 3] {
    [
        ("NOISE_TILING", float_literal(k.noise_tiling)),
        ("NOISE_MEAN", float_literal(k.noise_mean)),
        ("MIN_LENGTH_SQUARED", float_literal(k.min_length_squared)),
    ]
}

/// The guarded lines of skin_common.glsl and their unguarded forms: the
/// accuracy run builds a probe without the guards to prove they change
/// nothing where the maths is defined (docs/ACCURACY.md, "Guards").
const GUARDS: [(&str, &str); 3] = [
    (
        "return x > 0.0 ? pow(x, p) : (p > 0.0 ? 0.0 : 1.0);",
        "return pow(x, p);",
    ),
    (
        "return len2 > MIN_LENGTH_SQUARED ? v * inversesqrt(len2) : fallback;",
        "return v * inversesqrt(len2);",
    ),
    (
        "return len2 > HALF_VECTOR_MIN_LENGTH_SQUARED ? s * inversesqrt(len2) : vec3(0.0);",
        "return s * inversesqrt(len2);",
    ),
];

/// skin_common.glsl with its guards removed; None if a guarded line is no
/// longer found (the guards changed: update GUARDS).
pub fn unguarded_common() -> Option<String> {
    let mut s = SKIN_COMMON.to_string();
    for (guarded, bare) in GUARDS {
        if !s.contains(guarded) {
            return None;
        }
        s = s.replace(guarded, bare);
    }
    Some(s)
}

/// The accuracy probe (shaders/probe.vert, probe.frag) for one model, with
/// skin_common.glsl as given (`common`: [`SKIN_COMMON`] or [`unguarded_common`]).
pub fn probe_sources(
    dialect: Dialect,
    model_define: &str,
    k: &SkinConstants,
    common: &str,
) -> (String, String) {
    let mut defines = vec![(model_define, "1".to_string())];
    defines.extend(constant_defines(k));
    (
        assemble(dialect, Stage::Vertex, &[], &[PROBE_VERT]),
        assemble(
            dialect,
            Stage::Fragment,
            &defines,
            &[common, SKIN_MODELS, PROBE_FRAG],
        ),
    )
}

/// The head-frame capture: skin.vert unchanged, shaders/capture.frag.
pub fn capture_sources(dialect: Dialect, k: &SkinConstants) -> (String, String) {
    let defines = constant_defines(k);
    (
        assemble(dialect, Stage::Vertex, &defines, &[SKIN_COMMON, SKIN_VERT]),
        assemble(dialect, Stage::Fragment, &defines, &[CAPTURE_FRAG]),
    )
}

/// What the physical program writes (shaders/skin_physical.frag).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// Linear colour, for a float target a later pass reads.
    Linear,
    /// The display's colour: exposed, clamped, sRGB.
    Display,
    /// The same through ACES's curve instead of the clamp.
    DisplayAces,
}

/// The passes of the techniques beyond the paper that draw the head
/// (shaders/skin_physical.frag): name and switch.
pub const PHYSICAL_PASSES: [(&str, &str); 5] = [
    ("local", "DIFFUSE_LOCAL"),
    ("preintegrated", "DIFFUSE_PREINTEGRATED"),
    ("irradiance", "PASS_IRRADIANCE"),
    ("screen", "DIFFUSE_SCREEN"),
    ("texture", "DIFFUSE_TEXTURE"),
];

/// The parts of the head program beyond the paper a look may switch on,
/// compiled in or out (skin_physical.glsl reads them as `#define`d
/// booleans): a part switched off by a uniform still costs its full price on
/// llvmpipe, which runs both sides of a branch under a mask (the
/// preintegrated head pass, translucency and Kelemen off, 3.2 against 2.7
/// times the floor with them compiled out; docs/PERFORMANCE.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Features {
    /// Light through thin parts (ears, nostrils).
    pub translucency: bool,
    /// Kelemen/Szirmay-Kalos with Beckmann instead of Blinn-Phong.
    pub kelemen: bool,
    /// The tissue's thickness from the light's depth map (a head without a
    /// thickness map) instead of the head's map.
    pub depth_map: bool,
    /// Shadows from the light's depth map.
    pub shadows: bool,
}

impl Features {
    /// Every part on.
    pub const ALL: Features = Features {
        translucency: true,
        kelemen: true,
        depth_map: true,
        shadows: true,
    };

    /// A short name for file names and labels: the parts on, by initial
    /// ("tkds"), or "none".
    pub fn tag(self) -> String {
        let parts = [
            (self.translucency, 't'),
            (self.kelemen, 'k'),
            (self.depth_map, 'd'),
            (self.shadows, 's'),
        ];
        let s: String = parts
            .iter()
            .filter(|(on, _)| *on)
            .map(|(_, c)| *c)
            .collect();
        if s.is_empty() {
            "none".to_string()
        } else {
            s
        }
    }

    /// `FEATURE_*` true or false, one each.
    fn defines(self) -> [(&'static str, String); 4] {
        let b = |on: bool| on.to_string();
        [
            ("FEATURE_TRANSLUCENCY", b(self.translucency)),
            ("FEATURE_KELEMEN", b(self.kelemen)),
            ("FEATURE_DEPTH_MAP", b(self.depth_map)),
            ("FEATURE_SHADOWS", b(self.shadows)),
        ]
    }
}

/// Numbers the techniques beyond the paper take as `#define`s, from their
/// owners (src/assets/head, src/shading/preintegrated.rs).
#[derive(Clone, Copy, Debug)]
pub struct PhysicalConstants {
    /// Thickness in mm where the thickness map reads 1.0.
    pub thickness_mm_at_one: f32,
    /// Curvature (1/mm) at the pre-integrated table's last row.
    pub kappa_max_per_mm: f32,
    /// The table's texels: N.L columns, curvature rows.
    pub table_size: [f32; 2],
    /// The light's depth map's edge, texels.
    pub depth_map_size: f32,
}

/// The six-Gaussian profile (src/shading/profile.rs) as `#define`s: PROFILE_Wi a
/// vec3 of the channels' weights, PROFILE_Vi the variance in mm².
fn profile_defines() -> Vec<(&'static str, String)> {
    const W: [&str; 6] = [
        "PROFILE_W0",
        "PROFILE_W1",
        "PROFILE_W2",
        "PROFILE_W3",
        "PROFILE_W4",
        "PROFILE_W5",
    ];
    const V: [&str; 6] = [
        "PROFILE_V0",
        "PROFILE_V1",
        "PROFILE_V2",
        "PROFILE_V3",
        "PROFILE_V4",
        "PROFILE_V5",
    ];
    let w = crate::shading::profile::WEIGHTS;
    let mut out = Vec::new();
    for i in 0..6 {
        let f = |c: usize| float_literal(w[c][i] as f32);
        out.push((W[i], format!("vec3({}, {}, {})", f(0), f(1), f(2))));
        out.push((
            V[i],
            float_literal(crate::shading::profile::VARIANCES_MM2[i] as f32),
        ));
    }
    out
}

/// The numbers skin_physical.glsl and skin_physical.frag take, whatever
/// the pass.
fn physical_defines(k: &SkinConstants, p: &PhysicalConstants) -> Vec<(&'static str, String)> {
    let mut defines = constant_defines(k).to_vec();
    defines.extend(profile_defines());
    defines.push(("THICKNESS_MM_AT_ONE", float_literal(p.thickness_mm_at_one)));
    defines.push(("PREINTEGRATED_KAPPA_MAX", float_literal(p.kappa_max_per_mm)));
    let [w, h] = p.table_size.map(float_literal);
    defines.push(("PREINTEGRATED_SIZE", format!("vec2({w}, {h})")));
    defines.push(("DEPTH_MAP_SIZE", float_literal(p.depth_map_size)));
    defines
}

/// The head program of one pass beyond the paper with `features`, writing
/// `output`.
pub fn physical_sources(
    dialect: Dialect,
    pass_switch: &str,
    features: Features,
    output: Output,
    k: &SkinConstants,
    p: &PhysicalConstants,
) -> (String, String) {
    let mut defines = physical_pass_defines(pass_switch, features, output, k, p);
    defines.push(("LIGHT_SPACE", "1".to_string()));
    (
        assemble(dialect, Stage::Vertex, &defines, &[SKIN_COMMON, SKIN_VERT]),
        physical_fragment(dialect, &defines),
    )
}

/// The #defines of one pass of skin_physical.frag writing `output`.
fn physical_pass_defines<'a>(
    pass_switch: &'a str,
    features: Features,
    output: Output,
    k: &SkinConstants,
    p: &PhysicalConstants,
) -> Vec<(&'a str, String)> {
    let mut defines = vec![(pass_switch, "1".to_string())];
    defines.extend(features.defines());
    match output {
        Output::Linear => defines.push(("OUTPUT_LINEAR", "1".to_string())),
        Output::Display => {}
        Output::DisplayAces => defines.push(("TONEMAP_ACES", "1".to_string())),
    }
    defines.push(("ACES_SATURATES", float_literal(ACES_SATURATES)));
    defines.extend(physical_defines(k, p));
    defines
}

fn physical_fragment(dialect: Dialect, defines: &[(&str, String)]) -> String {
    assemble(
        dialect,
        Stage::Fragment,
        defines,
        &[SKIN_COMMON, SKIN_PHYSICAL, TONEMAP_GLSL, SKIN_PHYSICAL_FRAG],
    )
}

/// Texture-space diffusion's irradiance pass (skin_physical.frag
/// PASS_UV_IRRADIANCE): a full-screen quad over the UV map, linear output,
/// shadowed or not (the pass has no other part to switch).
pub fn uv_irradiance_sources(
    dialect: Dialect,
    shadows: bool,
    k: &SkinConstants,
    p: &PhysicalConstants,
) -> (String, String) {
    let features = Features {
        shadows,
        ..Features::default()
    };
    let defines = physical_pass_defines("PASS_UV_IRRADIANCE", features, Output::Linear, k, p);
    (
        assemble(dialect, Stage::Vertex, &[], &[POST_VERT]),
        physical_fragment(dialect, &defines),
    )
}

/// The surface maps texture-space diffusion lights (shaders/uv_geometry.frag):
/// the mesh in UV space with its tangent frame.
pub fn uv_geometry_sources(dialect: Dialect, k: &SkinConstants) -> (String, String) {
    let mut defines = constant_defines(k).to_vec();
    defines.push(("UV_SPACE", "1".to_string()));
    defines.push(("UV_GEOMETRY", "1".to_string()));
    (
        assemble(dialect, Stage::Vertex, &defines, &[SKIN_COMMON, SKIN_VERT]),
        assemble(
            dialect,
            Stage::Fragment,
            &defines,
            &[SKIN_COMMON, UV_GEOMETRY_FRAG],
        ),
    )
}

/// The function probe of skin_physical.glsl (shaders/probe.vert,
/// probe_physical.frag), with the head program's numbers: the functions it
/// evaluates are the ones every pass of [`physical_sources`] compiles, and
/// none depends on [`Features`].
pub fn probe_physical_sources(
    dialect: Dialect,
    k: &SkinConstants,
    p: &PhysicalConstants,
) -> (String, String) {
    let mut defines = physical_defines(k, p);
    defines.extend(Features::default().defines());
    (
        assemble(dialect, Stage::Vertex, &[], &[PROBE_VERT]),
        assemble(
            dialect,
            Stage::Fragment,
            &defines,
            &[SKIN_COMMON, SKIN_PHYSICAL, PROBE_PHYSICAL_FRAG],
        ),
    )
}

/// The separable blur of screen-space scattering, for up to `max_samples`
/// taps (the count is a uniform).
pub fn sss_blur_sources(dialect: Dialect, max_samples: usize) -> (String, String) {
    let defines = [
        ("SSS_MAX_SAMPLES", max_samples.to_string()),
        (
            "SSS_FOLLOW_SURFACE_MM",
            float_literal(crate::shading::profile::radius_mm() as f32),
        ),
    ];
    (
        assemble(dialect, Stage::Vertex, &[], &[POST_VERT]),
        assemble(dialect, Stage::Fragment, &defines, &[SSS_BLUR_FRAG]),
    )
}

/// Texture-space diffusion's limits: the most taps one blur pass takes, and
/// the range of log2(mm of surface per unit of u or v) the stretch map
/// stores (a head's UV square spans 2^4 to 2^14 mm).
pub const UV_MAX_TAPS: usize = 32;
pub const STRETCH_LOG2_RANGE: (f32, f32) = (4.0, 14.0);

/// A pass of texture-space diffusion (shaders/uv_blur.frag): a 1-D blur of
/// both levels `taps` wide (a compile-time count: see the shader's loop);
/// without `combine` the first, along u, from the irradiance; with it the
/// second, along v, which also normalises and sums the levels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UvPass {
    pub taps: usize,
    pub combine: bool,
}

/// Texture-space diffusion's blur pass.
pub fn uv_blur_sources(dialect: Dialect, pass: UvPass) -> (String, String) {
    let (lo, hi) = STRETCH_LOG2_RANGE;
    let mut defines = vec![
        ("UV_MAX_TAPS", UV_MAX_TAPS.to_string()),
        ("STRETCH_LOG2_MIN", float_literal(lo)),
        ("STRETCH_LOG2_MAX", float_literal(hi)),
    ];
    defines.push(("UV_TAPS", pass.taps.clamp(1, UV_MAX_TAPS).to_string()));
    if pass.combine {
        defines.push(("COMBINE", "1".to_string()));
    }
    (
        assemble(dialect, Stage::Vertex, &[], &[POST_VERT]),
        assemble(dialect, Stage::Fragment, &defines, &[UV_BLUR_FRAG]),
    )
}

/// The fitted ACES curve (shaders/tonemap.frag, src/shading/technique.rs) reaches 1
/// at about 7.3 (exposed linear): inputs are capped here, where it is 1
/// after the clamp, so that x² cannot overflow.
pub const ACES_SATURATES: f32 = 64.0;

/// The last pass: `aces` tone maps, otherwise the colour is clamped.
pub fn tonemap_sources(dialect: Dialect, aces: bool, k: &SkinConstants) -> (String, String) {
    let mut defines = constant_defines(k).to_vec();
    defines.push(("ACES_SATURATES", float_literal(ACES_SATURATES)));
    if aces {
        defines.push(("TONEMAP_ACES", "1".to_string()));
    }
    (
        assemble(dialect, Stage::Vertex, &[], &[POST_VERT]),
        assemble(
            dialect,
            Stage::Fragment,
            &defines,
            &[SKIN_COMMON, TONEMAP_GLSL, TONEMAP_FRAG],
        ),
    )
}

/// The light's depth map (shaders/shadow.frag) over skin.vert.
pub fn shadow_sources(dialect: Dialect, k: &SkinConstants) -> (String, String) {
    let defines = constant_defines(k);
    (
        assemble(dialect, Stage::Vertex, &defines, &[SKIN_COMMON, SKIN_VERT]),
        assemble(dialect, Stage::Fragment, &defines, &[SHADOW_FRAG]),
    )
}

/// The skin.frag models writing linear colour, for the HDR target.
pub fn skin_linear_sources(
    dialect: Dialect,
    model_define: &str,
    switches: &[(&str, String)],
    k: &SkinConstants,
) -> (String, String) {
    let mut s = switches.to_vec();
    s.push(("OUTPUT_LINEAR", "1".to_string()));
    skin_permutation_sources(dialect, model_define, &s, k)
}

/// Every program the sample builds, for validation: (name, vertex, fragment).
pub fn all_programs(dialect: Dialect, k: &SkinConstants) -> Vec<(String, String, String)> {
    let mut out = Vec::new();
    for model in SKIN_MODEL_DEFINES {
        let (vs, fs) = skin_sources(dialect, model, k);
        out.push((format!("skin-{model}"), vs, fs));
    }
    for (name, switches) in PAPER_PERMUTATIONS {
        let defines = permutation_defines(switches, [1.0, 1.0]);
        let (vs, fs) = skin_permutation_sources(dialect, SKIN_MODEL_DEFINES[0], &defines, k);
        out.push((format!("skin-paper-{name}"), vs, fs));
    }
    for (name, frag) in BASELINES {
        let (vs, fs) = baseline_sources(dialect, frag, k);
        out.push((format!("baseline-{name}"), vs, fs));
    }
    for model in SKIN_MODEL_DEFINES {
        let (vs, fs) = probe_sources(dialect, model, k, SKIN_COMMON);
        out.push((format!("probe-{model}"), vs, fs));
        if let Some(bare) = unguarded_common() {
            let (vs, fs) = probe_sources(dialect, model, k, &bare);
            out.push((format!("probe-unguarded-{model}"), vs, fs));
        }
    }
    let (vs, fs) = capture_sources(dialect, k);
    out.push(("capture".to_string(), vs, fs));
    for model in SKIN_MODEL_DEFINES {
        let (vs, fs) = skin_linear_sources(dialect, model, &[], k);
        out.push((format!("skin-{model}-linear"), vs, fs));
    }
    let p = PhysicalConstants {
        thickness_mm_at_one: 40.0,
        kappa_max_per_mm: 0.5,
        table_size: [128.0, 32.0],
        depth_map_size: 512.0,
    };
    // Every pass and output with no part and with every part; each part
    // alone in one pass, and the thickness map's translucency (depth map
    // off) in one.
    let alone = [
        Features {
            translucency: true,
            ..Features::default()
        },
        Features {
            kelemen: true,
            ..Features::default()
        },
        Features {
            shadows: true,
            ..Features::default()
        },
    ];
    for (name, switch) in PHYSICAL_PASSES {
        for output in [Output::Linear, Output::Display, Output::DisplayAces] {
            let mut sets = vec![Features::default(), Features::ALL];
            if (name, output) == ("texture", Output::Display) {
                sets.extend(alone);
            }
            for features in sets {
                let (vs, fs) = physical_sources(dialect, switch, features, output, k, &p);
                out.push((
                    format!("physical-{name}-{output:?}-{}", features.tag()),
                    vs,
                    fs,
                ));
            }
        }
    }
    for shadows in [false, true] {
        let (vs, fs) = uv_irradiance_sources(dialect, shadows, k, &p);
        out.push((format!("uv-irradiance-shadows{shadows}"), vs, fs));
    }
    let (vs, fs) = uv_geometry_sources(dialect, k);
    out.push(("uv-geometry".to_string(), vs, fs));
    let (vs, fs) = probe_physical_sources(dialect, k, &p);
    out.push(("probe-physical".to_string(), vs, fs));
    let most = crate::shading::profile::KERNEL_SAMPLE_COUNTS[2];
    let (vs, fs) = sss_blur_sources(dialect, most);
    out.push(("sss-blur".to_string(), vs, fs));
    for aces in [false, true] {
        let (vs, fs) = tonemap_sources(dialect, aces, k);
        out.push((format!("tonemap-aces{aces}"), vs, fs));
    }
    for taps in [1, UV_MAX_TAPS] {
        for combine in [false, true] {
            let (vs, fs) = uv_blur_sources(dialect, UvPass { taps, combine });
            out.push((format!("uv-blur-{taps}-combine{combine}"), vs, fs));
        }
    }
    let (vs, fs) = shadow_sources(dialect, k);
    out.push(("shadow".to_string(), vs, fs));
    for (name, vs, fs) in [
        ("marker", MARKER_VERT, MARKER_FRAG),
        ("hud", HUD_VERT, HUD_FRAG),
    ] {
        out.push((
            name.to_string(),
            assemble(dialect, Stage::Vertex, &[], &[vs]),
            assemble(dialect, Stage::Fragment, &[], &[fs]),
        ));
    }
    out
}

/// `const float NAME = value;` from a GLSL source: the tests that hold a
/// Rust mirror of a shader constant to the shader's value.
#[cfg(test)]
pub fn float_constant(src: &str, name: &str) -> Option<f64> {
    let start = src.find(&format!("const float {name} = "))?;
    let rest = &src[start..];
    let value = rest[rest.find('=')? + 1..rest.find(';')?].trim();
    value.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn version_line_comes_first() {
        for d in Dialect::ALL {
            for stage in [Stage::Vertex, Stage::Fragment] {
                let src = assemble(d, stage, &[("X", "1".into())], &["void main() {}"]);
                assert!(src.starts_with(&format!("#version {}", d.name())), "{src}");
                assert!(src.contains("#define X 1\n"));
            }
        }
    }

    #[test]
    fn no_switch_is_the_full_shader_and_switches_become_defines() {
        let k = SkinConstants {
            noise_tiling: 4.0,
            noise_mean: 0.5,
            min_length_squared: 1e-30,
        };
        let d = Dialect::Es100;
        assert_eq!(
            skin_sources(d, "MODEL_PAPER", &k),
            skin_permutation_sources(d, "MODEL_PAPER", &[], &k)
        );
        let defs = permutation_defines(&["BAKED_LAYERS", "LIGHT_COLOR_FIXED"], [2.0, 0.5]);
        let (_, fs) = skin_permutation_sources(d, "MODEL_PAPER", &defs, &k);
        assert!(fs.contains("#define BAKED_LAYERS 1\n"));
        assert!(fs.contains("#define BAKE_K_SCALE 2.0\n"));
        assert!(fs.contains("#define LIGHT_COLOR_FIXED vec3("));
        let names: Vec<_> = all_programs(d, &k).into_iter().map(|p| p.0).collect();
        assert!(names.iter().any(|n| n == "skin-paper-fast"));
        assert!(names.iter().any(|n| n == "baseline-blinn"));
    }

    #[test]
    fn the_guards_can_be_removed() {
        let bare = unguarded_common().expect("skin_common.glsl guards changed: update GUARDS");
        assert!(!bare.contains("> 0.0 ? pow") && !bare.contains("MIN_LENGTH_SQUARED ?"));
    }

    #[test]
    fn each_part_is_a_boolean_define_and_every_set_has_its_own_tag() {
        let k = SkinConstants {
            noise_tiling: 1.0,
            noise_mean: 0.5,
            min_length_squared: 1e-12,
        };
        let p = PhysicalConstants {
            thickness_mm_at_one: 40.0,
            kappa_max_per_mm: 0.5,
            table_size: [128.0, 32.0],
            depth_map_size: 512.0,
        };
        let src = |f: Features| {
            physical_sources(
                Dialect::Es100,
                "DIFFUSE_TEXTURE",
                f,
                Output::Display,
                &k,
                &p,
            )
            .1
        };
        let none = src(Features::default());
        let all = src(Features::ALL);
        for name in ["TRANSLUCENCY", "KELEMEN", "DEPTH_MAP", "SHADOWS"] {
            assert!(
                none.contains(&format!("#define FEATURE_{name} false\n")),
                "{name}"
            );
            assert!(
                all.contains(&format!("#define FEATURE_{name} true\n")),
                "{name}"
            );
        }
        let mut tags: Vec<String> = (0..16)
            .map(|bits: u8| {
                Features {
                    translucency: bits & 1 != 0,
                    kelemen: bits & 2 != 0,
                    depth_map: bits & 4 != 0,
                    shadows: bits & 8 != 0,
                }
                .tag()
            })
            .collect();
        tags.sort();
        tags.dedup();
        assert_eq!(tags.len(), 16);
        assert_eq!(Features::default().tag(), "none");
        assert_eq!(Features::ALL.tag(), "tkds");
    }

    #[test]
    fn float_literals_parse_back() {
        for x in [0.0f32, 1.0, 0.5, 1e-30, 4.0, 1.0 / 3.0] {
            let s = float_literal(x);
            assert!(s.contains('.') || s.contains('e'), "{s}");
            assert_eq!(s.parse::<f32>().unwrap(), x);
        }
    }
}
