//! The errors of compositing: counts MPI cannot address, an order that is no
//! permutation of the ranks, and the library's own.

/// An error of the MPI layer.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MpiError {
    /// A count MPI cannot address (its counts are 32-bit).
    #[error("{what}: {count} values exceed MPI's 32-bit counts")]
    Count {
        /// What was being sent.
        what: &'static str,
        /// The count.
        count: usize,
    },
    /// The compositing order does not name every rank's region exactly once.
    #[error("compositing order {order:?} is not a permutation of 0..{size}")]
    Order {
        /// The order given.
        order: Vec<usize>,
        /// The number of ranks.
        size: usize,
    },
    /// The library refused something (the split, the renderer).
    #[error(transparent)]
    Amray(#[from] amray::Error),
}
