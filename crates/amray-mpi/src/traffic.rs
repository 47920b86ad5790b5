//! What compositing moves: the bytes this rank sends to and receives from other ranks
//! (its own strip, which MPI copies locally, is not counted).

use std::ops::AddAssign;

/// Bytes sent and received by one rank.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Traffic {
    /// Bytes sent to other ranks.
    pub sent: u64,
    /// Bytes received from other ranks.
    pub received: u64,
}

impl AddAssign for Traffic {
    fn add_assign(&mut self, o: Traffic) {
        self.sent += o.sent;
        self.received += o.received;
    }
}
