//! Opening a FLASH file: the block size and time from the scalar tables, the variable
//! names, and per block its level and bounding box, checked against each other and
//! placed on their level's grid; then the [`Hierarchy`] whose [`FlashSource`] reads
//! blocks on demand.

use std::path::Path;
use std::sync::Arc;

use hdf5_reader::group::Group;

use super::source::FlashSource;
use crate::hierarchy::MAX_PATCH_SAMPLES;
use crate::io::hdf5;
use crate::{Centering, Error, Geometry, Hierarchy, HierarchyDesc, IBox, Result};

/// Most blocks accepted (PARAMESH runs rarely exceed a few million).
const MAX_BLOCKS: u64 = 1 << 26;
/// Most variables, levels and scalar-table entries accepted.
const MAX_VARS: u64 = 1024;
const MAX_LEVELS: i64 = 64;
const MAX_TABLE: u64 = 1 << 16;
/// How far a bounding box may be off its level's grid, in cells.
const GRID_TOLERANCE: f64 = 1e-6;
/// FLASH's names for the fields the optical model looks up by its own names.
const RENAMED: [(&str, &str); 2] = [("dens", "density"), ("temp", "temperature")];

/// An opened FLASH file: the hierarchy and what the reader says about it.
#[derive(Clone, Debug)]
pub struct FlashOutput {
    /// The hierarchy, with lazily read blocks.
    pub hierarchy: Hierarchy,
    /// The variables' names in the file, in the order of the hierarchy's fields.
    pub variables: Vec<String>,
    /// One line each: the renamed variables.
    pub notes: Vec<String>,
}

/// Read the FLASH file at `path`; see the [module docs](super).
pub fn read(path: &Path) -> Result<FlashOutput> {
    let file = hdf5::open(path)?;
    let root = file
        .root_group()
        .map_err(|e| hdf5::decode_error(path, "/", e))?;
    let ints = table(&root, path, "integer scalars")?;
    let reals = table(&root, path, "real scalars")?;
    let int = |key: &str| -> Result<i64> {
        match ints.iter().find(|(k, _)| k == key) {
            Some((_, v)) if v.fract() == 0.0 => Ok(*v as i64),
            Some((_, v)) => Err(Error::format(
                path,
                format!("/integer scalars: {key} is {v}, not an integer"),
            )),
            None => Err(Error::format(
                path,
                format!("/integer scalars has no {key}: it is needed for the block size"),
            )),
        }
    };
    let block = [int("nxb")?, int("nyb")?, int("nzb")?];
    if block.iter().any(|&n| !(1..=4096).contains(&n)) {
        return Err(Error::format(
            path,
            format!("/integer scalars: nxb, nyb, nzb are {block:?}: each must be 1 to 4096"),
        ));
    }
    if block.contains(&1) || ints.iter().any(|(k, v)| k == "dimensionality" && *v != 3.0) {
        return Err(Error::format(
            path,
            format!("blocks of {block:?} cells: only 3-D FLASH files can be read"),
        ));
    }
    let time = match reals.iter().find(|(k, _)| k == "time") {
        Some((_, t)) if t.is_finite() => *t,
        Some((_, t)) => return Err(Error::format(path, format!("/real scalars: time is {t}"))),
        None => return Err(Error::format(path, "/real scalars has no time")),
    };
    let variables = variables(&root, path)?;
    let levels_ds = hdf5::dataset(&root, path, "", "refine level")?;
    let n = match levels_ds.shape() {
        [n] if (1..=MAX_BLOCKS).contains(n) => *n,
        shape => {
            return Err(Error::format(
                path,
                format!("dataset /refine level has shape {shape:?}: 1 to {MAX_BLOCKS} blocks"),
            ));
        }
    };
    if let Some((_, g)) = ints.iter().find(|(k, _)| k == "globalnumblocks")
        && *g != n as f64
    {
        return Err(Error::format(
            path,
            format!("/integer scalars: globalnumblocks is {g}, but /refine level lists {n} blocks"),
        ));
    }
    let levels = hdf5::integers(&levels_ds, path, "/refine level", &[n])?;
    let bb_ds = hdf5::dataset(&root, path, "", "bounding box")?;
    let bb = per_block(
        hdf5::numbers(&bb_ds, path, "/bounding box", &[n, 3, 2]),
        &bb_ds,
        n,
        path,
    )?;
    let nt_ds = hdf5::dataset(&root, path, "", "node type")?;
    per_block(
        hdf5::integers(&nt_ds, path, "/node type", &[n]),
        &nt_ds,
        n,
        path,
    )?;
    let cells = block.iter().map(|&v| v as u64).product::<u64>();
    if cells > MAX_PATCH_SAMPLES {
        return Err(Error::format(
            path,
            format!("blocks of {block:?} cells are too large"),
        ));
    }
    for v in &variables {
        let ds = hdf5::dataset(&root, path, "", v)?;
        let want = [n, block[2] as u64, block[1] as u64, block[0] as u64];
        per_block(
            hdf5::check_shape(&ds, path, &format!("/{v}"), &want),
            &ds,
            n,
            path,
        )?;
    }
    let (geometry, patches, blocks) = place(&levels, &bb, block, path)?;
    let mut notes = Vec::new();
    let fields: Vec<String> = variables
        .iter()
        .map(|v| match RENAMED.iter().find(|(from, _)| from == v) {
            Some((from, to)) if !variables.iter().any(|o| o == to) => {
                notes.push(format!("FLASH's {from} is named {to}"));
                to.to_string()
            }
            _ => v.clone(),
        })
        .collect();
    let ratios = vec![[2; 3]; patches.len() - 1];
    let desc = HierarchyDesc {
        origin: path.display().to_string(),
        geometry,
        ratios,
        patches,
        fields,
        centering: Centering::Cell,
        time,
    };
    let source = FlashSource {
        path: path.to_path_buf(),
        file: Arc::new(file),
        blocks,
        datasets: variables.clone(),
        block,
    };
    Ok(FlashOutput {
        hierarchy: Hierarchy::new(desc, Arc::new(source))?,
        variables,
        notes,
    })
}

