//! The physical optical model (paper §5.1, docs/design.md §6): gas glows like a blackbody at its
//! temperature, seen through three photometric filters (Bessell 1990 UBVRI, default
//! R, V, B for the red, green and blue channels), and absorbs like Rayleigh scattering,
//! more in the blue, so cold dense gas reddens what lies behind it.
//!
//! [`filters`](Filter) owns the passbands, [`planck`](planck_nu) the blackbody fluxes
//! through them, [`ColourTable`] their tabulation over `log10 T`, and [`PhysicalTf`] /
//! [`PhysicalOptics`] the transfer function and its compiled, per-sample form.

mod filters;
mod model;
mod planck;
mod table;

pub use filters::{DEFAULT_FILTERS, FILTERS, Filter, parse_filters};
pub use model::{PhysicalOptics, PhysicalTf, rayleigh_weights};
pub use planck::{
    BOLTZMANN_K, PLANCK_H, SPEED_OF_LIGHT, filter_flux, ln_filter_flux, ln_planck_nu,
    normalised_fluxes, planck_nu,
};
pub use table::ColourTable;
