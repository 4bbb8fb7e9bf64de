//! The skin program (shaders/skin.vert, skin.frag): one pipeline per shading
//! model and permutation (src/shading/glsl.rs), built at start-up and cached, so no
//! frame ever compiles a shader.

use glam::{Mat4, Vec3};
use miniquad::{
    Bindings, BufferLayout, BufferSource, BufferType, BufferUsage, Comparison, CullFace, Pipeline,
    PipelineParams, RenderingBackend, ShaderMeta, TextureId, UniformsSource, VertexAttribute,
    VertexFormat,
};

use crate::assets::HeadAssets;
use crate::gpu::gl::textures::{self, Sampling};
use crate::gpu::programs::{self, uniform_block};
use crate::scene::visibility;
use crate::shading::bake::{self, Storage};
use crate::shading::glsl::{self, Dialect, SkinConstants};
use crate::shading::{self, Model, LIGHT_COLOR, PAPER_MATERIAL};

#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkinVertex {
    pub pos: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
    pub tangent: [f32; 4],
    /// 1/mm, for the pre-integrated lookup (src/assets/mesh/curvature.rs).
    pub curvature: f32,
}

pub const IMAGES: [&str; 5] = [
    "u_dermal",
    "u_epidermal",
    "u_subdermal",
    "u_normal_map",
    "u_noise",
];

uniform_block! {
    /// shaders/skin.vert's uniforms: the pose. Every program that draws the
    /// head through skin.vert declares them first.
    pub struct VertexUniforms {
        u_model: Mat4 = Mat4,
        u_view_proj: Mat4 = Mat4,
        u_light_pos: Vec3 = Float3,
        u_eye_pos: Vec3 = Float3,
    }
}

uniform_block! {
    /// What skin_models.glsl shade() reads besides its arguments: the
    /// paper's material, the light's colour and the terms switched on.
    pub struct MaterialUniforms {
        u_ambient: [f32; 4] = Float4,
        u_diffuse: [f32; 4] = Float4,
        u_specular: [f32; 4] = Float4,
        u_light_color: [f32; 4] = Float4,
        u_specular_power: f32 = Float1,
        u_terms: [f32; 4] = Float4,
    }
}

uniform_block! {
    /// The skin program's uniforms (shaders/skin.vert, skin.frag).
    pub struct Uniforms {
        vertex: VertexUniforms = block,
        material: MaterialUniforms = block,
    }
}

impl VertexUniforms {
    /// The head at the origin seen with `view_proj`, lit from `light`, seen
    /// from `eye` (mm).
    pub fn new(view_proj: Mat4, light: Vec3, eye: Vec3) -> VertexUniforms {
        VertexUniforms {
            u_model: Mat4::IDENTITY,
            u_view_proj: view_proj,
            u_light_pos: light,
            u_eye_pos: eye,
        }
    }
}

impl Uniforms {
    /// One pose with the paper's material (src/shading/mod.rs) and a light of
    /// `light_color` (linear, times its intensity): what the app draws
    /// (src/gpu/frame.rs), the benchmark draws, and src/tools/bench/cpu.rs times.
    pub fn paper(
        view_proj: Mat4,
        light: Vec3,
        eye: Vec3,
        terms: shading::Terms,
        light_color: [f32; 4],
    ) -> Uniforms {
        let m = PAPER_MATERIAL;
        Uniforms {
            vertex: VertexUniforms::new(view_proj, light, eye),
            material: MaterialUniforms {
                u_ambient: m.ambient,
                u_diffuse: m.diffuse,
                u_specular: m.specular,
                u_light_color: light_color,
                u_specular_power: m.specular_power,
                u_terms: terms.as_vec4(),
            },
        }
    }
}

pub fn meta() -> ShaderMeta {
    ShaderMeta {
        images: IMAGES.iter().map(|s| s.to_string()).collect(),
        uniforms: Uniforms::layout(),
    }
}

/// The numbers the shader takes as #defines, from their owners.
pub fn constants() -> SkinConstants {
    SkinConstants {
        noise_tiling: shading::NOISE_TILING,
        noise_mean: crate::assets::noise::NOISE_MEAN,
        min_length_squared: shading::MIN_LENGTH_SQUARED,
    }
}

