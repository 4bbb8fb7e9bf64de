//! The benchmark's own EventHandler (docs/PERFORMANCE.md): renders every variant of
//! src/tools/bench/variants.rs on the fixed path, interleaved (A B C A B C ...) so
//! that drift on a shared machine hits all alike, after a warm-up; then reads
//! back each variant at a few poses for its error against the exact path,
//! hands the samples over and quits.

use glam::Vec3;
use miniquad::{
    window, EventHandler, PassAction, Pipeline, RenderPass, RenderingBackend, TextureFormat,
    TextureId, TextureParams,
};

use crate::assets::mesh::Mesh;
use crate::assets::HeadAssets;
use crate::gpu::frame::{Frame, HeadRenderer};
use crate::gpu::gl::context::{self, GlInfo};
use crate::gpu::gl::timer::{self, GpuTimer, RING};
use crate::gpu::programs::physical::Pass;
use crate::gpu::programs::skin::{self, Skin};
use crate::scene::camera::OrbitCamera;
use crate::scene::light::Light;
use crate::scene::path::{self, PATH_LIGHT_PERIOD_FRAMES};
use crate::scene::visibility::{self, Sphere};
use crate::scene::BACKGROUND;
use crate::shading::diffusion::{self, SurfaceTexels};
use crate::shading::glsl;
use crate::shading::occlusion::DepthMap;
use crate::shading::{self, Model, Terms};
use crate::tools::bench::report::Samples;
use crate::tools::bench::variants::{self, Draw, Pose, Variant};
use crate::util::clock::Clock;
use crate::util::compare::{not_background, Diff};

/// What the run is asked for.
pub struct Config {
    pub width: u32,
    pub height: u32,
    /// Timed frames per variant.
    pub frames: usize,
    /// Untimed frames per variant before timing.
    pub warmup: usize,
    /// Poses at which each variant is read back for its error.
    pub error_poses: usize,
    pub variants: Vec<Variant>,
}

/// What the run hands back.
pub struct Output {
    pub gl: GlInfo,
    pub samples: Vec<Samples>,
    pub triangles: (i32, Option<i32>),
}

struct Capture {
    pass: RenderPass,
    color: TextureId,
}

struct FrameRec {
    variant: usize,
    timed: bool,
    start_s: f64,
    cpu_ms: f64,
    gpu_ms: Option<f64>,
}

/// The diffusion reference's texture size for the looks beyond the paper:
/// the accuracy run's `--quick` size (0.2 s a pose here, against 2.6 s at
/// 512²), since the benchmark reads back several poses.
const DIFFUSION_MAP_SIZE: u32 = crate::tools::accuracy::diffusion::MAP_SIZE_QUICK;

