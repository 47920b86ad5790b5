//! Reductions and gathers of small per-rank values: the transfer function's global
//! range from each rank's share, and per-rank figures collected on rank 0 for the report.

use mpi::collective::SystemOperation;
use mpi::traits::{Communicator, CommunicatorCollectives, Root};

use crate::World;

impl World {
    /// The range over all ranks: the least `lo` and the greatest `hi`.
    pub fn global_range(&self, [lo, hi]: [f64; 2]) -> [f64; 2] {
        let (mut glo, mut ghi) = (0.0f64, 0.0f64);
        self.comm()
            .all_reduce_into(&lo, &mut glo, SystemOperation::min());
        self.comm()
            .all_reduce_into(&hi, &mut ghi, SystemOperation::max());
        [glo, ghi]
    }

    /// The largest `v` over all ranks (a frame's time is its slowest rank's).
    pub fn max_f64(&self, v: f64) -> f64 {
        let mut out = 0.0f64;
        self.comm()
            .all_reduce_into(&v, &mut out, SystemOperation::max());
        out
    }

    /// Rank 0's `buf` on every rank (a decision only rank 0 can make, such as which
    /// files exist).
    pub fn broadcast_bytes(&self, buf: &mut [u8]) {
        self.comm().process_at_rank(0).broadcast_into(buf);
    }

    /// `K` numbers of every rank on rank 0, in rank order (`None` on the others).
    pub fn gather_on_root<const K: usize>(&self, v: [u64; K]) -> Option<Vec<[u64; K]>> {
        let comm = self.comm();
        let root = comm.process_at_rank(0);
        if self.is_root() {
            let mut all = vec![0u64; K * self.size()];
            root.gather_into_root(&v[..], &mut all[..]);
            Some(
                all.chunks_exact(K)
                    .map(|c| c.try_into().expect("chunks of K"))
                    .collect(),
            )
        } else {
            root.gather_into(&v[..]);
            None
        }
    }
}