/// Interleaves the mesh for the vertex buffer, with each vertex's
/// curvature estimated from the mesh.
pub fn vertices(head: &HeadAssets) -> Vec<SkinVertex> {
    let m = &head.mesh;
    let curvature =
        crate::assets::mesh::curvature::per_vertex(&m.positions, &m.normals, &m.indices);
    (0..m.positions.len())
        .map(|i| SkinVertex {
            pos: m.positions[i].to_array(),
            normal: m.normals[i].to_array(),
            uv: m.uvs[i].to_array(),
            tangent: m.tangents[i].to_array(),
            curvature: curvature.get(i).copied().unwrap_or(0.0),
        })
        .collect()
}

/// Which pipeline: a model, a permutation of src/shading/glsl.rs PAPER_PERMUTATIONS
/// ("full" for the corrected model), and whether back faces are culled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Key {
    pub model: Model,
    pub permutation: &'static str,
    pub cull_back: bool,
    /// Linear colour for the HDR target (OUTPUT_LINEAR), not encoded.
    pub linear: bool,
}

impl Key {
    pub const fn new(model: Model, permutation: &'static str) -> Key {
        Key {
            model,
            permutation,
            cull_back: true,
            linear: false,
        }
    }

    pub const fn linear(self) -> Key {
        Key {
            linear: true,
            ..self
        }
    }
}

/// The textures a pipeline reads: the head's five, or one of the bakes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum TexSet {
    Exact,
    Baked(Storage),
}

fn tex_set(permutation: &str) -> TexSet {
    match permutation {
        "fast" => TexSet::Baked(Storage::Sqrt),
        "baked-linear8" => TexSet::Baked(Storage::Linear),
        _ => TexSet::Exact,
    }
}

/// The paper's fast path: the layers baked at load (src/shading/bake.rs),
/// with the normal in the baked textures' alpha, so it serves heads with and
/// without a normal map alike.
pub const FAST_PAPER: Key = Key::new(Model::Paper, "fast");

/// The exact permutation that draws `model`:
/// the exact shader with the specular early out (same image), without the
/// normal-map fetch for a head that has none.
pub fn default_key(model: Model, head_has_normal_map: bool) -> Key {
    match (model, head_has_normal_map) {
        (Model::Paper, true) => Key::new(model, "early-out"),
        (Model::Paper, false) => Key::new(model, "early-out-flat"),
        (Model::Corrected, _) => Key::new(model, "full"),
    }
}

/// Whether the head has a real normal map (not the flat 1x1 stand-in).
pub fn has_normal_map(head: &HeadAssets) -> bool {
    !(head.normal.width == 1 && head.normal.height == 1 && head.normal.rgba[..3] == [128, 128, 255])
}

pub const ATTRIBUTES: [(&str, VertexFormat); 5] = [
    ("in_pos", VertexFormat::Float3),
    ("in_normal", VertexFormat::Float3),
    ("in_uv", VertexFormat::Float2),
    ("in_tangent", VertexFormat::Float4),
    ("in_curvature", VertexFormat::Float1),
];

/// A pipeline over the skin vertex layout, depth-tested.
pub fn new_pipeline(
    ctx: &mut dyn RenderingBackend,
    vs: &str,
    fs: &str,
    cull_back: bool,
    label: &str,
) -> Result<Pipeline, String> {
    new_pipeline_with(ctx, vs, fs, cull_back, meta(), label)
}

/// [`new_pipeline`] for another program over the same vertices (its own
/// images and uniforms).
pub fn new_pipeline_with(
    ctx: &mut dyn RenderingBackend,
    vs: &str,
    fs: &str,
    cull_back: bool,
    meta: ShaderMeta,
    label: &str,
) -> Result<Pipeline, String> {
    let shader = programs::shader(ctx, label, vs, fs, meta)?;
    let attrs: Vec<VertexAttribute> = ATTRIBUTES
        .iter()
        .map(|(n, f)| VertexAttribute::new(n, *f))
        .collect();
    Ok(ctx.new_pipeline(
        &[BufferLayout::default()],
        &attrs,
        shader,
        PipelineParams {
            depth_test: Comparison::LessOrEqual,
            depth_write: true,
            cull_face: if cull_back {
                CullFace::Back
            } else {
                CullFace::Nothing
            },
            ..Default::default()
        },
    ))
}

