//! Refinement flags for one patch: which of its cells need finer resolution, judged from
//! point samples of the model at the patch's own (coarse) cell centres.
//!
//! Two criteria, as in Enzo: overdensity (a density threshold that rises with level, so
//! that each refined cell holds about the same gas mass) and steep gradients (a large
//! relative jump of density or temperature to a face neighbour, which catches the
//! ionisation front and the shock shell).

use super::berger_rigoutsos::Flags;
use super::grid;
use super::model::{Model, Sample};
use super::source::{row_positions, sample_position};
use crate::{Centering, IBox};

/// Thresholds for one level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Criteria {
    /// Flag cells denser than this (units of the mean).
    pub overdensity: f64,
    /// Flag cells whose `|ln ρ|` differs from a face neighbour's by more than this.
    pub density_jump: f64,
    /// Flag cells whose `|ln T|` differs from a face neighbour's by more than this.
    pub temperature_jump: f64,
    /// Also flag cells within this many cells of a flagged one (buffer zones).
    pub buffer: i64,
}

/// Where one level's cells are.
#[derive(Clone, Copy, Debug)]
pub struct LevelFrame {
    /// Physical low corner of the domain.
    pub prob_lo: [f64; 3],
    /// Cell spacing of the level.
    pub dx: [f64; 3],
    /// The level's whole domain in its index space.
    pub domain: IBox,
}

/// Flags over `patch` by `c`, with every cell within one cell of `exterior` (the
/// uncovered cells around the patch) left unflagged, so that the finer level stays
/// properly nested inside this one with a one-cell margin.
pub fn flag_patch(
    model: &Model,
    frame: &LevelFrame,
    patch: &IBox,
    exterior: &[IBox],
    c: &Criteria,
) -> Flags {
    // One ring of neighbours for the gradient test, but never outside the domain: a
    // jump to gas that does not exist is not a reason to refine.
    let g = patch.grow(1).intersect(&frame.domain);
    let at = |i: [i64; 3]| sample_position(frame.prob_lo, frame.dx, Centering::Cell, i);
    let samples: Vec<[f32; 2]> = grid::fill_rows(g.lo, g.size(), |start, row: &mut [[f32; 2]]| {
        let (xs, y, z) = row_positions(start, row.len(), at);
        let mut s = vec![Sample::default(); row.len()];
        model.sample_row(&xs, y, z, &mut s);
        for (v, s) in row.iter_mut().zip(&s) {
            *v = [s.density.ln() as f32, s.temperature.ln() as f32];
        }
    });
    let ln_over = c.overdensity.ln() as f32;
    let jumps = [c.density_jump as f32, c.temperature_jump as f32];
    let at = |p: [i64; 3]| samples[g.linear_index(p)];
    let flagged = grid::fill(patch.lo, patch.size(), |p| {
        let s = at(p);
        if s[0] > ln_over {
            return true;
        }
        for a in 0..3 {
            for d in [-1, 1] {
                let mut q = p;
                q[a] += d;
                if g.contains(q) {
                    let n = at(q);
                    if (n[0] - s[0]).abs() > jumps[0] || (n[1] - s[1]).abs() > jumps[1] {
                        return true;
                    }
                }
            }
        }
        false
    });
    let mut flags = Flags::new(*patch);
    flags.bits_mut().copy_from_slice(&flagged);
    flags.dilate(c.buffer);
    for e in exterior {
        flags.clear(&e.grow(1));
    }
    flags
}

/// The cells just outside `patch` (within one cell, inside `domain`) that no box of
/// `level` covers. `neighbours` are the level's boxes that may touch the patch.
pub fn exterior(patch: &IBox, domain: &IBox, neighbours: &[IBox]) -> Vec<IBox> {
    let mut rest = vec![patch.grow(1).intersect(domain)];
    for n in neighbours {
        rest = rest.iter().flat_map(|r| r.subtract(n)).collect();
    }
    rest
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exterior_excludes_neighbours_and_domain_outside() {
        let domain = IBox::new([0; 3], [16; 3]);
        let a = IBox::new([0; 3], [8, 16, 16]);
        let b = IBox::new([8, 0, 0], [16, 8, 16]);
        let ext = exterior(&a, &domain, &[a, b]);
        let cells: u64 = ext.iter().map(|e| e.num_cells().unwrap()).sum();
        // Only the x = 8 column above y = 8 is uncovered.
        assert_eq!(cells, 8 * 16);
        assert!(ext.iter().all(|e| e.lo[0] == 8 && e.lo[1] >= 8));
    }

    #[test]
    fn margin_next_to_exterior_is_unflagged() {
        let model = Model::new(1);
        let frame = LevelFrame {
            prob_lo: [0.0; 3],
            dx: [1.0 / 16.0; 3],
            domain: IBox::new([0; 3], [16; 3]),
        };
        let all = Criteria {
            overdensity: 0.0,
            density_jump: 1e9,
            temperature_jump: 1e9,
            buffer: 1,
        };
        let patch = IBox::new([4; 3], [12; 3]);
        let ext = exterior(&patch, &frame.domain, &[patch]);
        let f = flag_patch(&model, &frame, &patch, &ext, &all);
        assert_eq!(f.count(), 6 * 6 * 6);
        assert!(!f.get([4, 6, 6]) && f.get([5, 6, 6]));
    }
}
