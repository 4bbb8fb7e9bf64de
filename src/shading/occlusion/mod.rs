//! The brute-force diffusion reference's shadows (docs/DIFFUSION.md,
//! "Visibility"), two ways: rays cast against the head's triangles
//! (ray_cast.rs), which score the real-time depth map's resolution, filter
//! and bias too; and that depth map itself, mirrored on the CPU
//! (depth_map.rs), so that a comparison scores the diffusion alone. No GL.

pub mod depth_map;
pub mod ray_cast;

pub use depth_map::DepthMap;
pub use ray_cast::Occluders;
