//! The HUD's layout: text and the frame-time graph as screen-space quads.
//! Plain logic; src/gpu/programs/hud.rs uploads and draws what this builds. The
//! buffers are reused frame to frame, so a steady-state frame allocates
//! nothing.

use std::fmt::Write;

use crate::app::controls::SceneState;
use crate::app::font;
use crate::app::stats::FrameStats;

/// Text scale: each font pixel is drawn as this many screen pixels; 1 in
/// a window smaller than [`LARGE_WINDOW_PX`] either way, so that the
/// compact panel stays in its corner of a small window.
pub fn text_scale(width: f32, height: f32) -> f32 {
    let (w, h) = LARGE_WINDOW_PX;
    if width >= w && height >= h {
        2.0
    } else {
        1.0
    }
}
pub const LARGE_WINDOW_PX: (f32, f32) = (1000.0, 600.0);
/// Around the panel's text and graph, and between them, in font pixels.
pub const MARGIN: f32 = 4.0;
/// The compact panel (the default): two lines of at most this many
/// characters (look; frame time and fps), the graph under them.
pub const COMPACT_COLUMNS: usize = 24;
pub const COMPACT_LINES: usize = 2;
/// The full panel (H, F1, ?): every key and setting.
pub const FULL_COLUMNS: usize = 62;
pub const FULL_LINES: usize = 7;
/// The graph's height, in font pixels, in each panel.
pub const COMPACT_GRAPH_H: f32 = 16.0;
pub const FULL_GRAPH_H: f32 = 35.0;
/// The graph's top is the slowest frame interval in the history, rounded
/// up to a multiple of GRAPH_STEP_MS and at least GRAPH_MIN_TOP_MS, so a
/// fast GPU's 2 ms and llvmpipe's 80 ms frames both fill it.
pub const GRAPH_MIN_TOP_MS: f64 = 20.0;
pub const GRAPH_STEP_MS: f64 = 10.0;
/// Quads the HUD may draw: three bars per graph column plus text.
pub const MAX_QUADS: usize = crate::app::stats::HISTORY_LEN * 3 + 1024;

/// The HUD panel's rectangle in a `width` x `height` window: x, y (from
/// the top left), width, height in pixels. Everything the HUD draws is
/// inside it, so a head outside it is never covered (tests/render.rs).
pub fn panel_rect(keys: bool, width: f32, height: f32) -> [f32; 4] {
    let k = text_scale(width, height);
    let (columns, lines, graph) = if keys {
        (FULL_COLUMNS, FULL_LINES, FULL_GRAPH_H)
    } else {
        (COMPACT_COLUMNS, COMPACT_LINES, COMPACT_GRAPH_H)
    };
    let w = columns as f32 * font::CELL_W as f32 + 2.0 * MARGIN;
    let h = lines as f32 * font::CELL_H as f32 + graph + 3.0 * MARGIN;
    [0.0, 0.0, w * k, h * k]
}

const WHITE: [f32; 4] = [1.0, 1.0, 1.0, 1.0];
const PANEL: [f32; 4] = [0.0, 0.0, 0.0, 0.55];
const INTERVAL_COLOR: [f32; 4] = [0.55, 0.55, 0.6, 0.9];
const GPU_COLOR: [f32; 4] = [0.3, 0.9, 0.4, 0.9];
const CPU_COLOR: [f32; 4] = [1.0, 0.6, 0.2, 0.9];