pub struct Skin {
    /// Built at start-up and cached: no frame ever compiles a shader.
    pipelines: Vec<(Key, Pipeline)>,
    /// (textures, level of detail) -> bindings.
    bindings: Vec<(TexSet, bool, Bindings)>,
    index_count: i32,
    lod_index_count: Option<i32>,
    defaults: [Key; 2],
}

impl Skin {
    /// The pipelines the app uses: each model's default permutation, the
    /// paper's fast path (its layers baked here, at load), and the
    /// decimated mesh for when the head is small on screen.
    pub fn new(
        ctx: &mut dyn RenderingBackend,
        dialect: Dialect,
        head: &HeadAssets,
    ) -> Result<Skin, String> {
        let n = has_normal_map(head);
        let keys = [
            default_key(Model::Paper, n),
            default_key(Model::Corrected, n),
            FAST_PAPER,
        ];
        let linear = keys.map(Key::linear);
        Skin::with_keys(ctx, dialect, head, &[keys, linear].concat(), true)
    }

    /// Builds a pipeline for each of `keys`, baking the textures the baked
    /// permutations read (src/shading/bake.rs), and with `lod` the decimated index
    /// buffer.
    pub fn with_keys(
        ctx: &mut dyn RenderingBackend,
        dialect: Dialect,
        head: &HeadAssets,
        keys: &[Key],
        lod: bool,
    ) -> Result<Skin, String> {
        let k = constants();
        let mut sets: Vec<(TexSet, Vec<TextureId>, [f32; 2])> = Vec::new();
        let mut pipelines = Vec::new();
        for key in keys {
            let set = tex_set(key.permutation);
            if !sets.iter().any(|(s, _, _)| *s == set) {
                sets.push(match set {
                    TexSet::Exact => (set, exact_textures(ctx, head), [1.0, 1.0]),
                    TexSet::Baked(storage) => {
                        let b = bake::bake_paper(head, &PAPER_MATERIAL, LIGHT_COLOR, storage);
                        let lit = textures::upload(ctx, &b.lit, Sampling::Trilinear);
                        let constant = textures::upload(ctx, &b.constant, Sampling::Trilinear);
                        let noise = textures::upload(ctx, &head.noise, Sampling::BilinearRepeat);
                        (set, vec![lit, constant, constant, lit, noise], b.scales)
                    }
                });
            }
            let scales = sets.iter().find(|(s, _, _)| *s == set).map(|s| s.2);
            let defines = match key.model {
                Model::Corrected => vec![],
                Model::Paper => {
                    let (_, switches) = glsl::PAPER_PERMUTATIONS
                        .iter()
                        .find(|(name, _)| *name == key.permutation)
                        .ok_or_else(|| format!("no skin permutation '{}'", key.permutation))?;
                    glsl::permutation_defines(switches, scales.unwrap_or([1.0, 1.0]))
                }
            };
            let (vs, fs) = if key.linear {
                glsl::skin_linear_sources(dialect, key.model.define(), &defines, &k)
            } else {
                glsl::skin_permutation_sources(dialect, key.model.define(), &defines, &k)
            };
            let label = format!(
                "skin shader ({} {}{}, GLSL {})",
                key.model.name(),
                key.permutation,
                if key.linear { " linear" } else { "" },
                dialect.name()
            );
            pipelines.push((*key, new_pipeline(ctx, &vs, &fs, key.cull_back, &label)?));
        }
        let verts = vertices(head);
        let vb = ctx.new_buffer(
            BufferType::VertexBuffer,
            BufferUsage::Immutable,
            BufferSource::slice(&verts),
        );
        let index_buffer = |ctx: &mut dyn RenderingBackend, idx: &[u32]| {
            ctx.new_buffer(
                BufferType::IndexBuffer,
                BufferUsage::Immutable,
                BufferSource::slice(idx),
            )
        };
        let ib = index_buffer(ctx, &head.mesh.indices);
        let lod_indices = lod.then(|| {
            let s = visibility::bounding_sphere(&head.mesh.positions);
            bake::decimate(&head.mesh, s.radius)
        });
        let lod_ib = lod_indices.as_ref().map(|i| index_buffer(ctx, i));
        let mut bindings = Vec::new();
        for (set, images, _) in &sets {
            for (is_lod, buffer) in [(false, Some(ib)), (true, lod_ib)] {
                if let Some(index_buffer) = buffer {
                    bindings.push((
                        *set,
                        is_lod,
                        Bindings {
                            vertex_buffers: vec![vb],
                            index_buffer,
                            images: images.clone(),
                        },
                    ));
                }
            }
        }
        let n = has_normal_map(head);
        Ok(Skin {
            pipelines,
            bindings,
            index_count: head.mesh.indices.len() as i32,
            lod_index_count: lod_indices.map(|i| i.len() as i32),
            defaults: Model::ALL.map(|m| default_key(m, n)),
        })
    }