pub struct BenchStage {
    ctx: Box<dyn RenderingBackend>,
    gl: GlInfo,
    /// The head in every look; its skin program holds the permutations.
    heads: HeadRenderer,
    /// A renderer of its own for each variant whose light holds still
    /// (Pose::CameraOnly), by name: its maps stay as the app keeps them
    /// from frame to frame, where in the shared one every other variant's
    /// light redraws them between its frames.
    held: Vec<(&'static str, HeadRenderer)>,
    /// The surface samples of the diffusion reference and the head's mesh
    /// that shadows them, when a variant draws a look beyond the paper.
    texels: Option<(SurfaceTexels, Mesh)>,
    baselines: Vec<Pipeline>,
    timer: Option<GpuTimer>,
    clock: Clock,
    cfg: Config,
    /// (variant, path frame, timed), in order.
    schedule: Vec<(usize, u64, bool)>,
    step: usize,
    frames: Vec<FrameRec>,
    drain: usize,
    sphere: Sphere,
    capture: Capture,
    /// Draw the looks beyond the paper with the reference's irradiance map
    /// (while measuring their error).
    reference_pass: bool,
    done: Option<Box<dyn FnOnce(Output)>>,
}

impl BenchStage {
    pub fn new(
        head: &HeadAssets,
        cfg: Config,
        done: Box<dyn FnOnce(Output)>,
    ) -> Result<BenchStage, String> {
        let mut ctx = window::new_rendering_backend();
        let gl = context::query(&*ctx, None);
        let keys = variants::keys(&cfg.variants);
        let skin = Skin::with_keys(&mut *ctx, gl.dialect, head, &keys, true)?;
        let heads = HeadRenderer::with_skin(&mut *ctx, &gl, head, skin)?;
        let mut held = Vec::new();
        for v in &cfg.variants {
            if v.pose == Pose::CameraOnly && matches!(v.draw, Draw::Frame { .. }) {
                let skin = Skin::with_keys(&mut *ctx, gl.dialect, head, &[keys[0]], false)?;
                let r = HeadRenderer::with_skin(&mut *ctx, &gl, head, skin)?;
                held.push((v.name, r));
            }
        }
        let any_frame = cfg
            .variants
            .iter()
            .any(|v| matches!(v.draw, Draw::Frame { .. }));
        let texels = any_frame.then(|| {
            (
                SurfaceTexels::new(head, DIFFUSION_MAP_SIZE),
                head.mesh.clone(),
            )
        });
        let k = skin::constants();
        let mut baselines = Vec::new();
        for (name, frag) in glsl::BASELINES {
            let (vs, fs) = glsl::baseline_sources(gl.dialect, frag, &k);
            let label = format!("baseline {name} (GLSL {})", gl.dialect.name());
            baselines.push(skin::new_pipeline(&mut *ctx, &vs, &fs, true, &label)?);
        }
        let timer = timer::supported(&gl.version).then(GpuTimer::create);
        let n = cfg.variants.len();
        let stride = (PATH_LIGHT_PERIOD_FRAMES as usize / cfg.frames.max(1)).max(1) as u64;
        let mut schedule = Vec::new();
        for r in 0..cfg.warmup {
            schedule.extend((0..n).map(|v| (v, r as u64 * stride, false)));
        }
        for r in 0..cfg.frames {
            schedule.extend((0..n).map(|v| (v, r as u64 * stride, true)));
        }
        let params = |format| TextureParams {
            format,
            width: cfg.width,
            height: cfg.height,
            ..Default::default()
        };
        let color = ctx.new_render_texture(params(TextureFormat::RGBA8));
        let depth = ctx.new_render_texture(params(TextureFormat::Depth));
        let pass = ctx.new_render_pass(color, Some(depth));
        Ok(BenchStage {
            ctx,
            gl,
            heads,
            held,
            texels,
            baselines,
            timer,
            clock: Clock::start(),
            frames: Vec::with_capacity(schedule.len()),
            schedule,
            step: 0,
            drain: 0,
            sphere: visibility::bounding_sphere(&head.mesh.positions),
            capture: Capture { pass, color },
            reference_pass: false,
            cfg,
            done: Some(done),
        })
    }

    fn pose(&self, pose: Pose, frame: u64) -> (OrbitCamera, Light) {
        let mut start = OrbitCamera::default();
        match pose {
            Pose::Path | Pose::CameraOnly => {}
            Pose::Far => start.distance = variants::FAR_DISTANCE_MM,
            Pose::Away => start.target = Vec3::new(variants::AWAY_TARGET_MM, 0.0, 0.0),
        }
        let (camera, light) = path::pose(&start, &Light::default(), frame);
        if pose == Pose::CameraOnly {
            // The light where the path starts, for every frame.
            return (camera, path::pose(&start, &Light::default(), 0).1);
        }
        (camera, light)
    }

    /// The renderer that draws `v`.
    fn renderer(&mut self, v: &Variant) -> &mut HeadRenderer {
        match self.held.iter_mut().find(|(name, _)| *name == v.name) {
            Some((_, r)) => r,
            None => &mut self.heads,
        }
    }

