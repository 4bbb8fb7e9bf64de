//! One frame of the head in any look: the pass order every runner shares
//! (the Stage, the accuracy run, the benchmark), so what is measured is what
//! the app draws.
//!
//!   paper, corrected without HDR   the head straight into the output
//!   with HDR                       the head into the HDR target, tone mapped
//!                                  into the output
//!   preintegrated                  the head straight into the output with
//!                                  Penner's lookup (shaders/skin_physical.frag),
//!                                  tone mapped in its own pass with HDR
//!   sss                            irradiance + depth into a float target,
//!                                  the separable blur (x, then y), then as
//!                                  preintegrated with the blurred irradiance
//!   tsd                            its UV-space maps first (irradiance,
//!                                  three blurred levels, their sum), then
//!                                  as preintegrated with the sum
//!
//! Shadows and translucency through the head add the light's depth map
//! before all of these. The depth map and the UV maps are kept while what
//! they were drawn for holds still (the light, for the head never moves).
//!
//! The light marker, when given, is drawn after the head in the same target.
//!
//! [`HeadRenderer::draw`] is the script: each pass is a function of its own
//! (depth map, irradiance, blur x and y, head, marker, tone map), and what
//! they need is decided once, before any of them, by `plan`.

use glam::{Mat4, Vec3};
use miniquad::{
    FilterMode, MipmapFilterMode, PassAction, Pipeline, RenderPass, RenderingBackend,
    TextureFormat, TextureId, TextureParams, TextureWrap, UniformsSource,
};

use crate::assets::import::images::Image;
use crate::assets::HeadAssets;
use crate::gpu::gl::context::GlInfo;
use crate::gpu::gl::textures::{self, Sampling};
use crate::gpu::programs::marker::Marker;
use crate::gpu::programs::physical::{self, Pass, Physical};
use crate::gpu::programs::post::{self, Axis, Curve, Post, Targets};
use crate::gpu::programs::skin::{self, Skin};
use crate::gpu::programs::texture_space::{self, TextureSpace};
use crate::scene::shadow::{self, LightView, SHADOW_MAP_SIZE};
use crate::scene::visibility::{self, Sphere};
use crate::scene::BACKGROUND;
use crate::shading::bake::PAPER_GAMMA;
use crate::shading::glsl::{Dialect, Features, Output};
use crate::shading::technique::{
    self, Capabilities, Diffusion, Look, PaperPath, Specular, Technique,
};
use crate::shading::{self, Model, Terms, PAPER_MATERIAL};

/// The light marker's colour: warm white.
const MARKER_COLOR: [f32; 4] = [1.0, 0.95, 0.8, 1.0];

/// What one frame shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub view_proj: Mat4,
    pub eye: Vec3,
    pub light: Vec3,
    /// Asked for; the context's fallbacks apply (technique::effective).
    pub look: Look,
    pub technique: Technique,
    pub terms: Terms,
    /// Draws the head with this pass of the physical program instead of
    /// the look's own (the accuracy run: `Local`, or `Texture` with a
    /// reference irradiance map set by [`HeadRenderer::set_irradiance_map`]).
    pub head_pass: Option<Pass>,
}

/// The light's depth map (src/scene/shadow.rs): shadows, and translucency
/// through a head without a thickness map.
struct DepthMap {
    pipeline: Pipeline,
    pass: RenderPass,
    /// The depth target the shaders read (u_depth_map).
    texture: TextureId,
    /// The light position and view it was last drawn from: the head does
    /// not move, so while the light holds still the map is kept.
    drawn: Option<(Vec3, Mat4)>,
}

