//! Direct-send compositing (docs/design.md §10): every rank cuts its partial image into
//! `N` strips of rows (`strips`) and sends strip `j` to rank `j` (one `MPI_Alltoallv`);
//! rank `j` composites the `N` pieces of its strip (`composite`); rank 0 gathers the
//! strips (`MPI_Gatherv`). Each rank sends and receives `(N-1)/N` of an image whatever
//! `N` is, so non-powers of two need no pairing; bench/mpi.md has the cost model.

use amray::Image;
use mpi::datatype::{Partition, PartitionMut};
use mpi::traits::{Communicator, CommunicatorCollectives, Root};

use crate::composite::{check_order, composite_strip};
use crate::pixels::{flatten, unflatten};
use crate::strips::{Strips, mpi_count};
use crate::traffic::Traffic;
use crate::{MpiError, World};

/// The composited image (on rank 0 only) and what this rank moved to make it.
#[derive(Debug)]
pub struct Composited {
    /// The whole image on rank 0, `None` elsewhere.
    pub image: Option<Image>,
    /// Bytes this rank sent and received.
    pub traffic: Traffic,
}

/// Composite every rank's `partial` image of the same view in `order` (region indices,
/// front to back; rank `r` rendered region `r`).
pub fn direct_send(
    world: &World,
    partial: &Image,
    order: &[usize],
) -> Result<Composited, MpiError> {
    let (n, rank) = (world.size(), world.rank());
    check_order(order, n)?;
    let (width, height) = (partial.width(), partial.height());
    let strips = Strips::new(width, height, n);
    let (counts, displs) = strips.counts()?;
    let mine = strips.floats(rank).len();
    let send = flatten(partial);
    let comm = world.comm();

    // Every rank's piece of my strip, rank by rank.
    let mut pieces = vec![0.0f32; mine * n];
    let recv_counts = vec![counts[rank]; n];
    let recv_displs = (0..n)
        .map(|i| mpi_count(i * mine, "received strips"))
        .collect::<Result<Vec<_>, _>>()?;
    comm.all_to_all_varcount_into(
        &Partition::new(&send[..], &counts[..], &displs[..]),
        &mut PartitionMut::new(&mut pieces[..], &recv_counts[..], &recv_displs[..]),
    );
    let strip = composite_strip(&pieces, mine, order);

    let floats = |v: usize| (v * std::mem::size_of::<f32>()) as u64;
    let others: usize = (0..n)
        .filter(|&j| j != rank)
        .map(|j| strips.floats(j).len())
        .sum();
    let mut traffic = Traffic {
        sent: floats(others),
        received: floats(mine * (n - 1)),
    };
    let root = comm.process_at_rank(0);
    let image = if world.is_root() {
        let mut whole = vec![0.0f32; send.len()];
        root.gather_varcount_into_root(
            &strip[..],
            &mut PartitionMut::new(&mut whole[..], &counts[..], &displs[..]),
        );
        traffic.received += floats(whole.len() - mine);
        Some(unflatten(width, height, &whole)?)
    } else {
        root.gather_varcount_into(&strip[..]);
        traffic.sent += floats(mine);
        None
    };
    Ok(Composited { image, traffic })
}