/// A per-block table's result, with its first dimension compared to the block count
/// for a clearer message when they disagree.
fn per_block<T>(r: Result<T>, ds: &hdf5_reader::Dataset, n: u64, path: &Path) -> Result<T> {
    r.map_err(|e| match ds.shape().first() {
        Some(&m) if m != n => Error::format(
            path,
            format!(
                "dataset /{} holds {m} blocks, but /refine level lists {n}",
                ds.name().trim_start_matches('/')
            ),
        ),
        _ => e,
    })
}

/// One of FLASH's `(name, value)` tables.
fn table(root: &Group, path: &Path, name: &str) -> Result<Vec<(String, f64)>> {
    let ds = hdf5::dataset(root, path, "", name)?;
    hdf5::named_numbers(&ds, path, &format!("/{name}"), MAX_TABLE)
}

/// The variables' names (`unknown names`, shaped `(nvar, 1)`).
fn variables(root: &Group, path: &Path) -> Result<Vec<String>> {
    let ds = hdf5::dataset(root, path, "", "unknown names")?;
    let ok = match ds.shape() {
        [n, 1] | [n] => (1..=MAX_VARS).contains(n),
        _ => false,
    };
    let names = if ok { ds.read_strings().ok() } else { None };
    let Some(names) = names else {
        return Err(Error::format(
            path,
            format!(
                "dataset /unknown names is {:?} of shape {:?}: a list of 1 to {MAX_VARS} names",
                ds.dtype(),
                ds.shape()
            ),
        ));
    };
    Ok(names.into_iter().map(|s| s.trim().to_string()).collect())
}

