//! The shader programs, one module each, all of the same shape: the
//! sources (assembled by src/shading/glsl.rs from shaders/), the images it
//! samples, a uniform block declared once with [`uniform_block!`], and the
//! pipelines it draws with. What a frame does with them is
//! src/gpu/frame.rs.

pub mod hud;
pub mod marker;
pub mod physical;
pub mod post;
pub mod quad;
pub mod skin;
pub mod texture_space;

use miniquad::{RenderingBackend, ShaderId, ShaderMeta, ShaderSource};

use crate::shading::glsl::{self, Dialect, Stage};

/// A `#[repr(C)]` uniform block and the layout miniquad reads it with, from
/// one list: each field is `name: rust type = UniformType` (`[count]` for an
/// array), named as in the GLSL, or `name: Block = block` for a group of
/// uniforms that several programs declare alike (their GLSL names are the
/// group's fields). miniquad reads the bytes tightly packed in this order,
/// so the struct must have no padding: glam's `scalar-math` feature keeps
/// `Vec3` and `Mat4` unaligned, and each module's size test checks it.
macro_rules! uniform_block {
    (
        $(#[$attr:meta])*
        pub struct $name:ident {
            $($(#[$field_attr:meta])* $field:ident: $ty:ty = $kind:ident $([$count:expr])?,)*
        }
    ) => {
        $(#[$attr])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name {
            $($(#[$field_attr])* pub $field: $ty,)*
        }

        impl $name {
            /// The uniforms in declaration order, with their GLSL names.
            // One push per field, as the list reads; blocks extend.
            #[allow(clippy::vec_init_then_push)]
            pub fn layout() -> miniquad::UniformBlockLayout {
                let mut uniforms = Vec::new();
                $($crate::gpu::programs::uniform_block!(@add uniforms, $field, $ty, $kind $([$count])?);)*
                miniquad::UniformBlockLayout { uniforms }
            }

            /// The bytes miniquad reads for the layout; a test holds
            /// `size_of::<Self>()` to it.
            #[cfg(test)]
            pub fn declared_size() -> usize {
                $crate::gpu::programs::declared_size(&Self::layout())
            }
        }
    };
    (@add $u:ident, $field:ident, $ty:ty, block) => {
        $u.extend(<$ty>::layout().uniforms)
    };
    (@add $u:ident, $field:ident, $ty:ty, $kind:ident) => {
        $u.push(miniquad::UniformDesc::new(stringify!($field), miniquad::UniformType::$kind))
    };
    (@add $u:ident, $field:ident, $ty:ty, $kind:ident [$count:expr]) => {
        $u.push(
            miniquad::UniformDesc::new(stringify!($field), miniquad::UniformType::$kind)
                .array($count),
        )
    };
}
pub(crate) use uniform_block;

/// The bytes miniquad reads for `layout`: its uniforms' sizes added up,
/// with no padding.
#[cfg(test)]
pub fn declared_size(layout: &miniquad::UniformBlockLayout) -> usize {
    layout
        .uniforms
        .iter()
        .map(|u| u.uniform_type.size() * u.array_count)
        .sum()
}

/// Compiles a program with no #defines from its two sources in shaders/
/// (the HUD, the marker); errors name it as "`name` shader (GLSL ...)".
pub fn plain_shader(
    ctx: &mut dyn RenderingBackend,
    dialect: Dialect,
    name: &str,
    [vertex, fragment]: [&str; 2],
    meta: ShaderMeta,
) -> Result<ShaderId, String> {
    let vs = glsl::assemble(dialect, Stage::Vertex, &[], &[vertex]);
    let fs = glsl::assemble(dialect, Stage::Fragment, &[], &[fragment]);
    let label = format!("{name} shader (GLSL {})", dialect.name());
    shader(ctx, &label, &vs, &fs, meta)
}

/// Compiles one program; a driver's error becomes one line naming `label`
/// (the program and its GLSL dialect).
pub fn shader(
    ctx: &mut dyn RenderingBackend,
    label: &str,
    vertex: &str,
    fragment: &str,
    meta: ShaderMeta,
) -> Result<ShaderId, String> {
    ctx.new_shader(ShaderSource::Glsl { vertex, fragment }, meta)
        .map_err(|e| format!("{label}: {e:?}"))
}
