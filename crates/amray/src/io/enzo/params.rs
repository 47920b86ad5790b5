//! The Enzo parameter file (`DD0000/DD0000`): the top grid, the domain, the time, the
//! gas and unit constants, which outputs were written (`OutputTemperature`,
//! `WriteGhostZones`) and the baryon field names (`DataLabel[i]`). Only what the reader
//! needs is kept; every other line is skipped, whatever it holds.

use std::collections::HashMap;
use std::path::Path;

use super::keyvalue::{Line, Value, parse_line};
use crate::Result;
use crate::io::plotfile::Fail;

/// Largest `TopGridDimensions` per axis accepted (Enzo stores indices in `int`).
pub(super) const MAX_DIM: i64 = i32::MAX as i64;
/// More `DataLabel` entries than this are refused: Enzo's `MAX_NUMBER_OF_BARYON_FIELDS`
/// is a few dozen.
const MAX_LABELS: usize = 1024;

/// CGS values of Enzo's code units; each is 1 when the file does not give it, as in
/// Enzo's own `GetUnits` for non-cosmological runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Units {
    /// `LengthUnits`: cm per code length.
    pub length: f64,
    /// `TimeUnits`: s per code time.
    pub time: f64,
    /// `DensityUnits`: g cm^-3 per code density.
    pub density: f64,
}

impl Units {
    /// cm/s per code velocity: `LengthUnits / TimeUnits`.
    pub fn velocity(&self) -> f64 {
        self.length / self.time
    }
}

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
    /// `OutputTemperature`: a `Temperature` dataset was written beside the baryon fields.
    pub output_temperature: bool,
    /// `WriteGhostZones`: datasets hold the ghost zones too.
    pub write_ghost_zones: bool,
    /// Code units, and whether the file gave `LengthUnits` and `TimeUnits`.
    pub units: Units,
    /// True when `LengthUnits` and `TimeUnits` were both in the file.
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
        let units = Units {
            length: length.unwrap_or(1.0),
            time: time_units.unwrap_or(1.0),
            density: opt_float("DensityUnits")?.unwrap_or(1.0),
        };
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
            time: need("InitialTime")?.float("InitialTime")?,
            gamma: opt_float("Gamma")?,
            mu: opt_float("Mu")?,
            hydro_method: get("HydroMethod")
                .map(|v| v.int("HydroMethod"))
                .transpose()?,
            dual_energy: flag("DualEnergyFormalism")?,
            comoving: flag("ComovingCoordinates")?,
            output_temperature: flag("OutputTemperature")?,
            write_ghost_zones: flag("WriteGhostZones")?,
            units,
            units_given: length.is_some() && time_units.is_some(),
            labels: labels.iter().map(|(_, v)| v.word().to_string()).collect(),
        })
    }

    /// Read and parse the parameter file at `path`.
    pub fn read(path: &Path) -> Result<Parameters> {
        let text = crate::io::plotfile::read_text(path)?;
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
}
