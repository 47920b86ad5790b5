//! Opening a Chombo file: the components from the root attributes, per level the ratio,
//! cell size, boxes, offsets and ghost layer, checked against each other, and the
//! [`Hierarchy`] whose [`ChomboSource`] reads boxes on demand.

use std::path::Path;
use std::sync::Arc;

use hdf5_reader::Hdf5File;
use hdf5_reader::group::Group;

use super::source::{ChomboSource, Field, LevelData};
use super::temperature::{Recipe, STORED};
use crate::hierarchy::MAX_PATCH_SAMPLES;
use crate::io::hdf5;
use crate::{Centering, Error, Geometry, Hierarchy, HierarchyDesc, IBox, Result};

/// Most levels and components accepted (Chombo allows far fewer of either).
const MAX_LEVELS: usize = 64;
const MAX_COMPONENTS: i64 = 4096;
/// Most boxes on one level.
const MAX_BOXES: u64 = 1 << 24;
/// The members of Chombo's box type, lo then hi, i j k.
const BOX: [&str; 6] = ["lo_i", "lo_j", "lo_k", "hi_i", "hi_j", "hi_k"];
/// The members of Chombo's integer vector type.
const INTVECT: [&str; 3] = ["intvecti", "intvectj", "intvectk"];
/// The datasets of a level.
pub(super) const DATA: &str = "data:datatype=0";
const OFFSETS: &str = "data:offsets=0";

/// An opened Chombo file: the hierarchy and what the reader made up for it.
#[derive(Clone, Debug)]
pub struct ChomboOutput {
    /// The hierarchy, with lazily read boxes.
    pub hierarchy: Hierarchy,
    /// One line each: the derived temperature, or why there is none.
    pub notes: Vec<String>,
}

/// Read the Chombo file at `path`; see the [module docs](super).
pub fn read(path: &Path) -> Result<ChomboOutput> {
    let file = hdf5::open(path)?;
    let root = file
        .root_group()
        .map_err(|e| hdf5::decode_error(path, "/", e))?;
    if root.group("Chombo_global").is_err() {
        return Err(Error::format(
            path,
            "no group /Chombo_global: not a Chombo file (FLASH files are read by the \
             name *_hdf5_plt_cnt_NNNN or *_hdf5_chk_NNNN, Athena++ ones as .athdf)",
        ));
    }
    let global = hdf5::group(&file, path, "Chombo_global")?;
    let dim = hdf5::attribute(&global, path, "/Chombo_global", "SpaceDim")?;
    let dim = hdf5::attr_int(&dim, path, "/Chombo_global")?;
    if dim != 3 {
        return Err(Error::format(
            path,
            format!("SpaceDim is {dim}: only 3-D Chombo files can be read"),
        ));
    }
    let names = components(&root, path)?;
    let time = time(&root, path)?;
    let mut levels = Vec::new();
    for l in 0.. {
        let name = format!("level_{l}");
        if root.group(&name).is_err() {
            break;
        }
        if l >= MAX_LEVELS {
            return Err(Error::format(
                path,
                format!("more than {MAX_LEVELS} levels"),
            ));
        }
        levels.push(level(&file, path, l, names.len())?);
    }
    if levels.is_empty() {
        return Err(Error::format(
            path,
            "no group /level_0: the file holds no level",
        ));
    }
    let mut ratios = Vec::with_capacity(levels.len() - 1);
    for l in 1..levels.len() {
        let r = levels[l - 1].ratio;
        let (coarse, fine) = (levels[l - 1].dx, levels[l].dx);
        if ((coarse / r as f64) - fine).abs() > 1e-9 * coarse {
            return Err(Error::format(
                path,
                format!(
                    "/level_{l}: dx {fine} is not dx {coarse} of level {} over its ref_ratio {r}",
                    l - 1
                ),
            ));
        }
        ratios.push([r; 3]);
    }
    let mut fields: Vec<Field> = (0..names.len()).map(Field::Stored).collect();
    let mut all = names.clone();
    let mut notes = Vec::new();
    if !names.iter().any(|n| STORED.contains(&n.as_str())) {
        match Recipe::new(&names) {
            Ok(recipe) => {
                notes.push(recipe.note.clone());
                all.push("temperature".into());
                fields.push(Field::Temperature(recipe));
            }
            Err(why) => notes.push(format!("no temperature: {why}")),
        }
    }
    let dx0 = levels[0].dx;
    let domain = levels[0].domain;
    let desc = HierarchyDesc {
        origin: path.display().to_string(),
        geometry: Geometry {
            prob_lo: domain.lo.map(|v| v as f64 * dx0),
            prob_hi: domain.hi.map(|v| v as f64 * dx0),
            domain,
        },
        ratios,
        patches: levels.iter().map(|l| l.boxes.clone()).collect(),
        fields: all,
        centering: Centering::Cell,
        time,
    };
    let source = ChomboSource {
        path: path.to_path_buf(),
        file: Arc::new(file),
        levels: levels.into_iter().map(|l| l.data).collect(),
        fields,
    };
    Ok(ChomboOutput {
        hierarchy: Hierarchy::new(desc, Arc::new(source))?,
        notes,
    })
}

