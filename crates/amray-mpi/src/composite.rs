//! What a rank does with the pieces of its strip (direct send, docs/design.md §10): the
//! `N` ranks' pieces composited front to back in the view's kD order, starting from the
//! identity, so that one rank's image passes unchanged, bit for bit.

use crate::MpiError;
use crate::pixels::{FLOATS_PER_PIXEL, identity, over_in_place};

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

/// One strip composited from the `order.len()` pieces laid one after another in
/// `pieces` (rank `i`'s at `i * len`), front to back in `order`.
pub fn composite_strip(pieces: &[f32], len: usize, order: &[usize]) -> Vec<f32> {
    let mut acc = identity(len / FLOATS_PER_PIXEL);
    for &r in order {
        over_in_place(&mut acc, &pieces[r * len..(r + 1) * len]);
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::strips::Strips;

    /// Partial images of a 4 x 5 view, different per rank.
    fn partials(n: usize) -> Vec<Vec<f32>> {
        (0..n)
            .map(|r| {
                (0..20 * FLOATS_PER_PIXEL)
                    .map(|i| ((i * 5 + r * 13) % 17) as f32 / 17.0)
                    .collect()
            })
            .collect()
    }

    #[test]
    fn strip_by_strip_equals_whole_images_composited() {
        for n in 1..=5 {
            let images = partials(n);
            let order: Vec<usize> = (0..n).rev().collect();
            let mut whole = identity(20);
            for &r in &order {
                over_in_place(&mut whole, &images[r]);
            }
            let strips = Strips::new(4, 5, n);
            let mut joined = Vec::new();
            for j in 0..n {
                let f = strips.floats(j);
                let pieces: Vec<f32> = images
                    .iter()
                    .flat_map(|im| im[f.clone()].to_vec())
                    .collect();
                joined.extend(composite_strip(&pieces, f.len(), &order));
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
