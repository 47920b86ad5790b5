//! What opening a dataset gives, in the same terms whatever the format: the hierarchy,
//! the format it was found in, and what the reader found besides (a cosmological run's
//! redshift and cosmology) or made up (derived fields, said in notes). The time is the
//! hierarchy's ([`Hierarchy::time`]).

use super::Format;
use crate::Hierarchy;

/// The cosmology of a cosmological run, as every format that has one can say it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cosmology {
    /// h: the Hubble constant now in units of 100 km/s/Mpc.
    pub hubble: f64,
    /// Ω_m, the matter density now.
    pub omega_matter: f64,
    /// Ω_Λ, the dark-energy density now, where the output says.
    pub omega_lambda: Option<f64>,
    /// The domain's edge in comoving Mpc/h, where the output says.
    pub comoving_box: Option<f64>,
}

/// A dataset as opened: its hierarchy, the format it was found in, and what else the
/// reader found or derived.
#[derive(Clone, Debug)]
pub struct Dataset {
    /// The hierarchy, with lazily read fields.
    pub hierarchy: Hierarchy,
    /// The on-disk format it was read from; `None` for data generated in memory
    /// ([`crate::synth`]).
    pub format: Option<Format>,
    /// One line each: what the reader computed rather than read, and what else it found.
    pub notes: Vec<String>,
    /// The redshift of a cosmological run's output, where the format says.
    pub redshift: Option<f64>,
    /// The cosmology of a cosmological run, where the format says.
    pub cosmology: Option<Cosmology>,
}

impl Dataset {
    /// A dataset of `format` with nothing found besides its hierarchy.
    pub fn new(format: Format, hierarchy: Hierarchy) -> Dataset {
        Dataset {
            hierarchy,
            format: Some(format),
            notes: Vec::new(),
            redshift: None,
            cosmology: None,
        }
    }

    /// Data generated in memory (a synthetic preset): no format, nothing else found.
    pub fn generated(hierarchy: Hierarchy) -> Dataset {
        Dataset {
            format: None,
            ..Dataset::new(Format::ALL[0], hierarchy)
        }
    }

    /// The format's name, or `synthetic` for generated data.
    pub fn format_name(&self) -> &'static str {
        self.format.map_or("synthetic", Format::name)
    }

    /// Simulation time of the output, in the format's time unit.
    pub fn time(&self) -> f64 {
        self.hierarchy.time()
    }
}
