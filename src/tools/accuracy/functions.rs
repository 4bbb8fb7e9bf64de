//! The functions of the physical shader (docs/ACCURACY.md, "Functions of
//! the physical shader"): D_Beckmann, transmittance and thickness_through
//! of shaders/skin_physical.glsl on chosen inputs, each against what the
//! CPU expects: the f64 maths, src/shading/profile.rs, and the depth map's
//! clear value src/gpu/frame.rs DEPTH_MAP_CLEAR. The cases sit where the
//! maths breaks: underflow, denormals, no surface. Plain Rust; the drawing
//! is src/tools/accuracy/functions_gpu.rs.

use std::fmt::Write as _;
use std::path::Path;

use crate::gpu::frame::DEPTH_MAP_CLEAR;
use crate::shading::profile;
use crate::tools::accuracy::functions_gpu::{Job, Outcome, Request};

/// skin_physical.glsl's KELEMEN_ROUGHNESS, the Beckmann m of the Kelemen
/// lobe; the CPU has no such lobe to own it (a test holds the two equal).
pub const KELEMEN_ROUGHNESS: f64 = 0.3;
/// skin_physical.glsl's EXP_UNDERFLOW: D_Beckmann is 0 where N.H² < 1 /
/// (1 + EXP_UNDERFLOW m²).
pub const EXP_UNDERFLOW: f64 = 87.0;
/// skin_physical.glsl's DEPTH_MAP_BIAS_MM: depth differences below it are
/// no tissue.
pub const DEPTH_MAP_BIAS_MM: f64 = 0.5;

/// The roughnesses D_Beckmann is probed at: the sample's own, a sharp and a
/// wide lobe (the wider, the nearer N.H = 0 the exponential underflows).
pub const BECKMANN_ROUGHNESSES: [f64; 3] = [KELEMEN_ROUGHNESS, 0.1, 1.0];
/// N.H: two denormals (below f32's smallest normal, 1.2e-38), tiny values
/// whose square flushes to 0, then the lobe, its peak, the terminator and
/// behind.
pub const BECKMANN_COSINES: [f64; 14] = [
    1e-44, 1e-38, 1e-30, 1e-20, 1e-10, 0.05, 0.1, 0.3, 0.5, 0.9, 0.99, 1.0, 0.0, -0.5,
];
/// Distances through tissue, mm: none, the profile's narrow and wide
/// Gaussians, past the widest, and far past anything (NO_TISSUE_MM).
pub const TRANSMITTANCE_DISTANCES_MM: [f64; 9] = [0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 1e4];
/// A point's distance to the light, mm: a close light, the sample's orbit,
/// and a far one.
pub const LIGHT_DISTANCES_MM: [f64; 3] = [250.0, 400.0, 5000.0];
/// The depth map's planes lie this far before and behind the point (mm),
/// as they lie about the head's bounding sphere.
pub const PLANES_FROM_POINT_MM: f64 = 100.0;
/// The tissue behind a real depth-map texel, mm (an ear's thickness).
pub const TISSUE_MM: f64 = 2.0;

// What every renderer must meet; each bound is far below the error a wrong
// formula makes (a guard missing gives NaN, exp(-d² / v) instead of
// exp(-d² / 2v) is 0.1 off at 2 mm, a clear value the shader does not read
// as empty passes all the light). tests/accuracy.rs holds llvmpipe to its
// own measured errors, at least 50x smaller.
/// D_Beckmann against the f64 maths, relative, where it is not 0: exp
/// turns its argument's rounding into a relative error of |x| ulp, up to
/// 87 x 6e-8 = 5e-6 before the guard cuts the lobe off.
pub const BECKMANN_RELATIVE: f64 = 1e-4;
/// transmittance against src/shading/profile.rs, absolute per channel.
pub const TRANSMITTANCE_ABSOLUTE: f64 = 1e-5;
/// The most light an empty depth-map texel may let through, per channel.
pub const EMPTY_TEXEL_MAX: f64 = 1e-6;
/// transmittance through a real texel's [`TISSUE_MM`] against
/// profile::transmittance, absolute per channel.
pub const THROUGH_ABSOLUTE: f64 = 1e-4;

/// A function of skin_physical.glsl, as shaders/probe_physical.frag's
/// u_function numbers them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Function {
    /// D_Beckmann(x, y): N.H, roughness.
    Beckmann,
    /// transmittance(x): mm.
    Transmittance,
    /// transmittance(thickness_through(x, y)): the texel's mm, the point's.
    ThicknessThrough,
}

