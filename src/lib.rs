//! Real-time skin rendering sample: the GLSL skin shader of Massimo Maj's paper
//! "Real-time skin shader in GLSL" on miniquad.
//!
//! Logic lives in plain modules that make no GL calls, so `cargo test` covers
//! them without a display; everything that touches the GPU is under [`gpu`].

pub mod accuracy;
pub mod assets;
pub mod bake;
pub mod bench;
pub mod camera;
pub mod chart;
pub mod cli;
pub mod clock;
pub mod controls;
pub mod curvature;
pub mod default_head;
pub mod diffusion;
pub mod diffusion_report;
pub mod font;
pub mod glsl;
pub mod head;
pub mod hud;
pub mod images;
pub mod layers;
pub mod light;
pub mod load;
pub mod mesh;
pub mod noise;
pub mod obj;
pub mod path;
pub mod plot;
pub mod preintegrated;
pub mod profile;
pub mod reference;
pub mod screenshot;
pub mod shading;
pub mod shadow;
pub mod soak;
pub mod startup;
pub mod stats;
pub mod tangents;
pub mod technique;
pub mod visibility;

pub mod gpu;
