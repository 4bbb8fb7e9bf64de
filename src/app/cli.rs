//! Command-line options. Every mistake is one line naming the option and
//! what was wrong, never a panic.

use std::path::PathBuf;

use crate::assets::load::{FlipV, HeadFiles};
use crate::assets::mesh::fit::{self, Scale};
use crate::shading::glsl::Dialect;
use crate::shading::technique::{self, Diffusion, Look, Shadows, Specular, Technique};
use crate::shading::{Model, Terms};
use crate::util::args::Args;

pub const USAGE: &str = "\
skin-sample: real-time skin rendering (Maj, \"Real-time skin shader in GLSL\")

usage: skin-sample [OPTIONS]
       skin-sample accuracy [--help]   GPU against the CPU reference
       skin-sample bench [--help]      run time against error, every variant
       skin-sample soak [--help]       a long run: memory, GL errors, drift
       skin-sample startup [--help]    start-up time, phase by phase
       skin-sample plot-profile FILE.png  the diffusion profile and kernels
       skin-sample face-fit [FILE.obj]  the head's face against the average face

  --head FILE            a head to show instead of the built-in one: OBJ,
                         or glTF 2.0 (.glb, or .gltf with its buffers)
  --albedo FILE          its colour map (PNG or JPEG); default: the file's
  --normal FILE          its tangent-space normal map; default: the file's
  --units mm|cm|m|in     the head file's units (default: its skull breadth
                         is set to an adult's 150 mm)
  --scale F              or: millimetres per file unit
  --flip-v auto|yes|no   turn the head's texture v upside down (auto: a
                         glTF head with --albedo/--normal whose UVs put
                         the crown at the bottom of the image)
  --epidermal FILE       a painted epidermal layer (default: derived)
  --subdermal FILE       a painted sub-dermal layer (default: derived)
  --thickness FILE       its thickness map (R, 255 = 40 mm) for translucency
  --real-size            keep the --head file's size and place, read as mm
                         (as --units mm, without centring: for an export
                         of the built-in head)
  --model NAME           paper | corrected | preintegrated | sss | tsd
                         (default paper); the last three diffuse the light
                         under the skin (docs/MODEL.md, \"Beyond the paper\")
  --exact                the paper's look through its exact shader (default:
                         the fast path, layers baked at load, within 1 LSB)
  --specular NAME        blinn | kelemen: the lobe of preintegrated and sss
  --no-translucency      no light through ears and nostrils
  --shadows WHERE        off | diffusion | always: the light's shadows in
                         the looks that diffuse (default), also in
                         corrected, or nowhere
  --hdr                  linear light, exposure and tone mapping (ACES)
  --tone-map CURVE       with --hdr: aces (default) or clamp to [0, 1]
  --exposure EV          with --hdr: stops of exposure (default 0)
  --light-intensity X    light colour times X (default 1; HDR lets it pass 1)
  --sss-samples N        the sss blur's taps: 11, 17 or 25 (default 11)
  --terms LIST           terms on, any of a,d,s,n (ambient, diffuse,
                         specular, noise); default adsn
  --frames N             render N frames on the fixed path, print a JSON
                         summary of the frame times, exit
  --still                with --frames: hold the start pose
  --hold-light           with --frames: the camera on the path, the light
                         held at its start (what tsd and the depth map keep)
  --screenshot FILE.png  with --frames: write the last frame (never
                         overwrites a file)
  --size WxH             window and screenshot size (default 1280x720)
  --camera YAW,PITCH,DIST  start camera, radians and millimetres
  --light AZ,EL,DIST     start light, radians and millimetres
  --glsl 100|300es|330   force a GLSL dialect (default: from the context)
  --no-hud               start with the HUD hidden
  --vsync                wait for the display (default off: measure)
  --startup-report       with --frames: one stderr line of start-up phases
  --write-layers FILE.png  write the head's dermal, epidermal and sub-dermal
                         layers side by side, then exit (no window)
  --write-head DIR       write the built-in head as OBJ, MTL and PNGs into a
                         new or empty folder, then exit (no window)
  -h, --help             this text
";

