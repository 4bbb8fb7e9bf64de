//! The skin program (shaders/skin.vert, skin.frag): one pipeline per shading
//! model, built at start-up and cached, so no frame ever compiles a shader.

use glam::{Mat4, Vec3};
use miniquad::{
    Bindings, BufferLayout, BufferSource, BufferType, BufferUsage, Comparison, CullFace, Pipeline,
    PipelineParams, RenderingBackend, ShaderMeta, ShaderSource, UniformBlockLayout, UniformDesc,
    UniformType, UniformsSource, VertexAttribute, VertexFormat,
};

use crate::assets::HeadAssets;
use crate::glsl::{self, Dialect, SkinConstants};
use crate::gpu::textures::{self, Sampling};
use crate::shading::{self, Model};

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkinVertex {
    pub pos: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
    pub tangent: [f32; 4],
}

pub const IMAGES: [&str; 5] = [
    "u_dermal",
    "u_epidermal",
    "u_subdermal",
    "u_normal_map",
    "u_noise",
];

/// Field order and names follow `meta()` and the GLSL exactly; glam's
/// scalar-math feature keeps Vec3/Mat4 unpadded, so the bytes are tight.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uniforms {
    pub u_model: Mat4,
    pub u_view_proj: Mat4,
    pub u_light_pos: Vec3,
    pub u_eye_pos: Vec3,
    pub u_ambient: [f32; 4],
    pub u_diffuse: [f32; 4],
    pub u_specular: [f32; 4],
    pub u_light_color: [f32; 4],
    pub u_specular_power: f32,
    pub u_terms: [f32; 4],
}

pub fn meta() -> ShaderMeta {
    let u = |name: &str, t| UniformDesc::new(name, t);
    ShaderMeta {
        images: IMAGES.iter().map(|s| s.to_string()).collect(),
        uniforms: UniformBlockLayout {
            uniforms: vec![
                u("u_model", UniformType::Mat4),
                u("u_view_proj", UniformType::Mat4),
                u("u_light_pos", UniformType::Float3),
                u("u_eye_pos", UniformType::Float3),
                u("u_ambient", UniformType::Float4),
                u("u_diffuse", UniformType::Float4),
                u("u_specular", UniformType::Float4),
                u("u_light_color", UniformType::Float4),
                u("u_specular_power", UniformType::Float1),
                u("u_terms", UniformType::Float4),
            ],
        },
    }
}

/// The numbers the shader takes as #defines, from their owners.
pub fn constants() -> SkinConstants {
    SkinConstants {
        noise_tiling: shading::NOISE_TILING,
        noise_mean: crate::noise::NOISE_MEAN,
        min_length_squared: shading::MIN_LENGTH_SQUARED,
    }
}

/// Interleaves the mesh for the vertex buffer.
pub fn vertices(head: &HeadAssets) -> Vec<SkinVertex> {
    let m = &head.mesh;
    (0..m.positions.len())
        .map(|i| SkinVertex {
            pos: m.positions[i].to_array(),
            normal: m.normals[i].to_array(),
            uv: m.uvs[i].to_array(),
            tangent: m.tangents[i].to_array(),
        })
        .collect()
}

pub struct Skin {
    pipelines: Vec<(Model, Pipeline)>,
    bindings: Bindings,
    index_count: i32,
}

impl Skin {
    pub fn new(
        ctx: &mut dyn RenderingBackend,
        dialect: Dialect,
        head: &HeadAssets,
    ) -> Result<Skin, String> {
        let k = constants();
        let mut pipelines = Vec::new();
        for model in Model::ALL {
            let (vs, fs) = glsl::skin_sources(dialect, model.define(), &k);
            let shader = ctx
                .new_shader(
                    ShaderSource::Glsl {
                        vertex: &vs,
                        fragment: &fs,
                    },
                    meta(),
                )
                .map_err(|e| {
                    format!(
                        "skin shader ({}, GLSL {}): {e:?}",
                        model.name(),
                        dialect.name()
                    )
                })?;
            let pipeline = ctx.new_pipeline(
                &[BufferLayout::default()],
                &[
                    VertexAttribute::new("in_pos", VertexFormat::Float3),
                    VertexAttribute::new("in_normal", VertexFormat::Float3),
                    VertexAttribute::new("in_uv", VertexFormat::Float2),
                    VertexAttribute::new("in_tangent", VertexFormat::Float4),
                ],
                shader,
                PipelineParams {
                    depth_test: Comparison::LessOrEqual,
                    depth_write: true,
                    cull_face: CullFace::Back,
                    ..Default::default()
                },
            );
            pipelines.push((model, pipeline));
        }
        let verts = vertices(head);
        let vb = ctx.new_buffer(
            BufferType::VertexBuffer,
            BufferUsage::Immutable,
            BufferSource::slice(&verts),
        );
        let ib = ctx.new_buffer(
            BufferType::IndexBuffer,
            BufferUsage::Immutable,
            BufferSource::slice(&head.mesh.indices),
        );
        let images = vec![
            textures::upload(ctx, &head.dermal, Sampling::Trilinear),
            textures::upload(ctx, &head.epidermal, Sampling::Trilinear),
            textures::upload(ctx, &head.subdermal, Sampling::Trilinear),
            textures::upload(ctx, &head.normal, Sampling::Trilinear),
            textures::upload(ctx, &head.noise, Sampling::BilinearRepeat),
        ];
        Ok(Skin {
            pipelines,
            bindings: Bindings {
                vertex_buffers: vec![vb],
                index_buffer: ib,
                images,
            },
            index_count: head.mesh.indices.len() as i32,
        })
    }

    pub fn draw(&self, ctx: &mut dyn RenderingBackend, model: Model, u: &Uniforms) {
        let Some((_, pipeline)) = self.pipelines.iter().find(|(m, _)| *m == model) else {
            return;
        };
        ctx.apply_pipeline(pipeline);
        ctx.apply_bindings(&self.bindings);
        ctx.apply_uniforms(UniformsSource::table(u));
        ctx.draw(0, self.index_count, 1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniforms_are_tightly_packed_in_layout_order() {
        let declared: usize = meta()
            .uniforms
            .uniforms
            .iter()
            .map(|u| u.uniform_type.size() * u.array_count)
            .sum();
        assert_eq!(std::mem::size_of::<Uniforms>(), declared);
        assert_eq!(std::mem::size_of::<SkinVertex>(), 12 * 4);
    }
}
