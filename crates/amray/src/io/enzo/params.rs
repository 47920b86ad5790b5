//! The Enzo parameter file (`DD0000/DD0000`): the top grid, the domain, the time, the
//! gas and unit constants (for comoving runs, the cosmology they follow from), which
//! outputs were written (`OutputTemperature`, `WriteGhostZones`) and the baryon field
//! names (`DataLabel[i]`). Only what the reader needs is kept; every other line is
//! skipped, whatever it holds.

use std::collections::HashMap;
use std::path::Path;

use super::keyvalue::{Line, Value, parse_line};
use crate::Result;
use crate::io::text::Fail;

/// Largest `TopGridDimensions` per axis accepted (Enzo stores indices in `int`).
pub(super) const MAX_DIM: i64 = i32::MAX as i64;
/// More `DataLabel` entries than this are refused: Enzo's `MAX_NUMBER_OF_BARYON_FIELDS`
/// is a few dozen.
pub(super) const MAX_LABELS: usize = 1024;

/// CGS values of Enzo's code units. In a non-cosmological run each is 1 when the file
/// does not give it, as in Enzo's own `GetUnits`, and velocity is length over time; in a
/// comoving run they follow from the cosmology ([`Units::cosmological`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Units {
    /// `LengthUnits`: cm per code length.
    pub length: f64,
    /// `TimeUnits`: s per code time.
    pub time: f64,
    /// `DensityUnits`: g cm^-3 per code density.
    pub density: f64,
    /// cm/s per code velocity.
    pub velocity: f64,
}

/// Centimetres in a megaparsec, as Enzo defines it (`Mpc_cm`).
const MPC_CM: f64 = 3.0857e24;

impl Units {
    /// Non-cosmological units: velocity is `LengthUnits / TimeUnits`.
    pub fn new(length: f64, time: f64, density: f64) -> Units {
        Units {
            length,
            time,
            density,
            velocity: length / time,
        }
    }

    /// The units of a comoving run at redshift `c.current_redshift`, as Enzo's
    /// `CosmologyGetUnits` defines them: with `ρ0 = 3 Ω_m H0² / (8πG)`, density
    /// `ρ0 (1+z)³`, length `box Mpc / h / (1+z)` (proper), time
    /// `1 / sqrt(4πG ρ0 (1+z_i)³)`, and velocity the comoving length unit over the time
    /// unit times `a_i = 1/(1+z_i)` (Enzo's velocities are `a dx/dt` in code units). The
    /// numbers are Enzo's (`1.8788e-29 Ω_m h²` g cm⁻³, `2.519445e17 / sqrt(Ω_m) / h` s,
    /// `1.22475e7 box sqrt(Ω_m)` cm/s), so that temperatures match what Enzo and yt derive.
    pub fn cosmological(c: &Cosmology) -> Units {
        let (h, om, bx) = (c.hubble, c.omega_matter, c.box_size);
        let (z, zi) = (1.0 + c.current_redshift, 1.0 + c.initial_redshift);
        Units {
            density: 1.8788e-29 * om * h * h * z.powi(3),
            length: MPC_CM * bx / h / z,
            time: 2.519445e17 / om.sqrt() / h / zi.powf(1.5),
            velocity: 1.22475e7 * bx * om.sqrt() * zi.sqrt(),
        }
    }
}

/// The cosmology of a comoving run (`Cosmology*` parameters).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cosmology {
    /// `CosmologyHubbleConstantNow`: h, H0 in units of 100 km/s/Mpc.
    pub hubble: f64,
    /// `CosmologyOmegaMatterNow`.
    pub omega_matter: f64,
    /// `CosmologyComovingBoxSize`: the domain's edge in comoving Mpc/h.
    pub box_size: f64,
    /// `CosmologyInitialRedshift`: where the run started (its time unit's epoch).
    pub initial_redshift: f64,
    /// `CosmologyCurrentRedshift`: this output's redshift.
    pub current_redshift: f64,
}

/// The parameters a comoving run's units need, in the order of [`Cosmology`]'s fields.
pub(super) const COSMOLOGY_KEYS: [&str; 5] = [
    "CosmologyHubbleConstantNow",
    "CosmologyOmegaMatterNow",
    "CosmologyComovingBoxSize",
    "CosmologyInitialRedshift",
    "CosmologyCurrentRedshift",
];

