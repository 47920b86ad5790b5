//! The Athena++ reader's lazy [`FieldSource`]: a stored meshblock's variable is one
//! hyperslab `[variable, block, :, :, :]` of its dataset, read when asked for; a refined
//! block's is the mean of its children's `2 x 2 x 2` cells (or `2 x 2` in 2-D), read or
//! averaged in turn, so a coarse patch costs one read of the leaves under it. The derived
//! temperature is computed per patch from that patch's `press` and `rho`. Every error
//! names the patch: the meshblock, or the refined block's level and location.

use std::path::PathBuf;
use std::sync::Arc;

use hdf5_reader::{Datatype, Hdf5File, SliceInfo, SliceInfoElem};

use super::header::Header;
use super::tree::Node;
use crate::io::hdf5::decode_error;
use crate::{Error, FieldArray, FieldSource, IBox, Result};

/// What one of the hierarchy's fields is.
#[derive(Clone, Debug)]
pub(super) enum FieldKind {
    /// Variable `index` of dataset `dataset`.
    Stored {
        /// The dataset (`prim`, `cons`, `B`...).
        dataset: String,
        /// Its index on the dataset's first axis.
        index: usize,
    },
    /// `factor * press / rho`, from the fields of those indices.
    Temperature {
        /// The field index of `press`.
        press: usize,
        /// The field index of `rho`.
        rho: usize,
        /// `mu m_H / k_B` in the file's units taken as CGS.
        factor: f64,
    },
}

/// Field data of an `.athdf` file, read on demand.
pub(super) struct AthenaSource {
    /// The file.
    pub path: PathBuf,
    /// The opened file.
    pub file: Arc<Hdf5File>,
    /// Root attributes.
    pub header: Header,
    /// Per level, per patch: stored or refined.
    pub nodes: Vec<Vec<Node>>,
    /// Per level, per patch: its box (for offsets and messages).
    pub boxes: Vec<Vec<IBox>>,
    /// Per field of the hierarchy.
    pub fields: Vec<FieldKind>,
}

impl std::fmt::Debug for AthenaSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // The open HDF5 handle has no useful Debug form.
        f.debug_struct("AthenaSource")
            .field("path", &self.path)
            .field("fields", &self.fields)
            .finish_non_exhaustive()
    }
}

impl AthenaSource {
    /// A stored field of a patch: read for a leaf, averaged for a refined block.
    fn stored(
        &self,
        level: usize,
        patch: usize,
        dataset: &str,
        index: usize,
    ) -> Result<FieldArray> {
        match &self.nodes[level][patch] {
            Node::Leaf(b) => self.read_block(*b, dataset, index),
            Node::Refined(children) => {
                let h = &self.header;
                let [nx, ny, nz] = h.block.map(|n| n as usize);
                let r = h.ratio.map(|n| n as usize);
                let mut sum = vec![0.0f64; nx * ny * nz];
                for &(child, off) in children {
                    let fine = self.stored(level + 1, child, dataset, index)?;
                    let off = off.map(|o| o as usize);
                    // Child cell (i, j, k) lies in this block's cell
                    // (off * n / r + (i, j, k) / r) on each axis.
                    let mut c = 0;
                    for k in 0..nz {
                        let pk = (off[2] * nz + k) / r[2];
                        for j in 0..ny {
                            let pj = (off[1] * ny + j) / r[1];
                            let row = (pk * ny + pj) * nx;
                            for i in 0..nx {
                                sum[row + (off[0] * nx + i) / r[0]] += fine.get(c);
                                c += 1;
                            }
                        }
                    }
                }
                // A uniform mesh: every child cell has the same volume, so the volume
                // average is the plain mean.
                let cells = (r[0] * r[1] * r[2]) as f64;
                Ok(FieldArray::F64(
                    sum.into_iter().map(|s| s / cells).collect(),
                ))
            }
        }
    }

    /// Variable `index` of dataset `dataset` of meshblock `b`, x fastest.
    fn read_block(&self, b: usize, dataset: &str, index: usize) -> Result<FieldArray> {
        let object = format!("/{dataset}");
        let ds = self
            .file
            .dataset(&object)
            .map_err(|e| decode_error(&self.path, &object, e))?;
        let whole = |n: i64| SliceInfoElem::Slice {
            start: 0,
            end: n as u64,
            step: 1,
        };
        let [nx, ny, nz] = self.header.block;
        let selection = SliceInfo {
            selections: vec![
                SliceInfoElem::Index(index as u64),
                SliceInfoElem::Index(b as u64),
                whole(nz),
                whole(ny),
                whole(nx),
            ],
        };
        let what = format!("{object}[{index}, {b}, :, :, :]");
        let decode = |e| decode_error(&self.path, &what, e);
        match ds.dtype() {
            Datatype::FloatingPoint { size: 4, .. } => Ok(FieldArray::F32(
                ds.read_slice::<f32>(&selection)
                    .map_err(decode)?
                    .iter()
                    .copied()
                    .collect(),
            )),
            Datatype::FloatingPoint { size: 8, .. } => Ok(FieldArray::F64(
                ds.read_slice::<f64>(&selection)
                    .map_err(decode)?
                    .iter()
                    .copied()
                    .collect(),
            )),
            other => Err(Error::format(
                &self.path,
                format!("dataset {object} holds {other:?}: only 32- and 64-bit floats can be read"),
            )),
        }
    }

    fn field(&self, level: usize, patch: usize, field: usize) -> Result<FieldArray> {
        match &self.fields[field] {
            FieldKind::Stored { dataset, index } => self.stored(level, patch, dataset, *index),
            FieldKind::Temperature { press, rho, factor } => {
                let p = self.field(level, patch, *press)?;
                let d = self.field(level, patch, *rho)?;
                Ok(FieldArray::F64(
                    (0..p.len()).map(|i| factor * p.get(i) / d.get(i)).collect(),
                ))
            }
        }
    }

    /// How a patch is named in messages.
    fn name(&self, level: usize, patch: usize) -> String {
        match &self.nodes[level][patch] {
            Node::Leaf(b) => format!("Athena++ meshblock {b}"),
            Node::Refined(_) => format!(
                "refined block {} (averaged from its children)",
                self.boxes[level][patch]
            ),
        }
    }
}

impl FieldSource for AthenaSource {
    fn read(&self, level: usize, patch: usize, field: usize) -> Result<FieldArray> {
        let known = self.nodes.get(level).is_some_and(|l| patch < l.len());
        if !known || field >= self.fields.len() {
            return Err(Error::format(
                &self.path,
                format!("no field {field} of patch {patch} on level {level}"),
            ));
        }
        self.field(level, patch, field).map_err(|e| Error::InPatch {
            origin: self.path.display().to_string(),
            level,
            patch,
            name: self.name(level, patch),
            cause: Box::new(e),
        })
    }
}