    /// One variant at one pose, into `pass` (None: the window).
    fn render(&mut self, pass: Option<RenderPass>, v: &Variant, frame: u64) {
        let (camera, light) = self.pose(v.pose, frame);
        let (w, h) = (self.cfg.width as f32, self.cfg.height as f32);
        let view_proj = camera.view_proj(w, h);
        let light_color = shading::LIGHT_COLOR;
        let u = skin::Uniforms::paper(
            view_proj,
            light.position(),
            camera.eye(),
            v.terms,
            light_color,
        );
        if let Draw::Frame { look, technique } = v.draw {
            let f = Frame {
                view_proj,
                eye: camera.eye(),
                light: light.position(),
                look,
                technique,
                terms: v.terms,
                head_pass: self.reference_pass.then_some(Pass::Texture),
            };
            // Fields apart, not renderer(): the context is borrowed beside it.
            let heads = match self.held.iter_mut().find(|(name, _)| *name == v.name) {
                Some((_, r)) => r,
                None => {
                    // The variant before it may have drawn the maps for the
                    // same light (each round draws every variant at one
                    // path frame): its light moves, so it draws them.
                    self.heads.forget();
                    &mut self.heads
                }
            };
            heads.draw(&mut *self.ctx, &f, pass, w, h, None);
            return;
        }
        let ctx = &mut *self.ctx;
        let (r, g, b, a) = BACKGROUND;
        ctx.begin_pass(pass, PassAction::clear_color(r, g, b, a));
        match v.draw {
            Draw::Baseline(i) => {
                let skin = &self.heads.skin;
                if let Some(bindings) = skin.exact_bindings() {
                    ctx.apply_pipeline(&self.baselines[i]);
                    ctx.apply_bindings(bindings);
                    ctx.apply_uniforms(miniquad::UniformsSource::table(&u));
                    ctx.draw(0, skin.index_count(), 1);
                }
            }
            Draw::Skin { key, lod } => self.heads.skin.draw_key(ctx, key, lod, &u),
            Draw::Culled { key } => {
                if visibility::sphere_visible(&view_proj, &self.sphere) {
                    self.heads.skin.draw_key(ctx, key, false, &u);
                }
            }
            Draw::Idle | Draw::Frame { .. } => {}
        }
        ctx.end_render_pass();
    }

    fn read_back(&mut self, v: &Variant, frame: u64, rgba: &mut [u8]) {
        self.render(Some(self.capture.pass), v, frame);
        self.ctx.texture_read_pixels(self.capture.color, rgba);
    }

    /// Reads back every variant at `error_poses` poses and compares it with
    /// the exact paper path at the same pose, over the head's pixels.
    fn measure_errors(&mut self, samples: &mut [Samples]) {
        let size = (self.cfg.width * self.cfg.height * 4) as usize;
        let mut reference = vec![0u8; size];
        let mut image = vec![0u8; size];
        let bg = crate::scene::background_rgb8();
        let exact = Variant {
            name: "reference",
            draw: Draw::Skin {
                key: skin::Key::new(Model::Paper, "full"),
                lod: false,
            },
            pose: Pose::Path,
            terms: Terms::ALL_ON,
            claim_rmse_lsb: None,
            what: "",
        };
        let poses = self.cfg.error_poses.max(1) as u64;
        for p in 0..poses {
            let frame = p * PATH_LIGHT_PERIOD_FRAMES as u64 / poses;
            for pose in [Pose::Path, Pose::Far, Pose::Away, Pose::CameraOnly] {
                let users: Vec<usize> = (0..self.cfg.variants.len())
                    .filter(|&i| {
                        let v = &self.cfg.variants[i];
                        v.pose == pose && v.draw != Draw::Idle
                    })
                    .collect();
                if users.is_empty() {
                    continue;
                }
                let (frames, paper): (Vec<usize>, Vec<usize>) = users
                    .into_iter()
                    .partition(|&i| matches!(self.cfg.variants[i].draw, Draw::Frame { .. }));
                self.read_back(&Variant { pose, ..exact }, frame, &mut reference);
                for i in paper {
                    let v = self.cfg.variants[i];
                    self.read_back(&v, frame, &mut image);
                    samples[i].errors.push(compare(&reference, &image, bg));
                }
                if frames.is_empty() {
                    continue;
                }
                // The looks beyond the paper against the brute-force
                // diffusion reference of this pose, drawn with each
                // variant's own settings (tone mapping, lobe), so that what
                // differs is the diffusion.
                let Some(map) = self.diffusion_map(pose, frame) else {
                    continue;
                };
                let id = miniquad::TextureId::from_raw_id(miniquad::RawId::OpenGl(map));
                for i in frames {
                    let v = self.cfg.variants[i];
                    self.renderer(&v).set_irradiance_map(id);
                    self.reference_pass = true;
                    self.read_back(&v, frame, &mut reference);
                    self.reference_pass = false;
                    self.read_back(&v, frame, &mut image);
                    samples[i].errors.push(compare(&reference, &image, bg));
                }
                // SAFETY: a texture name float_map made and nothing holds.
                unsafe { miniquad::gl::glDeleteTextures(1, &map) };
            }
        }
    }

