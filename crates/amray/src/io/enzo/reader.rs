//! Opening an Enzo output: parse the parameter and hierarchy files (text only), rebuild
//! the levels, check that every data file exists, list the fields from the first grid's
//! group, decide how `Temperature` is derived when it was not written, and build the
//! [`Hierarchy`] whose [`EnzoSource`] reads the grids later, on demand.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use super::grid_data::GridData;
use super::hierarchy_file::HierarchyFile;
use super::levels;
use super::params::Parameters;
use super::source::{EnzoSource, FieldKind, GridLoc};
use super::temperature::Recipe;
use crate::hierarchy::MAX_PATCH_SAMPLES;
use crate::io::hdf5;
use crate::io::{file, text::read_text};
use crate::{Centering, Error, Geometry, Hierarchy, HierarchyDesc, IBox, Result};

/// Choices the user can make when opening an Enzo output.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EnzoOptions {
    /// Mean molecular weight for a derived temperature; `None` takes the parameter
    /// file's `Mu`, else [`DEFAULT_MU`](super::DEFAULT_MU) (0.6).
    pub mu: Option<f64>,
}

/// A field that the output does not store but the reader computes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DerivedField {
    /// Its name in [`Hierarchy::fields`].
    pub name: String,
    /// How it is computed, with the constants used, for the user.
    pub how: String,
}

/// An opened Enzo output: the hierarchy and what the reader made up for it.
#[derive(Clone, Debug)]
pub struct EnzoOutput {
    /// The hierarchy, with lazily read grids.
    pub hierarchy: Hierarchy,
    /// Fields listed in the hierarchy that are derived rather than stored.
    pub derived: Vec<DerivedField>,
    /// What else the user should know, a line each: a comoving run's redshift and
    /// cosmology, and why no Temperature could be derived.
    pub notes: Vec<String>,
    /// A comoving run's redshift (`CosmologyCurrentRedshift`).
    pub redshift: Option<f64>,
    /// A comoving run's cosmology.
    pub cosmology: Option<crate::io::Cosmology>,
}

impl EnzoOutput {
    /// Fields listed in the hierarchy that are derived rather than stored.
    pub fn derived_fields(&self) -> &[DerivedField] {
        &self.derived
    }
}

/// Read the Enzo output at `path` with default options; see the [module docs](super).
pub fn read(path: &Path) -> Result<Hierarchy> {
    Ok(read_with(path, &EnzoOptions::default())?.hierarchy)
}

