//! What the benchmark renders: the variants, each a way to draw the same
//! head on the same path, with the error each shortcut claims. Plain data.

use crate::gpu::programs::skin::Key;
use crate::shading::technique::{Look, Shadows, Specular, Technique};
use crate::shading::{Model, Terms};

/// How a variant draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Draw {
    /// A baseline program of src/shading/glsl.rs BASELINES, by index.
    Baseline(usize),
    /// A skin pipeline; `lod`: the decimated mesh.
    Skin { key: Key, lod: bool },
    /// The skin pipeline behind the bounding-sphere test: skipped when the
    /// head is outside the view.
    Culled { key: Key },
    /// Nothing moved: the frame skips its draw (src/gpu/stage.rs).
    Idle,
    /// A look beyond the paper, drawn as the app draws it
    /// (src/gpu/frame.rs: every pass, float targets and tone mapping
    /// included). Its error is against the brute-force diffusion reference
    /// of the same pose (src/shading/diffusion.rs), not against the paper's path.
    Frame { look: Look, technique: Technique },
}

/// Which camera the variant sees the path from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pose {
    /// The fixed path (src/scene/path.rs) from the default camera.
    Path,
    /// The same path from FAR_DISTANCE_MM, where the head is small.
    Far,
    /// The camera turned away, the head outside the view.
    Away,
    /// The path's camera with the light held where the path starts: what
    /// texture-space diffusion does not redraw.
    CameraOnly,
}

/// The far camera: the head is about 40 pixels in radius at 720 high.
pub const FAR_DISTANCE_MM: f32 = 2900.0;
/// Away: the camera looks at a point this far to the head's side.
pub const AWAY_TARGET_MM: f32 = 2500.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variant {
    pub name: &'static str,
    pub draw: Draw,
    pub pose: Pose,
    pub terms: Terms,
    /// The RMSE this shortcut promises against the exact path, in LSB
    /// (tests/shortcuts.rs holds it to that); None for baselines and terms
    /// switched off on purpose.
    pub claim_rmse_lsb: Option<f64>,
    pub what: &'static str,
}

const fn skin(
    name: &'static str,
    model: Model,
    permutation: &'static str,
    claim: Option<f64>,
    what: &'static str,
) -> Variant {
    Variant {
        name,
        draw: Draw::Skin {
            key: Key::new(model, permutation),
            lod: false,
        },
        pose: Pose::Path,
        terms: Terms::ALL_ON,
        claim_rmse_lsb: claim,
        what,
    }
}

const fn term_off(name: &'static str, terms: Terms, what: &'static str) -> Variant {
    Variant {
        terms,
        ..skin(name, Model::Paper, "full", None, what)
    }
}

const ON: Terms = Terms::ALL_ON;
const PAPER: Key = Key::new(Model::Paper, "full");

/// The reference every error is measured against: the paper's exact path.
pub const REFERENCE: &str = "paper";
/// The floor every cost is a ratio to.
pub const FLOOR: &str = "unlit";

