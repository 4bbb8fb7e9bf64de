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

pub const SKIN_COMMON: &str = include_str!("../shaders/skin_common.glsl");
pub const SKIN_VERT: &str = include_str!("../shaders/skin.vert");
pub const SKIN_MODELS: &str = include_str!("../shaders/skin_models.glsl");
pub const SKIN_FRAG: &str = include_str!("../shaders/skin.frag");
pub const MARKER_VERT: &str = include_str!("../shaders/marker.vert");
pub const MARKER_FRAG: &str = include_str!("../shaders/marker.frag");
pub const HUD_VERT: &str = include_str!("../shaders/hud.vert");
pub const HUD_FRAG: &str = include_str!("../shaders/hud.frag");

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

/// The skin program's vertex and fragment sources for one model define.
pub fn skin_sources(dialect: Dialect, model_define: &str, k: &SkinConstants) -> (String, String) {
    let defines = [
        (model_define, "1".to_string()),
        ("NOISE_TILING", float_literal(k.noise_tiling)),
        ("NOISE_MEAN", float_literal(k.noise_mean)),
        ("MIN_LENGTH_SQUARED", float_literal(k.min_length_squared)),
    ];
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

/// Every program the sample builds, for validation: (name, vertex, fragment).
pub fn all_programs(dialect: Dialect, k: &SkinConstants) -> Vec<(String, String, String)> {
    let mut out = Vec::new();
    for model in SKIN_MODEL_DEFINES {
        let (vs, fs) = skin_sources(dialect, model, k);
        out.push((format!("skin-{model}"), vs, fs));
    }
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
    fn float_literals_parse_back() {
        for x in [0.0f32, 1.0, 0.5, 1e-30, 4.0, 1.0 / 3.0] {
            let s = float_literal(x);
            assert!(s.contains('.') || s.contains('e'), "{s}");
            assert_eq!(s.parse::<f32>().unwrap(), x);
        }
    }
}
