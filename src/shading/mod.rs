//! The shading models' CPU side: what the skin shader is asked to compute
//! (the model, its terms and the material constants, here), the techniques
//! beyond the paper and their fallbacks, the GLSL assembly, the diffusion
//! profile and Penner's pre-integration, the paper's layers baked at load,
//! and the two references the GPU is measured against (the f64 mirror of
//! the shaders and the brute-force diffusion).
//!
//! No GL: the GPU side (src/gpu/programs) and the references read the same
//! values. Uses util, scene and assets (the head the references shade).

pub mod bake;
pub mod diffusion;
pub mod glsl;
pub mod occlusion;
pub mod preintegrated;
pub mod profile;
pub mod reference;
pub mod technique;

/// The shading models the sample ships (docs/MODEL.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// Maj's equations as printed, quirks kept.
    Paper,
    /// The same layers made physically sane.
    Corrected,
}

impl Model {
    pub const ALL: [Model; 2] = [Model::Paper, Model::Corrected];

    pub fn name(self) -> &'static str {
        match self {
            Model::Paper => "paper",
            Model::Corrected => "corrected",
        }
    }

    pub fn parse(s: &str) -> Option<Model> {
        Model::ALL.into_iter().find(|m| m.name() == s)
    }

    /// The `#define` that selects this model in shaders/skin.frag.
    pub fn define(self) -> &'static str {
        crate::shading::glsl::SKIN_MODEL_DEFINES[self as usize]
    }

    pub fn next(self) -> Model {
        Model::ALL[(self as usize + 1) % Model::ALL.len()]
    }
}

/// Which terms of the model are on: the HUD's toggles, as the shader's
/// `u_terms` (1 keeps a term, 0 removes it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Terms {
    pub ambient: bool,
    pub diffuse: bool,
    pub specular: bool,
    pub noise: bool,
}

impl Terms {
    pub const ALL_ON: Terms = Terms {
        ambient: true,
        diffuse: true,
        specular: true,
        noise: true,
    };

    pub fn as_vec4(self) -> [f32; 4] {
        let f = |on: bool| if on { 1.0 } else { 0.0 };
        [
            f(self.ambient),
            f(self.diffuse),
            f(self.specular),
            f(self.noise),
        ]
    }
}

/// Maj's blend of the three painted layers: dermal, epidermal, sub-dermal
/// (shaders/skin_common.glsl holds the same three; a test checks).
pub const W_DERMAL: f64 = 0.5;
pub const W_EPIDERMAL: f64 = 0.4;
pub const W_SUBDERMAL: f64 = 0.1;
/// The scatter layers are fetched at uv + noise / 512 (the author's shader,
/// shaders/skin_models.glsl JITTER_SCALE).
pub const JITTER_SCALE: f64 = 1.0 / 512.0;

/// The paper's material uniforms. Maj does not print their values; these are
/// the defaults of RenderMonkey's "Textured Bump" effect, the template his
/// RenderMonkey shader's fvAmbient / fvDiffuse / fvSpecular / fSpecularPower
/// names come from (docs/MODEL.md, "Constants").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub ambient: [f32; 4],
    pub diffuse: [f32; 4],
    pub specular: [f32; 4],
    pub specular_power: f32,
}

pub const PAPER_MATERIAL: Material = Material {
    ambient: [0.3686, 0.3686, 0.3686, 1.0],
    diffuse: [0.8863, 0.8863, 0.8863, 1.0],
    specular: [0.4902, 0.4902, 0.4902, 1.0],
    specular_power: 25.0,
};

/// White light of unit intensity: the paper's LDR light.
pub const LIGHT_COLOR: [f32; 4] = [1.0, 1.0, 1.0, 1.0];

/// The noise texture repeats this often across the UV square, so a 256²
/// noise texture gives 1024² noise texels over the head, one per colour-map
/// texel of the default head.
pub const NOISE_TILING: f32 = 4.0;

/// Below this squared length a vector is treated as having no direction
/// (shaders/skin_common.glsl, normalize_or). Far below any real input: the
/// shortest normal-map vector, texel (128,128,128), has length² 4.6e-5.
pub const MIN_LENGTH_SQUARED: f32 = 1e-30;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shaders_blend_the_layers_with_the_same_weights() {
        for (name, w) in [
            ("W_DERMAL", W_DERMAL),
            ("W_EPIDERMAL", W_EPIDERMAL),
            ("W_SUBDERMAL", W_SUBDERMAL),
        ] {
            let line = format!("const float {name} = {w:?};");
            assert!(
                glsl::SKIN_COMMON.contains(&line),
                "skin_common.glsl lacks {line}"
            );
        }
        assert!(glsl::SKIN_MODELS.contains("const float JITTER_SCALE = 1.0 / 512.0;"));
        assert_eq!(JITTER_SCALE, 1.0 / 512.0);
    }

    #[test]
    fn model_names_round_trip_and_cycle() {
        for m in Model::ALL {
            assert_eq!(Model::parse(m.name()), Some(m));
        }
        assert_eq!(Model::Paper.next(), Model::Corrected);
        assert_eq!(Model::Corrected.next(), Model::Paper);
        assert_eq!(Model::Paper.define(), "MODEL_PAPER");
    }

    #[test]
    fn terms_map_to_zero_or_one() {
        let t = Terms {
            diffuse: false,
            ..Terms::ALL_ON
        };
        assert_eq!(t.as_vec4(), [1.0, 0.0, 1.0, 1.0]);
    }
}
