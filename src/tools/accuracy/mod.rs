//! `skin-sample accuracy`: the GPU against the CPU reference
//! (docs/ACCURACY.md). This file is plain Rust: the inputs, the stress list,
//! the error statistics, the CSV and the heat maps; diffusion.rs is the
//! diffusion techniques against the brute-force reference, functions.rs the
//! physical shader's functions at their limits. The GPU passes are gpu.rs,
//! diffusion_gpu.rs and functions_gpu.rs; the references are in src/shading.

pub mod diffusion;
pub mod diffusion_gpu;
pub mod functions;
pub mod functions_gpu;
pub mod gpu;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::scene::camera::OrbitCamera;
use crate::scene::light::Light;
use crate::shading::reference::{self, FragmentInputs, Half, HeadTextures, Params};
use crate::shading::Model;
use crate::tools::accuracy::gpu::{HeadJob, ProbeJob, Request};
use crate::util::args::Args;
use crate::util::compare::heat_map;
use crate::util::png::{self, Existing, Rows};

pub const USAGE: &str = "\
skin-sample accuracy: the GPU against the CPU reference (docs/ACCURACY.md)

usage: skin-sample accuracy [--quick] [--out DIR]

  --quick     fewer probe inputs and a smaller head frame (for CI)
  --out DIR   where the CSV files and heat maps go (default out/accuracy);
              a folder that exists must be empty or from an earlier run
  -h, --help  this text
";

/// The default output folder, relative to the working directory.
pub const DEFAULT_OUT: &str = "out/accuracy";
/// The file that marks a folder as made by this command, so a later run may
/// replace what it wrote there and nothing else.
pub const MARKER_FILE: &str = ".skin-sample-accuracy";

/// Probe inputs per specular power: full run and `--quick`.
pub const PROBE_INPUTS: usize = 256 * 128;
pub const PROBE_INPUTS_QUICK: usize = 256 * 32;
/// The specular powers probed (u_specular_power), spanning its documented
/// range [0, 1e4]: 0 (pow(x, 0) = 1), fractional, the sample's 25, huge.
pub const POWERS: [f64; 8] = [0.0, 0.5, 1.0, 5.0, 25.0, 100.0, 1000.0, 10000.0];
pub const POWERS_QUICK: [f64; 3] = [0.0, 25.0, 10000.0];
/// The head frame's size: the window default, and `--quick`.
pub const HEAD_SIZE: (u32, u32) = (1280, 720);
pub const HEAD_SIZE_QUICK: (u32, u32) = (320, 180);
/// Light distances the probe spans, in the head's units (mm).
pub const LIGHT_DISTANCE_RANGE: (f64, f64) = (1e-4, 1e4);

#[derive(Clone, Debug, PartialEq)]
pub struct AccuracyArgs {
    pub quick: bool,
    pub out: PathBuf,
}

pub fn parse_args(args: &[String]) -> Result<Option<AccuracyArgs>, String> {
    let mut a = AccuracyArgs {
        quick: false,
        out: PathBuf::from(DEFAULT_OUT),
    };
    let mut args = Args::new("accuracy", args.to_vec());
    while let Some(arg) = args.next_option() {
        match arg.as_str() {
            "-h" | "--help" => return Ok(None),
            "--quick" => a.quick = true,
            "--out" => a.out = args.path("--out")?,
            other => return Err(args.unknown(other)),
        }
    }
    Ok(Some(a))
}

