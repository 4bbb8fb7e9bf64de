//! Small helpers every room may use and that know nothing of skin: the
//! clock and start-up phases, command-line argument reading, JSON in and out,
//! PNG writing and the row flip, sRGB and Schlick's Fresnel, and the
//! comparison of two 8-bit images.
//!
//! Nothing here uses another room of the sample. Several files are std-only
//! (colour, png) so build.rs can mount them too.

pub mod args;
pub mod clock;
pub mod colour;
pub mod compare;
pub mod json;
pub mod phases;
pub mod png;
pub mod rows;