impl Function {
    pub const ALL: [Function; 3] = [
        Function::Beckmann,
        Function::Transmittance,
        Function::ThicknessThrough,
    ];

    /// The value of u_function that selects it.
    pub fn selector(self) -> f32 {
        self as u8 as f32
    }

    pub fn name(self) -> &'static str {
        match self {
            Function::Beckmann => "D_Beckmann",
            Function::Transmittance => "transmittance",
            Function::ThicknessThrough => "transmittance(thickness_through)",
        }
    }

    /// The output channels it writes: D_Beckmann a scalar, the others rgb.
    fn channels(self) -> usize {
        match self {
            Function::Beckmann => 1,
            _ => 3,
        }
    }
}

/// What the CPU expects of one case's output; every channel must also be
/// finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Expect {
    /// Exactly 0.
    Zero,
    /// Within `bound` of `value`, relative.
    Relative { value: f64, bound: f64 },
    /// Each channel within `bound` of `value`.
    Absolute { value: [f64; 3], bound: f64 },
    /// Each channel at most `bound`.
    AtMost { bound: f64 },
}

impl Expect {
    /// The error's kind, for the summary and the CSV.
    pub fn kind(&self) -> &'static str {
        match self {
            Expect::Zero => "zero",
            Expect::Relative { .. } => "relative",
            Expect::Absolute { .. } => "absolute",
            Expect::AtMost { .. } => "at most",
        }
    }

    fn describe(&self) -> String {
        match self {
            Expect::Zero => "0".to_string(),
            Expect::Relative { value, .. } => format!("{value:e}"),
            Expect::Absolute { value, .. } => format!("{value:?}"),
            Expect::AtMost { bound } => format!("<= {bound:e}"),
        }
    }

    fn bound(&self) -> f64 {
        match *self {
            Expect::Zero => 0.0,
            Expect::Relative { bound, .. }
            | Expect::Absolute { bound, .. }
            | Expect::AtMost { bound } => bound,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    pub name: String,
    pub function: Function,
    /// The arguments as the data texture holds them.
    pub input: [f32; 4],
    pub expect: Expect,
}

/// Beckmann 1963's distribution as skin_physical.glsl normalises it,
/// exp(-tan² / m²) / (m² cos⁴), without the 1/π (the light colour is
/// irradiance over π), in f64.
pub fn beckmann(noh: f64, m: f64) -> f64 {
    let c2 = noh * noh;
    let tan2 = (1.0 - c2) / c2;
    (-tan2 / (m * m)).exp() / (m * m * c2 * c2)
}

/// Where D_Beckmann is 0: N.H <= 0, or its exponential underflows f32.
pub fn beckmann_is_zero(noh: f64, m: f64) -> bool {
    noh <= 0.0 || noh * noh * (1.0 + EXP_UNDERFLOW * m * m) < 1.0
}

/// Every case, in the order of functions.csv.
pub fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for m in BECKMANN_ROUGHNESSES {
        for noh in BECKMANN_COSINES {
            let input = [noh as f32, m as f32, 0.0, 0.0];
            let (x, y) = (input[0] as f64, input[1] as f64);
            let expect = if beckmann_is_zero(x, y) {
                Expect::Zero
            } else {
                Expect::Relative {
                    value: beckmann(x, y),
                    bound: BECKMANN_RELATIVE,
                }
            };
            out.push(Case {
                name: format!("m {m}, N.H {noh:e}"),
                function: Function::Beckmann,
                input,
                expect,
            });
        }
    }
    for d in TRANSMITTANCE_DISTANCES_MM {
        out.push(Case {
            name: format!("{d} mm"),
            function: Function::Transmittance,
            input: [d as f32, 0.0, 0.0, 0.0],
            expect: Expect::Absolute {
                value: profile::transmittance(d as f32 as f64),
                bound: TRANSMITTANCE_ABSOLUTE,
            },
        });
    }
    let planes = |z: f64| [z - PLANES_FROM_POINT_MM, z + PLANES_FROM_POINT_MM];
    for z in LIGHT_DISTANCES_MM {
        let [near, far] = planes(z);
        out.push(Case {
            name: format!("empty texel, point {z} mm from the light"),
            function: Function::ThicknessThrough,
            input: [DEPTH_MAP_CLEAR, z as f32, near as f32, far as f32],
            expect: Expect::AtMost {
                bound: EMPTY_TEXEL_MAX,
            },
        });
    }
    for z in LIGHT_DISTANCES_MM {
        let [near, far] = planes(z);
        let first = z - TISSUE_MM - DEPTH_MAP_BIAS_MM;
        out.push(Case {
            name: format!("{TISSUE_MM} mm of tissue, point {z} mm from the light"),
            function: Function::ThicknessThrough,
            input: [
                window_depth(first, near, far) as f32,
                z as f32,
                near as f32,
                far as f32,
            ],
            expect: Expect::Absolute {
                value: profile::transmittance(TISSUE_MM),
                bound: THROUGH_ABSOLUTE,
            },
        });
    }
    out
}