/// Makes `dir` ready for writing: created if absent; if it exists it must be
/// empty or hold [`MARKER_FILE`] (an earlier run's), else nothing is touched.
pub fn prepare_out_dir(dir: &Path) -> Result<(), String> {
    if dir.exists() {
        let mut entries = std::fs::read_dir(dir)
            .map_err(|e| format!("{}: {e}", dir.display()))?
            .peekable();
        if entries.peek().is_some() && !dir.join(MARKER_FILE).exists() {
            return Err(format!(
                "{}: exists, is not empty and was not made by `skin-sample accuracy`; \
                 choose another --out",
                dir.display()
            ));
        }
    } else {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    std::fs::write(
        dir.join(MARKER_FILE),
        "made by skin-sample accuracy; a later run replaces this folder's files\n",
    )
    .map_err(|e| format!("{}: {e}", dir.display()))
}

// ---- the probe's inputs ----

/// A small deterministic hash (SplitMix64 finaliser, Steele et al. 2014), so
/// the inputs are the same on every run and platform.
fn hash(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

fn unit(i: u64, salt: u64) -> f64 {
    (hash(i ^ (salt << 40)) >> 11) as f64 / (1u64 << 53) as f64
}

/// Cosines the probe always includes, so N.L, N.V and R.V take exactly 0,
/// ±1 and values next to them.
pub const KEY_COSINES: [f64; 11] = [
    -1.0, -0.5, -1e-3, 0.0, 1e-3, 0.01, 0.1, 0.5, 0.9, 0.999, 1.0,
];

/// A unit vector making angle acos(c) with +Z, turned by `phi` about Z.
fn dir(c: f64, phi: f64) -> [f64; 3] {
    let s = (1.0 - c * c).max(0.0).sqrt();
    [s * phi.cos(), s * phi.sin(), c]
}

/// The probe's `n` input sets. Every layer channel takes every byte value
/// (input i has byte (i + offset) mod 256); half the inputs use an exact
/// +Z normal with N.L and N.V from [`KEY_COSINES`] and the light and view in
/// one plane or opposite ones (so R.V = ±1 and 0 occur), the other half a
/// normal-map texel with every byte value and random directions; light and
/// view distances are log-uniform over [`LIGHT_DISTANCE_RANGE`]. All values
/// go through f32, as the data textures hold them.
pub fn probe_inputs(n: usize) -> Vec<FragmentInputs> {
    let f = |x: f64| x as f32 as f64;
    let f3 = |v: [f64; 3]| v.map(f);
    let byte = |i: usize, k: usize| ((i + k * 85) % 256) as f64 / 255.0;
    let (lo, hi) = (LIGHT_DISTANCE_RANGE.0.ln(), LIGHT_DISTANCE_RANGE.1.ln());
    (0..n)
        .map(|i| {
            let u = |s| unit(i as u64, s);
            let dl = (lo + (hi - lo) * u(1)).exp();
            let dv = (lo + (hi - lo) * u(2)).exp();
            let (normal, l, v) = if i % 2 == 0 {
                let k = KEY_COSINES.len();
                let cl = KEY_COSINES[(i / 2) % k];
                let cv = KEY_COSINES[(i / 2 / k) % k];
                // phi_v - phi_l in {0, pi/2, pi, random}: R.V = 2 NoL NoV - L.V.
                let dphi = match (i / 2 / k / k) % 4 {
                    0 => 0.0,
                    1 => std::f64::consts::FRAC_PI_2,
                    2 => std::f64::consts::PI,
                    _ => std::f64::consts::TAU * u(3),
                };
                let phi = std::f64::consts::TAU * u(4);
                ([0.5, 0.5, 1.0], dir(cl, phi), dir(cv, phi + dphi))
            } else {
                let nt = [byte(i / 2, 0), byte(i / 2, 1), byte(i / 2, 2)];
                let sphere = |a: f64, b: f64| dir(2.0 * a - 1.0, std::f64::consts::TAU * b);
                (nt, sphere(u(5), u(6)), sphere(u(7), u(8)))
            };
            let scale = |v: [f64; 3], d: f64| v.map(|x| x * d);
            FragmentInputs {
                normal_texel: f3(normal),
                noise_texel: [0.0, 0.0, 0.0, byte(i, 3)],
                dermal_texel: [byte(i, 0), byte(i, 1), byte(i, 2)],
                epidermal_texel: [byte(i, 1), byte(i, 2), byte(i, 0)],
                subdermal_texel: [byte(i, 2), byte(i, 0), byte(i, 1)],
                light_ts: f3(scale(l, dl)),
                view_ts: f3(scale(v, dv)),
            }
        })
        .collect()
}

/// Whether every guarded operation in the shader is safely inside its
/// defined domain for this input (by a margin), so the guards cannot act:
/// the probe's guarded and unguarded programs must agree exactly there.
pub fn is_safe(model: Model, p: &Params, i: &FragmentInputs) -> bool {
    const MARGIN: f64 = 1e-3;
    let nt = i.normal_texel.map(|c| 2.0 * c - 1.0);
    let len2 = |v: [f64; 3]| v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let norm = |v: [f64; 3]| {
        let l = len2(v).sqrt();
        v.map(|x| x / l)
    };
    if len2(nt) < MARGIN || len2(i.light_ts) < MARGIN || len2(i.view_ts) < MARGIN {
        return false;
    }
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let (n, l, v) = (norm(nt), norm(i.light_ts), norm(i.view_ts));
    let (nol, nov) = (dot(n, l), dot(n, v));
    let texels = [i.dermal_texel, i.epidermal_texel, i.subdermal_texel];
    if texels.iter().flatten().any(|&c| c < 0.05) || nol < MARGIN || nov < MARGIN {
        return false;
    }
    let ok = match model {
        Model::Paper => {
            let r = [0, 1, 2].map(|k| 2.0 * n[k] * nol - l[k]);
            dot(r, v) > MARGIN
        }
        Model::Corrected => {
            let s = [0, 1, 2].map(|k| l[k] + v[k]);
            let h = norm(s);
            len2(s) > reference::HALF_VECTOR_MIN_LENGTH_SQUARED / MARGIN
                && dot(n, h) > MARGIN
                && 1.0 - dot(v, h) > MARGIN
                && 1.0 - nol > MARGIN
                && 1.0 - nov > MARGIN
        }
    };
    // encode's pow needs a positive input in (0, 1).
    let (lin, _) = reference::fragment_linear::<f64>(model, p, i);
    ok && lin.iter().all(|&c| c > MARGIN && c < 1.0 - MARGIN)
}

// ---- the stress list ----

/// One input that breaks shading maths somewhere, and why it matters.
#[derive(Clone, Debug)]
pub struct StressCase {
    pub name: &'static str,
    pub why: &'static str,
    pub params: Params,
    pub input: FragmentInputs,
}

/// The deliberate list of inputs that break shading maths. Each is
/// run through the reference and the GPU probe; both must give finite
/// linear output and an encoded colour in [0, 1].
pub fn stress_cases() -> Vec<StressCase> {
    let base = Params::default_sample();
    let skin = [0.8, 0.6, 0.5];
    let flat = [0.5, 0.5, 1.0];
    let input = |normal: [f64; 3], l: [f64; 3], v: [f64; 3]| FragmentInputs {
        normal_texel: normal,
        noise_texel: [0.5, 0.5, 0.5, 0.5],
        dermal_texel: skin,
        epidermal_texel: skin,
        subdermal_texel: skin,
        light_ts: l,
        view_ts: v,
    };
    let with_power = |p: f64| Params {
        specular_power: p,
        ..base
    };
    let with_light = |c: f64| Params {
        light_color: [c; 3],
        ..base
    };
    let eps = f32::EPSILON as f64;
    let below = |c: f64| (c - eps).max(-1.0);
    let v_back = |c: f64| {
        let s = (1.0 - c * c).max(0.0).sqrt();
        [s, 0.0, c]
    };
    let lv = [0.3, 0.2, 0.9];
    let case = |name, why, params, input| StressCase {
        name,
        why,
        params,
        input,
    };
    vec![
        case("V.N = -1 - eps", "paper Fresnel pow(1 + V.N, 1.3): rounding puts the base slightly below 0, NaN unguarded",
            base, input(flat, lv, [0.0, 0.0, -1.0 - eps])),
        case("V.N = -1 + eps", "the same base just above 0: the guard must not change it",
            base, input(flat, lv, v_back(below(-1.0) + 2.0 * eps))),
        case("R.V = 0, power 25", "pow(0, p): undefined in GLSL for p <= 0, must be 0 here",
            base, input(flat, [1.0, 0.0, 1.0], [-1.0, 0.0, 1.0])),
        case("R.V = 0, power 0", "pow(0, 0) is undefined in GLSL (NaN or 1 by driver)",
            with_power(0.0), input(flat, [1.0, 0.0, 1.0], [-1.0, 0.0, 1.0])),
        case("R.V = 1, power 0", "pow(1, 0) = 1: the specularity at its largest",
            with_power(0.0), input(flat, [0.0, 0.0, 1.0], [0.0, 0.0, 1.0])),
        case("power 1e4", "a huge exponent: pow underflows off the peak, exactly 1 on it",
            with_power(1e4), input(flat, [0.0, 0.0, 1.0], [0.01, 0.0, 1.0])),
        case("power 1e4 on the peak", "1^1e4 = 1, and in corrected (n + 8)/8 = 5001 times the lobe",
            with_power(1e4), input(flat, [0.0, 0.0, 1.0], [0.0, 0.0, 1.0])),
        case("normal texel (128,128,128)", "a near-zero normal-map vector, length 0.0068: normalising must not blow up",
            base, input([128.0 / 255.0; 3], lv, lv)),
        case("normal texel exact zero vector", "0.5 in all channels decodes to (0,0,0): normalize(0) is 0/0",
            base, input([0.5; 3], lv, lv)),
        case("light on the surface", "a zero-length light vector: L = normalize(0)",
            base, input(flat, [0.0; 3], lv)),
        case("eye on the surface", "a zero-length view vector: V = normalize(0)",
            base, input(flat, lv, [0.0; 3])),
        case("unnormalised interpolated normal", "interpolation shortens normals: a texel far from unit length",
            base, input([0.6, 0.55, 0.7], lv, lv)),
        case("grazing N.V -> 0", "N.V = 1e-7: Fresnel and the lobes at the silhouette",
            base, input(flat, lv, [1.0, 0.0, 1e-7])),
        case("back-facing view", "N.V < 0: the eye behind the surface (normal map tilts past the silhouette)",
            base, input(flat, lv, [0.3, 0.0, -0.95])),
        case("L = -V", "the light straight behind the surface as the eye sees it: L + V = 0, the half vector has no direction",
            base, input(flat, [0.0, 0.0, 84.3], [0.0, 0.0, -3.13])),
        case("L = -V, oblique", "the same off the normal: f32 rounding leaves L + V ~1e-7 long, pointing anywhere",
            base, input(flat, [-887.48, -764.4, 676.25], [70.907, 61.073, -54.03])),
        case("N.L exactly 0", "the terminator: max(N.L, 0) = 0, R = -L",
            base, input(flat, [1.0, 0.0, 0.0], lv)),
        case("light behind", "N.L < 0: no diffuse in corrected, no specularity in either",
            base, input(flat, [0.0, 0.3, -1.0], lv)),
        case("light very near", "|L| = 1e-4 mm: the squared length 1e-8 is still above MIN_LENGTH_SQUARED",
            base, input(flat, [0.0, 6e-5, 8e-5], lv)),
        case("light very far", "|L| = 1e4 mm: squared length 1e8, overflows fp16",
            base, input(flat, [6e3, 0.0, 8e3], lv)),
        case("light 1e19 mm", "squared length 1e38, next to f32 overflow",
            base, input(flat, [0.0, 0.0, 1e19], lv)),
        case("huge light colour", "HDR light 1e6: output must clamp to white, not wrap or NaN",
            with_light(1e6), input(flat, lv, lv)),
        case("tiny light colour", "1e-30: denormal products must stay finite and non-negative",
            with_light(1e-30), input(flat, lv, lv)),
        case("texels 0", "black layers: pow(0, 2.2) and the sRGB linear branch",
            base, FragmentInputs { dermal_texel: [0.0; 3], epidermal_texel: [0.0; 3], subdermal_texel: [0.0; 3], ..input(flat, lv, lv) }),
        case("texels 255", "white layers: pow(1, 2.2) = 1, encode's clamp at the top",
            base, FragmentInputs { dermal_texel: [1.0; 3], epidermal_texel: [1.0; 3], subdermal_texel: [1.0; 3], ..input(flat, lv, lv) }),
        case("noise 0 and 1", "the noise at its extremes scales the specularity by 0 and 2",
            base, FragmentInputs { noise_texel: [1.0, 0.0, 1.0, 1.0], ..input(flat, lv, lv) }),
    ]
}

// ---- error statistics ----

/// How far one image is from another, in 8-bit steps (LSB).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorStats {
    pub pixels: usize,
    pub max_lsb: f64,
    pub rmse_lsb: f64,
    /// 20 log10(255 / RMSE); infinite when identical.
    pub psnr_db: f64,
    /// Share of pixels whose largest channel error exceeds 1 LSB.
    pub over_1lsb: f64,
    /// Pixels where either side is NaN or infinite.
    pub nonfinite: usize,
}

impl ErrorStats {
    /// `pairs`: (test, reference) colours in [0, 1] display units. Returns
    /// the statistics and each pixel's largest channel error in LSB.
    pub fn of(pairs: impl Iterator<Item = ([f64; 3], [f64; 3])>) -> (ErrorStats, Vec<f64>) {
        let mut s = ErrorStats::default();
        let mut sum2 = 0.0;
        let mut per_pixel = Vec::new();
        for (a, b) in pairs {
            s.pixels += 1;
            let mut worst = 0.0f64;
            let mut bad = false;
            for c in 0..3 {
                if !a[c].is_finite() || !b[c].is_finite() {
                    bad = true;
                    continue;
                }
                let e = 255.0 * (a[c] - b[c]).abs();
                sum2 += e * e;
                worst = worst.max(e);
            }
            if bad {
                s.nonfinite += 1;
                worst = f64::INFINITY;
            }
            // Two 8-bit levels' 255 (a - b) is not exact in f64: an error
            // within ONE_LSB_SLACK of 1 is 1 LSB, not more.
            if worst > 1.0 + ONE_LSB_SLACK {
                s.over_1lsb += 1.0;
            }
            s.max_lsb = s.max_lsb.max(worst);
            per_pixel.push(worst);
        }
        if s.pixels > 0 {
            s.rmse_lsb = (sum2 / (3 * s.pixels) as f64).sqrt();
            s.over_1lsb /= s.pixels as f64;
        }
        s.psnr_db = 20.0 * (255.0 / s.rmse_lsb).log10();
        (s, per_pixel)
    }
}

/// Rounding slack when counting errors over 1 LSB, in LSB.
pub const ONE_LSB_SLACK: f64 = 1e-9;

/// One row of the summary.
#[derive(Clone, Debug)]
pub struct Row {
    pub comparison: String,
    pub model: Model,
    pub stats: ErrorStats,
}

pub const CSV_HEADER: &str =
    "comparison,model,pixels,max_lsb,rmse_lsb,psnr_db,over_1lsb_percent,nonfinite";

/// One row's columns, in [`CSV_HEADER`]'s order: the four error figures
/// (max, RMSE, PSNR, share over 1 LSB) with `decimals` digits each.
fn cells(r: &Row, decimals: [usize; 4]) -> [String; 8] {
    let t = &r.stats;
    let [d0, d1, d2, d3] = decimals;
    [
        r.comparison.clone(),
        r.model.name().to_string(),
        t.pixels.to_string(),
        format!("{:.d0$}", t.max_lsb),
        format!("{:.d1$}", t.rmse_lsb),
        format!("{:.d2$}", t.psnr_db),
        format!("{:.d3$}", 100.0 * t.over_1lsb),
        t.nonfinite.to_string(),
    ]
}

pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    for r in rows {
        let [comparison, rest @ ..] = cells(r, [4, 4, 2, 4]);
        let _ = writeln!(s, "\"{comparison}\",{}", rest.join(","));
    }
    s
}

