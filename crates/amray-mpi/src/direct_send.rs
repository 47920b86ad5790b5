//! Direct-send compositing (docs/design.md §10): every rank cuts its partial image into
//! `N` strips of rows (`strips`) and sends strip `j` to rank `j` (an `MPI_Alltoallv` for
//! the radiance and one for the transmittance, straight from the image's arrays); rank
//! `j` composites the `N` pieces of its strip (`composite`); rank 0 gathers the strips
//! (`MPI_Gatherv`) into the final image's arrays. Each rank sends and receives `(N-1)/N`
//! of an image whatever `N` is, so non-powers of two need no pairing; bench/mpi.md has
//! the cost model.

use amray::Image;
use mpi::datatype::{Partition, PartitionMut};
use mpi::traits::{Communicator, CommunicatorCollectives, Root};

use crate::composite::{check_order, composite_strip};
use crate::pixels::{BYTES_PER_PIXEL, States};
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
/// front to back; rank `r` rendered region `r`). `partial` is freed once sent.
pub fn direct_send(world: &World, partial: Image, order: &[usize]) -> Result<Composited, MpiError> {
    let (n, rank) = (world.size(), world.rank());
    check_order(order, n)?;
    let (width, height) = (partial.width(), partial.height());
    let strips = Strips::new(width, height, n);
    let (counts, displs) = strips.counts(3)?;
    let mine = strips.pixels(rank).len();
    let comm = world.comm();

    // Every rank's piece of my strip, rank by rank.
    let mut pieces = States {
        radiance: vec![[0.0; 3]; mine * n],
        transmittance: vec![[0.0; 3]; mine * n],
    };
    let recv_counts = vec![counts[rank]; n];
    let recv_displs = (0..n)
        .map(|i| mpi_count(i * mine * 3, "received strips"))
        .collect::<Result<Vec<_>, _>>()?;
    for (send, recv) in [
        (partial.radiance(), &mut pieces.radiance),
        (partial.transmittance(), &mut pieces.transmittance),
    ] {
        comm.all_to_all_varcount_into(
            &Partition::new(send.as_flattened(), &counts[..], &displs[..]),
            &mut PartitionMut::new(recv.as_flattened_mut(), &recv_counts[..], &recv_displs[..]),
        );
    }
    let total = partial.radiance().len();
    drop(partial);
    let strip = composite_strip(&pieces, mine, order);
    drop(pieces);

    let bytes = |pixels: usize| (pixels * BYTES_PER_PIXEL) as u64;
    let mut traffic = Traffic {
        sent: bytes(total - mine),
        received: bytes(mine * (n - 1)),
    };
    let root = comm.process_at_rank(0);
    let image = if world.is_root() {
        let mut whole = States::identity(total);
        for (send, recv) in [
            (&strip.radiance, &mut whole.radiance),
            (&strip.transmittance, &mut whole.transmittance),
        ] {
            root.gather_varcount_into_root(
                send.as_flattened(),
                &mut PartitionMut::new(recv.as_flattened_mut(), &counts[..], &displs[..]),
            );
        }
        traffic.received += bytes(total - mine);
        Some(Image::from_parts(
            width,
            height,
            whole.radiance,
            whole.transmittance,
        ))
    } else {
        root.gather_varcount_into(strip.radiance.as_flattened());
        root.gather_varcount_into(strip.transmittance.as_flattened());
        traffic.sent += bytes(mine);
        None
    };
    Ok(Composited { image, traffic })
}