/// The component names, `component_0 .. component_{num_components - 1}`.
fn components(root: &Group, path: &Path) -> Result<Vec<String>> {
    let n = hdf5::attribute(root, path, "/", "num_components")?;
    let n = hdf5::attr_int(&n, path, "/")?;
    if !(1..=MAX_COMPONENTS).contains(&n) {
        return Err(Error::format(
            path,
            format!("num_components is {n}: it must be 1 to {MAX_COMPONENTS}"),
        ));
    }
    let attrs = hdf5::attributes(root, path, "/")?;
    (0..n)
        .map(|i| {
            let key = format!("component_{i}");
            match attrs.iter().find(|a| a.name == key) {
                Some(a) => hdf5::attr_string(a, path, "/"),
                None => Err(Error::format(
                    path,
                    format!("num_components is {n}, but / has no attribute {key}"),
                )),
            }
        })
        .collect()
}

/// The time: the root's `time`, else level 0's, else 0 (as yt reads it).
fn time(root: &Group, path: &Path) -> Result<f64> {
    let attrs = hdf5::attributes(root, path, "/")?;
    if let Some(a) = attrs.iter().find(|a| a.name == "time") {
        return hdf5::attr_number(a, path, "/");
    }
    let Ok(level0) = root.group("level_0") else {
        return Ok(0.0);
    };
    let attrs = hdf5::attributes(&level0, path, "/level_0")?;
    match attrs.iter().find(|a| a.name == "time") {
        Some(a) => hdf5::attr_number(a, path, "/level_0"),
        None => Ok(0.0),
    }
}

/// One level as the file gives it.
struct LevelMeta {
    ratio: i64,
    dx: f64,
    domain: IBox,
    boxes: Vec<IBox>,
    data: LevelData,
}