/// Column widths of [`table`]; the first two are left-aligned.
const TABLE_WIDTHS: [usize; 8] = [34, 10, 9, 9, 9, 8, 9, 6];

pub fn table(rows: &[Row]) -> String {
    let header = [
        "comparison",
        "model",
        "pixels",
        "max LSB",
        "RMSE LSB",
        "PSNR dB",
        ">1 LSB %",
        "NaN",
    ];
    let line = |cells: [String; 8]| {
        let mut s = String::new();
        for (k, (c, w)) in cells.iter().zip(TABLE_WIDTHS).enumerate() {
            if k > 0 {
                s.push(' ');
            }
            let _ = if k < 2 {
                write!(s, "{c:<w$}")
            } else {
                write!(s, "{c:>w$}")
            };
        }
        s + "\n"
    };
    let mut s = line(header.map(String::from));
    for r in rows {
        s.push_str(&line(cells(r, [3, 4, 1, 4])));
    }
    s
}

/// An RGBA8 image, in `rows` order, into `path` inside the run's own out
/// folder (see [`prepare_out_dir`]): a later run replaces it.
pub fn write_image(path: &Path, w: u32, h: u32, rows: Rows, rgba: &[u8]) -> Result<(), String> {
    png::write(
        path,
        &png::Picture::rgba(w, h, rows, rgba),
        Existing::Replace,
    )
}