pub const DEFAULT_WIDTH: u32 = 1280;
pub const DEFAULT_HEIGHT: u32 = 720;
/// Larger than any display or render target the sample needs, small enough
/// that a typo cannot ask for gigabytes.
pub const MAX_SIZE_PX: u32 = 8192;

#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// The head and its texture files; none: the built-in head.
    pub files: HeadFiles,
    pub model: Model,
    pub diffusion: Diffusion,
    pub technique: Technique,
    pub terms: Terms,
    pub frames: Option<u64>,
    pub still: bool,
    pub hold_light: bool,
    pub screenshot: Option<PathBuf>,
    pub width: u32,
    pub height: u32,
    pub camera: Option<[f32; 3]>,
    pub light: Option<[f32; 3]>,
    pub glsl: Option<Dialect>,
    pub hud: bool,
    pub vsync: bool,
    pub write_layers: Option<PathBuf>,
    pub write_head: Option<PathBuf>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            files: HeadFiles::default(),
            model: Model::Paper,
            diffusion: Diffusion::None,
            technique: Technique::default(),
            terms: Terms::ALL_ON,
            frames: None,
            still: false,
            hold_light: false,
            screenshot: None,
            width: DEFAULT_WIDTH,
            height: DEFAULT_HEIGHT,
            camera: None,
            light: None,
            glsl: None,
            hud: true,
            vsync: false,
            write_layers: None,
            write_head: None,
        }
    }
}

/// What the command line asks for. The subcommands parse their own
/// arguments (src/tools/accuracy/mod.rs, src/tools/bench/mod.rs, src/tools/soak/mod.rs, src/tools/plot.rs,
/// src/tools/face_fit/mod.rs).
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    Run(Box<Options>),
    Help,
    Accuracy(Vec<String>),
    Bench(Vec<String>),
    Soak(Vec<String>),
    PlotProfile(Vec<String>),
    FaceFit(Vec<String>),
}