/// Level 0's geometry from the root blocks, and each block's box on its level: per
/// level the boxes and the file's block index of each.
#[allow(clippy::type_complexity)]
fn place(
    levels: &[i64],
    bb: &[f64],
    block: [i64; 3],
    path: &Path,
) -> Result<(Geometry, Vec<Vec<IBox>>, Vec<Vec<usize>>)> {
    let lo_of = |b: usize| [0, 1, 2].map(|a| bb[6 * b + 2 * a]);
    let hi_of = |b: usize| [0, 1, 2].map(|a| bb[6 * b + 2 * a + 1]);
    let top = levels.iter().copied().max().unwrap_or(0);
    if let Some((b, l)) = levels
        .iter()
        .enumerate()
        .find(|(_, l)| !(1..=MAX_LEVELS).contains(l))
    {
        return Err(Error::format(
            path,
            format!(
                "/refine level: block {} is at level {l}: levels are 1 to {MAX_LEVELS}",
                b + 1
            ),
        ));
    }
    let roots: Vec<usize> = (0..levels.len()).filter(|&b| levels[b] == 1).collect();
    let Some(&first) = roots.first() else {
        return Err(Error::format(path, "/refine level: no block is at level 1"));
    };
    let dx0 = [0, 1, 2].map(|a| (hi_of(first)[a] - lo_of(first)[a]) / block[a] as f64);
    if dx0.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
        return Err(Error::format(
            path,
            format!(
                "/bounding box of block {}: {:?} to {:?}",
                first + 1,
                lo_of(first),
                hi_of(first)
            ),
        ));
    }
    let dom_lo = [0, 1, 2].map(|a| {
        roots
            .iter()
            .map(|&b| lo_of(b)[a])
            .fold(f64::INFINITY, f64::min)
    });
    let dom_hi = [0, 1, 2].map(|a| {
        roots
            .iter()
            .map(|&b| hi_of(b)[a])
            .fold(f64::NEG_INFINITY, f64::max)
    });
    let mut patches = vec![Vec::new(); top as usize];
    let mut blocks = vec![Vec::new(); top as usize];
    for (b, &level) in levels.iter().enumerate() {
        let l = (level - 1) as usize;
        let mut lo = [0i64; 3];
        for a in 0..3 {
            let dx = dx0[a] / (1u64 << l) as f64;
            let u = (lo_of(b)[a] - dom_lo[a]) / dx;
            let w = (hi_of(b)[a] - lo_of(b)[a]) / dx;
            let off_grid = (u - u.round()).abs() > GRID_TOLERANCE
                || (w - block[a] as f64).abs() > GRID_TOLERANCE
                || !(u.is_finite() && u.abs() < (1u64 << 40) as f64);
            if off_grid {
                return Err(Error::format(
                    path,
                    format!(
                        "/bounding box of block {} ({:?} to {:?}) is not {block:?} cells of \
                         level {} (cell size {:?}) on that level's grid",
                        b + 1,
                        lo_of(b),
                        hi_of(b),
                        l + 1,
                        dx0.map(|d| d / (1u64 << l) as f64)
                    ),
                ));
            }
            lo[a] = u.round() as i64;
        }
        patches[l].push(IBox::new(lo, [0, 1, 2].map(|a| lo[a] + block[a])));
        blocks[l].push(b);
    }
    if let Some(l) = patches.iter().position(Vec::is_empty) {
        return Err(Error::format(
            path,
            format!(
                "/refine level: no block is at level {}, below level {top}",
                l + 1
            ),
        ));
    }
    let cells = [0, 1, 2].map(|a| ((dom_hi[a] - dom_lo[a]) / dx0[a]).round() as i64);
    let geometry = Geometry {
        prob_lo: dom_lo,
        prob_hi: dom_hi,
        domain: IBox::new([0; 3], cells),
    };
    Ok((geometry, patches, blocks))
}