fn to3(v: [f32; 4]) -> [f64; 3] {
    [v[0] as f64, v[1] as f64, v[2] as f64]
}

// ---- the run ----

/// The head comparison whose reference shades the GPU's own filtered texels.
pub const HEAD_GPU_TEXELS: &str = "head, GPU-fetched texels";
/// The head comparison whose reference fetches with exact bilinear weights.
pub const HEAD_EXACT_BILINEAR: &str = "head, exact bilinear weights";

/// How far the GPU's filtered texels are from the reference's exact
/// bilinear fetch of the same coordinates, per texture, over the head's
/// pixels: (name, max |difference| in 8-bit levels, share of fetches off by
/// more than 1/16 level in %, share of GPU samples that are a whole 8-bit
/// level in %). The coordinates are the GPU's (v_uv, and the jitter formed
/// from the GPU's noise sample) so only the filter differs.
pub fn texel_filter_error(
    tex: &HeadTextures,
    params: &Params,
    cap: &gpu::HeadCapture,
) -> Vec<(&'static str, f64, f64, f64)> {
    /// A sample within this of k/255 counts as a whole level (f32 k/255 is
    /// within 1e-5 levels of it).
    const WHOLE_LEVEL: f64 = 1e-3;
    const NOTABLE_LEVELS: f64 = 1.0 / 16.0;
    let exact = reference::Filter::Bilinear { weight_bits: None };
    let t = &cap.texels;
    let tiling = params.noise_tiling as f32;
    let k = params.terms[3] as f32 * crate::shading::JITTER_SCALE as f32;
    let mut acc = [(0.0f64, 0usize, 0usize); 5];
    let mut n = 0usize;
    for i in 0..cap.uv.len() {
        if cap.uv[i][3] <= 0.5 {
            continue;
        }
        n += 1;
        let uv = [cap.uv[i][0], cap.uv[i][1]];
        let g = t.noise[i];
        let jitter = [uv[0] + k * g[1], uv[1] + k * g[2]];
        let jitter2 = [uv[0] + k * g[0], uv[1] + k * g[1]];
        let at = |c: [f32; 2]| [c[0] as f64, c[1] as f64];
        let pairs = [
            (
                tex.noise
                    .sample(at([uv[0] * tiling, uv[1] * tiling]), exact),
                t.noise[i],
                4,
            ),
            (tex.normal.sample(at(uv), exact), t.normal[i], 3),
            (tex.dermal.sample(at(uv), exact), t.dermal[i], 3),
            (tex.epidermal.sample(at(jitter), exact), t.epidermal[i], 3),
            (tex.subdermal.sample(at(jitter2), exact), t.subdermal[i], 3),
        ];
        for (a, (r, g, channels)) in acc.iter_mut().zip(pairs) {
            let d = (0..channels)
                .map(|c| 255.0 * (g[c] as f64 - r[c]).abs())
                .fold(0.0, f64::max);
            a.0 = a.0.max(d);
            a.1 += usize::from(d > NOTABLE_LEVELS);
            a.2 += usize::from((0..channels).all(|c| {
                let l = 255.0 * g[c] as f64;
                (l - l.round()).abs() < WHOLE_LEVEL
            }));
        }
    }
    let names = ["noise", "normal map", "dermal", "epidermal", "subdermal"];
    names
        .into_iter()
        .zip(acc)
        .map(|(name, (max, over, whole))| {
            let pct = |k: usize| 100.0 * k as f64 / n.max(1) as f64;
            (name, max, pct(over), pct(whole))
        })
        .collect()
}