/// The graph's top, in ms (see GRAPH_MIN_TOP_MS).
pub fn graph_top(stats: &FrameStats) -> f64 {
    let slowest = (0..stats.history_len())
        .map(|k| stats.history_at(k).interval_ms)
        .fold(0.0, f64::max);
    ((slowest / GRAPH_STEP_MS).ceil() * GRAPH_STEP_MS).max(GRAPH_MIN_TOP_MS)
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HudVertex {
    pub pos: [f32; 2],
    pub uv: [f32; 2],
    pub color: [f32; 4],
}

/// What the HUD says besides the timings.
pub struct HudInfo<'a> {
    pub renderer: &'a str,
    pub glsl: &'a str,
    pub gpu_timer: bool,
    /// The look and settings that run, after the context's fallbacks
    /// (src/shading/technique.rs effective()).
    pub look: crate::shading::technique::Look,
    pub technique: crate::shading::technique::Technique,
    /// The paper's path that runs, where the look is the paper's.
    pub paper_path: Option<crate::shading::technique::PaperPath>,
}

pub struct HudLayout {
    pub vertices: Vec<HudVertex>,
    text: String,
    atlas_w: f32,
    atlas_h: f32,
}

impl HudLayout {
    pub fn new(atlas_w: u32, atlas_h: u32) -> HudLayout {
        HudLayout {
            vertices: Vec::with_capacity(MAX_QUADS * 4),
            text: String::with_capacity(512),
            atlas_w: atlas_w as f32,
            atlas_h: atlas_h as f32,
        }
    }

    pub fn quad_count(&self) -> usize {
        self.vertices.len() / 4
    }

    fn quad(&mut self, x: f32, y: f32, w: f32, h: f32, cell: u32, color: [f32; 4]) {
        if self.quad_count() >= MAX_QUADS {
            return;
        }
        let (cx, cy) = font::cell_origin(cell);
        let (u0, v0) = (cx as f32 / self.atlas_w, cy as f32 / self.atlas_h);
        let (u1, v1) = (
            (cx + font::GLYPH_W) as f32 / self.atlas_w,
            (cy + font::GLYPH_H) as f32 / self.atlas_h,
        );
        for (px, py, u, v) in [
            (x, y, u0, v0),
            (x + w, y, u1, v0),
            (x + w, y + h, u1, v1),
            (x, y + h, u0, v1),
        ] {
            self.vertices.push(HudVertex {
                pos: [px, py],
                uv: [u, v],
                color,
            });
        }
    }