/// Read the Enzo output at `path` (its parameter file, its hierarchy file, or the
/// directory holding them).
pub fn read_with(path: &Path, options: &EnzoOptions) -> Result<EnzoOutput> {
    let param_path = super::parameter_file_for(path).unwrap_or_else(|| path.to_path_buf());
    let p = Parameters::read(&param_path)?;
    let mut h_name = param_path.clone().into_os_string();
    h_name.push(".hierarchy");
    let h_path = PathBuf::from(h_name);
    file::required(&h_path, || {
        format!("the parameter file {} needs it", param_path.display())
    })?;
    let text = read_text(&h_path)?;
    let hf = HierarchyFile::parse(&text).map_err(|f| f.at(&h_path))?;
    let layout = levels::layout(&hf, &p, &h_path)?;
    let origin = param_path.display().to_string();
    let dir = param_path.parent().unwrap_or(Path::new("."));
    let mut grids = Vec::with_capacity(layout.levels.len());
    for (l, level) in layout.levels.iter().enumerate() {
        let mut locs = Vec::with_capacity(level.len());
        for (patch, &g) in level.iter().enumerate() {
            let loc = grid_loc(&hf, g, (l, patch), dir, &h_path).map_err(|e| Error::InPatch {
                origin: origin.clone(),
                level: l,
                patch,
                name: format!("Enzo grid {}", hf.grids[g].id),
                cause: Box::new(e),
            })?;
            locs.push(loc);
        }
        grids.push(locs);
    }
    let root = grids[0][0].clone();
    let in_root = |e: Error| Error::InPatch {
        origin: origin.clone(),
        level: 0,
        patch: 0,
        name: format!("Enzo grid {}", root.id),
        cause: Box::new(e),
    };
    let file = hdf5::open(&root.data.file).map_err(in_root)?;
    let mut names = hdf5::datasets_3d(&file, &root.data.file, &root.data.group).map_err(in_root)?;
    // The parameter file's order (DataLabel) first, then what else the grid holds
    // (Temperature and other extra outputs), as the file lists them.
    names.sort_by_key(|n| p.labels.iter().position(|l| l == n).unwrap_or(usize::MAX));
    if names.is_empty() {
        return Err(in_root(Error::format(
            &root.data.file,
            format!("group /{} holds no 3-D datasets", root.data.group),
        )));
    }
    let mut fields: Vec<FieldKind> = names.iter().cloned().map(FieldKind::Stored).collect();
    let mut derived = Vec::new();
    let mut notes = Vec::new();
    if let Some(c) = p.cosmology {
        notes.push(format!(
            "comoving run at redshift {} (h = {}, Omega_m = {}, box {} Mpc/h); code units \
             from the cosmology",
            c.current_redshift, c.hubble, c.omega_matter, c.box_size
        ));
    }
    if !names.iter().any(|n| n == "Temperature") {
        // Without the inputs there is no Temperature: a note says why, and asking for it
        // lists the fields there are.
        match Recipe::new(&p, &names, options.mu) {
            Ok(recipe) => {
                derived.push(DerivedField {
                    name: "Temperature".into(),
                    how: recipe.note.clone(),
                });
                names.push("Temperature".into());
                fields.push(FieldKind::Temperature(recipe));
            }
            Err(why) => notes.push(format!("no Temperature: {why}")),
        }
    }
    let desc = HierarchyDesc {
        origin: origin.clone(),
        geometry: Geometry {
            prob_lo: p.left,
            prob_hi: p.right,
            domain: IBox::new([0; 3], p.top_dims),
        },
        ratios: layout.ratios,
        patches: layout.boxes,
        fields: names,
        centering: Centering::Cell,
        time: p.time,
    };
    let source = EnzoSource {
        origin,
        grids,
        fields,
        files: Mutex::new(std::iter::once((root.data.file.clone(), Arc::new(file))).collect()),
    };
    Ok(EnzoOutput {
        hierarchy: Hierarchy::new(desc, Arc::new(source))?,
        derived,
        notes,
        redshift: p.cosmology.map(|c| c.current_redshift),
        cosmology: p.cosmology.map(|c| crate::io::Cosmology {
            hubble: c.hubble,
            omega_matter: c.omega_matter,
            omega_lambda: p.omega_lambda,
            comoving_box: Some(c.box_size),
        }),
    })
}

/// Where grid `g`'s data are; its data file must exist.
fn grid_loc(
    hf: &HierarchyFile,
    g: usize,
    (level, patch): (usize, usize),
    dir: &Path,
    h_path: &Path,
) -> Result<GridLoc> {
    let e = &hf.grids[g];
    let Some((name, line)) = &e.file else {
        return Err(Error::format(
            h_path,
            format!("grid {} (line {}) has no BaryonFileName", e.id, e.line),
        ));
    };
    // Enzo writes the name as the run saw it (`./DD0003/DD0003.cpu0000`, or bare);
    // the file is beside the parameter file wherever the output was moved, as yt
    // assumes too. Taking the last component also keeps reads inside the output.
    let Some(base) = Path::new(name).file_name() else {
        return Err(Error::Parse {
            path: h_path.to_path_buf(),
            line: *line,
            what: format!("grid {}: BaryonFileName {name:?} names no file", e.id),
        });
    };
    let file = dir.join(base);
    file::required(&file, || {
        format!(
            "{} (line {line}) names it as BaryonFileName of grid {}",
            h_path.display(),
            e.id
        )
    })?;
    let stored = IBox::new([0; 3], e.dimension);
    if stored.num_cells().is_none_or(|n| n > MAX_PATCH_SAMPLES) {
        return Err(Error::BoxTooLarge {
            origin: h_path.display().to_string(),
            level,
            patch,
            bx: format!(
                "GridDimension {:?} of grid {} (line {})",
                e.dimension, e.id, e.line
            ),
            cells: e
                .dimension
                .iter()
                .map(|&d| d as u128)
                .product::<u128>()
                .to_string(),
            limit: MAX_PATCH_SAMPLES,
        });
    }
    Ok(GridLoc {
        id: e.id,
        data: GridData {
            file,
            group: format!("Grid{:08}", e.id),
            dimension: e.dimension,
            active: IBox::new(e.start, [0, 1, 2].map(|a| e.end[a] + 1)),
            hierarchy: h_path.to_path_buf(),
        },
    })
}