pub const ALL: &[Variant] = &[
    Variant {
        name: "flat",
        draw: Draw::Baseline(0),
        pose: Pose::Path,
        terms: ON,
        claim_rmse_lsb: None,
        what: "baseline: one flat colour",
    },
    Variant {
        name: "unlit",
        draw: Draw::Baseline(1),
        pose: Pose::Path,
        terms: ON,
        claim_rmse_lsb: None,
        what: "baseline (the floor): the colour map, one fetch",
    },
    Variant {
        name: "blinn",
        draw: Draw::Baseline(2),
        pose: Pose::Path,
        terms: ON,
        claim_rmse_lsb: None,
        what: "baseline: colour + normal map, Blinn-Phong",
    },
    skin(
        "paper",
        Model::Paper,
        "full",
        Some(0.0),
        "the paper's shader as written",
    ),
    skin(
        "corrected",
        Model::Corrected,
        "full",
        None,
        "the corrected model",
    ),
    term_off(
        "paper-no-ambient",
        Terms {
            ambient: false,
            ..ON
        },
        "term off: ambient (uniform)",
    ),
    term_off(
        "paper-no-diffuse",
        Terms {
            diffuse: false,
            ..ON
        },
        "term off: diffuse (uniform)",
    ),
    term_off(
        "paper-no-specular",
        Terms {
            specular: false,
            ..ON
        },
        "term off: specular (uniform)",
    ),
    term_off(
        "paper-no-noise",
        Terms { noise: false, ..ON },
        "term off: noise (uniform)",
    ),
    skin(
        "perm-no-normal-map",
        Model::Paper,
        "no-normal-map",
        None,
        "compiled out: normal map (a head without one)",
    ),
    Variant {
        terms: Terms { noise: false, ..ON },
        ..skin(
            "perm-no-noise",
            Model::Paper,
            "no-noise",
            None,
            "compiled out: noise texture (vs paper-no-noise: 0)",
        )
    },
    Variant {
        terms: Terms {
            ambient: false,
            ..ON
        },
        ..skin(
            "perm-no-ambient",
            Model::Paper,
            "no-ambient",
            None,
            "compiled out: ambient (vs paper-no-ambient: 0)",
        )
    },
    skin(
        "perm-light-fixed",
        Model::Paper,
        "light-fixed",
        Some(0.05),
        "compiled in: white light",
    ),
    skin(
        "early-out",
        Model::Paper,
        "early-out",
        Some(0.05),
        "specular skipped where N.L <= 0 (the app's default)",
    ),
    skin(
        "baked-linear8",
        Model::Paper,
        "baked-linear8",
        None,
        "baked layers stored 8-bit linear",
    ),
    skin(
        "fast",
        Model::Paper,
        "fast",
        Some(1.0),
        "baked layers (sqrt storage), early outs: the fast paper path",
    ),
    Variant {
        draw: Draw::Skin {
            key: Key {
                cull_back: false,
                ..PAPER
            },
            lod: false,
        },
        ..skin(
            "no-backface-cull",
            Model::Paper,
            "full",
            Some(0.5),
            "back faces drawn (what culling saves)",
        )
    },
    Variant {
        pose: Pose::Far,
        ..skin(
            "far",
            Model::Paper,
            "full",
            Some(0.0),
            "far camera, full mesh",
        )
    },
    Variant {
        pose: Pose::Far,
        draw: Draw::Skin {
            key: PAPER,
            lod: true,
        },
        ..skin(
            "far-lod",
            Model::Paper,
            "full",
            Some(4.0),
            "far camera, decimated mesh",
        )
    },
    Variant {
        pose: Pose::Away,
        ..skin(
            "away-drawn",
            Model::Paper,
            "full",
            None,
            "head outside the view, drawn",
        )
    },
    Variant {
        pose: Pose::Away,
        draw: Draw::Culled { key: PAPER },
        ..skin(
            "away-culled",
            Model::Paper,
            "full",
            Some(0.0),
            "head outside the view, skipped",
        )
    },
    Variant {
        draw: Draw::Idle,
        ..skin("idle", Model::Paper, "full", None, "nothing moved: no draw")
    },
    frame(
        "preintegrated",
        Look::PreIntegrated,
        TECHNIQUE,
        "Penner's lookup; error vs the diffusion reference",
    ),
    frame(
        "preintegrated-no-shadows",
        Look::PreIntegrated,
        Technique {
            shadows: Shadows::Off,
            ..TECHNIQUE
        },
        "preintegrated without shadows: what its depth map and filter cost",
    ),
    Variant {
        pose: Pose::CameraOnly,
        ..frame(
            "preintegrated-camera-only",
            Look::PreIntegrated,
            TECHNIQUE,
            "preintegrated with the light still: the depth map kept",
        )
    },
    frame(
        "kelemen",
        Look::PreIntegrated,
        Technique {
            specular: Specular::Kelemen,
            ..TECHNIQUE
        },
        "preintegrated with the Kelemen lobe; error vs the diffusion reference",
    ),
    frame(
        "translucent",
        Look::PreIntegrated,
        Technique {
            translucency: true,
            ..TECHNIQUE
        },
        "preintegrated with translucency (a loaded head: the light's depth map); \
         its error includes the transmitted light the reference does not model",
    ),
    frame(
        "sss-11",
        Look::ScreenSpace,
        Technique {
            sss_samples: 11,
            ..TECHNIQUE
        },
        "screen-space scattering, 11 taps; error vs the diffusion reference",
    ),
    frame(
        "sss-17",
        Look::ScreenSpace,
        Technique {
            sss_samples: 17,
            ..TECHNIQUE
        },
        "screen-space scattering, 17 taps; error vs the diffusion reference",
    ),
    frame(
        "sss-25",
        Look::ScreenSpace,
        Technique {
            sss_samples: 25,
            ..TECHNIQUE
        },
        "screen-space scattering, 25 taps; error vs the diffusion reference",
    ),
    frame(
        "sss-17-hdr",
        Look::ScreenSpace,
        Technique {
            sss_samples: 17,
            hdr: true,
            ..TECHNIQUE
        },
        "sss 17 with HDR (ACES in the head pass); error vs the reference, tone mapped",
    ),
    frame(
        "tsd",
        Look::TextureSpace,
        TECHNIQUE,
        "texture-space diffusion (256² UV target); error vs the diffusion reference",
    ),
    Variant {
        pose: Pose::CameraOnly,
        ..frame(
            "tsd-camera-only",
            Look::TextureSpace,
            TECHNIQUE,
            "tsd with the light still: the UV diffusion kept from frame to frame",
        )
    },
    frame(
        "tsd-full",
        Look::TextureSpace,
        FULL,
        "the full tier: tsd + shadows + HDR (ACES) + translucency",
    ),
    Variant {
        pose: Pose::CameraOnly,
        ..frame(
            "tsd-full-camera-only",
            Look::TextureSpace,
            FULL,
            "the full tier with the light still: UV maps and depth map kept",
        )
    },
    frame(
        "sss-full",
        Look::ScreenSpace,
        FULL,
        "the full tier: sss 17 + shadows + HDR (ACES) + translucency",
    ),
];