/// The window depth of a view depth `z` between the planes, in f64: what
/// the depth pass stores for a surface there (on the light's axis).
pub fn window_depth(z: f64, near: f64, far: f64) -> f64 {
    (far - near * far / z) / (far - near)
}

/// The GPU's passes: one per function, its cases' inputs in order.
pub fn request(cases: &[Case]) -> Request {
    let jobs = Function::ALL
        .into_iter()
        .map(|function| Job {
            function,
            inputs: cases
                .iter()
                .filter(|c| c.function == function)
                .map(|c| c.input)
                .collect(),
        })
        .collect();
    Request { jobs }
}

/// One case's verdict: its error in the expectation's kind, and whether it
/// passes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verdict {
    pub error: f64,
    pub pass: bool,
}

pub fn check(case: &Case, gpu: [f32; 4]) -> Verdict {
    let got: Vec<f64> = gpu[..case.function.channels()]
        .iter()
        .map(|&x| x as f64)
        .collect();
    if got.iter().any(|x| !x.is_finite()) {
        return Verdict {
            error: f64::INFINITY,
            pass: false,
        };
    }
    let worst = |f: &dyn Fn(usize, f64) -> f64| {
        got.iter()
            .enumerate()
            .map(|(c, &x)| f(c, x))
            .fold(0.0, f64::max)
    };
    let error = match case.expect {
        Expect::Zero | Expect::AtMost { .. } => worst(&|_, x| x.abs()),
        Expect::Relative { value, .. } => (got[0] - value).abs() / value.abs(),
        Expect::Absolute { value, .. } => worst(&|c, x| (x - value[c]).abs()),
    };
    let pass = match case.expect {
        Expect::Zero => error == 0.0,
        _ => error <= case.expect.bound(),
    };
    Verdict { error, pass }
}

