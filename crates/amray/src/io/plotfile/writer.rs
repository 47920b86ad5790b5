//! Writing a [`Hierarchy`] as a plotfile (`HyperCLaw-V1.1`, VisMF version 1, no ghost
//! cells): little-endian FABs, one per patch, packed into `Cell_D_NNNNN` files of a
//! bounded size; `Cell_H` with per-patch min/max; `Header` with per-grid physical
//! bounds. The whole directory appears atomically.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::Path;

use super::fab::FabHeader;
use super::real_format::RealFormat;
use super::scan::format_box;
use crate::io::write_dir_atomic;
use crate::{Centering, Error, FieldArray, Hierarchy, Result};

/// Precision of the values written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Precision {
    /// IEEE 754 binary32.
    F32,
    /// IEEE 754 binary64 (exact for data read as f64).
    #[default]
    F64,
}

impl Precision {
    fn format(self) -> RealFormat {
        match self {
            Precision::F32 => RealFormat::F32_LE,
            Precision::F64 => RealFormat::F64_LE,
        }
    }
}

impl std::str::FromStr for Precision {
    type Err = Error;

    fn from_str(s: &str) -> Result<Precision> {
        match s {
            "f32" | "float32" | "single" => Ok(Precision::F32),
            "f64" | "float64" | "double" => Ok(Precision::F64),
            _ => Err(Error::UnknownName {
                kind: "precision",
                name: s.to_string(),
                choices: vec!["f32".into(), "f64".into()],
            }),
        }
    }
}

/// A data file is closed and the next begun once it holds this many bytes.
const FILE_BYTES: u64 = 256 << 20;

/// Write `h` to the plotfile directory `dir` (replaced if it exists) at `precision`.
pub fn write(h: &Hierarchy, dir: &Path, precision: Precision) -> Result<()> {
    write_with_file_limit(h, dir, precision, FILE_BYTES)
}

/// [`write`] with data files of at most about `file_bytes` (at least one FAB each).
pub(super) fn write_with_file_limit(
    h: &Hierarchy,
    dir: &Path,
    precision: Precision,
    file_bytes: u64,
) -> Result<()> {
    check_writable(h, dir)?;
    write_dir_atomic(dir, |tmp| {
        let mut header = header_text(h);
        for l in 0..h.levels().len() {
            let name = format!("Level_{l}");
            let level_dir = tmp.join(&name);
            fs::create_dir(&level_dir).map_err(|e| Error::io(&level_dir, e))?;
            write_level(h, l, &level_dir, precision.format(), file_bytes)?;
            header.push_str(&level_section(h, l));
            header.push_str(&format!("{name}/Cell\n"));
        }
        let path = tmp.join("Header");
        fs::write(&path, header).map_err(|e| Error::io(&path, e))
    })
}

/// Refuse what a plotfile cannot say, before anything is written.
fn check_writable(h: &Hierarchy, dir: &Path) -> Result<()> {
    if h.centering() != Centering::Cell {
        return Err(Error::format(
            dir,
            "cannot write vertex-centred data as a plotfile: plotfiles are cell-centred",
        ));
    }
    for (l, lev) in h.levels().iter().enumerate() {
        if let Some(r) = lev.ratio_to_next().filter(|r| r[0] != r[1] || r[0] != r[2]) {
            return Err(Error::format(
                dir,
                format!("cannot write level {l}'s ratio {r:?}: plotfile ratios are isotropic"),
            ));
        }
    }
    for f in h.fields() {
        if f.is_empty() || f.trim() != f || f.contains(['\n', '\r']) {
            return Err(Error::format(
                dir,
                format!("cannot write field name {f:?}: names are whole lines of a text header"),
            ));
        }
    }
    Ok(())
}

