//! Direct-send compositing (docs/design.md §10.1): every rank cuts each of its regions'
//! partial images into `N` strips of rows (`strips`) and sends strip `j` of each to rank
//! `j` (an `MPI_Alltoallv` for the radiance and one for the transmittance); rank `j`
//! composites every region's piece of its strip in the view's order (`composite`); rank 0
//! gathers the strips (`MPI_Gatherv`) into the final image's arrays. A rank owning `k`
//! regions sends `k (N-1)/N` of an image whatever `N` is, so non-powers of two need no
//! pairing; bench/mpi.md has the cost model.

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

/// Composite every region's partial image of the same view in `order` (region indices,
/// front to back). `partials` are this rank's regions' images with their indices, in
/// ascending order; `owned[r]` lists rank `r`'s regions, ascending (so every rank knows
/// where each region's piece of its strip arrives). The partial images are freed once sent.
pub fn direct_send(
    world: &World,
    partials: Vec<(usize, Image)>,
    owned: &[Vec<usize>],
    order: &[usize],
) -> Result<Composited, MpiError> {
    let (n, rank) = (world.size(), world.rank());
    let regions: usize = owned.iter().map(Vec::len).sum();
    check_order(order, regions)?;
    let Some((_, first)) = partials.first() else {
        return Err(MpiError::Order {
            order: order.to_vec(),
            size: regions,
        });
    };
    let (width, height) = (first.width(), first.height());
    let strips = Strips::new(width, height, n);
    let mine = strips.pixels(rank).len();
    let k = partials.len();
    let comm = world.comm();

    // What goes to rank j: strip j of each of my regions' images, in region order.
    let mut send = States {
        radiance: Vec::with_capacity(k * first.radiance().len()),
        transmittance: Vec::with_capacity(k * first.radiance().len()),
    };
    let (mut send_counts, mut send_displs) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for j in 0..n {
        let at = strips.pixels(j);
        send_displs.push(mpi_count(send.radiance.len() * 3, "sent strips")?);
        for (_, image) in &partials {
            send.radiance
                .extend_from_slice(&image.radiance()[at.clone()]);
            send.transmittance
                .extend_from_slice(&image.transmittance()[at.clone()]);
        }
        send_counts.push(mpi_count(k * at.len() * 3, "sent strips")?);
    }
    let total = first.radiance().len();
    drop(partials);
    // Every region's piece of my strip, rank by rank, each rank's regions in order.
    let mut pieces = States {
        radiance: vec![[0.0; 3]; mine * regions],
        transmittance: vec![[0.0; 3]; mine * regions],
    };
    let mut recv_counts = Vec::with_capacity(n);
    let mut recv_displs = Vec::with_capacity(n);
    let mut before = 0;
    for o in owned {
        recv_counts.push(mpi_count(o.len() * mine * 3, "received strips")?);
        recv_displs.push(mpi_count(before * mine * 3, "received strips")?);
        before += o.len();
    }
    for (send, recv) in [
        (&send.radiance, &mut pieces.radiance),
        (&send.transmittance, &mut pieces.transmittance),
    ] {
        comm.all_to_all_varcount_into(
            &Partition::new(send.as_flattened(), &send_counts[..], &send_displs[..]),
            &mut PartitionMut::new(recv.as_flattened_mut(), &recv_counts[..], &recv_displs[..]),
        );
    }
    drop(send);
    // Region g's piece sits where its owner's list puts it.
    let mut slot = vec![0; regions];
    for (p, &g) in owned.iter().flatten().enumerate() {
        if let Some(s) = slot.get_mut(g) {
            *s = p;
        }
    }
    let by_slot: Vec<usize> = order.iter().map(|&g| slot[g]).collect();
    let strip = composite_strip(&pieces, mine, &by_slot);
    drop(pieces);

    let (counts, displs) = strips.counts(3)?;
    let bytes = |pixels: usize| (pixels * BYTES_PER_PIXEL) as u64;
    let mut traffic = Traffic {
        sent: bytes(k * (total - mine)),
        received: bytes(mine * (regions - k)),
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