    /// A solid rectangle (samples the atlas's solid cell at its centre).
    fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, color: [f32; 4]) {
        self.quad(x, y, w, h, font::SOLID_CELL, color);
    }

    /// Draws self.text from (x, y) at `scale`, one line per '\n', each cut
    /// at `columns` characters.
    fn text_block(&mut self, x: f32, y: f32, scale: f32, columns: usize) {
        let (cw, ch) = (font::CELL_W as f32 * scale, font::CELL_H as f32 * scale);
        let (gw, gh) = (font::GLYPH_W as f32 * scale, font::GLYPH_H as f32 * scale);
        let text = std::mem::take(&mut self.text);
        for (row, line) in text.split('\n').enumerate() {
            let cy = y + row as f32 * ch;
            for (col, c) in line.chars().take(columns).enumerate() {
                let cell = font::cell_of(c);
                if cell != font::cell_of(' ') {
                    self.quad(x + col as f32 * cw, cy, gw, gh, cell, WHITE);
                }
            }
        }
        self.text = text;
    }

    /// Lays out the HUD for this frame in a `width` x `height` window: the
    /// compact panel, or with `scene.hud_keys` the full one.
    pub fn build(
        &mut self,
        scene: &SceneState,
        stats: &FrameStats,
        info: &HudInfo,
        width: f32,
        height: f32,
    ) {
        self.vertices.clear();
        self.text.clear();
        let m = stats.recent_mean();
        let fps = if m.interval_ms > 0.0 {
            1000.0 / m.interval_ms
        } else {
            0.0
        };
        let look = info.look.name();
        let path = info.paper_path.map_or("", |p| p.name());
        // Writing into a String never fails.
        if scene.hud_keys {
            self.full_text(scene, stats, info, fps);
        } else {
            let _ = write!(
                self.text,
                "{look} {path}\n{:.1} MS {fps:.0} FPS  H KEYS",
                m.interval_ms
            );
        }
        let [x, y, w, h] = panel_rect(scene.hud_keys, width, height);
        let k = text_scale(width, height);
        let (columns, lines, graph_h) = if scene.hud_keys {
            (FULL_COLUMNS, FULL_LINES, FULL_GRAPH_H)
        } else {
            (COMPACT_COLUMNS, COMPACT_LINES, COMPACT_GRAPH_H)
        };
        self.rect(x, y, w, h, PANEL);
        self.text_block(x + MARGIN * k, y + MARGIN * k, k, columns);
        let graph_y = y + (2.0 * MARGIN + lines as f32 * font::CELL_H as f32) * k;
        let graph_w = w - 2.0 * MARGIN * k;
        self.graph(stats, x + MARGIN * k, graph_y, graph_w, graph_h * k, k);
    }

    /// The full panel's text: every key and what it set.
    fn full_text(&mut self, scene: &SceneState, stats: &FrameStats, info: &HudInfo, fps: f64) {
        let m = stats.recent_mean();
        let on = |b: bool| if b { "ON " } else { "OFF" };
        let t = scene.terms;
        let x = &info.technique;
        let _ = write!(
            self.text,
            "{} {} (M) [E] PATH   {} GLSL {}\n\
             [1] AMBIENT {} [2] DIFFUSE {} [3] SPECULAR {} [4] NOISE {}\n\
             FRAME {:6.2} MS {:6.1} FPS  CPU {:5.2} MS  GPU ",
            info.look.name(),
            info.paper_path.map_or("", |p| p.name()),
            info.renderer,
            info.glsl,
            on(t.ambient),
            on(t.diffuse),
            on(t.specular),
            on(t.noise),
            m.interval_ms,
            fps,
            m.cpu_ms,
        );
        match (info.gpu_timer, m.gpu_ms) {
            (true, Some(g)) => {
                let _ = write!(self.text, "{g:5.2} MS");
            }
            (true, None) => self.text.push_str("..."),
            (false, _) => self.text.push_str("N/A"),
        }
        let _ = write!(
            self.text,
            "\nLIGHT {} (SPACE)  R RESET  GRAPH 0-{:.0} MS\n\
             [T] TRANSLUCENT {} [P] {} [G] SSS {}\n\
             [X] HDR {} EXPOSURE {:+.1} [ ]  LIGHT X{:.2} , .\n\
             H HIDE  F1 OR ? THIS LIST",
            if scene.light.orbiting {
                "ORBITING"
            } else {
                "HELD"
            },
            graph_top(stats),
            on(x.translucency),
            match x.specular {
                crate::shading::technique::Specular::BlinnPhong => "BLINN  ",
                crate::shading::technique::Specular::Kelemen => "KELEMEN",
            },
            x.sss_samples,
            on(x.hdr),
            x.exposure_ev,
            x.light_intensity,
        );
    }

    /// The frame history as columns `scale` pixels wide, newest right, as
    /// many as fit in `w`: the interval behind, the GPU and CPU times in
    /// front.
    fn graph(&mut self, stats: &FrameStats, x: f32, y: f32, w: f32, h: f32, scale: f32) {
        let top = graph_top(stats);
        let bar = |ms: f64| ((ms / top).clamp(0.0, 1.0) as f32) * h;
        let n = stats.history_len();
        let fit = ((w / scale) as usize).min(n);
        for (i, k) in (n - fit..n).enumerate() {
            let t = stats.history_at(k);
            let cx = x + i as f32 * scale;
            let hi = bar(t.interval_ms);
            self.rect(cx, y + h - hi, scale, hi, INTERVAL_COLOR);
            if let Some(g) = t.gpu_ms {
                let hg = bar(g);
                self.rect(cx, y + h - hg, scale, hg, GPU_COLOR);
            }
            let hc = bar(t.cpu_ms);
            self.rect(cx, y + h - hc, scale, hc, CPU_COLOR);
        }
    }
}