impl DepthMap {
    /// The depth pass and its 16-bit depth-only target; None where such a
    /// target does not render (the framebuffer is incomplete).
    fn new(ctx: &mut dyn RenderingBackend, dialect: Dialect) -> Result<Option<DepthMap>, String> {
        let (vs, fs) = crate::shading::glsl::shadow_sources(dialect, &skin::constants());
        let label = format!("light depth map (GLSL {})", dialect.name());
        let pipeline = skin::new_pipeline(ctx, &vs, &fs, true, &label)?;
        // Depth only, 16 bits: no colour to clear, shade or write, and a
        // fetch the head pass reads faster than a float colour's. Nearest:
        // a depth blended across a silhouette is no depth at all.
        let texture = ctx.new_render_texture(TextureParams {
            format: TextureFormat::Depth,
            width: SHADOW_MAP_SIZE,
            height: SHADOW_MAP_SIZE,
            wrap: TextureWrap::Clamp,
            min_filter: FilterMode::Nearest,
            mag_filter: FilterMode::Nearest,
            mipmap_filter: MipmapFilterMode::None,
            ..Default::default()
        });
        let pass = ctx.new_render_pass_mrt(&[], None, Some(texture));
        if !post::complete(ctx, pass) {
            ctx.delete_render_pass(pass);
            ctx.delete_texture(texture);
            ctx.delete_pipeline(pipeline);
            return Ok(None);
        }
        Ok(Some(DepthMap {
            pipeline,
            pass,
            texture,
            drawn: None,
        }))
    }
}

/// The depth map's clear value: the far plane, which no surface of the head
/// reaches (the planes touch its bounding sphere, src/scene/shadow.rs); the
/// shaders read it as "nothing there": lit, and no tissue to pass
/// (skin_physical.glsl first_surface_mm).
pub const DEPTH_MAP_CLEAR: f32 = 1.0;

pub struct HeadRenderer {
    pub skin: Skin,
    pub physical: Physical,
    pub post: Post,
    pub caps: Capabilities,
    /// Built where float targets exist.
    depth_map: Option<DepthMap>,
    /// Texture-space diffusion's maps, where float targets exist.
    texture_space: Option<TextureSpace>,
    /// The head's bounding sphere: its draw is skipped outside the view and
    /// decimated when small on screen (src/scene/visibility.rs).
    sphere: Sphere,
}

impl HeadRenderer {
    /// Builds the app's pipelines. WebGL1 and GL 2 have no RGBA16F: no
    /// such texture is made there, and the looks that need one fall back.
    /// The light's depth map needs only a depth texture that renders
    /// (WEBGL_depth_texture on WebGL1, which miniquad requires there), so
    /// the looks that fall back keep their shadows.
    pub fn new(
        ctx: &mut dyn RenderingBackend,
        gl: &GlInfo,
        head: &HeadAssets,
    ) -> Result<HeadRenderer, String> {
        let skin = Skin::new(ctx, gl.dialect, head)?;
        HeadRenderer::with_skin(ctx, gl, head, skin)
    }

    /// [`HeadRenderer::new`] around a skin program built elsewhere (the
    /// benchmark's, with its permutations).
    pub fn with_skin(
        ctx: &mut dyn RenderingBackend,
        gl: &GlInfo,
        head: &HeadAssets,
        skin: Skin,
    ) -> Result<HeadRenderer, String> {
        let post = Post::new(ctx, gl.dialect, gl.gl3)?;
        let depth_map = DepthMap::new(ctx, gl.dialect)?;
        let caps = Capabilities {
            float_targets: post.float_targets,
            depth_map: depth_map.is_some(),
        };
        let black = textures::upload(
            ctx,
            &Image::filled(1, 1, [0, 0, 0, 255]),
            Sampling::BilinearClamp,
        );
        let mut physical = Physical::new(ctx, gl.dialect, head, &skin, black);
        if let Some(dm) = &depth_map {
            physical.set_depth_map(dm.texture);
        }
        // Texture-space diffusion renders into float targets of its own.
        let texture_space = match (&depth_map, caps.float_targets) {
            (Some(dm), true) => Some(TextureSpace::new(ctx, gl.dialect, head, &skin, dm.texture)?),
            _ => None,
        };
        Ok(HeadRenderer {
            skin,
            physical,
            post,
            caps,
            depth_map,
            texture_space,
            sphere: visibility::bounding_sphere(&head.mesh.positions),
        })
    }

    /// Drops what is kept between frames (the depth map, the UV maps), so
    /// the next draw makes them afresh: the benchmark's variants share one
    /// renderer, and one must not draw with the maps of another.
    pub fn forget(&mut self) {
        if let Some(dm) = &mut self.depth_map {
            dm.drawn = None;
        }
        if let Some(ts) = &mut self.texture_space {
            ts.forget();
        }
    }

