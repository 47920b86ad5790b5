//! What one sample does to a ray ([`SampleShader`]): projection ([`EmitOnly`]), a
//! colormap table with grey extinction ([`Grey`]) and the physical model
//! ([`Physical`]), in scalar code; the lane loops shade as these do, bit for bit.

use super::reconstruct::Reconstruct;
use crate::integrator::Segment;
use crate::optics::Table;
use crate::optics::physical::PhysicalOptics;

/// What a sample does to a ray over length `dt`, given where it was located.
pub(in crate::render) trait SampleShader {
    fn segment<R: Reconstruct>(&self, rec: &R, at: &R::At, dt: f32) -> Segment;
}

/// Projection: emission equals the value, no absorption.
pub(in crate::render) struct EmitOnly;

impl SampleShader for EmitOnly {
    #[inline(always)]
    fn segment<R: Reconstruct>(&self, rec: &R, at: &R::At, dt: f32) -> Segment {
        Segment::emission_only(rec.fetch(rec.values(), at), dt)
    }
}

/// A colormap table with grey extinction.
pub(in crate::render) struct Grey<'a>(pub(in crate::render) &'a Table);

impl SampleShader for Grey<'_> {
    #[inline(always)]
    fn segment<R: Reconstruct>(&self, rec: &R, at: &R::At, dt: f32) -> Segment {
        let e = self.0.lookup(rec.fetch(rec.values(), at));
        Segment::grey([e[0], e[1], e[2]], e[3], dt)
    }
}

/// The physical model: density from the reconstructed bricks, `log10 T` from the
/// temperature bricks at the same position, per-channel extinction.
pub(in crate::render) struct Physical<'a> {
    pub(in crate::render) optics: &'a PhysicalOptics,
    pub(in crate::render) temperature: &'a [f32],
}

impl SampleShader for Physical<'_> {
    #[inline(always)]
    fn segment<R: Reconstruct>(&self, rec: &R, at: &R::At, dt: f32) -> Segment {
        let rho = rec.fetch(rec.values(), at);
        let log_t = rec.fetch(self.temperature, at);
        Segment::exact(&self.optics.eval(log_t, rho), dt)
    }
}
