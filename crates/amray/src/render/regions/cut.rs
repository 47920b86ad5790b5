//! Where regions are cut from the kD-tree: balanced into a given number, or each under a
//! cost.

use crate::partition::{Node, Partition};
use crate::{Error, Result};

/// Per node: the summed cost and the number of blocks below it.
fn subtree_totals(part: &Partition, cost: &[u64]) -> Vec<(u64, u64)> {
    let mut totals = vec![(0u64, 0u64); part.nodes().len()];
    let mut stack = vec![(part.root(), false)];
    while let Some((n, children_done)) = stack.pop() {
        match part.nodes()[n as usize] {
            Node::Leaf { block } => totals[n as usize] = (cost[block as usize], 1),
            Node::Split { low, high, .. } if children_done => {
                let (a, b) = (totals[low as usize], totals[high as usize]);
                totals[n as usize] = (a.0.saturating_add(b.0), a.1 + b.1);
            }
            Node::Split { low, high, .. } => {
                stack.push((n, true));
                stack.push((low, false));
                stack.push((high, false));
            }
        }
    }
    totals
}

/// The roots of `n` regions of balanced cost, in the tree's low-first order.
pub(super) fn balanced(part: &Partition, cost: &[u64], n: usize) -> Result<Vec<u32>> {
    let blocks = part.blocks().len();
    if n == 0 || n > blocks {
        return Err(Error::InvalidScene {
            what: format!("cannot split {blocks} blocks into {n} regions (1 to {blocks})"),
        });
    }
    let totals = subtree_totals(part, cost);
    let mut roots = Vec::with_capacity(n);
    let mut stack = vec![(part.root(), n as u64)];
    while let Some((node, k)) = stack.pop() {
        let Node::Split { low, high, .. } = part.nodes()[node as usize] else {
            roots.push(node);
            continue;
        };
        if k == 1 {
            roots.push(node);
            continue;
        }
        let ((cl, bl), (ch, bh)) = (totals[low as usize], totals[high as usize]);
        // The low side's share: at least one region each, no more than blocks, and the
        // smallest largest cost per region.
        let lo_min = k.saturating_sub(bh).max(1);
        let lo_max = (k - 1).min(bl);
        let kl = (lo_min..=lo_max)
            .min_by(|&a, &b| {
                let worst = |x: u64| (cl as f64 / x as f64).max(ch as f64 / (k - x) as f64);
                worst(a).total_cmp(&worst(b))
            })
            .unwrap_or(lo_min);
        stack.push((high, k - kl));
        stack.push((low, kl));
    }
    Ok(roots)
}

/// The roots of the largest subtrees of cost at most `max` (single blocks above it).
pub(super) fn at_most(part: &Partition, cost: &[u64], max: u64) -> Vec<u32> {
    let totals = subtree_totals(part, cost);
    let mut roots = Vec::new();
    let mut stack = vec![part.root()];
    while let Some(node) = stack.pop() {
        match part.nodes()[node as usize] {
            Node::Split { low, high, .. } if totals[node as usize].0 > max => {
                stack.push(high);
                stack.push(low);
            }
            _ => roots.push(node),
        }
    }
    roots
}