/// The full tier: every part of a look beyond the paper on at once. Its
/// error includes the transmitted light the reference does not model.
const FULL: Technique = Technique {
    translucency: true,
    hdr: true,
    ..TECHNIQUE
};

/// The settings of the looks beyond the paper in the benchmark: the app's
/// defaults less translucency, which the diffusion reference does not model
/// (the default light never sits behind the ears long enough to matter).
const TECHNIQUE: Technique = Technique {
    specular: Specular::BlinnPhong,
    shadows: Shadows::Diffusion,
    translucency: false,
    hdr: false,
    aces: true,
    exposure_ev: crate::shading::technique::DEFAULT_EXPOSURE_EV,
    light_intensity: 1.0,
    // 17, so that the `*-full` and HDR rows compare with `sss-17`.
    sss_samples: 17,
    exact: false,
};

const fn frame(
    name: &'static str,
    look: Look,
    technique: Technique,
    what: &'static str,
) -> Variant {
    Variant {
        draw: Draw::Frame { look, technique },
        ..skin(name, Model::Paper, "full", None, what)
    }
}

/// The skin pipelines the variants need, without repeats.
pub fn keys(variants: &[Variant]) -> Vec<Key> {
    let mut out: Vec<Key> = vec![PAPER];
    for v in variants {
        if let Draw::Skin { key, .. } | Draw::Culled { key } = v.draw {
            if !out.contains(&key) {
                out.push(key);
            }
        }
    }
    out
}

/// The variants named in `list` (comma-separated), always with the floor and
/// the reference; all when `list` is None.
pub fn select(list: Option<&str>) -> Result<Vec<Variant>, String> {
    let Some(list) = list else {
        return Ok(ALL.to_vec());
    };
    let mut names: Vec<&str> = vec![FLOOR, REFERENCE];
    for n in list.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        if !ALL.iter().any(|v| v.name == n) {
            let known: Vec<&str> = ALL.iter().map(|v| v.name).collect();
            return Err(format!(
                "--variants: unknown variant '{n}' (one of {})",
                known.join(", ")
            ));
        }
        if !names.contains(&n) {
            names.push(n);
        }
    }
    Ok(ALL
        .iter()
        .filter(|v| names.contains(&v.name))
        .copied()
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_the_floor_and_reference_exist() {
        for (i, v) in ALL.iter().enumerate() {
            assert!(ALL[i + 1..].iter().all(|w| w.name != v.name), "{}", v.name);
        }
        assert!(ALL.iter().any(|v| v.name == FLOOR));
        assert!(ALL.iter().any(|v| v.name == REFERENCE));
    }

    #[test]
    fn selection_keeps_the_floor_and_reference() {
        let v = select(Some("fast")).unwrap();
        let names: Vec<_> = v.iter().map(|v| v.name).collect();
        assert_eq!(names, vec!["unlit", "paper", "fast"]);
        assert!(select(Some("bogus")).unwrap_err().contains("bogus"));
    }
}
