//! The ray-casting shader's two uniforms, each defined once here and checked member by
//! member against its WGSL struct through naga (the tests below): [`FrameUniform`], the
//! camera and the levels' steps in the shader's `real` (f64 or f32), and [`Params`], the
//! 32-bit parameters of the frame's optics and options.
//!
//! `FrameUniform` is written in f64 and, where the shader's `real` is f32, narrowed
//! member by member: every member is a group of four reals (a `vec3<real>` and the
//! scalar in its fourth slot, as WGSL lays them out for both widths), so the f32
//! uniform is the f64 one with each real at half the offset.

use amray::camera::Frame;
use amray::partition::Partition;
use amray::render::RenderOptions;

use crate::layout::MAX_LEVELS;

/// One level's cell size and ray step (`Level` in the shader).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct LevelReals {
    pub dx: [f64; 3],
    /// `step × min(dx)`, exactly the CPU's step expression.
    pub step: f64,
}

/// The per-frame reals (`Frame` in the shader): the camera's frame, the domain, and per
/// level its cell size and step.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct FrameUniform {
    pub position: [f64; 3],
    pub half_width: f64,
    pub right: [f64; 3],
    pub half_height: f64,
    pub up: [f64; 3],
    pub width: f64,
    pub forward: [f64; 3],
    pub height: f64,
    pub domain_lo: [f64; 3],
    pub pad0: f64,
    pub domain_hi: [f64; 3],
    pub pad1: f64,
    pub levels: [LevelReals; MAX_LEVELS],
}

const _: () = assert!(std::mem::size_of::<FrameUniform>() == (6 + MAX_LEVELS) * 32);

/// Bytes of the larger uniform binding (the frame's reals in f64).
pub(crate) const UNIFORM_BYTES: u64 = std::mem::size_of::<FrameUniform>() as u64;

impl FrameUniform {
    /// The reals of a `width` x `height` frame of `part` seen through `frame`, stepped
    /// as `opts` says.
    pub fn new(
        frame: &Frame,
        width: u32,
        height: u32,
        part: &Partition,
        opts: &RenderOptions,
    ) -> Self {
        let (half_width, half_height) = frame.half_extent();
        let (domain_lo, domain_hi) = part.domain_bounds();
        let mut levels = [LevelReals::default(); MAX_LEVELS];
        // `Layout::new` refused hierarchies of more levels than the uniform holds.
        for (level, dx) in levels.iter_mut().zip(part.level_dx()) {
            *level = LevelReals {
                dx: *dx,
                step: opts.step * dx[0].min(dx[1]).min(dx[2]),
            };
        }
        FrameUniform {
            position: frame.position(),
            half_width,
            right: frame.right(),
            half_height,
            up: frame.up(),
            width: width as f64,
            forward: frame.forward(),
            height: height as f64,
            domain_lo,
            pad0: 0.0,
            domain_hi,
            pad1: 0.0,
            levels,
        }
    }

    /// Its bytes as the shader's `real`: f64, or each real narrowed to f32.
    pub fn bytes(&self, f64: bool) -> Vec<u8> {
        real_bytes(bytemuck::cast_slice(bytemuck::bytes_of(self)), f64)
    }
}

/// Reals as the shader's `real` type: f64 bytes or f32 bytes.
pub(crate) fn real_bytes(values: &[f64], f64: bool) -> Vec<u8> {
    if f64 {
        bytemuck::cast_slice(values).to_vec()
    } else {
        let v: Vec<f32> = values.iter().map(|&x| x as f32).collect();
        bytemuck::cast_slice(&v).to_vec()
    }
}

/// The shader's `Params` uniform.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Params {
    pub width: u32,
    pub height: u32,
    pub perspective: u32,
    pub root: u32,
    pub block_base: u32,
    pub table_lo: f32,
    pub table_inv_span: f32,
    pub stop_below: f32,
    pub shift: f32,
    pub macro_base: u32,
    pub table_len: u32,
    pub emission_per_density: f32,
    pub extinction: [f32; 3],
    pub density_limit: f32,
    pub colour_lo: f32,
    pub colour_inv_step: f32,
    pub colour_last: f32,
    pub origin_x: u32,
    pub origin_y: u32,
    pub end_x: u32,
    pub end_y: u32,
    pub resume: u32,
}

const _: () = assert!(std::mem::size_of::<Params>() == 24 * 4);

#[cfg(test)]
pub(crate) mod tests {
    use std::mem::{offset_of, size_of};

    use super::{FrameUniform, LevelReals, Params};
    use crate::layout::MAX_LEVELS;
    use crate::shader::tests::specialised;
    use crate::storage::Storage;

