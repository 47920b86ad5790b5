//! What a rank does with the pieces of its strip (direct send, docs/design.md §10): the
//! `N` ranks' pieces composited front to back in the view's kD order, starting from the
//! identity, so that one rank's image passes unchanged, bit for bit.

use crate::MpiError;
use crate::pixels::States;

/// `order` names each of the `n` ranks' regions once.
pub fn check_order(order: &[usize], n: usize) -> Result<(), MpiError> {
    let mut seen = vec![false; n];
    for &r in order {
        if r >= n || std::mem::replace(&mut seen[r], true) {
            break;
        }
    }
    if order.len() == n && seen.iter().all(|&s| s) {
        Ok(())
    } else {
        Err(MpiError::Order {
            order: order.to_vec(),
            size: n,
        })
    }
}

/// One strip of `len` pixels composited from the pieces laid one after another in
/// `pieces` (rank `i`'s at `i * len`), front to back in `order`.
pub fn composite_strip(pieces: &States, len: usize, order: &[usize]) -> States {
    let mut acc = States::identity(len);
    for &r in order {
        let at = r * len..(r + 1) * len;
        acc.over(&pieces.radiance[at.clone()], &pieces.transmittance[at]);
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::strips::Strips;

    /// Partial images of a 4 x 5 view, different per rank.
    fn partials(n: usize) -> Vec<States> {
        let f = |i: usize, r: usize| ((i * 5 + r * 13) % 17) as f32 / 17.0;
        (0..n)
            .map(|r| States {
                radiance: (0..20)
                    .map(|i| [f(i, r), f(i + 1, r), f(i + 2, r)])
                    .collect(),
                transmittance: (0..20)
                    .map(|i| [f(i + 3, r), f(i + 4, r), f(i, r)])
                    .collect(),
            })
            .collect()
    }

    #[test]
    fn strip_by_strip_equals_whole_images_composited() {
        for n in 1..=5 {
            let images = partials(n);
            let order: Vec<usize> = (0..n).rev().collect();
            let mut whole = States::identity(20);
            for &r in &order {
                whole.over(&images[r].radiance, &images[r].transmittance);
            }
            let strips = Strips::new(4, 5, n);
            let mut joined = States {
                radiance: Vec::new(),
                transmittance: Vec::new(),
            };
            for j in 0..n {
                let p = strips.pixels(j);
                let pieces = States {
                    radiance: images
                        .iter()
                        .flat_map(|s| s.radiance[p.clone()].to_vec())
                        .collect(),
                    transmittance: images
                        .iter()
                        .flat_map(|s| s.transmittance[p.clone()].to_vec())
                        .collect(),
                };
                let s = composite_strip(&pieces, p.len(), &order);
                joined.radiance.extend(s.radiance);
                joined.transmittance.extend(s.transmittance);
            }
            assert_eq!(joined, whole, "n = {n}: bit for bit");
        }
    }

    #[test]
    fn orders_must_be_permutations() {
        assert!(check_order(&[2, 0, 1], 3).is_ok());
        assert!(check_order(&[0, 0, 1], 3).is_err());
        assert!(check_order(&[0, 1], 3).is_err());
        assert!(check_order(&[0, 1, 3], 3).is_err());
    }
}
