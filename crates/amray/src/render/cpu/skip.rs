//! Empty-space skipping inside a block: which macrocells of the current brick are
//! invisible, and how many following samples of a ray are certain to stay in one, so
//! that the march jumps over them.

use crate::brick::MACRO_SHIFT;

/// Which macrocells of the current brick are invisible (empty: skip nothing).
pub(in crate::render) struct Skip<'a> {
    pub(in crate::render) invisible: &'a [bool],
    pub(in crate::render) dims: [usize; 3],
}

impl Skip<'_> {
    /// The macrocell holding sample corner `q`, if it is invisible.
    #[inline(always)]
    pub(in crate::render) fn invisible_cell(&self, q: [usize; 3]) -> Option<[usize; 3]> {
        if self.invisible.is_empty() {
            return None;
        }
        // Written out: `array::map` is not reliably inlined in this hot path.
        let m = [
            q[0] >> MACRO_SHIFT,
            q[1] >> MACRO_SHIFT,
            q[2] >> MACRO_SHIFT,
        ];
        self.invisible[m[0] + self.dims[0] * (m[1] + self.dims[1] * m[2])].then_some(m)
    }

    /// How many of the following samples (positions `c + j·step`, `j = 1, 2, ...`) are
    /// certain to have their corner `floor(c + bias)` in macrocell `m` as well. An
    /// underestimate only costs a look-up; the margin keeps f32 rounding of the sample
    /// positions from ever making it an overestimate.
    #[cold]
    pub(in crate::render) fn run_length(
        &self,
        c: [f32; 3],
        m: [usize; 3],
        bias: f32,
        step: [f32; 3],
    ) -> u64 {
        const MARGIN: f32 = 0.01;
        let edge = (1usize << MACRO_SHIFT) as f32;
        let mut k = f32::INFINITY;
        for a in 0..3 {
            let p = c[a] + bias;
            let room = if step[a] > 0.0 {
                ((m[a] + 1) as f32 * edge - p - MARGIN) / step[a]
            } else if step[a] < 0.0 {
                (p - m[a] as f32 * edge - MARGIN) / -step[a]
            } else {
                continue;
            };
            k = k.min(room);
        }
        // Saturating: a negative room (a clamped corner) means no run, NaN likewise.
        if k >= 1.0 {
            k.min(u32::MAX as f32) as u64
        } else {
            0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::SplitMix;

    /// Every sample a run claims, computed as `Path::run` computes positions, has its
    /// corner in the same macrocell: a run never skips a sample of another macrocell.
    #[test]
    fn run_lengths_never_leave_the_macrocell() {
        let invisible = vec![true; 64];
        let skip = Skip {
            invisible: &invisible,
            dims: [4, 4, 4],
        };
        let mut rng = SplitMix::new(11);
        let (mut runs, mut claimed) = (0, 0);
        for trial in 0..200_000 {
            let start = [0; 3].map(|_| (rng.unit() * 31.0) as f32);
            let step = [0; 3].map(|_| match rng.range(0, 5) {
                0 => 0.0,
                _ => ((rng.unit() - 0.5) * 3.0) as f32,
            });
            let bias = if trial % 2 == 0 { 0.0 } else { 0.5 };
            let at = |i: u64| [0, 1, 2].map(|a| start[a] + i as f32 * step[a]);
            let cell = |c: [f32; 3]| c.map(|v| ((v + bias).floor() as i64) >> MACRO_SHIFT);
            let inside = |c: [f32; 3]| c.iter().all(|&v| (0.0..31.0).contains(&v));
            let i = rng.range(0, 40) as u64;
            let c = at(i);
            if !inside(c) {
                continue;
            }
            let m = cell(c);
            let k = skip.run_length(c, m.map(|v| v as usize), bias, step);
            runs += u64::from(k > 0);
            claimed += k.min(500);
            for j in 1..=k.min(500) {
                assert_eq!(
                    cell(at(i + j)),
                    m,
                    "start {start:?} step {step:?} bias {bias} i {i} j {j} of {k}"
                );
            }
        }
        // The runs are not trivially empty: most samples of a macrocell are claimed.
        assert!(
            runs > 50_000 && claimed > 200_000,
            "{runs} runs, {claimed} claimed"
        );
    }
}