    /// The light's depth map as last drawn, if one was (the accuracy run
    /// compares it with its CPU mirror, src/shading/occlusion/depth_map.rs).
    pub fn depth_map_texture(&self) -> Option<miniquad::TextureId> {
        let dm = self.depth_map.as_ref()?;
        dm.drawn.map(|_| dm.texture)
    }

    /// Points the `Texture` pass at a diffused irradiance map in UV space.
    pub fn set_irradiance_map(&mut self, texture: miniquad::TextureId) {
        self.physical.set_irradiance(texture);
    }

    /// Draws `f` into `pass` (None: the window) at `width` x `height`: the
    /// pass script (the table at the top of this file).
    pub fn draw(
        &mut self,
        ctx: &mut dyn RenderingBackend,
        f: &Frame,
        pass: Option<RenderPass>,
        width: f32,
        height: f32,
        marker: Option<&Marker>,
    ) {
        let plan = self.plan(f, width, height);
        if let Some(view) = plan.light_view {
            self.depth_map_pass(ctx, &plan, f.light, view.view_proj);
        }
        if let (true, Some(ts)) = (plan.texture_space, &mut self.texture_space) {
            let drawn = texture_space::Drawn {
                light: f.light,
                light_color: plan.physical.u_light_color,
                diffuse_term: plan.physical.u_terms[1],
                shadows: plan.features.shadows,
            };
            let map = ts.diffuse(ctx, &plan.physical, drawn);
            self.physical.set_irradiance(map);
        }
        let targets = if plan.sss || plan.tone_map_after {
            let (w, h) = plan.size;
            self.post.targets(ctx, w, h).map(TargetIds::of)
        } else {
            None
        };
        if let (true, Some(t)) = (plan.sss, targets) {
            self.irradiance_pass(ctx, &plan, t.irr_pass);
            let taps = plan.technique.sss_samples;
            self.post
                .blur_pass(ctx, Axis::X, taps, plan.aspect, plan.head_rect);
            self.post
                .blur_pass(ctx, Axis::Y, taps, plan.aspect, plan.head_rect);
            self.physical.set_irradiance(t.irr);
        }
        // The head: straight into `pass`, or into the HDR target, whose
        // alpha 0 marks the background for the tone mapper.
        let hdr_pass = targets.filter(|_| plan.tone_map_after).map(|t| t.hdr_pass);
        let head_target = hdr_pass.or(pass);
        self.head_pass(ctx, &plan, head_target, hdr_pass.is_some());
        if let Some(marker) = marker {
            marker_pass(ctx, marker, f, head_target, plan.aspect);
        }
        if hdr_pass.is_some() {
            self.tone_map_pass(ctx, &plan, pass);
        }
    }