/// How many of each probe row's worst inputs `worst_probe.csv` lists.
pub const WORST_LISTED: usize = 8;
const WORST_HEADER: &str = "comparison,model,index,error_lsb,gpu,reference,inputs\n";

/// Appends the [`WORST_LISTED`] largest errors of one probe job to the
/// `worst_probe.csv` text: the input, what the GPU gave and the reference.
fn worst_rows(
    out: &mut String,
    label: &str,
    model: Model,
    job: &ProbeJob,
    got: &[[f32; 4]],
    refs: &[[f64; 3]],
    err: &[f64],
) {
    let mut order: Vec<usize> = (0..err.len()).filter(|&i| err[i] > 1.0).collect();
    order.sort_by(|&a, &b| err[b].total_cmp(&err[a]));
    for &i in order.iter().take(WORST_LISTED) {
        let _ = writeln!(
            out,
            "\"{label}\",{},{i},{:.3},\"{:?}\",\"{:?}\",\"{:?}\"",
            model.name(),
            err[i],
            &got[i][..3],
            refs[i],
            job.inputs[i]
        );
    }
}

/// One stress result: the case, the model, what each side gave.
#[derive(Clone, Debug)]
pub struct StressResult {
    pub name: &'static str,
    pub model: Model,
    pub ref_linear_finite: bool,
    pub gpu_linear_finite: bool,
    pub gpu_encoded_in_range: bool,
    pub diff_lsb: f64,
    pub fp16_diff_lsb: f64,
    /// The GPU's linear (pre-encode) output, for the CSV.
    pub gpu_linear: [f32; 3],
}

