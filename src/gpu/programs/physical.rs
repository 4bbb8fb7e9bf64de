//! The head program of the techniques beyond the paper
//! (shaders/skin_physical.frag, skin_physical.glsl): one pipeline per pass,
//! parts and output, each built the first time a frame needs it, drawing
//! the skin program's own vertex and index buffers
//! (src/gpu/programs/skin.rs) with its own textures: the albedo baked at
//! load, the skin program's normal map and noise, thickness, Penner's
//! table, the diffused irradiance and the light's depth map.

use glam::Mat4;
use miniquad::{Bindings, Pipeline, RenderingBackend, ShaderMeta, TextureId, UniformsSource};

use crate::assets::import::images::Image;
use crate::assets::HeadAssets;
use crate::gpu::gl::textures::{self, Sampling};
use crate::gpu::programs::skin::{self, Skin};
use crate::gpu::programs::uniform_block;
use crate::shading::glsl::{self, Dialect, Features, Output, PhysicalConstants};
use crate::shading::{bake, preintegrated};

/// Which pass of shaders/skin_physical.frag (src/shading/glsl.rs PHYSICAL_PASSES).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pass {
    /// No diffusion: E itself (the accuracy report's baseline).
    Local,
    PreIntegrated,
    /// Screen-space scattering's first pass: irradiance and depth.
    Irradiance,
    /// Screen-space scattering's last: the head shaded with the blur.
    Screen,
    /// The head shaded with a UV-space irradiance map (texture-space
    /// diffusion's, or the CPU reference's).
    Texture,
}

impl Pass {
    fn switch(self) -> &'static str {
        glsl::PHYSICAL_PASSES[self as usize].1
    }
}

/// One pipeline: its pass, the parts compiled in, and what it writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key {
    pub pass: Pass,
    pub features: Features,
    pub output: Output,
}

pub const IMAGES: [&str; 7] = [
    "u_albedo",
    "u_normal_map",
    "u_noise",
    "u_thickness",
    "u_lut",
    "u_irradiance",
    "u_depth_map",
];
/// Where the textures set after start-up sit in the bindings' images.
const IRRADIANCE_SLOT: usize = 5;
const DEPTH_MAP_SLOT: usize = 6;
/// Where the skin program's normal map and noise sit in its images.
const SKIN_NORMAL_SLOT: usize = 3;
const SKIN_NOISE_SLOT: usize = 4;

uniform_block! {
    /// Field order and names follow `meta()` and the GLSL.
    pub struct Uniforms {
        vertex: skin::VertexUniforms = block,
        u_ambient: [f32; 4] = Float4,
        u_light_color: [f32; 4] = Float4,
        u_specular_power: f32 = Float1,
        u_terms: [f32; 4] = Float4,
        u_viewport: [f32; 4] = Float4,
        u_exposure: [f32; 4] = Float4,
        u_local: [f32; 4] = Float4,
        u_light_view_proj: Mat4 = Mat4,
        u_depth_range: [f32; 4] = Float4,
    }
}

pub fn meta() -> ShaderMeta {
    ShaderMeta {
        images: IMAGES.iter().map(|s| s.to_string()).collect(),
        uniforms: Uniforms::layout(),
    }
}

/// The numbers the shader takes as #defines, from their owners.
pub fn constants() -> PhysicalConstants {
    PhysicalConstants {
        thickness_mm_at_one: crate::assets::head::THICKNESS_MM_AT_255,
        kappa_max_per_mm: preintegrated::KAPPA_MAX_PER_MM as f32,
        table_size: [
            preintegrated::NOL_COLUMNS as f32,
            preintegrated::KAPPA_ROWS as f32,
        ],
        depth_map_size: crate::scene::shadow::SHADOW_MAP_SIZE as f32,
    }
}

/// Penner's table, integrated by build.rs (src/shading/preintegrated.rs table()).
static TABLE_RGBA: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/preintegrated.rgba"));

/// Penner's table as an image the GPU samples bilinearly.
pub fn lut_image() -> Image {
    Image {
        width: preintegrated::NOL_COLUMNS as u32,
        height: preintegrated::KAPPA_ROWS as u32,
        rgba: TABLE_RGBA.to_vec(),
    }
}

/// A thickness map for a head without one: every texel at the map's
/// thickest, where nothing is transmitted (translucency is also switched
/// off for such a head, this only keeps the binding valid).
fn opaque_thickness() -> Image {
    Image::filled(1, 1, [255, 255, 255, 255])
}

pub struct Physical {
    dialect: Dialect,
    /// Built on first use: a look's parts are switched at run time, and
    /// every combination built at start-up would be over a hundred
    /// pipelines. None where the build failed (said once, then the head is
    /// not drawn).
    pipelines: Vec<(Key, Option<Pipeline>)>,
    /// Full mesh, then the decimated one where built; with index counts.
    bindings: Vec<(bool, Bindings, i32)>,
    /// Whether the head has a thickness map (translucency possible).
    pub has_thickness: bool,
}