pub fn parse<I: IntoIterator<Item = String>>(args: I) -> Result<Command, String> {
    let mut it = args.into_iter().peekable();
    match it.peek().map(String::as_str) {
        Some("accuracy") => return Ok(Command::Accuracy(it.skip(1).collect())),
        Some("bench") => return Ok(Command::Bench(it.skip(1).collect())),
        Some("soak") => return Ok(Command::Soak(it.skip(1).collect())),
        Some("plot-profile") => return Ok(Command::PlotProfile(it.skip(1).collect())),
        Some("face-fit") => return Ok(Command::FaceFit(it.skip(1).collect())),
        _ => {}
    }
    let mut o = Options::default();
    let mut a = Args::new("", it.collect());
    while let Some(arg) = a.next_option() {
        let name = arg.as_str();
        match name {
            "-h" | "--help" => return Ok(Command::Help),
            "--head" => o.files.head = Some(a.path(name)?),
            "--albedo" => o.files.albedo = Some(a.path(name)?),
            "--normal" => o.files.normal = Some(a.path(name)?),
            "--epidermal" => o.files.epidermal = Some(a.path(name)?),
            "--subdermal" => o.files.subdermal = Some(a.path(name)?),
            "--thickness" => o.files.thickness = Some(a.path(name)?),
            "--units" | "--scale" | "--real-size"
                if o.files.scale != Scale::ByHead || o.files.real_size =>
            {
                return Err(a.error(name, "give one of --units, --scale and --real-size, once"));
            }
            "--real-size" => o.files.real_size = true,
            "--units" => {
                let v = a.value(name)?;
                o.files.scale = Scale::units(&v)
                    .ok_or_else(|| a.error(name, format!("expected mm, cm, m or in, got '{v}'")))?;
            }
            "--scale" => {
                let (lo, hi) = fit::SCALE_RANGE;
                let mm = a.number(name, lo, hi)?;
                o.files.scale = Scale::MmPerUnit {
                    mm: mm as f32,
                    said: format!("--scale {mm}"),
                };
            }
            "--flip-v" => {
                let v = a.value(name)?;
                o.files.flip_v = FlipV::parse(&v).ok_or_else(|| {
                    a.error(name, format!("expected {}, got '{v}'", FlipV::NAMES))
                })?;
            }
            "--model" => {
                let v = a.value(name)?;
                let look = Look::parse(&v).ok_or_else(|| {
                    a.error(name, format!("unknown model '{v}' ({})", Look::NAMES))
                })?;
                (o.model, o.diffusion) = look.split();
            }
            "--specular" => {
                o.technique.specular = match a.value(name)?.as_str() {
                    "blinn" => Specular::BlinnPhong,
                    "kelemen" => Specular::Kelemen,
                    v => return Err(a.error(name, format!("expected blinn or kelemen, got '{v}'"))),
                }
            }
            "--no-translucency" => o.technique.translucency = false,
            "--shadows" => {
                let v = a.value(name)?;
                o.technique.shadows = Shadows::parse(&v).ok_or_else(|| {
                    a.error(
                        name,
                        format!("expected one of {}, got '{v}'", Shadows::NAMES),
                    )
                })?;
            }
            "--hdr" => o.technique.hdr = true,
            "--exact" => o.technique.exact = true,
            "--tone-map" => {
                let v = a.value(name)?;
                o.technique.aces = match v.as_str() {
                    "aces" => true,
                    "clamp" => false,
                    _ => return Err(a.error(name, format!("expected aces or clamp, got '{v}'"))),
                };
            }
            "--exposure" => {
                let r = technique::EXPOSURE_RANGE_EV as f64;
                o.technique.exposure_ev = a.number(name, -r, r)? as f32;
            }
            "--light-intensity" => {
                let (lo, hi) = technique::LIGHT_INTENSITY_RANGE;
                o.technique.light_intensity = a.number(name, lo as f64, hi as f64)? as f32;
            }
            "--sss-samples" => {
                let v = a.value(name)?;
                o.technique.sss_samples = v
                    .parse()
                    .ok()
                    .filter(|n| technique::SSS_SAMPLE_COUNTS.contains(n))
                    .ok_or_else(|| a.error(name, format!("expected 11, 17 or 25, got '{v}'")))?;
            }
            "--terms" => o.terms = parse_terms(&a.value(name)?)?,
            "--frames" => o.frames = Some(a.count(name, 1..=u64::MAX)?),
            "--still" => o.still = true,
            "--hold-light" => o.hold_light = true,
            "--screenshot" => o.screenshot = Some(a.path(name)?),
            "--size" => (o.width, o.height) = a.size(name, MAX_SIZE_PX)?,
            "--camera" => o.camera = Some(a.triple(name)?),
            "--light" => o.light = Some(a.triple(name)?),
            "--glsl" => {
                let v = a.value(name)?;
                o.glsl = Some(Dialect::parse(&v).ok_or_else(|| {
                    a.error(name, format!("expected 100, 300es or 330, got '{v}'"))
                })?);
            }
            "--no-hud" => o.hud = false,
            "--vsync" => o.vsync = true,
            "--write-layers" => o.write_layers = Some(a.path(name)?),
            "--write-head" => o.write_head = Some(a.path(name)?),
            other => return Err(a.unknown(other)),
        }
    }
    if o.screenshot.is_some() && o.frames.is_none() {
        return Err("--screenshot: needs --frames N (the last frame is written)".into());
    }
    if o.write_head.is_some() && o.files.head.is_some() {
        return Err("--write-head: writes the built-in head (leave out --head)".into());
    }
    if o.files.head.is_none() {
        for (name, v) in [
            ("--albedo", o.files.albedo.is_some()),
            ("--normal", o.files.normal.is_some()),
            ("--thickness", o.files.thickness.is_some()),
            ("--units or --scale", o.files.scale != Scale::ByHead),
            ("--flip-v", o.files.flip_v != FlipV::Auto),
            ("--real-size", o.files.real_size),
        ] {
            if v {
                return Err(format!(
                    "{name}: needs --head (the built-in head has its own)"
                ));
            }
        }
    }
    Ok(Command::Run(Box::new(o)))
}

