//! Optics (docs/design.md §5–6): how sampled field values become emission ε and extinction κ
//! per colour channel. [`TransferFunction`] is what the user describes (and what scene
//! files hold); [`Optics`] is its compiled, table-driven form that renderers evaluate.

mod colormap;
mod opacity;
pub mod physical;
mod table;
mod transfer_function;

pub use colormap::{COLORMAP_NAMES, Colormap};
pub use opacity::{Gaussian, Opacity};
pub use table::{Optics, Sample, Table, ValueSpace};
pub use transfer_function::{ColormapTf, Scale, TransferFunction};