/// `Header` up to the per-level sections.
fn header_text(h: &Hierarchy) -> String {
    let g = h.geometry();
    let levels = h.levels();
    let join = |v: Vec<String>| v.join(" ");
    let f3 = |v: [f64; 3]| join(v.iter().map(|x| format!("{x:?}")).collect());
    let mut s = format!("HyperCLaw-V1.1\n{}\n", h.fields().len());
    for f in h.fields() {
        s += &format!("{f}\n");
    }
    s += &format!("3\n{:?}\n{}\n", h.time(), levels.len() - 1);
    s += &format!("{}\n{}\n", f3(g.prob_lo), f3(g.prob_hi));
    let ratios = levels.iter().filter_map(|l| l.ratio_to_next());
    s += &format!("{}\n", join(ratios.map(|r| r[0].to_string()).collect()));
    s += &format!(
        "{}\n",
        join(levels.iter().map(|l| format_box(&l.domain())).collect())
    );
    s += &format!("{}\n", join(vec!["0".to_string(); levels.len()]));
    for l in levels {
        s += &format!("{}\n", f3(l.dx()));
    }
    s += "0\n0\n";
    s
}

/// One level's section: `level ngrids time`, step, and each grid's physical bounds.
fn level_section(h: &Hierarchy, l: usize) -> String {
    let lev = &h.levels()[l];
    let (lo0, dx, base) = (h.geometry().prob_lo, lev.dx(), lev.domain().lo);
    let mut s = format!("{l} {} {:?}\n0\n", lev.patches().len(), h.time());
    for p in lev.patches() {
        for a in 0..3 {
            let lo = lo0[a] + (p.bx.lo[a] - base[a]) as f64 * dx[a];
            let hi = lo0[a] + (p.bx.hi[a] - base[a]) as f64 * dx[a];
            s += &format!("{lo:?} {hi:?}\n");
        }
    }
    s
}

/// The data files and `Cell_H` of level `l`.
fn write_level(
    h: &Hierarchy,
    l: usize,
    level_dir: &Path,
    format: RealFormat,
    file_bytes: u64,
) -> Result<()> {
    let lev = &h.levels()[l];
    let ncomp = h.fields().len();
    let mut out: Option<(String, BufWriter<File>, u64)> = None;
    let mut files = 0;
    let mut fods = Vec::new();
    let (mut mins, mut maxs) = (Vec::new(), Vec::new());
    for (p, patch) in lev.patches().iter().enumerate() {
        if out.as_ref().is_none_or(|o| o.2 >= file_bytes) {
            if let Some((name, w, _)) = out.take() {
                finish(w, &level_dir.join(name))?;
            }
            let name = format!("Cell_D_{files:05}");
            files += 1;
            let path = level_dir.join(&name);
            let f = File::create(&path).map_err(|e| Error::io(&path, e))?;
            out = Some((name, BufWriter::new(f), 0));
        }
        let (name, w, offset) = out.as_mut().expect("a data file is open");
        let path = level_dir.join(&*name);
        fods.push(format!("FabOnDisk: {name} {offset}\n"));
        let head = FabHeader {
            format,
            bx: patch.bx,
            ncomp,
        }
        .to_line();
        w.write_all(head.as_bytes())
            .map_err(|e| Error::io(&path, e))?;
        *offset += head.len() as u64;
        let (mut lo, mut hi) = (Vec::new(), Vec::new());
        for field in 0..ncomp {
            let data = to_written(h.read_field_native(l, p, field)?, format);
            let bytes = encode(&data);
            w.write_all(&bytes).map_err(|e| Error::io(&path, e))?;
            *offset += bytes.len() as u64;
            let (a, b) = min_max(&data);
            lo.push(a);
            hi.push(b);
        }
        mins.push(lo);
        maxs.push(hi);
    }
    if let Some((name, w, _)) = out {
        finish(w, &level_dir.join(name))?;
    }
    let path = level_dir.join("Cell_H");
    let text = cell_h_text(
        lev.patches().iter().map(|p| p.bx),
        ncomp,
        &fods,
        &mins,
        &maxs,
    );
    fs::write(&path, text).map_err(|e| Error::io(&path, e))
}