fn parse_terms(v: &str) -> Result<Terms, String> {
    if let Some(bad) = v.chars().find(|c| !"adsn".contains(*c)) {
        return Err(format!("--terms: unknown term '{bad}' (any of a, d, s, n)"));
    }
    Ok(Terms {
        ambient: v.contains('a'),
        diffuse: v.contains('d'),
        specular: v.contains('s'),
        noise: v.contains('n'),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(args: &[&str]) -> Result<Options, String> {
        match parse(args.iter().map(|s| s.to_string()))? {
            Command::Run(o) => Ok(*o),
            other => Err(format!("{other:?}")),
        }
    }

    #[test]
    fn defaults_and_values() {
        assert_eq!(run(&[]).unwrap(), Options::default());
        let o = run(&[
            "--frames",
            "3",
            "--screenshot",
            "a.png",
            "--size",
            "64x32",
            "--model",
            "corrected",
            "--terms",
            "as",
            "--camera",
            "0,0.1,500",
            "--glsl",
            "300es",
        ])
        .unwrap();
        assert_eq!((o.frames, o.width, o.height), (Some(3), 64, 32));
        assert_eq!(o.model, Model::Corrected);
        assert!(o.terms.ambient && o.terms.specular && !o.terms.diffuse && !o.terms.noise);
        assert_eq!(o.camera, Some([0.0, 0.1, 500.0]));
        assert_eq!(o.glsl, Some(Dialect::Es300));
        let o = run(&[
            "--model",
            "sss",
            "--hdr",
            "--specular",
            "kelemen",
            "--sss-samples",
            "25",
        ]);
        let o = o.unwrap();
        assert_eq!(
            (o.model, o.diffusion),
            (Model::Corrected, Diffusion::ScreenSpace)
        );
        assert!(o.technique.hdr && o.technique.specular == Specular::Kelemen);
        assert_eq!(o.technique.sss_samples, 25);
    }

    #[test]
    fn units_scale_and_flip_reach_the_head_files() {
        let o = run(&["--head", "h.glb", "--units", "cm", "--flip-v", "yes"]).unwrap();
        assert_eq!(o.files.scale, Scale::units("cm").unwrap());
        assert_eq!(o.files.flip_v, FlipV::Yes);
        let o = run(&["--head", "h.obj", "--scale", "2.5"]).unwrap();
        assert_eq!(
            o.files.scale,
            Scale::MmPerUnit {
                mm: 2.5,
                said: "--scale 2.5".into()
            }
        );
    }

    #[test]
    fn mistakes_are_one_line_naming_the_option() {
        for (args, needle) in [
            (&["--size", "0x10"][..], "--size"),
            (&["--size", "axb"], "--size"),
            (&["--frames", "-1"], "--frames"),
            (&["--frames", "0"], "--frames"),
            (&["--frames"], "missing value"),
            (&["--model", "pbr"], "--model"),
            (&["--specular", "ggx"], "--specular"),
            (&["--exposure", "99"], "--exposure"),
            (&["--light-intensity", "-1"], "--light-intensity"),
            (&["--sss-samples", "12"], "--sss-samples"),
            (&["--terms", "x"], "--terms"),
            (&["--camera", "1,2"], "--camera"),
            (&["--light", "1,NaN,3"], "--light"),
            (&["--screenshot", "a.png"], "--frames"),
            (&["--albedo", "a.png"], "--head"),
            (&["--real-size"], "--head"),
            (&["--write-head", "d", "--head", "a.obj"], "--write-head"),
            (&["--units", "cm"], "--head"),
            (&["--head", "a.obj", "--units", "ft"], "--units"),
            (&["--head", "a.obj", "--scale", "0"], "--scale"),
            (
                &["--head", "a.obj", "--units", "cm", "--scale", "10"],
                "one of --units, --scale and --real-size",
            ),
            (
                &["--head", "a.obj", "--units", "mm", "--real-size"],
                "--real-size: give one of",
            ),
            (&["--head", "a.obj", "--flip-v", "maybe"], "--flip-v"),
            (&["--bogus"], "--bogus"),
        ] {
            let e = run(args).unwrap_err();
            assert!(e.contains(needle) && !e.contains('\n'), "{args:?}: {e}");
        }
    }
}
