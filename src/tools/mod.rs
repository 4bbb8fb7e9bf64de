//! The sub-commands: `accuracy` (the GPU against an f64 reference),
//! `bench` (run time against error), `soak` (a long run under faults),
//! `startup` (start-up phase by phase), `plot-profile` and `face-fit` (the
//! head's face against the average face; no GL).
//!
//! Each tool keeps its plain logic (arguments, inputs, statistics, reports)
//! apart from its GPU runner, a file named `gpu.rs` (or `*_gpu.rs`) beside
//! it: the only GL outside src/gpu. Tools may use every other room; nothing
//! uses a tool.

// The tools that open windows of their own or write files run on the
// desktop only; the web build needs only the start-up report.
#[cfg(not(target_arch = "wasm32"))]
pub mod accuracy;
#[cfg(not(target_arch = "wasm32"))]
pub mod bench;
#[cfg(not(target_arch = "wasm32"))]
pub mod face_fit;
#[cfg(not(target_arch = "wasm32"))]
pub mod plot;
#[cfg(not(target_arch = "wasm32"))]
pub mod soak;
pub mod startup;
