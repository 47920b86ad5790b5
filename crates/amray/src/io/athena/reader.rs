//! Opening an `.athdf` file: the header, the per-block index datasets, the shapes of
//! the data datasets, the levels rebuilt from the leaves ([`super::tree`]), the fields
//! (the file's variables, `density` for `rho`, and the derived `temperature`), and the
//! [`Hierarchy`] whose [`AthenaSource`] reads the blocks later, on demand.

use std::path::Path;
use std::sync::Arc;

use hdf5_reader::Datatype;

use super::header::Header;
use super::source::{AthenaSource, FieldKind};
use super::tree;
use super::values;
use crate::io::enzo::temperature::{DEFAULT_MU, K_B, M_H};
use crate::io::{Dataset, Format, hdf5};
use crate::{Centering, Error, Geometry, Hierarchy, HierarchyDesc, IBox, Result};

/// Read the Athena++ output at `path`; see the [module docs](super).
pub fn read(path: &Path) -> Result<Dataset> {
    let file = hdf5::open(path)?;
    let h = Header::read(&file, path)?;
    let n = h.blocks as u64;
    let levels = values::dataset(&file, path, "Levels", &[n])?;
    let locations = values::dataset(&file, path, "LogicalLocations", &[n, 3])?;
    let faces = [0, 1, 2].map(|a| {
        let name = format!("x{}f", a + 1);
        values::dataset(&file, path, &name, &[n, h.block[a] as u64 + 1])
    });
    let [f1, f2, f3] = faces;
    let faces = [f1?, f2?, f3?];
    for (name, nvar) in &h.datasets {
        check_data(&file, path, &h, name, *nvar)?;
    }
    let layout = tree::layout(&h, path, &levels, &locations, &faces)?;

    let mut names: Vec<String> = h.variables.iter().map(|v| v.name.clone()).collect();
    let mut fields: Vec<FieldKind> = h
        .variables
        .iter()
        .map(|v| FieldKind::Stored {
            dataset: v.dataset.clone(),
            index: v.index,
        })
        .collect();
    let mut notes = vec![format!(
        "{} stored meshblocks (the leaves); {} refined blocks above them averaged down from \
         their children",
        h.blocks,
        layout.nodes.iter().flatten().count() - h.blocks
    )];
    let find = |names: &[String], n: &str| names.iter().position(|s| s == n);
    if let (Some(rho), None) = (find(&names, "rho"), find(&names, "density")) {
        names.push("density".into());
        fields.push(fields[rho].clone());
        notes.push("density: the stored rho under the name the optical model uses".into());
    }
    match (find(&names, "press"), find(&names, "rho")) {
        (Some(press), Some(rho)) if find(&names, "temperature").is_none() => {
            let factor = DEFAULT_MU * M_H / K_B;
            names.push("temperature".into());
            fields.push(FieldKind::Temperature { press, rho, factor });
            notes.push(format!(
                "temperature derived: mu m_H press / (rho k_B) with mu = {DEFAULT_MU}, \
                 m_H = {M_H:e} g, k_B = {K_B:e} erg/K, taking the code units as CGS (press in \
                 erg/cm^3, rho in g/cm^3: yt's default for Athena++), so in K; a refined \
                 block's from its averaged press and rho"
            ));
        }
        (None, _) | (_, None) => {
            notes.push("no temperature: it needs the variables press and rho".into());
        }
        _ => {}
    }

    let origin = path.display().to_string();
    let n_levels = layout.boxes.len();
    let desc = HierarchyDesc {
        origin,
        geometry: Geometry {
            prob_lo: h.lo,
            prob_hi: h.hi,
            domain: IBox::new([0; 3], h.root),
        },
        ratios: vec![h.ratio; n_levels - 1],
        patches: layout.boxes.clone(),
        fields: names,
        centering: Centering::Cell,
        time: h.time,
    };
    let source = AthenaSource {
        path: path.to_path_buf(),
        file: Arc::new(file),
        header: h,
        nodes: layout.nodes,
        boxes: layout.boxes,
        fields,
    };
    let hierarchy = Hierarchy::new(desc, Arc::new(source))?;
    Ok(Dataset {
        notes,
        ..Dataset::new(Format::Athena, hierarchy)
    })
}

/// That dataset `name` is `(nvar, blocks, nx3, nx2, nx1)` floats, as the header says.
fn check_data(
    file: &hdf5_reader::Hdf5File,
    path: &Path,
    h: &Header,
    name: &str,
    nvar: usize,
) -> Result<()> {
    let object = format!("/{name}");
    let ds = file.dataset(&object).map_err(|e| {
        match file.root_group().and_then(|g| g.member_names()) {
            Ok((_, names)) => Error::format(
                path,
                format!(
                    "DatasetNames lists {name}, but there is no dataset {object}; / holds: {}",
                    names.join(", ")
                ),
            ),
            Err(_) => hdf5::decode_error(path, &object, e),
        }
    })?;
    let want = [
        nvar as u64,
        h.blocks as u64,
        h.block[2] as u64,
        h.block[1] as u64,
        h.block[0] as u64,
    ];
    if ds.shape() != want {
        return Err(Error::format(
            path,
            format!(
                "dataset {object} has shape {:?}, not the {want:?} (NumVariables, \
                 NumMeshBlocks, MeshBlockSize as z, y, x) the header gives",
                ds.shape()
            ),
        ));
    }
    if !matches!(ds.dtype(), Datatype::FloatingPoint { size: 4 | 8, .. }) {
        return Err(Error::format(
            path,
            format!(
                "dataset {object} holds {:?}: only 32- and 64-bit floats can be read",
                ds.dtype()
            ),
        ));
    }
    Ok(())
}
