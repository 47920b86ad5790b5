//! Structural checks of a [`HierarchyDesc`]: everything that can be verified from boxes
//! alone. Each broken rule is its own typed error naming the level and patch.

use super::{BoxIndex, HierarchyDesc, IBox};
use crate::{Error, Result};

/// The largest number of samples one patch may hold (per field). Larger patches are
/// refused before anything is allocated for them.
pub const MAX_PATCH_SAMPLES: u64 = 1 << 31;

/// Check ratios, geometry, patch sizes, domain containment, overlaps and proper nesting.
pub(super) fn structure(d: &HierarchyDesc) -> Result<()> {
    let bad = |what: String| Error::BadGeometry {
        origin: d.origin.clone(),
        what,
    };
    if d.patches.is_empty() {
        return Err(bad("the hierarchy has no levels".into()));
    }
    if d.ratios.len() + 1 != d.patches.len() {
        return Err(bad(format!(
            "{} levels need {} refinement ratios, found {}",
            d.patches.len(),
            d.patches.len() - 1,
            d.ratios.len()
        )));
    }
    for (l, r) in d.ratios.iter().enumerate() {
        if r.iter().any(|&v| !(1..=64).contains(&v)) {
            return Err(bad(format!(
                "refinement ratio {r:?} from level {l} to {} must be between 1 and 64",
                l + 1
            )));
        }
    }
    let g = &d.geometry;
    if g.domain.is_empty() || g.domain.num_cells().is_none() {
        return Err(bad(format!(
            "level 0 domain {} is empty or too large",
            g.domain
        )));
    }
    for a in 0..3 {
        let ok =
            g.prob_lo[a].is_finite() && g.prob_hi[a].is_finite() && g.prob_hi[a] > g.prob_lo[a];
        if !ok {
            return Err(bad(format!(
                "physical extent on axis {a} is [{}, {}]: needs finite lo < hi",
                g.prob_lo[a], g.prob_hi[a]
            )));
        }
    }
    let mut domain = g.domain;
    for (l, boxes) in d.patches.iter().enumerate() {
        for (p, bx) in boxes.iter().enumerate() {
            check_patch_box(d, l, p, bx, &domain)?;
        }
        check_disjoint(d, l, boxes)?;
        if l == 0 {
            check_root_covers_domain(d)?;
        }
        if l > 0 {
            check_nested(d, l, d.ratios[l - 1])?;
        }
        if let Some(r) = d.ratios.get(l) {
            domain = domain.refine(*r);
        }
    }
    Ok(())
}

fn check_patch_box(d: &HierarchyDesc, l: usize, p: usize, bx: &IBox, domain: &IBox) -> Result<()> {
    match d.centering.num_samples(bx) {
        Some(n) if n <= MAX_PATCH_SAMPLES => {}
        n => {
            let cells = n.map_or_else(|| big_cell_count(bx), |n| n.to_string());
            return Err(Error::BoxTooLarge {
                origin: d.origin.clone(),
                level: l,
                patch: p,
                bx: bx.to_string(),
                cells,
                limit: MAX_PATCH_SAMPLES,
            });
        }
    }
    if bx.is_empty() || !domain.contains_box(bx) {
        return Err(Error::OutsideDomain {
            origin: d.origin.clone(),
            level: l,
            patch: p,
            bx: bx.to_string(),
            domain: domain.to_string(),
        });
    }
    Ok(())
}

fn big_cell_count(bx: &IBox) -> String {
    let [x, y, z] = bx.size();
    format!("{}", x as u128 * y as u128 * z as u128)
}

fn check_disjoint(d: &HierarchyDesc, l: usize, boxes: &[IBox]) -> Result<()> {
    let index = BoxIndex::new(boxes);
    for (a, ba) in boxes.iter().enumerate() {
        for b in index.candidates(ba) {
            if b > a && ba.intersects(&boxes[b]) {
                return Err(Error::Overlap {
                    origin: d.origin.clone(),
                    level: l,
                    a,
                    box_a: ba.to_string(),
                    b,
                    box_b: boxes[b].to_string(),
                });
            }
        }
    }
    Ok(())
}

/// Level 0 must cover the whole domain: the partition and every renderer rely on each
/// point of the domain having data at some level.
fn check_root_covers_domain(d: &HierarchyDesc) -> Result<()> {
    let domain = d.geometry.domain;
    let covered: u64 = d.patches[0]
        .iter()
        .map(|b| b.num_cells().unwrap_or(0))
        .sum();
    let cells = domain.num_cells().unwrap_or(u64::MAX);
    if covered != cells {
        return Err(Error::BadGeometry {
            origin: d.origin.clone(),
            what: format!(
                "level 0 patches cover {covered} of the domain's {cells} cells ({domain}); level 0 must cover the whole domain"
            ),
        });
    }
    Ok(())
}