/// What the reader uses from the parameter file.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Parameters {
    /// `TopGridDimensions`: level 0's cells per axis.
    pub top_dims: [i64; 3],
    /// `DomainLeftEdge` (code length).
    pub left: [f64; 3],
    /// `DomainRightEdge`.
    pub right: [f64; 3],
    /// `InitialTime` (code time) of this output.
    pub time: f64,
    /// `Gamma`, the adiabatic index.
    pub gamma: Option<f64>,
    /// `Mu`, the mean molecular weight, when the run set it.
    pub mu: Option<f64>,
    /// `HydroMethod` (2 is ZEUS, whose `TotalEnergy` holds the internal energy).
    pub hydro_method: Option<i64>,
    /// `DualEnergyFormalism`: a `GasEnergy` field is evolved beside `TotalEnergy`.
    pub dual_energy: bool,
    /// `ComovingCoordinates`: units follow from the cosmology, not from the file.
    pub comoving: bool,
    /// The cosmology of a comoving run whose file gives every one of [`COSMOLOGY_KEYS`]
    /// (`None` for other runs: their units do not follow from it).
    pub cosmology: Option<Cosmology>,
    /// `CosmologyOmegaLambdaNow`, where given.
    pub omega_lambda: Option<f64>,
    /// `OutputTemperature`: a `Temperature` dataset was written beside the baryon fields.
    pub output_temperature: bool,
    /// `WriteGhostZones`: datasets hold the ghost zones too.
    pub write_ghost_zones: bool,
    /// Code units: from the cosmology in a comoving run that gives it, else from
    /// `LengthUnits`, `TimeUnits` and `DensityUnits`.
    pub units: Units,
    /// True when the units are known: a comoving run with its cosmology, or another run
    /// with `LengthUnits` and `TimeUnits`.
    pub units_given: bool,
    /// `DataLabel[i]` in order of `i`: the baryon field names.
    pub labels: Vec<String>,
}