fn finish(w: BufWriter<File>, path: &Path) -> Result<()> {
    let f = w
        .into_inner()
        .map_err(|e| Error::io(path, e.into_error()))?;
    f.sync_all().map_err(|e| Error::io(path, e))
}

fn cell_h_text(
    boxes: impl ExactSizeIterator<Item = crate::IBox>,
    ncomp: usize,
    fods: &[String],
    mins: &[Vec<f64>],
    maxs: &[Vec<f64>],
) -> String {
    let mut s = format!("1\n0\n{ncomp}\n0\n({} 0\n", boxes.len());
    for b in boxes {
        s += &format_box(&b);
        s.push('\n');
    }
    s += &format!(")\n{}\n", fods.len());
    s.extend(fods.iter().map(String::as_str));
    for block in [mins, maxs] {
        s += &format!("\n{},{ncomp}\n", block.len());
        for row in block {
            s.extend(row.iter().map(|v| format!("{},", sci(*v))));
            s.push('\n');
        }
    }
    s
}

/// Scientific notation as C++ streams print it with precision 17 (`1.5e+00`).
fn sci(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}").to_lowercase();
    }
    let s = format!("{v:.17e}");
    match s.split_once('e') {
        Some((m, e)) => {
            let (sign, digits) = e.strip_prefix('-').map_or(("+", e), |d| ("-", d));
            format!("{m}e{sign}{digits:0>2}")
        }
        None => s,
    }
}

/// The values in the precision of `format` (exact when it is the stored one).
fn to_written(data: FieldArray, format: RealFormat) -> FieldArray {
    match (data, format.bytes) {
        (FieldArray::F64(v), 4) => FieldArray::F32(v.into_iter().map(|x| x as f32).collect()),
        (FieldArray::F32(v), 8) => FieldArray::F64(v.into_iter().map(f64::from).collect()),
        (same, _) => same,
    }
}

/// Little-endian bytes of the values.
fn encode(data: &FieldArray) -> Vec<u8> {
    let mut out = Vec::new();
    match data {
        FieldArray::F32(v) => {
            out.reserve_exact(v.len() * 4);
            v.iter()
                .for_each(|x| out.extend_from_slice(&x.to_le_bytes()));
        }
        FieldArray::F64(v) => {
            out.reserve_exact(v.len() * 8);
            v.iter()
                .for_each(|x| out.extend_from_slice(&x.to_le_bytes()));
        }
    }
    out
}