fn level(file: &Hdf5File, path: &Path, l: usize, ncomp: usize) -> Result<LevelMeta> {
    let name = format!("level_{l}");
    let object = format!("/{name}");
    let g = hdf5::group(file, path, &name)?;
    let attr = |key: &str| hdf5::attribute(&g, path, &object, key);
    let ratio = hdf5::attr_int(&attr("ref_ratio")?, path, &object)?;
    if !(1..=64).contains(&ratio) {
        return Err(Error::format(
            path,
            format!("{object}: ref_ratio is {ratio}: it must be 1 to 64"),
        ));
    }
    let dx = hdf5::attr_number(&attr("dx")?, path, &object)?;
    if !(dx.is_finite() && dx > 0.0) {
        return Err(Error::format(path, format!("{object}: dx is {dx}")));
    }
    let pd = hdf5::attr_record(&attr("prob_domain")?, &BOX, path, &object)?;
    let domain = inclusive_box(&pd, path, &format!("{object} prob_domain"))?;
    let ghost = ghost(&g, path, &object)?;
    let boxes_ds = hdf5::dataset(&g, path, &name, "boxes")?;
    let n = match boxes_ds.shape() {
        [n] if *n <= MAX_BOXES => *n,
        shape => {
            return Err(Error::format(
                path,
                format!(
                    "dataset {object}/boxes has shape {shape:?}: a list of at most {MAX_BOXES} boxes"
                ),
            ));
        }
    };
    let records = hdf5::records(&boxes_ds, path, &format!("{object}/boxes"), n, &BOX)?;
    let mut boxes = Vec::with_capacity(records.len());
    let mut stored = Vec::with_capacity(records.len());
    for (b, r) in records.iter().enumerate() {
        let bx = inclusive_box(r, path, &format!("{object}/boxes[{b}]"))?;
        let grown = IBox::new(
            [0, 1, 2].map(|a| bx.lo[a] - ghost[a]),
            [0, 1, 2].map(|a| bx.hi[a] + ghost[a]),
        );
        match grown.num_cells() {
            Some(c) if c <= MAX_PATCH_SAMPLES => {}
            c => {
                return Err(Error::BoxTooLarge {
                    origin: path.display().to_string(),
                    level: l,
                    patch: b,
                    bx: format!("{object}/boxes[{b}] {r:?} with ghost {ghost:?}"),
                    cells: c.map_or("more than 2^64".into(), |c| c.to_string()),
                    limit: MAX_PATCH_SAMPLES,
                });
            }
        }
        boxes.push(bx);
        stored.push(grown);
    }
    let offsets_ds = hdf5::dataset(&g, path, &name, OFFSETS)?;
    let off_object = format!("{object}/{OFFSETS}");
    let offsets = hdf5::integers(&offsets_ds, path, &off_object, &[n + 1]).map_err(|e| {
        if offsets_ds.shape() != [n + 1] {
            Error::format(
                path,
                format!(
                    "dataset {off_object} has shape {:?}, but {object}/boxes lists {n} boxes \
                     (it needs {} offsets)",
                    offsets_ds.shape(),
                    n + 1
                ),
            )
        } else {
            e
        }
    })?;
    let data = hdf5::dataset(&g, path, &name, DATA)?;
    let len = match data.shape() {
        [len] => *len,
        shape => {
            return Err(Error::format(
                path,
                format!("dataset {object}/{DATA} has shape {shape:?}, not one dimension"),
            ));
        }
    };
    let mut starts = Vec::with_capacity(stored.len());
    for (b, s) in stored.iter().enumerate() {
        let cells = s.num_cells().unwrap_or(0);
        let want = cells.saturating_mul(ncomp as u64);
        let (a, z) = (offsets[b], offsets[b + 1]);
        if a < 0 || z < a || (z - a) as u64 != want || z as u64 > len {
            return Err(Error::format(
                path,
                format!(
                    "{off_object}: box {b} runs from {a} to {z} of the {len} values of \
                     {DATA}, but its {cells} stored cells (ghost {ghost:?}) of {ncomp} \
                     components need {want}"
                ),
            ));
        }
        starts.push(a as u64);
    }
    Ok(LevelMeta {
        ratio,
        dx,
        domain,
        boxes: boxes.clone(),
        data: LevelData {
            name,
            valid: boxes,
            stored,
            starts,
        },
    })
}

/// The ghost layer stored around each box of a level (`data_attributes/outputGhost`);
/// none when the level does not say, as yt assumes.
fn ghost(level: &Group, path: &Path, object: &str) -> Result<[i64; 3]> {
    let Ok(attrs) = level.group("data_attributes") else {
        return Ok([0; 3]);
    };
    let object = format!("{object}/data_attributes");
    let list = hdf5::attributes(&attrs, path, &object)?;
    let Some(a) = list.iter().find(|a| a.name == "outputGhost") else {
        return Ok([0; 3]);
    };
    let g = hdf5::attr_record(a, &INTVECT, path, &object)?;
    if g.iter().any(|&v| !(0..=64).contains(&v)) {
        return Err(Error::format(
            path,
            format!("{object}: outputGhost is {g:?}: each must be 0 to 64"),
        ));
    }
    Ok([g[0], g[1], g[2]])
}

/// The box of inclusive corners `lo_i lo_j lo_k hi_i hi_j hi_k`, which must not be empty.
fn inclusive_box(r: &[i64], path: &Path, what: &str) -> Result<IBox> {
    let limit = 1i64 << 40;
    if r.iter().any(|v| v.abs() > limit) || (0..3).any(|a| r[a + 3] < r[a]) {
        return Err(Error::format(
            path,
            format!("{what} is {r:?}: hi below lo, or beyond ±2^40"),
        ));
    }
    Ok(IBox::from_inclusive([r[0], r[1], r[2]], [r[3], r[4], r[5]]))
}
