//! The root attributes of an `.athdf` file, read and checked: the mesh (uniform
//! Cartesian only: `Coordinates` and the `RootGridX*` ratios say so), the root grid and
//! meshblock sizes, the block count, the levels, the time, and which variable is in which
//! dataset (`DatasetNames`, `NumVariables`, `VariableNames`, which must agree). Every
//! number is bounded here before anything is sized by it.

use std::path::Path;

use hdf5_reader::Hdf5File;

use super::values::{integers, numbers, strings};
use crate::hierarchy::MAX_PATCH_SAMPLES;
use crate::{Error, Result};

/// The most meshblocks a file may have (Athena++ runs reach 10^6; this is far above).
pub(super) const MAX_BLOCKS: i64 = 1 << 24;
/// The deepest level (a level's index range, root size times 2^level, stays in i64).
pub(super) const MAX_LEVEL: i64 = 30;
/// Root grid cells per axis.
const MAX_ROOT: i64 = 1 << 20;

/// What the root attributes say.
#[derive(Clone, Debug)]
pub(super) struct Header {
    /// `RootGridSize`: level 0's cells per axis.
    pub root: [i64; 3],
    /// `MeshBlockSize`: every block's cells per axis.
    pub block: [i64; 3],
    /// Refinement ratio per axis: 2, or 1 on an axis of one cell (2-D and 1-D runs).
    pub ratio: [i64; 3],
    /// The domain's low corner (`RootGridX*[0]`).
    pub lo: [f64; 3],
    /// Its high corner (`RootGridX*[1]`).
    pub hi: [f64; 3],
    /// `NumMeshBlocks`.
    pub blocks: usize,
    /// `MaxLevel`: the finest level, 0 being the root.
    pub max_level: usize,
    /// `Time`.
    pub time: f64,
    /// Per variable: its name, its dataset and its index there.
    pub variables: Vec<Variable>,
    /// Per dataset: its name and number of variables.
    pub datasets: Vec<(String, usize)>,
}

/// One variable of the file.
#[derive(Clone, Debug)]
pub(super) struct Variable {
    /// Its name in `VariableNames`.
    pub name: String,
    /// The dataset holding it.
    pub dataset: String,
    /// Its index on that dataset's first axis.
    pub index: usize,
}

impl Header {
    /// Read and check the root attributes of `file` (at `path`).
    pub fn read(file: &Hdf5File, path: &Path) -> Result<Header> {
        let bad = |what: String| Error::format(path, what);
        let coords = strings(file, path, "Coordinates")?;
        let coords = coords.first().map(|s| s.trim()).unwrap_or("");
        if coords != "cartesian" {
            return Err(bad(format!(
                "Coordinates is {coords:?}: only Cartesian meshes can be read"
            )));
        }
        let mut lo = [0.0; 3];
        let mut hi = [0.0; 3];
        for a in 0..3 {
            let name = format!("RootGridX{}", a + 1);
            let x = numbers(file, path, &name, 3)?;
            if x[2] != 1.0 {
                return Err(bad(format!(
                    "{name} gives the cell-size ratio {}: only uniform meshes (ratio 1) \
                     can be read",
                    x[2]
                )));
            }
            if !(x[0].is_finite() && x[1].is_finite() && x[0] < x[1]) {
                return Err(bad(format!(
                    "{name} gives the extent [{}, {}]: it needs finite min < max",
                    x[0], x[1]
                )));
            }
            [lo[a], hi[a]] = [x[0], x[1]];
        }
        let root = to3(integers(file, path, "RootGridSize", 3, 1..=MAX_ROOT)?);
        let block = to3(integers(file, path, "MeshBlockSize", 3, 1..=MAX_ROOT)?);
        let ratio = root.map(|n| if n > 1 { 2 } else { 1 });
        for a in 0..3 {
            if root[a] % block[a] != 0 {
                return Err(bad(format!(
                    "MeshBlockSize {:?} does not divide RootGridSize {:?} (axis {})",
                    block,
                    root,
                    a + 1
                )));
            }
        }
        if block.iter().map(|&n| n as u64).product::<u64>() > MAX_PATCH_SAMPLES {
            return Err(bad(format!(
                "MeshBlockSize {block:?} holds more than {MAX_PATCH_SAMPLES} cells"
            )));
        }
        let blocks = integers(file, path, "NumMeshBlocks", 1, 1..=MAX_BLOCKS)?[0] as usize;
        let max_level = integers(file, path, "MaxLevel", 1, 0..=MAX_LEVEL)?[0] as usize;
        if max_level > 0 && (0..3).any(|a| block[a] % ratio[a] != 0) {
            return Err(bad(format!(
                "MeshBlockSize {block:?} is odd on a refined axis: a refined mesh needs \
                 even meshblocks"
            )));
        }
        let time = numbers(file, path, "Time", 1)?[0];
        let names = strings(file, path, "DatasetNames")?;
        let counts = integers(file, path, "NumVariables", names.len(), 0..=MAX_BLOCKS)?;
        let all = strings(file, path, "VariableNames")?;
        let total: i64 = counts.iter().sum();
        if total != all.len() as i64 {
            return Err(bad(format!(
                "NumVariables {counts:?} adds up to {total} variables, but VariableNames \
                 lists {}",
                all.len()
            )));
        }
        let mut variables = Vec::with_capacity(all.len());
        let mut names_iter = all.into_iter();
        for (dataset, &n) in names.iter().zip(&counts) {
            for index in 0..n as usize {
                let name = names_iter.next().unwrap_or_default();
                if variables.iter().any(|v: &Variable| v.name == name) {
                    return Err(bad(format!("VariableNames lists {name:?} twice")));
                }
                variables.push(Variable {
                    name,
                    dataset: dataset.clone(),
                    index,
                });
            }
        }
        let datasets = names
            .into_iter()
            .zip(counts.iter().map(|&n| n as usize))
            .collect();
        Ok(Header {
            root,
            block,
            ratio,
            lo,
            hi,
            blocks,
            max_level,
            time,
            variables,
            datasets,
        })
    }

    /// Cells per axis of level `l`'s whole domain.
    pub fn level_cells(&self, l: usize) -> [i64; 3] {
        [0, 1, 2].map(|a| self.root[a] * self.ratio[a].pow(l as u32))
    }

    /// Blocks per axis of level `l`'s whole domain.
    pub fn level_blocks(&self, l: usize) -> [i64; 3] {
        let n = self.level_cells(l);
        [0, 1, 2].map(|a| n[a] / self.block[a])
    }
}

fn to3(v: Vec<i64>) -> [i64; 3] {
    [v[0], v[1], v[2]]
}
