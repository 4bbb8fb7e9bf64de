//! Everything that touches the GPU. One module per shader program, each of
//! the same shape: its sources, `meta()`, and a `#[repr(C)] Uniforms` whose
//! fields follow the uniform layout order.

pub mod accuracy;
pub mod bench;
pub mod context;
pub mod diffusion;
pub mod frame;
pub mod glcheck;
pub mod hud;
pub mod marker;
pub mod physical;
pub mod post;
pub mod quad;
pub mod skin;
pub mod soak;
pub mod stage;
pub mod textures;
pub mod timer;