impl Parameters {
    /// Parse the parameter file text; `Fail` carries the line.
    pub fn parse(text: &str) -> std::result::Result<Parameters, Fail> {
        let mut map: HashMap<&str, Value> = HashMap::new();
        let mut labels: Vec<(usize, Value)> = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let Line::Entry(e) = parse_line(i + 1, line) else {
                continue;
            };
            if let Some(n) = e
                .key
                .strip_prefix("DataLabel[")
                .and_then(|r| r.strip_suffix(']'))
            {
                let n: usize = n.parse().ok().filter(|&n| n < MAX_LABELS).ok_or_else(|| {
                    e.value
                        .fail(format!("{}: index must be below {MAX_LABELS}", e.key))
                })?;
                if e.value.word().is_empty() {
                    return Err(e.value.fail(format!("{} has no value", e.key)));
                }
                labels.push((n, e.value));
            } else {
                map.insert(e.key, e.value);
            }
        }
        let get = |key: &str| map.get(key).copied();
        let need = |key: &str| {
            get(key).ok_or_else(|| Fail {
                line: text.lines().count().max(1),
                what: format!("no {key} line: an Enzo parameter file gives it"),
            })
        };
        let flag = |key: &str| -> std::result::Result<bool, Fail> {
            get(key).map_or(Ok(false), |v| v.int(key).map(|x| x != 0))
        };
        let opt_float = |key: &str| get(key).map(|v| v.float(key)).transpose();
        if let Some(v) = get("TopGridRank") {
            let rank = v.int("TopGridRank")?;
            if rank != 3 {
                return Err(v.fail(format!(
                    "TopGridRank is {rank}: only 3-D outputs can be read"
                )));
            }
        }
        let dims_v = need("TopGridDimensions")?;
        let top_dims = dims_v.ints3("TopGridDimensions")?;
        if top_dims.iter().any(|d| !(1..=MAX_DIM).contains(d)) {
            return Err(dims_v.fail(format!(
                "TopGridDimensions {top_dims:?} must be between 1 and {MAX_DIM}"
            )));
        }
        let left = need("DomainLeftEdge")?.floats3("DomainLeftEdge")?;
        let right = need("DomainRightEdge")?.floats3("DomainRightEdge")?;
        let length = opt_float("LengthUnits")?;
        let time_units = opt_float("TimeUnits")?;
        let comoving = flag("ComovingCoordinates")?;
        let mut c = [f64::NAN; 5];
        let mut complete = true;
        for (i, (v, key)) in c.iter_mut().zip(COSMOLOGY_KEYS).enumerate() {
            let Some(value) = get(key) else {
                complete = false;
                continue;
            };
            *v = value.float(key)?;
            // h, Omega_m and the box are positive; redshifts are above -1.
            let least = if i < 3 { 0.0 } else { -1.0 };
            if !(v.is_finite() && *v > least) {
                return Err(value.fail(format!("{key} is {v}: it must be above {least}")));
            }
        }
        let cosmology = (comoving && complete).then_some(Cosmology {
            hubble: c[0],
            omega_matter: c[1],
            box_size: c[2],
            initial_redshift: c[3],
            current_redshift: c[4],
        });
        // Enzo ignores `LengthUnits` and `TimeUnits` in a comoving run.
        let (units, units_given) = match (comoving, cosmology) {
            (_, Some(c)) => (Units::cosmological(&c), true),
            (true, None) => (Units::new(1.0, 1.0, 1.0), false),
            (false, None) => (
                Units::new(
                    length.unwrap_or(1.0),
                    time_units.unwrap_or(1.0),
                    opt_float("DensityUnits")?.unwrap_or(1.0),
                ),
                length.is_some() && time_units.is_some(),
            ),
        };
        // A time or Omega_Lambda of NaN or infinity would pass silently into every
        // consumer; nothing checks them later.
        let finite = |v: Value, key: &str| -> std::result::Result<f64, Fail> {
            let x = v.float(key)?;
            if !x.is_finite() {
                return Err(v.fail(format!("{key} is {x}: it must be a finite number")));
            }
            Ok(x)
        };
        let time = finite(need("InitialTime")?, "InitialTime")?;
        let omega_lambda = get("CosmologyOmegaLambdaNow")
            .map(|v| finite(v, "CosmologyOmegaLambdaNow"))
            .transpose()?;
        labels.sort_by_key(|(n, _)| *n);
        for (k, (n, v)) in labels.iter().enumerate() {
            if *n != k {
                return Err(v.fail(format!(
                    "DataLabel[{n}] follows {k} labels: the indices must run 0, 1, 2, ... without gaps or repeats"
                )));
            }
        }
        Ok(Parameters {
            top_dims,
            left,
            right,
            time,
            gamma: opt_float("Gamma")?,
            mu: opt_float("Mu")?,
            hydro_method: get("HydroMethod")
                .map(|v| v.int("HydroMethod"))
                .transpose()?,
            dual_energy: flag("DualEnergyFormalism")?,
            comoving,
            cosmology,
            omega_lambda,
            output_temperature: flag("OutputTemperature")?,
            write_ghost_zones: flag("WriteGhostZones")?,
            units,
            units_given,
            labels: labels.iter().map(|(_, v)| v.word().to_string()).collect(),
        })
    }

    /// Read and parse the parameter file at `path`.
    pub fn read(path: &Path) -> Result<Parameters> {
        let text = crate::io::text::read_text(path)?;
        Parameters::parse(&text).map_err(|f| f.at(path))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "InitialTime = 0.75\nTopGridRank = 3\nTopGridDimensions   = 16 16 8 \n\
        DomainLeftEdge = 0 0 0\nDomainRightEdge = 1 1 0.5\nGamma = 1.66667\n\
        DataLabel[1] = TotalEnergy\nDataLabel[0] = Density\n#TimeUnits = 5\n\
        LengthUnits = 3.0857e+21\nTimeUnits = 3.1e13\nDualEnergyFormalism = 1\n";

    #[test]
    fn parses_what_the_reader_needs() {
        let p = Parameters::parse(TEXT).unwrap();
        assert_eq!(p.top_dims, [16, 16, 8]);
        assert_eq!(p.right, [1.0, 1.0, 0.5]);
        assert_eq!(p.time, 0.75);
        assert_eq!(p.gamma, Some(1.66667));
        assert_eq!(p.labels, ["Density", "TotalEnergy"]);
        assert!(p.dual_energy && !p.output_temperature && !p.write_ghost_zones);
        assert!(p.units_given);
        assert_eq!(p.units.time, 3.1e13);
        assert_eq!(p.units.density, 1.0);
    }

    #[test]
    fn refuses_missing_and_malformed_values() {
        let e = Parameters::parse("InitialTime = 0\n").unwrap_err();
        assert!(e.what.contains("TopGridDimensions"), "{}", e.what);
        let bad = TEXT.replace("16 16 8", "16 x 8");
        assert_eq!(Parameters::parse(&bad).unwrap_err().line, 3);
        let bad = TEXT.replace("16 16 8", "16 0 8");
        assert!(Parameters::parse(&bad).is_err());
        let bad = TEXT.replace("TopGridRank = 3", "TopGridRank = 2");
        assert!(Parameters::parse(&bad).unwrap_err().what.contains("3-D"));
        let bad = TEXT.replace("DataLabel[0]", "DataLabel[2]");
        assert!(
            Parameters::parse(&bad)
                .unwrap_err()
                .what
                .contains("DataLabel")
        );
    }

    const COSMOLOGY: &str = "ComovingCoordinates = 1\nCosmologyHubbleConstantNow = 0.7\n\
        CosmologyOmegaMatterNow = 0.3\nCosmologyComovingBoxSize = 0.3\n\
        CosmologyInitialRedshift = 99\nCosmologyCurrentRedshift = 15\n";

    /// A comoving run's units are Enzo's cosmology units, checked against their
    /// definitions from G, the megaparsec and H0 = 100 h km/s/Mpc; its `LengthUnits` and
    /// `TimeUnits` lines are ignored, as Enzo ignores them.
    #[test]
    fn comoving_units_follow_from_the_cosmology() {
        let p = Parameters::parse(&format!("{TEXT}{COSMOLOGY}")).unwrap();
        assert!(p.comoving && p.units_given);
        let (h, om, bx, z, zi) = (0.7, 0.3, 0.3, 15.0, 99.0);
        let g = 6.67428e-8; // Enzo's GravConst
        let h0 = 100.0 * h * 1e5 / MPC_CM; // s^-1
        let rho0 = 3.0 * om * h0 * h0 / (8.0 * std::f64::consts::PI * g);
        let time = 1.0 / (4.0 * std::f64::consts::PI * g * rho0 * (1.0f64 + zi).powi(3)).sqrt();
        let comoving_length = MPC_CM * bx / h;
        let want = Units {
            density: rho0 * (1.0f64 + z).powi(3),
            length: comoving_length / (1.0 + z),
            time,
            velocity: comoving_length / time / (1.0 + zi),
        };
        let u = p.units;
        for (got, want, what) in [
            (u.density, want.density, "density"),
            (u.length, want.length, "length"),
            (u.time, want.time, "time"),
            (u.velocity, want.velocity, "velocity"),
        ] {
            // Enzo's constants were rounded from older values of G and the megaparsec:
            // they differ from these definitions by up to 2.6e-4.
            assert!(
                (got / want - 1.0).abs() < 5e-4,
                "{what}: {got} against {want}"
            );
        }
        // Without every Cosmology* line the units are unknown, LengthUnits or not.
        let partial = COSMOLOGY.replace("CosmologyCurrentRedshift = 15\n", "");
        let p = Parameters::parse(&format!("{TEXT}{partial}")).unwrap();
        assert!(p.comoving && !p.units_given && p.cosmology.is_none());
        let bad = COSMOLOGY.replace("BoxSize = 0.3", "BoxSize = -0.3");
        let e = Parameters::parse(&format!("{TEXT}{bad}")).unwrap_err();
        assert!(e.what.contains("CosmologyComovingBoxSize"), "{}", e.what);
        let bad = COSMOLOGY.replace("CurrentRedshift = 15", "CurrentRedshift = -1");
        assert!(Parameters::parse(&format!("{TEXT}{bad}")).is_err());
    }
}