/// Min and max of the values (NaN only when every value is NaN).
fn min_max(data: &FieldArray) -> (f64, f64) {
    let fold = |(lo, hi): (f64, f64), v: f64| (lo.min(v), hi.max(v));
    let start = (f64::NAN, f64::NAN);
    match data {
        FieldArray::F32(v) => v.iter().map(|&x| f64::from(x)).fold(start, fold),
        FieldArray::F64(v) => v.iter().copied().fold(start, fold),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scientific_like_cpp() {
        assert_eq!(sci(1.1875), "1.18750000000000000e+00");
        assert_eq!(sci(18850.0), "1.88500000000000000e+04");
        assert_eq!(sci(-0.03125), "-3.12500000000000000e-02");
        assert!(sci(1e-300).ends_with("e-300"));
        for v in [1e-300, 0.1, 12345.678, -7e22] {
            assert_eq!(sci(v).parse::<f64>().unwrap(), v);
        }
        assert_eq!(sci(f64::NAN), "nan");
        assert_eq!(sci(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn min_max_skips_nan_of_the_written_values() {
        let d = FieldArray::F64(vec![f64::NAN, 0.1, -2.0]);
        assert_eq!(min_max(&d), (-2.0, 0.1));
        let narrow = to_written(d, RealFormat::F32_LE);
        assert_eq!(min_max(&narrow).1, 0.1f32 as f64);
        assert_eq!(encode(&narrow).len(), 12);
        let nan = min_max(&FieldArray::F32(vec![f32::NAN]));
        assert!(nan.0.is_nan() && nan.1.is_nan());
    }

    #[test]
    fn precision_names() {
        assert_eq!("f32".parse::<Precision>().unwrap(), Precision::F32);
        assert!(matches!(
            "f16".parse::<Precision>(),
            Err(Error::UnknownName { .. })
        ));
    }

    fn all_values(h: &Hierarchy) -> Vec<FieldArray> {
        let lev = |l: usize| h.levels()[l].patches().len();
        (0..h.levels().len())
            .flat_map(|l| (0..lev(l)).map(move |p| (l, p)))
            .flat_map(|(l, p)| (0..h.fields().len()).map(move |f| (l, p, f)))
            .map(|(l, p, f)| h.read_field_native(l, p, f).unwrap())
            .collect()
    }

    #[test]
    fn packs_fabs_into_files_of_bounded_size() {
        let fixture =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/three_level_mixed_f32_be");
        let h = crate::io::plotfile::read(&fixture).unwrap();
        let out = tempfile::tempdir().unwrap();
        let count = |dir: &Path| fs::read_dir(dir.join("Level_1")).unwrap().count();
        // One file per FAB (several files per level), then all FABs in one file.
        for (limit, files) in [(1, 3), (u64::MAX, 2)] {
            let dir = out.path().join(format!("limit{limit}"));
            write_with_file_limit(&h, &dir, Precision::F32, limit).unwrap();
            assert_eq!(count(&dir), files, "Cell_H and data files");
            let back = crate::io::plotfile::read(&dir).unwrap();
            assert_eq!(all_values(&h), all_values(&back));
        }
        let packed = out.path().join(format!("limit{}/Level_1/Cell_H", u64::MAX));
        let packed = fs::read_to_string(packed).unwrap();
        assert!(packed.contains("FabOnDisk: Cell_D_00000 0\nFabOnDisk: Cell_D_00000 "));
    }

    #[derive(Debug)]
    struct Ones;

    impl crate::FieldSource for Ones {
        fn read(&self, _: usize, _: usize, _: usize) -> Result<FieldArray> {
            Ok(FieldArray::F32(vec![1.0; 8]))
        }
    }

    #[test]
    fn refuses_what_a_plotfile_cannot_hold() {
        let desc = |ratio: [i64; 3], field: &str| crate::HierarchyDesc {
            origin: "test".into(),
            geometry: crate::Geometry {
                prob_lo: [0.0; 3],
                prob_hi: [1.0; 3],
                domain: crate::IBox::new([0; 3], [2; 3]),
            },
            ratios: vec![ratio],
            patches: vec![
                vec![crate::IBox::new([0; 3], [2; 3])],
                vec![crate::IBox::new([0; 3], [2; 3])],
            ],
            fields: vec![field.into()],
            centering: Centering::Cell,
            time: 0.0,
        };
        let make = |d| Hierarchy::new(d, std::sync::Arc::new(Ones)).unwrap();
        let out = tempfile::tempdir().unwrap();
        let dir = out.path().join("plt");
        write(&make(desc([2, 2, 2], "rho")), &dir, Precision::F32).unwrap();
        let e = write(&make(desc([2, 2, 1], "rho")), &dir, Precision::F32).unwrap_err();
        assert!(e.to_string().contains("isotropic"), "{e}");
        let e = write(&make(desc([2; 3], "a\nb")), &dir, Precision::F32).unwrap_err();
        assert!(e.to_string().contains("field name"), "{e}");
        // The refused writes left the earlier plotfile as it was.
        assert_eq!(crate::io::plotfile::read(&dir).unwrap().fields(), ["rho"]);
    }
}