/// Checks the GPU's outputs, writes `functions.csv` into `dir`, prints one
/// summary line (and one per failing case); returns how many failed.
pub fn report(cases: &[Case], out: &Outcome, dir: &Path) -> Result<usize, String> {
    let mut rows = Vec::with_capacity(cases.len());
    for (function, got) in Function::ALL.into_iter().zip(&out.outputs) {
        let of: Vec<&Case> = cases.iter().filter(|c| c.function == function).collect();
        if of.len() != got.len() {
            return Err(format!(
                "accuracy (functions): {} of {} outputs for {}",
                got.len(),
                of.len(),
                function.name()
            ));
        }
        for (c, g) in of.into_iter().zip(got) {
            rows.push((c, *g, check(c, *g)));
        }
    }
    if rows.len() != cases.len() {
        return Err("accuracy (functions): a function's pass is missing".into());
    }
    let mut csv = String::from("case,function,inputs,gpu,cpu,error_kind,error,bound,result\n");
    for (c, g, v) in &rows {
        let _ = writeln!(
            csv,
            "\"{}\",{},\"{:?}\",\"{:?}\",\"{}\",{},{:e},{:e},{}",
            c.name,
            c.function.name(),
            c.input,
            &g[..c.function.channels()],
            c.expect.describe(),
            c.expect.kind(),
            v.error,
            c.expect.bound(),
            if v.pass { "pass" } else { "fail" }
        );
    }
    std::fs::write(dir.join("functions.csv"), csv)
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    let failing = rows.iter().filter(|r| !r.2.pass).count();
    let mut worst = Vec::new();
    for function in Function::ALL {
        let mut kinds: Vec<(&str, f64)> = Vec::new();
        for (c, _, v) in rows.iter().filter(|r| r.0.function == function) {
            let kind = c.expect.kind();
            match kinds.iter_mut().find(|k| k.0 == kind) {
                Some(k) => k.1 = k.1.max(v.error),
                None => kinds.push((kind, v.error)),
            }
        }
        let kinds: Vec<String> = kinds.iter().map(|(k, e)| format!("{e:.1e} {k}")).collect();
        worst.push(format!("{} {}", function.name(), kinds.join(", ")));
    }
    println!(
        "functions: {} cases, {failing} failing; max error: {}",
        rows.len(),
        worst.join("; ")
    );
    for (c, g, _) in rows.iter().filter(|r| !r.2.pass) {
        println!(
            "  FAIL {} {}: GPU {:?}, CPU {}",
            c.function.name(),
            c.name,
            &g[..c.function.channels()],
            c.expect.describe()
        );
    }
    Ok(failing)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_constants_are_the_shaders() {
        let src = crate::shading::glsl::SKIN_PHYSICAL;
        for (name, value) in [
            ("KELEMEN_ROUGHNESS", KELEMEN_ROUGHNESS),
            ("EXP_UNDERFLOW", EXP_UNDERFLOW),
            ("DEPTH_MAP_BIAS_MM", DEPTH_MAP_BIAS_MM),
        ] {
            assert_eq!(
                crate::shading::glsl::float_constant(src, name),
                Some(value),
                "{name}"
            );
        }
    }

    #[test]
    fn every_case_is_there_and_none_sits_on_the_underflow_edge() {
        let c = cases();
        let beckmann = BECKMANN_ROUGHNESSES.len() * BECKMANN_COSINES.len();
        let through = 2 * LIGHT_DISTANCES_MM.len();
        assert_eq!(
            c.len(),
            beckmann + TRANSMITTANCE_DISTANCES_MM.len() + through
        );
        // f32 rounding cannot move a case across the threshold.
        for case in c.iter().filter(|c| c.function == Function::Beckmann) {
            let [x, m, _, _] = case.input.map(|v| v as f64);
            let t = x * x * (1.0 + EXP_UNDERFLOW * m * m);
            assert!(!(0.9..1.1).contains(&t), "{}: {t}", case.name);
        }
        // Both sides of the threshold are probed at every roughness.
        for m in BECKMANN_ROUGHNESSES {
            let of_m: Vec<&Case> = c
                .iter()
                .filter(|c| c.function == Function::Beckmann && c.input[1] == m as f32)
                .collect();
            assert!(of_m.iter().any(|c| c.expect == Expect::Zero));
            assert!(of_m.iter().any(|c| c.expect != Expect::Zero));
        }
    }

    #[test]
    fn a_real_texel_leaves_exactly_the_tissue() {
        for case in cases().iter().filter(|c| c.name.contains("of tissue")) {
            let [depth, z, near, far] = case.input.map(|v| v as f64);
            // The inverse of window_depth, as first_surface_mm computes it.
            let first = near * far / (far - depth * (far - near));
            let tissue = z - first - DEPTH_MAP_BIAS_MM;
            assert!((tissue - TISSUE_MM).abs() < 1e-3, "{}: {tissue}", case.name);
        }
        // The profile's red through 2 mm (docs/MODEL.md).
        assert!((profile::transmittance(2.0)[0] - 0.194).abs() < 1e-3);
    }

    #[test]
    fn checks_fail_on_nan_and_hold_zero_exactly() {
        let c = cases();
        let zero = c.iter().find(|c| c.expect == Expect::Zero).unwrap();
        assert!(check(zero, [0.0; 4]).pass);
        assert!(!check(zero, [1e-40, 0.0, 0.0, 1.0]).pass);
        assert!(!check(zero, [f32::NAN, 0.0, 0.0, 1.0]).pass);
        let empty = c.iter().find(|c| c.name.starts_with("empty")).unwrap();
        assert!(check(empty, [0.0, 0.0, 0.0, 1.0]).pass);
        assert!(!check(empty, [1.0, 1.0, 1.0, 1.0]).pass);
        let peak = c
            .iter()
            .find(|c| c.function == Function::Beckmann && c.input[0] == 1.0)
            .unwrap();
        let m = peak.input[1] as f64;
        assert!((beckmann(1.0, m) - 1.0 / (m * m)).abs() < 1e-12);
        assert!(check(peak, [(1.0 / (m * m)) as f32, 0.0, 0.0, 1.0]).pass);
    }
}