/// Runs the subcommand with its own arguments; Err is one line for stderr.
pub fn main(args: Vec<String>) -> Result<(), String> {
    let Some(a) = parse_args(&args)? else {
        print!("{USAGE}");
        return Ok(());
    };
    prepare_out_dir(&a.out)?;
    let head = crate::assets::load::default_head()?;
    let params = Params::default_sample();
    let (n, powers): (usize, &[f64]) = if a.quick {
        (PROBE_INPUTS_QUICK, &POWERS_QUICK)
    } else {
        (PROBE_INPUTS, &POWERS)
    };
    let (w, h) = if a.quick { HEAD_SIZE_QUICK } else { HEAD_SIZE };
    let inputs = probe_inputs(n);
    let stress = stress_cases();
    // The brute-force diffusion reference, drawn in the same GPU
    // run (one window per process) and compared after it.
    let diffusion = crate::tools::accuracy::diffusion::prepare(&head, a.quick);
    let function_cases = functions::cases();

    // The GPU's jobs: the domain probe per model and power; the stress list
    // (linear and encoded); the guard proof on the safe inputs.
    let mut jobs = Vec::new();
    let job = |model, guarded, linear, params, inputs| ProbeJob {
        model,
        guarded,
        linear,
        params,
        inputs,
    };
    for model in Model::ALL {
        for &power in powers {
            let p = Params {
                specular_power: power,
                ..params
            };
            jobs.push(job(model, true, false, p, inputs.clone()));
        }
    }
    for model in Model::ALL {
        for c in &stress {
            for linear in [true, false] {
                jobs.push(job(model, true, linear, c.params, vec![c.input]));
            }
        }
    }
    let mut safe = Vec::new();
    for model in Model::ALL {
        let s: Vec<FragmentInputs> = inputs
            .iter()
            .filter(|i| is_safe(model, &params, i))
            .copied()
            .collect();
        for guarded in [true, false] {
            jobs.push(job(model, guarded, true, params, s.clone()));
        }
        safe.push(s);
    }
    let req = Request {
        probes: jobs.clone(),
        head: Some(HeadJob {
            head: head.clone(),
            camera: OrbitCamera::default(),
            light: Light::default(),
            width: w,
            height: h,
            models: Model::ALL.to_vec(),
            params,
        }),
        glsl: None,
        diffusion: Some(diffusion.request.clone()),
        functions: Some(functions::request(&function_cases)),
    };
    let out = gpu::run(req)?;

    let mut rows = Vec::new();
    let mut worst = String::from(WORST_HEADER);
    let mut k = 0;
    // 1. The shading probe: GPU float output against the f64 reference; the
    // fp16 prediction against the same reference.
    for model in Model::ALL {
        for &power in powers {
            let j = &jobs[k];
            let got = &out.probes[k];
            k += 1;
            let refs: Vec<[f64; 3]> = j
                .inputs
                .iter()
                .map(|i| reference::fragment::<f64>(model, &j.params, i))
                .collect();
            let (st, err) = ErrorStats::of(got.iter().map(|g| to3(*g)).zip(refs.iter().copied()));
            worst_rows(
                &mut worst,
                &format!("probe, power {power}"),
                model,
                j,
                got,
                &refs,
                &err,
            );
            rows.push(Row {
                comparison: format!("probe, power {power}"),
                model,
                stats: st,
            });
            if power == params.specular_power {
                let pw = gpu::PROBE_WIDTH as u32;
                let ph = err.len().div_ceil(gpu::PROBE_WIDTH) as u32;
                let mut e = err.clone();
                e.resize((pw * ph) as usize, 0.0);
                let mut mask = vec![true; err.len()];
                mask.resize(e.len(), false);
                write_image(
                    &a.out.join(format!("heat_probe_{}.png", model.name())),
                    pw,
                    ph,
                    Rows::BottomUp,
                    &heat_map(pw, ph, &e, &mask),
                )?;
                let (st16, _) = ErrorStats::of(
                    j.inputs
                        .iter()
                        .map(|i| reference::fragment::<Half>(model, &j.params, i))
                        .zip(refs.iter().copied()),
                );
                rows.push(Row {
                    comparison: format!("fp16 reference, probe, power {power}"),
                    model,
                    stats: st16,
                });
            }
        }
    }
    // Stress: both sides finite and in range.
    let mut stress_results = Vec::new();
    for model in Model::ALL {
        for c in &stress {
            let lin = &out.probes[k];
            let enc = &out.probes[k + 1];
            k += 2;
            let (rl, re) = reference::fragment_linear::<f64>(model, &c.params, &c.input);
            let h16 = reference::fragment::<Half>(model, &c.params, &c.input);
            let g = to3(enc[0]);
            stress_results.push(StressResult {
                name: c.name,
                model,
                ref_linear_finite: rl.iter().all(|x| x.is_finite())
                    && re.iter().all(|x| (0.0..=1.0).contains(x)),
                gpu_linear_finite: lin[0][..3].iter().all(|x| x.is_finite()),
                gpu_linear: [lin[0][0], lin[0][1], lin[0][2]],
                gpu_encoded_in_range: g.iter().all(|x| (0.0..=1.0).contains(x)),
                diff_lsb: (0..3)
                    .map(|i| 255.0 * (g[i] - re[i]).abs())
                    .fold(0.0, f64::max),
                fp16_diff_lsb: (0..3).map(|i| 255.0 * (h16[i] - re[i]).abs()).fold(
                    0.0,
                    |a: f64, b| if b.is_nan() { f64::INFINITY } else { a.max(b) },
                ),
            });
        }
    }
    let mut guard_proof = Vec::new();
    // Guards: guarded against unguarded on the safe inputs, bit for bit.
    for (m, model) in Model::ALL.into_iter().enumerate() {
        let g = &out.probes[k];
        let u = &out.probes[k + 1];
        k += 2;
        let (st, _) = ErrorStats::of(g.iter().map(|x| to3(*x)).zip(u.iter().map(|x| to3(*x))));
        // Bit-identical floats, and identical 8-bit outputs (what is shown).
        let identical = g.iter().zip(u).filter(|(a, b)| a == b).count();
        let to8 = |x: &[f32; 4]| [0, 1, 2].map(|c| (x[c].clamp(0.0, 1.0) * 255.0).round() as u8);
        let same8 = g.iter().zip(u).filter(|(a, b)| to8(a) == to8(b)).count();
        rows.push(Row {
            comparison: format!("guards on vs off, {} safe inputs", safe[m].len()),
            model,
            stats: st,
        });
        guard_proof.push((model, safe[m].len(), identical, same8));
    }
    // 2. The head frame.
    if let Some(cap) = &out.head {
        let tex = HeadTextures::of(&head);
        let mask: Vec<bool> = cap.uv.iter().map(|v| v[3] > 0.5).collect();
        for (model, img) in &cap.images {
            // The reference shades either its own fetches (filter
            // emulation: maths and filtering together) or the GPU's filtered
            // samples (None: the maths alone).
            for (label, filter) in [
                (HEAD_GPU_TEXELS, None),
                (
                    HEAD_EXACT_BILINEAR,
                    Some(reference::Filter::Bilinear { weight_bits: None }),
                ),
                (
                    "head, 8-bit bilinear weights",
                    Some(reference::Filter::Bilinear {
                        weight_bits: Some(8),
                    }),
                ),
                (
                    "head, 8-bit integer bilinear",
                    Some(reference::Filter::BilinearUnorm8),
                ),
            ] {
                let mut err = vec![0.0; mask.len()];
                let mut pairs = Vec::new();
                let mut pairs16 = Vec::new();
                for i in 0..mask.len() {
                    if !mask[i] {
                        continue;
                    }
                    let uv = [cap.uv[i][0], cap.uv[i][1]];
                    let (light_ts, view_ts) = (to3(cap.light_ts[i]), to3(cap.view_ts[i]));
                    let fi = match filter {
                        Some(f) => tex.fetch(&params, uv, light_ts, view_ts, f),
                        None => cap.texels.inputs(i, light_ts, view_ts),
                    };
                    let r = reference::fragment::<f64>(*model, &params, &fi);
                    // What an exact renderer stores: the nearest 8-bit level.
                    let r8 = r.map(|c| (c * 255.0).round() / 255.0);
                    let g = [0, 1, 2].map(|c| img[i * 4 + c] as f64 / 255.0);
                    let e = (0..3)
                        .map(|c| 255.0 * (g[c] - r8[c]).abs())
                        .fold(0.0, f64::max);
                    err[i] = e;
                    pairs.push((g, r8));
                    if label == HEAD_EXACT_BILINEAR {
                        let h16 = reference::fragment::<Half>(*model, &params, &fi);
                        pairs16.push((h16.map(|c| (c * 255.0).round() / 255.0), r8));
                    }
                }
                let (st, _) = ErrorStats::of(pairs.into_iter());
                rows.push(Row {
                    comparison: label.to_string(),
                    model: *model,
                    stats: st,
                });
                if filter.is_none() {
                    write_image(
                        &a.out
                            .join(format!("heat_head_gpu_texels_{}.png", model.name())),
                        cap.width,
                        cap.height,
                        Rows::BottomUp,
                        &heat_map(cap.width, cap.height, &err, &mask),
                    )?;
                }
                if !pairs16.is_empty() {
                    let (st16, _) = ErrorStats::of(pairs16.into_iter());
                    rows.push(Row {
                        comparison: "fp16 reference, head".to_string(),
                        model: *model,
                        stats: st16,
                    });
                    write_image(
                        &a.out.join(format!("heat_head_{}.png", model.name())),
                        cap.width,
                        cap.height,
                        Rows::BottomUp,
                        &heat_map(cap.width, cap.height, &err, &mask),
                    )?;
                    write_image(
                        &a.out.join(format!("head_{}.png", model.name())),
                        cap.width,
                        cap.height,
                        Rows::BottomUp,
                        img,
                    )?;
                }
            }
        }
    }

    let mut tc = String::from("texture,max_levels,over_1_16_level_percent,whole_level_percent\n");
    if let Some(cap) = &out.head {
        let tex = HeadTextures::of(&head);
        for (name, max, over, whole) in texel_filter_error(&tex, &params, cap) {
            let _ = writeln!(tc, "{name},{max:.4},{over:.3},{whole:.3}");
        }
    }
    println!(
        "renderer: {} ({}), GLSL {} (probe and capture: GLSL {})",
        out.renderer,
        out.gl_version,
        out.dialect.name(),
        out.float_dialect.name()
    );
    print!("{}", table(&rows));
    let bad: Vec<&StressResult> = stress_results
        .iter()
        .filter(|s| !(s.ref_linear_finite && s.gpu_linear_finite && s.gpu_encoded_in_range))
        .collect();
    println!(
        "stress: {} cases x {} models, {} failing; worst GPU-reference {:.3} LSB",
        stress.len(),
        Model::ALL.len(),
        bad.len(),
        stress_results
            .iter()
            .map(|s| s.diff_lsb)
            .fold(0.0, f64::max)
    );
    for s in &bad {
        println!("  FAIL {} ({})", s.name, s.model.name());
    }
    let mut sc = String::from(
        "case,model,why,ref_finite_in_range,gpu_linear_finite,gpu_encoded_in_range,gpu_vs_ref_lsb,fp16_vs_ref_lsb,gpu_linear\n",
    );
    for (s, c) in stress_results.iter().zip(stress.iter().cycle()) {
        let _ = writeln!(
            sc,
            "\"{}\",{},\"{}\",{},{},{},{:.4},{:.4},\"{:?}\"",
            s.name,
            s.model.name(),
            c.why,
            s.ref_linear_finite,
            s.gpu_linear_finite,
            s.gpu_encoded_in_range,
            s.diff_lsb,
            s.fp16_diff_lsb,
            s.gpu_linear
        );
    }
    let write = |name: &str, text: &str| {
        std::fs::write(a.out.join(name), text).map_err(|e| format!("{}: {e}", a.out.display()))
    };
    write("summary.csv", &csv(&rows))?;
    write("stress.csv", &sc)?;
    write("worst_probe.csv", &worst)?;
    write("texels.csv", &tc)?;
    print!("GPU texel filter against exact bilinear (8-bit levels):\n{tc}");
    write(
        "renderer.txt",
        &format!(
            "{}\n{}\nGLSL {}\n",
            out.renderer,
            out.gl_version,
            out.dialect.name()
        ),
    )?;
    let mut gc = String::from("model,safe_inputs,float_identical,byte_identical\n");
    for (model, n, same, same8) in &guard_proof {
        println!(
            "guards ({}): {n} safe inputs, {same} bit-identical floats, {same8} identical 8-bit outputs",
            model.name()
        );
        let _ = writeln!(gc, "{},{n},{same},{same8}", model.name());
    }
    write("guards.csv", &gc)?;
    let failing_functions = match &out.functions {
        Some(Ok(f)) => functions::report(&function_cases, f, &a.out)?,
        Some(Err(e)) => return Err(format!("accuracy (functions): {e}")),
        None => 0,
    };
    match &out.diffusion {
        Some(Ok(d)) => {
            crate::tools::accuracy::diffusion::report(&diffusion, d, &a.out)?;
        }
        Some(Err(e)) => return Err(format!("accuracy (diffusion): {e}")),
        None => {}
    }
    println!("wrote {}", a.out.display());
    if failing_functions > 0 {
        return Err(format!(
            "accuracy: {failing_functions} of {} cases of the physical shader's functions failed \
             (functions.csv)",
            function_cases.len()
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn probe_inputs_cover_every_byte_and_the_key_cosines() {
        let inputs = probe_inputs(PROBE_INPUTS_QUICK);
        for c in 0..3 {
            let mut seen = [false; 256];
            for i in &inputs {
                seen[(i.dermal_texel[c] * 255.0).round() as usize] = true;
            }
            assert!(seen.iter().all(|&s| s));
        }
        let nol: Vec<f64> = inputs
            .iter()
            .step_by(2)
            .map(|i| {
                let l = i.light_ts;
                l[2] / (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt()
            })
            .collect();
        for c in [-1.0, 0.0, 1.0] {
            assert!(
                nol.iter().any(|&x| (x - c).abs() < 1e-6),
                "N.L = {c} missing"
            );
        }
    }

    #[test]
    fn out_dir_refuses_a_foreign_non_empty_folder() {
        let dir = std::env::temp_dir().join(format!("accuracy-out-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("user.txt"), "mine").unwrap();
        assert!(prepare_out_dir(&dir).is_err());
        assert!(!dir.join(MARKER_FILE).exists());
        std::fs::remove_file(dir.join("user.txt")).unwrap();
        prepare_out_dir(&dir).unwrap();
        std::fs::write(dir.join("summary.csv"), "old").unwrap();
        prepare_out_dir(&dir).unwrap(); // ours: accepted again
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn error_stats_of_identical_images_are_zero() {
        let px = [0.2, 0.4, 0.6];
        let (s, e) = ErrorStats::of([(px, px); 4].into_iter());
        assert_eq!(
            (s.max_lsb, s.rmse_lsb, s.over_1lsb, s.nonfinite),
            (0.0, 0.0, 0.0, 0)
        );
        assert!(s.psnr_db.is_infinite() && e == vec![0.0; 4]);
    }
}