    /// What this frame draws, worked out before any pass.
    fn plan(&self, f: &Frame, width: f32, height: f32) -> Plan {
        let (look, t) = technique::effective(f.look, f.technique, self.caps);
        let (model, diffusion) = look.split();
        let [r, g, b, a] = shading::LIGHT_COLOR;
        let i = t.light_intensity;
        let light_color = [r * i, g * i, b * i, a];
        let skin = skin::Uniforms::paper(f.view_proj, f.light, f.eye, f.terms, light_color);
        // Translucency needs a thickness: the head's map, or the light's
        // depth map; shadows need the depth map. It is drawn this frame only
        // for the looks that use it.
        let through_depth = t.translucency
            && diffusion != Diffusion::None
            && !self.physical.has_thickness
            && self.depth_map.is_some();
        let shadows = t.shadows.in_look(look) && self.depth_map.is_some();
        let light_view = (through_depth || shadows)
            .then(|| shadow::light_view(f.light, self.sphere))
            .flatten();
        let size = (width.max(1.0) as u32, height.max(1.0) as u32);
        let features = Features {
            translucency: t.translucency
                && (self.physical.has_thickness || (through_depth && light_view.is_some())),
            kelemen: t.specular == Specular::Kelemen,
            depth_map: through_depth && light_view.is_some(),
            shadows: shadows && light_view.is_some(),
        };
        let texture_space = diffusion == Diffusion::TextureSpace && f.head_pass.is_none();
        let m = PAPER_MATERIAL;
        let physical = physical::Uniforms {
            vertex: skin.vertex,
            u_ambient: m.ambient,
            u_light_color: light_color,
            u_specular_power: m.specular_power,
            u_terms: skin.material.u_terms,
            u_viewport: [1.0 / size.0 as f32, 1.0 / size.1 as f32, 0.0, 0.0],
            u_exposure: [if t.hdr { t.exposure_scale() } else { 1.0 }, 0.0, 0.0, 0.0],
            u_local: if texture_space {
                let [r, g, b] = texture_space::level_weights()[0];
                [r, g, b, 0.0]
            } else {
                [0.0; 4]
            },
            u_light_view_proj: light_view.map_or(Mat4::IDENTITY, |v| v.view_proj),
            u_depth_range: light_view.map_or([0.0; 4], |v| v.depth_range()),
        };
        let sss = diffusion == Diffusion::ScreenSpace && f.head_pass.is_none();
        let head_pass = f.head_pass.or(match diffusion {
            // The corrected model with shadows: the physical program's
            // local pass, which has the depth map.
            Diffusion::None => features.shadows.then_some(Pass::Local),
            Diffusion::PreIntegrated => Some(Pass::PreIntegrated),
            Diffusion::ScreenSpace => Some(Pass::Screen),
            Diffusion::TextureSpace => Some(Pass::Texture),
        });
        Plan {
            model,
            paper_fast: technique::paper_path(&t, f.terms) == PaperPath::Fast,
            technique: t,
            head_pass,
            features,
            texture_space,
            skin,
            physical,
            light_view,
            size,
            aspect: width / height.max(1.0),
            sss,
            // The physical program tone maps in its own pass; the skin
            // program writes linear colour for the tone-mapping pass.
            tone_map_after: t.hdr && head_pass.is_none(),
            // Outside the view the head costs nothing; small on screen it is
            // drawn with the decimated mesh.
            visible: visibility::sphere_visible(&f.view_proj, &self.sphere),
            head_rect: visibility::screen_rect(&f.view_proj, &self.sphere, size.0, size.1),
            lod: visibility::use_lod(&f.view_proj, &self.sphere, height),
        }
    }

    /// The light's depth map: each texel the distance from the light to the
    /// first surface it meets (src/scene/shadow.rs); kept while the light
    /// holds still.
    fn depth_map_pass(
        &mut self,
        ctx: &mut dyn RenderingBackend,
        plan: &Plan,
        light: Vec3,
        light_view_proj: Mat4,
    ) {
        let Some(dm) = &mut self.depth_map else {
            return;
        };
        if dm.drawn == Some((light, light_view_proj)) {
            return;
        }
        dm.drawn = Some((light, light_view_proj));
        let clear = PassAction::Clear {
            color: None,
            depth: Some(DEPTH_MAP_CLEAR),
            stencil: None,
        };
        ctx.begin_pass(Some(dm.pass), clear);
        if let Some((bindings, count)) = self.skin.geometry(false) {
            let from_light = skin::Uniforms {
                vertex: skin::VertexUniforms {
                    u_view_proj: light_view_proj,
                    ..plan.skin.vertex
                },
                ..plan.skin
            };
            ctx.apply_pipeline(&dm.pipeline);
            ctx.apply_bindings(bindings);
            ctx.apply_uniforms(UniformsSource::table(&from_light));
            ctx.draw(0, count, 1);
        }
        ctx.end_render_pass();
    }

    /// Screen-space scattering's first pass: the irradiance entering the
    /// skin and the view depth, into the float target the blur spreads.
    fn irradiance_pass(&mut self, ctx: &mut dyn RenderingBackend, plan: &Plan, irr: RenderPass) {
        ctx.begin_pass(Some(irr), PassAction::clear_color(0.0, 0.0, 0.0, 0.0));
        if plan.visible {
            self.physical
                .draw(ctx, plan.irradiance_key(), plan.lod, &plan.physical);
        }
        ctx.end_render_pass();
    }

    /// The shaded head into `target` (None: the window); linear for the
    /// HDR target, else each model's own display output.
    fn head_pass(
        &mut self,
        ctx: &mut dyn RenderingBackend,
        plan: &Plan,
        target: Option<RenderPass>,
        linear: bool,
    ) {
        let (r, g, b, a) = if linear {
            (0.0, 0.0, 0.0, 0.0)
        } else {
            BACKGROUND
        };
        ctx.begin_pass(target, PassAction::clear_color(r, g, b, a));
        if plan.visible {
            match plan.head_pass {
                None => self.skin.draw_lod(
                    ctx,
                    plan.model,
                    plan.paper_fast,
                    plan.lod,
                    linear,
                    &plan.skin,
                ),
                Some(pass) => {
                    let key = plan.head_key(pass, linear);
                    self.physical.draw(ctx, key, plan.lod, &plan.physical)
                }
            }
        }
        ctx.end_render_pass();
    }