    /// The diffusion reference's D[E] at this pose, as a float texture.
    fn diffusion_map(&self, pose: Pose, frame: u64) -> Option<u32> {
        let (texels, mesh) = self.texels.as_ref()?;
        let (_, light) = self.pose(pose, frame);
        let mut e = diffusion::irradiance(texels, light.position(), [1.0; 3]);
        // Shadowed by the light's depth map as the looks are
        // (src/shading/occlusion/depth_map.rs), so the error is the diffusion's.
        if let Some(map) = DepthMap::new(mesh, light.position()) {
            diffusion::shadow_mapped(texels, &map, &mut e);
        }
        let d = diffusion::diffuse(texels, &e);
        let map = diffusion::to_texture(texels, &d);
        Some(crate::tools::accuracy::diffusion_gpu::float_map(
            DIFFUSION_MAP_SIZE,
            &map,
        ))
    }

    fn finish(&mut self) {
        let n = self.cfg.variants.len();
        let mut samples = vec![Samples::default(); n];
        for (i, f) in self.frames.iter().enumerate() {
            if !f.timed {
                continue;
            }
            let s = &mut samples[f.variant];
            s.cpu_ms.push(f.cpu_ms);
            if let Some(g) = f.gpu_ms {
                s.gpu_ms.push(g);
            }
            if let Some(next) = self.frames.get(i + 1) {
                s.interval_ms.push((next.start_s - f.start_s) * 1e3);
            }
        }
        self.measure_errors(&mut samples);
        if let Some(done) = self.done.take() {
            done(Output {
                gl: self.gl.clone(),
                samples,
                triangles: self.heads.skin.triangle_counts(),
            });
        }
        window::order_quit();
    }
}

/// Sum of squared channel differences, channel count and the largest
/// difference, over pixels where either image shows the head.
fn compare(a: &[u8], b: &[u8], bg: [u8; 3]) -> (f64, u64, u8) {
    let head: Vec<bool> = not_background(a, bg, 0)
        .into_iter()
        .zip(not_background(b, bg, 0))
        .map(|(p, q)| p || q)
        .collect();
    let d = Diff::of(a, b, 4, Some(&head));
    (d.sum_sq, d.channels() as u64, d.max)
}

impl EventHandler for BenchStage {
    fn update(&mut self) {}

    fn draw(&mut self) {
        let f = self.frames.len();
        if let Some(t) = &mut self.timer {
            let frames = &mut self.frames;
            t.collect(|age, ms| {
                if let Some(rec) = f.checked_sub(1 + age).and_then(|i| frames.get_mut(i)) {
                    rec.gpu_ms = Some(ms);
                }
            });
        }
        let Some(&(vi, frame, timed)) = self.schedule.get(self.step) else {
            // Let the last timer queries come back, then measure the errors.
            self.drain += 1;
            if self.drain > RING + 1 {
                self.finish();
            }
            self.ctx.commit_frame();
            return;
        };
        let start_s = self.clock.now_s();
        let v = self.cfg.variants[vi];
        if let Some(t) = &mut self.timer {
            t.begin();
        }
        if v.draw != Draw::Idle {
            self.render(None, &v, frame);
        }
        if let Some(t) = &mut self.timer {
            t.end();
        }
        let cpu_ms = (self.clock.now_s() - start_s) * 1e3;
        self.ctx.commit_frame();
        self.frames.push(FrameRec {
            variant: vi,
            timed,
            start_s,
            cpu_ms,
            gpu_ms: None,
        });
        self.step += 1;
    }
}