impl Physical {
    /// The textures over the skin program's buffers, normal map and noise;
    /// no pipeline yet ([`Physical::draw`] builds each on first use). The irradiance and
    /// depth-map slots start at `empty` (a 1x1 black texture until the
    /// first target exists).
    pub fn new(
        ctx: &mut dyn RenderingBackend,
        dialect: Dialect,
        head: &HeadAssets,
        skin: &Skin,
        empty: TextureId,
    ) -> Physical {
        let thickness = match &head.thickness {
            Some(t) => textures::upload(ctx, t, Sampling::Trilinear),
            None => textures::upload(ctx, &opaque_thickness(), Sampling::BilinearClamp),
        };
        let lut = textures::upload(ctx, &lut_image(), Sampling::BilinearClamp);
        let albedo = textures::upload(ctx, &bake::albedo(head), Sampling::Trilinear);
        let mut bindings = Vec::new();
        for lod in [false, true] {
            if let Some((b, count)) = skin.geometry(lod) {
                let mut b = b.clone();
                let (normal, noise) = (b.images[SKIN_NORMAL_SLOT], b.images[SKIN_NOISE_SLOT]);
                b.images = vec![albedo, normal, noise, thickness, lut, empty, empty];
                bindings.push((lod, b, count));
            }
        }
        Physical {
            dialect,
            pipelines: Vec::new(),
            bindings,
            has_thickness: head.thickness.is_some(),
        }
    }

    /// `key`'s pipeline, built unless built (or tried) before: the first
    /// frame of a new combination pays its link; llvmpipe compiles a shader
    /// at its first draw either way (docs/PERFORMANCE.md, "Start-up").
    fn pipeline(&mut self, ctx: &mut dyn RenderingBackend, key: Key) -> Option<Pipeline> {
        if let Some(&(_, p)) = self.pipelines.iter().find(|(k, _)| *k == key) {
            return p;
        }
        let (vs, fs) = glsl::physical_sources(
            self.dialect,
            key.pass.switch(),
            key.features,
            key.output,
            &skin::constants(),
            &constants(),
        );
        let label = format!(
            "skin shader ({:?}, parts {}, {:?}, GLSL {})",
            key.pass,
            key.features.tag(),
            key.output,
            self.dialect.name()
        );
        let pipeline = match skin::new_pipeline_with(ctx, &vs, &fs, true, meta(), &label) {
            Ok(p) => Some(p),
            Err(e) => {
                eprintln!("error: {e}");
                None
            }
        };
        self.pipelines.push((key, pipeline));
        pipeline
    }

    /// Points u_depth_map at the light's depth map.
    pub fn set_depth_map(&mut self, texture: TextureId) {
        for (_, b, _) in &mut self.bindings {
            b.images[DEPTH_MAP_SLOT] = texture;
        }
    }

    /// Points u_irradiance at another texture (a new target after a resize,
    /// or the reference's map). Allocates nothing.
    pub fn set_irradiance(&mut self, texture: TextureId) {
        for (_, b, _) in &mut self.bindings {
            b.images[IRRADIANCE_SLOT] = texture;
        }
    }

    /// Draws the head with `key`'s pipeline, built on first use; `lod`
    /// picks the decimated mesh where built. A key whose build failed
    /// draws nothing.
    pub fn draw(&mut self, ctx: &mut dyn RenderingBackend, key: Key, lod: bool, u: &Uniforms) {
        let Some(pipeline) = self.pipeline(ctx, key) else {
            return;
        };
        let found = self.bindings.iter().find(|(l, _, _)| *l == lod);
        let Some((_, bindings, count)) = found.or(self.bindings.first()) else {
            return;
        };
        ctx.apply_pipeline(&pipeline);
        ctx.apply_bindings(bindings);
        ctx.apply_uniforms(UniformsSource::table(u));
        ctx.draw(0, *count, 1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniforms_are_tightly_packed_in_layout_order() {
        assert_eq!(std::mem::size_of::<Uniforms>(), Uniforms::declared_size());
        assert_eq!(IMAGES[IRRADIANCE_SLOT], "u_irradiance");
        assert_eq!(IMAGES[DEPTH_MAP_SLOT], "u_depth_map");
        assert_eq!(skin::IMAGES[SKIN_NORMAL_SLOT], "u_normal_map");
        assert_eq!(skin::IMAGES[SKIN_NOISE_SLOT], "u_noise");
    }

    #[test]
    fn passes_name_their_switch() {
        assert_eq!(Pass::Irradiance.switch(), "PASS_IRRADIANCE");
        assert_eq!(Pass::Texture.switch(), "DIFFUSE_TEXTURE");
        assert_eq!(Pass::Local.switch(), "DIFFUSE_LOCAL");
    }

    #[test]
    fn the_embedded_table_is_the_one_the_code_integrates() {
        let img = lut_image();
        assert_eq!(img.rgba.len(), (img.width * img.height * 4) as usize);
        let now: Vec<u8> = preintegrated::table().into_iter().flatten().collect();
        assert_eq!(img.rgba, now);
    }
}