    /// The HDR target into `pass` (None: the window): exposure, ACES or a
    /// clamp, sRGB; the background where no head was drawn.
    fn tone_map_pass(&self, ctx: &mut dyn RenderingBackend, plan: &Plan, pass: Option<RenderPass>) {
        let t = plan.technique;
        let exposure = if t.hdr { t.exposure_scale() } else { 1.0 };
        // The clear colour as the 8-bit target stores it: 0.1 * 255 = 25.5
        // sits on a rounding boundary, and GLSL 100's mediump output
        // rounded it the other way.
        let (r, g, b, a) = BACKGROUND;
        let bg = [r, g, b, a].map(|c| (c * 255.0).round() / 255.0);
        // Each model keeps its own display encoding: the paper's pow 1/2.2.
        let gamma = if plan.model == Model::Paper {
            PAPER_GAMMA
        } else {
            0.0
        };
        let curve = Curve {
            aces: t.hdr && t.aces,
            exposure,
            gamma,
        };
        self.post.tonemap(ctx, pass, curve, bg, plan.head_rect);
    }
}

/// The light marker over the head in `target`, depth-tested against it.
fn marker_pass(
    ctx: &mut dyn RenderingBackend,
    marker: &Marker,
    f: &Frame,
    target: Option<RenderPass>,
    aspect: f32,
) {
    ctx.begin_pass(target, PassAction::Nothing);
    marker.draw(ctx, f.view_proj, f.light, aspect, MARKER_COLOR);
    ctx.end_render_pass();
}

/// What [`HeadRenderer::plan`] decides for one frame.
struct Plan {
    /// The skin.frag model, where the head is not drawn by the physical
    /// program.
    model: Model,
    /// The paper's look through the fast path (layers baked at load).
    paper_fast: bool,
    /// After the context's fallbacks.
    technique: Technique,
    /// The physical program's pass that draws the head; None: skin.frag.
    head_pass: Option<Pass>,
    /// The physical program's parts this frame.
    features: Features,
    skin: skin::Uniforms,
    physical: physical::Uniforms,
    /// The light's view, where this frame draws its depth map.
    light_view: Option<LightView>,
    /// The target's size in pixels, and width over height.
    size: (u32, u32),
    aspect: f32,
    /// Screen-space scattering: irradiance and blur passes first.
    sss: bool,
    /// Texture-space diffusion: its map first (redrawn if the light moved).
    texture_space: bool,
    /// The head goes into the HDR target and is tone mapped out of it
    /// (the skin program with HDR; the physical program tone maps in its
    /// own pass).
    tone_map_after: bool,
    visible: bool,
    lod: bool,
    /// The pixels the head can cover: the full-screen passes shade only
    /// these (None: all).
    head_rect: Option<[i32; 4]>,
}

impl Plan {
    /// Screen-space scattering's first pass.
    fn irradiance_key(&self) -> physical::Key {
        physical::Key {
            pass: Pass::Irradiance,
            features: self.features,
            output: Output::Linear,
        }
    }

    /// The head pass `pass`, into the HDR target (`linear`) or for the
    /// display.
    fn head_key(&self, pass: Pass, linear: bool) -> physical::Key {
        let t = self.technique;
        let output = if linear {
            Output::Linear
        } else if t.hdr && t.aces {
            Output::DisplayAces
        } else {
            Output::Display
        };
        physical::Key {
            pass,
            features: self.features,
            output,
        }
    }
}

/// The float targets' ids a frame uses (copies, so the frame can borrow
/// the passes' owners again).
#[derive(Clone, Copy)]
struct TargetIds {
    hdr_pass: RenderPass,
    irr_pass: RenderPass,
    irr: TextureId,
}

impl TargetIds {
    fn of(t: &Targets) -> TargetIds {
        TargetIds {
            hdr_pass: t.hdr_pass,
            irr_pass: t.irr_pass,
            irr: t.irr,
        }
    }
}