fn check_nested(d: &HierarchyDesc, l: usize, ratio: [i64; 3]) -> Result<()> {
    let coarse = &d.patches[l - 1];
    let index = BoxIndex::new(coarse);
    for (p, fine) in d.patches[l].iter().enumerate() {
        // A fine patch that splits a coarse cell would leave that cell partly refined,
        // which no block of the partition can represent; AMReX and Enzo never write one.
        if !fine.is_coarsenable(ratio) {
            return Err(Error::Misaligned {
                origin: d.origin.clone(),
                level: l,
                patch: p,
                bx: fine.to_string(),
                ratio,
            });
        }
        let under = fine.coarsen(ratio);
        let covered: u64 = index
            .candidates(&under)
            .into_iter()
            .map(|c| coarse[c].intersect(&under).num_cells().unwrap_or(0))
            .sum();
        let cells = under.num_cells().unwrap_or(u64::MAX);
        if covered < cells {
            return Err(Error::NotNested {
                origin: d.origin.clone(),
                level: l,
                patch: p,
                bx: fine.to_string(),
                uncovered: cells - covered,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::{Centering, Geometry};
    use super::*;

    fn desc(patches: Vec<Vec<IBox>>) -> HierarchyDesc {
        let n = patches.len();
        HierarchyDesc {
            origin: "test".into(),
            geometry: Geometry {
                prob_lo: [0.0; 3],
                prob_hi: [1.0; 3],
                domain: IBox::new([0; 3], [8; 3]),
            },
            ratios: vec![[2; 3]; n.saturating_sub(1)],
            patches,
            fields: vec!["density".into()],
            centering: Centering::Cell,
            time: 0.0,
        }
    }

    fn root() -> Vec<IBox> {
        vec![IBox::new([0; 3], [8; 3])]
    }

    #[test]
    fn accepts_nested() {
        let d = desc(vec![
            root(),
            vec![IBox::new([0; 3], [4; 3]), IBox::new([4, 0, 0], [16, 4, 4])],
        ]);
        structure(&d).unwrap();
    }

    #[test]
    fn rejects_overlap() {
        let d = desc(vec![
            root(),
            vec![IBox::new([0; 3], [4; 3]), IBox::new([3, 0, 0], [6, 4, 4])],
        ]);
        assert!(matches!(
            structure(&d),
            Err(Error::Overlap {
                level: 1,
                a: 0,
                b: 1,
                ..
            })
        ));
    }

    #[test]
    fn rejects_improper_nesting() {
        let level1 = vec![
            IBox::new([0; 3], [8, 16, 16]),
            IBox::new([8, 0, 0], [16, 8, 16]),
        ];
        let d = desc(vec![
            root(),
            level1,
            vec![IBox::new([12, 12, 0], [20, 20, 2])],
        ]);
        let e = structure(&d).unwrap_err();
        assert!(
            matches!(
                e,
                Error::NotNested {
                    level: 2,
                    patch: 0,
                    uncovered: 4,
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn rejects_root_with_a_hole() {
        let d = desc(vec![vec![IBox::new([0; 3], [8, 8, 4])]]);
        assert!(matches!(structure(&d), Err(Error::BadGeometry { .. })));
    }

    #[test]
    fn rejects_patch_that_splits_a_coarse_cell() {
        let d = desc(vec![root(), vec![IBox::new([1, 0, 0], [4, 4, 4])]]);
        assert!(matches!(
            structure(&d),
            Err(Error::Misaligned {
                level: 1,
                patch: 0,
                ..
            })
        ));
    }

    #[test]
    fn rejects_huge_box_without_allocating() {
        let big = 1i64 << 40;
        let mut d = desc(vec![vec![IBox::new([0; 3], [big, big, big])]]);
        d.geometry.domain = IBox::new([0; 3], [big; 3]);
        let e = structure(&d);
        assert!(matches!(
            e,
            Err(Error::BadGeometry { .. }) | Err(Error::BoxTooLarge { .. })
        ));
        let mut d = desc(vec![vec![IBox::new([0; 3], [1 << 20, 1 << 20, 1])]]);
        d.geometry.domain = IBox::new([0; 3], [1 << 20, 1 << 20, 1]);
        assert!(matches!(structure(&d), Err(Error::BoxTooLarge { .. })));
    }

    #[test]
    fn rejects_patch_outside_domain_and_bad_ratio() {
        let d = desc(vec![root(), vec![IBox::new([10, 0, 0], [18, 2, 2])]]);
        assert!(matches!(structure(&d), Err(Error::OutsideDomain { .. })));
        let mut d = desc(vec![root(), vec![IBox::new([0; 3], [2; 3])]]);
        d.ratios = vec![[0, 2, 2]];
        assert!(matches!(structure(&d), Err(Error::BadGeometry { .. })));
    }
}