    /// The members of the WGSL struct `name` in `module` (name, byte offset) and its size.
    pub fn members(module: &naga::Module, name: &str) -> (Vec<(String, usize)>, usize) {
        module
            .types
            .iter()
            .find_map(|(_, t)| match (&t.name, &t.inner) {
                (Some(n), naga::TypeInner::Struct { members, span }) if n == name => Some((
                    members
                        .iter()
                        .map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize))
                        .collect(),
                    *span as usize,
                )),
                _ => None,
            })
            .unwrap_or_else(|| panic!("the shader declares {name}"))
    }

    fn named(list: &[(&str, usize)]) -> Vec<(String, usize)> {
        list.iter().map(|&(n, o)| (n.to_string(), o)).collect()
    }

    /// The shader's `Params` has our fields, in our order, at our offsets (the WGSL
    /// spells the extinction array as three scalars).
    #[test]
    fn shader_params_match_the_host_struct() {
        let module = naga::front::wgsl::parse_str(&specialised(true, Storage::Buffer))
            .expect("the shader parses");
        let (shader, span) = members(&module, "Params");
        let ext = offset_of!(Params, extinction);
        let host = named(&[
            ("width", offset_of!(Params, width)),
            ("height", offset_of!(Params, height)),
            ("perspective", offset_of!(Params, perspective)),
            ("root", offset_of!(Params, root)),
            ("block_base", offset_of!(Params, block_base)),
            ("table_lo", offset_of!(Params, table_lo)),
            ("table_inv_span", offset_of!(Params, table_inv_span)),
            ("stop_below", offset_of!(Params, stop_below)),
            ("shift", offset_of!(Params, shift)),
            ("macro_base", offset_of!(Params, macro_base)),
            ("table_len", offset_of!(Params, table_len)),
            (
                "emission_per_density",
                offset_of!(Params, emission_per_density),
            ),
            ("extinction_r", ext),
            ("extinction_g", ext + 4),
            ("extinction_b", ext + 8),
            ("density_limit", offset_of!(Params, density_limit)),
            ("colour_lo", offset_of!(Params, colour_lo)),
            ("colour_inv_step", offset_of!(Params, colour_inv_step)),
            ("colour_last", offset_of!(Params, colour_last)),
            ("origin_x", offset_of!(Params, origin_x)),
            ("origin_y", offset_of!(Params, origin_y)),
            ("end_x", offset_of!(Params, end_x)),
            ("end_y", offset_of!(Params, end_y)),
            ("resume", offset_of!(Params, resume)),
        ]);
        assert_eq!(shader, host);
        assert_eq!(span, size_of::<Params>());
    }

    /// The shader's `Frame` and `Level` have our members at our offsets, scaled to the
    /// shader's `real` (so the f32 narrowing of [`FrameUniform::bytes`] lands every real
    /// where the f32 shader reads it), and room for [`MAX_LEVELS`] levels.
    #[test]
    fn shader_frame_matches_the_host_struct() {
        for f64 in [true, false] {
            let module = naga::front::wgsl::parse_str(&specialised(f64, Storage::Buffer))
                .expect("the shader parses");
            let real = if f64 { 8 } else { 4 };
            let scaled = |list: &[(&str, usize)]| -> Vec<(String, usize)> {
                list.iter()
                    .map(|&(n, o)| (n.to_string(), o / 8 * real))
                    .collect()
            };
            let (shader, span) = members(&module, "Frame");
            let host = scaled(&[
                ("position", offset_of!(FrameUniform, position)),
                ("half_width", offset_of!(FrameUniform, half_width)),
                ("right", offset_of!(FrameUniform, right)),
                ("half_height", offset_of!(FrameUniform, half_height)),
                ("up", offset_of!(FrameUniform, up)),
                ("width", offset_of!(FrameUniform, width)),
                ("forward", offset_of!(FrameUniform, forward)),
                ("height", offset_of!(FrameUniform, height)),
                ("domain_lo", offset_of!(FrameUniform, domain_lo)),
                ("pad0", offset_of!(FrameUniform, pad0)),
                ("domain_hi", offset_of!(FrameUniform, domain_hi)),
                ("pad1", offset_of!(FrameUniform, pad1)),
                ("levels", offset_of!(FrameUniform, levels)),
            ]);
            assert_eq!(shader, host, "f64 {f64}");
            assert_eq!(span, size_of::<FrameUniform>() / 8 * real, "f64 {f64}");
            let (shader, span) = members(&module, "Level");
            let host = scaled(&[
                ("dx", offset_of!(LevelReals, dx)),
                ("step", offset_of!(LevelReals, step)),
            ]);
            assert_eq!(shader, host, "f64 {f64}");
            assert_eq!(span, size_of::<LevelReals>() / 8 * real, "f64 {f64}");
            assert_eq!(
                size_of::<FrameUniform>() - offset_of!(FrameUniform, levels),
                MAX_LEVELS * size_of::<LevelReals>()
            );
        }
    }
}
