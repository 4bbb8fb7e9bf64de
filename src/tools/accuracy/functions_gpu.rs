//! The GPU half of the function probe (src/tools/accuracy/functions.rs):
//! shaders/probe_physical.frag evaluates one function of skin_physical.glsl
//! per pass on inputs read from an RGBA32F data texture, one input per
//! pixel, into an RGBA32F target read back as floats, as the shading probe
//! does (src/tools/accuracy/gpu.rs, whose window and float target it uses).

use miniquad::{
    BufferLayout, PipelineParams, RawId, RenderingBackend, ShaderMeta, TextureId, UniformsSource,
    VertexAttribute, VertexFormat,
};

use crate::gpu::gl::textures;
use crate::gpu::programs::{self, physical, quad, skin, uniform_block};
use crate::shading::glsl::{self, Dialect};
use crate::tools::accuracy::functions::Function;
use crate::tools::accuracy::gpu::{self, PROBE_WIDTH};

/// One pass per job: `function` on each of `inputs` (x, y, z, w its arguments).
#[derive(Clone, Debug)]
pub struct Job {
    pub function: Function,
    pub inputs: Vec<[f32; 4]>,
}

#[derive(Clone, Debug)]
pub struct Request {
    pub jobs: Vec<Job>,
}

#[derive(Clone, Debug)]
pub struct Outcome {
    /// Per job, in order: what the shader wrote for each input.
    pub outputs: Vec<Vec<[f32; 4]>>,
}

uniform_block! {
    /// Field order and names follow `meta()` and shaders/probe_physical.frag.
    pub struct Uniforms {
        u_size: [f32; 2] = Float2,
        u_function: f32 = Float1,
    }
}

pub fn meta() -> ShaderMeta {
    ShaderMeta {
        images: vec!["u_in".to_string()],
        uniforms: Uniforms::layout(),
    }
}

/// Runs every job in the current context (the accuracy run's window);
/// `dialect` is one whose output is highp (gpu.rs float_output_dialect).
pub fn work(
    ctx: &mut dyn RenderingBackend,
    dialect: Dialect,
    req: &Request,
) -> Result<Outcome, String> {
    let (vs, fs) =
        glsl::probe_physical_sources(dialect, &skin::constants(), &physical::constants());
    let label = format!("accuracy function probe (GLSL {})", dialect.name());
    let shader = programs::shader(ctx, &label, &vs, &fs, meta())?;
    let pipeline = ctx.new_pipeline(
        &[BufferLayout::default()],
        &[VertexAttribute::new("in_pos", VertexFormat::Float2)],
        shader,
        PipelineParams::default(),
    );
    let quad = quad::unit_quad(ctx);
    let mut outputs = Vec::with_capacity(req.jobs.len());
    for job in &req.jobs {
        let n = job.inputs.len();
        if n == 0 {
            outputs.push(Vec::new());
            continue;
        }
        let w = n.min(PROBE_WIDTH);
        let h = n.div_ceil(w);
        let mut data = job.inputs.clone();
        data.resize(w * h, [0.0; 4]);
        let raw = textures::float_texture(w as i32, h as i32, &data);
        let mut bindings = quad.clone();
        bindings.images = vec![TextureId::from_raw_id(RawId::OpenGl(raw))];
        let u = Uniforms {
            u_size: [w as f32, h as f32],
            u_function: job.function.selector(),
        };
        let table = UniformsSource::table(&u);
        let mut out = gpu::quad_to_floats(ctx, &pipeline, &bindings, table, w, h)?;
        textures::delete_raw_texture(raw);
        out.truncate(n);
        outputs.push(out);
    }
    ctx.delete_pipeline(pipeline);
    ctx.delete_shader(shader);
    for b in quad.vertex_buffers.iter().chain([&quad.index_buffer]) {
        ctx.delete_buffer(*b);
    }
    Ok(Outcome { outputs })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniforms_are_tightly_packed_in_layout_order() {
        assert_eq!(std::mem::size_of::<Uniforms>(), Uniforms::declared_size());
    }
}
