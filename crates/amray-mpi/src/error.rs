//! The errors of compositing: what a rank received does not fit the image it expects.

/// An error of the MPI layer.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MpiError {
    /// A partial image whose size differs from this rank's view.
    #[error("partial image of {got} pixels, expected {expected} ({what})")]
    ImageSize {
        /// Pixels expected.
        expected: usize,
        /// Pixels given.
        got: usize,
        /// Which image.
        what: &'static str,
    },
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