    /// The exact textures' bindings and index count of the full (`lod`
    /// false) or decimated mesh, for other programs on the same vertices.
    pub fn geometry(&self, lod: bool) -> Option<(&Bindings, i32)> {
        let count = if lod {
            self.lod_index_count?
        } else {
            self.index_count
        };
        self.bindings
            .iter()
            .find(|(s, l, _)| *s == TexSet::Exact && *l == lod)
            .map(|b| (&b.2, count))
    }

    /// The head's own five textures and the full mesh, for other programs
    /// on the same mesh (the benchmark's baselines).
    pub fn exact_bindings(&self) -> Option<&Bindings> {
        self.bindings
            .iter()
            .find(|(s, lod, _)| *s == TexSet::Exact && !lod)
            .map(|b| &b.2)
    }

    pub fn index_count(&self) -> i32 {
        self.index_count
    }

    /// Triangles of the full and the decimated mesh.
    pub fn triangle_counts(&self) -> (i32, Option<i32>) {
        (self.index_count / 3, self.lod_index_count.map(|n| n / 3))
    }

    /// Draws with the model's default permutation.
    pub fn draw(&self, ctx: &mut dyn RenderingBackend, model: Model, u: &Uniforms) {
        self.draw_key(ctx, self.defaults[model as usize], false, u);
    }

    /// Draws with one pipeline; `lod` picks the decimated mesh where built.
    /// A key that was not built draws nothing.
    pub fn draw_key(&self, ctx: &mut dyn RenderingBackend, key: Key, lod: bool, u: &Uniforms) {
        let Some((_, pipeline)) = self.pipelines.iter().find(|(k, _)| *k == key) else {
            return;
        };
        let set = tex_set(key.permutation);
        let lod = lod && self.lod_index_count.is_some();
        let Some((_, _, bindings)) = self
            .bindings
            .iter()
            .find(|(s, l, _)| *s == set && *l == lod)
        else {
            return;
        };
        let count = if lod {
            self.lod_index_count.unwrap_or(self.index_count)
        } else {
            self.index_count
        };
        ctx.apply_pipeline(pipeline);
        ctx.apply_bindings(bindings);
        ctx.apply_uniforms(UniformsSource::table(u));
        ctx.draw(0, count, 1);
    }

    /// Draws with the model's default permutation, or for the paper with
    /// `fast` its fast path; decimated when `lod`; `linear` for the HDR
    /// target.
    pub fn draw_lod(
        &self,
        ctx: &mut dyn RenderingBackend,
        model: Model,
        fast: bool,
        lod: bool,
        linear: bool,
        u: &Uniforms,
    ) {
        let key = match model {
            Model::Paper if fast => FAST_PAPER,
            _ => self.defaults[model as usize],
        };
        let key = if linear { key.linear() } else { key };
        self.draw_key(ctx, key, lod, u);
    }
}

fn exact_textures(ctx: &mut dyn RenderingBackend, head: &HeadAssets) -> Vec<TextureId> {
    vec![
        textures::upload(ctx, &head.dermal, Sampling::Trilinear),
        textures::upload(ctx, &head.epidermal, Sampling::Trilinear),
        textures::upload(ctx, &head.subdermal, Sampling::Trilinear),
        textures::upload(ctx, &head.normal, Sampling::Trilinear),
        textures::upload(ctx, &head.noise, Sampling::BilinearRepeat),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniforms_are_tightly_packed_in_layout_order() {
        assert_eq!(std::mem::size_of::<Uniforms>(), Uniforms::declared_size());
        let names: Vec<String> = Uniforms::layout()
            .uniforms
            .into_iter()
            .map(|u| u.name)
            .collect();
        assert_eq!(names[0], "u_model");
        assert_eq!(names[9], "u_terms");
        assert_eq!(std::mem::size_of::<SkinVertex>(), 13 * 4);
    }
}
