//! The plotfile's top-level `Header` (`HyperCLaw-V1.1`, as AMReX's
//! `WriteGenericPlotfileHeader` writes it): field names, time, geometry, refinement
//! ratios, the domain box and cell size of every level, and per level its grid count,
//! the physical bounds of each grid and the path of its `Cell` MultiFab.
//!
//! Parsing checks the syntax and the sizes that bound allocation; agreement between
//! the numbers (domains against ratios, cell sizes against the extent) is checked by
//! [`PlotHeader::check`].

use super::fab::MAX_COMPONENTS;
use super::scan::{Fail, Scan, Scanner, quote};
use crate::IBox;

/// The header versions this reader knows; both are AMReX's current layout.
pub(super) const VERSIONS: [&str; 2] = ["HyperCLaw-V1.1", "NavierStokes-V1.1"];
/// Most levels accepted (AMReX's own limit is far lower in practice).
pub(super) const MAX_LEVELS: i64 = 64;
/// Most grids accepted on one level.
pub(super) const MAX_GRIDS: i64 = 10_000_000;

/// Everything the top-level `Header` says.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct PlotHeader {
    /// The version line.
    pub version: String,
    /// Field (component) names, in file order.
    pub fields: Vec<String>,
    /// Simulation time.
    pub time: f64,
    /// Physical low corner of the domain.
    pub prob_lo: [f64; 3],
    /// Physical high corner of the domain.
    pub prob_hi: [f64; 3],
    /// Refinement ratio from level `l` to `l + 1`.
    pub ratios: Vec<[i64; 3]>,
    /// Each level's domain box.
    pub domains: Vec<IBox>,
    /// Each level's cell size.
    pub dx: Vec<[f64; 3]>,
    /// Coordinate system: 0 Cartesian, 1 cylindrical, 2 spherical.
    pub coord_sys: i64,
    /// The per-level sections.
    pub levels: Vec<LevelHeader>,
}

/// One level's section of the `Header`.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct LevelHeader {
    /// Line of the `level ngrids time` line, for messages.
    pub line: usize,
    /// Physical `[lo, hi]` of each grid on each axis.
    pub grids: Vec<[[f64; 2]; 3]>,
    /// The MultiFab path relative to the plotfile, e.g. `Level_0/Cell`.
    pub cell_path: String,
}

impl PlotHeader {
    /// Parse the text of a `Header` file.
    pub fn parse(text: &str) -> Scan<PlotHeader> {
        let mut s = Scanner::new(text)?;
        let version = s.next_line("the version line")?.to_string();
        if !VERSIONS.contains(&version.as_str()) {
            return Err(s.fail(format!(
                "unsupported plotfile version {}: this reader knows {}",
                quote(&version),
                VERSIONS.join(" and ")
            )));
        }
        let ncomp = s.int_in("the number of fields", 0..=MAX_COMPONENTS)?;
        let mut fields = Vec::new();
        for _ in 0..ncomp {
            let name = s.next_line("a field name")?;
            if name.is_empty() {
                return Err(s.fail("a field name is empty"));
            }
            if fields.iter().any(|f| f == name) {
                return Err(s.fail(format!("field name {} appears twice", quote(name))));
            }
            fields.push(name.to_string());
        }
        let dim = s.int("the dimension")?;
        if dim != 3 {
            return Err(s.fail(format!(
                "the plotfile is {dim}-dimensional: only 3-D plotfiles are supported"
            )));
        }
        let time = s.finite("the time")?;
        let nlevels = s.int_in("the finest level", 0..=MAX_LEVELS - 1)? as usize + 1;
        let prob_lo = floats3(&mut s, "prob_lo")?;
        let prob_hi = floats3(&mut s, "prob_hi")?;
        let mut ratios = Vec::new();
        for _ in 1..nlevels {
            // One integer (isotropic, as AMReX writes it) or `(rx,ry,rz)`; the hierarchy
            // applies its own limit, this one only keeps the arithmetic small.
            ratios.push(s.int_or_vect_in("a refinement ratio", 1..=1 << 16)?);
        }
        let mut domains = Vec::new();
        for _ in 0..nlevels {
            domains.push(s.ibox("a level's domain box")?);
        }
        for _ in 0..nlevels {
            s.int("a level's step count")?;
        }
        let mut dx = Vec::new();
        for _ in 0..nlevels {
            dx.push(floats3(&mut s, "a level's cell size")?);
        }
        let coord_sys = s.int("the coordinate system")?;
        s.int("the boundary width")?;
        let mut levels = Vec::new();
        for l in 0..nlevels {
            levels.push(level(&mut s, l)?);
        }
        Ok(PlotHeader {
            version,
            fields,
            time,
            prob_lo,
            prob_hi,
            ratios,
            domains,
            dx,
            coord_sys,
            levels,
        })
    }

    /// Check that the numbers agree with each other: Cartesian coordinates, each
    /// domain the refinement of the one before, cell sizes matching extent and ratios.
    pub fn check(&self) -> Result<(), String> {
        if self.coord_sys != 0 {
            let name = match self.coord_sys {
                1 => "cylindrical",
                2 => "spherical",
                _ => "unknown",
            };
            return Err(format!(
                "coordinate system {} ({name}) is not supported: only Cartesian (0) is",
                self.coord_sys
            ));
        }
        for (l, r) in self.ratios.iter().enumerate() {
            let want = refine(&self.domains[l], *r);
            if want != Some(self.domains[l + 1]) {
                return Err(format!(
                    "level {} domain {} is not level {l}'s domain {} refined by {r:?}",
                    l + 1,
                    self.domains[l + 1],
                    self.domains[l],
                ));
            }
        }
        let mut want = [0, 1, 2]
            .map(|a| (self.prob_hi[a] - self.prob_lo[a]) / self.domains[0].size()[a].max(1) as f64);
        for (l, dx) in self.dx.iter().enumerate() {
            for a in 0..3 {
                // Writers print at various precisions; a real disagreement is gross.
                let close = (dx[a] - want[a]).abs() <= 1e-4 * want[a].abs();
                if !close {
                    return Err(format!(
                        "level {l} cell size {} on axis {a} disagrees with the extent and \
                         ratios, which give {}",
                        dx[a], want[a]
                    ));
                }
            }
            if let Some(r) = self.ratios.get(l) {
                want = [0, 1, 2].map(|a| want[a] / r[a] as f64);
            }
        }
        Ok(())
    }
}

/// `b` refined by `r`, or `None` on overflow.
fn refine(b: &IBox, r: [i64; 3]) -> Option<IBox> {
    let mut out = *b;
    for (a, r) in r.into_iter().enumerate() {
        out.lo[a] = b.lo[a].checked_mul(r)?;
        out.hi[a] = b.hi[a].checked_mul(r)?;
    }
    Some(out)
}

fn floats3(s: &mut Scanner, what: &str) -> Scan<[f64; 3]> {
    Ok([s.float(what)?, s.float(what)?, s.float(what)?])
}

fn level(s: &mut Scanner, l: usize) -> Scan<LevelHeader> {
    let number = s.int("the level number")?;
    let line = s.line();
    if number != l as i64 {
        return Err(s.fail(format!(
            "expected the section of level {l}, found level {number}"
        )));
    }
    let ngrids = s.int_in("the grid count", 0..=MAX_GRIDS)?;
    s.finite("the level's time")?;
    s.int("the level's step count")?;
    let mut grids = Vec::new();
    for _ in 0..ngrids {
        let mut g = [[0.0; 2]; 3];
        for axis in &mut g {
            *axis = [
                s.float("a grid's low bound")?,
                s.float("a grid's high bound")?,
            ];
        }
        grids.push(g);
    }
    let cell_path = s.token("the level's MultiFab path (e.g. Level_0/Cell)")?;
    check_relative(cell_path).map_err(|what| Fail {
        line: s.line(),
        what,
    })?;
    Ok(LevelHeader {
        line,
        grids,
        cell_path: cell_path.to_string(),
    })
}

/// A path written in a header must stay inside the plotfile directory.
pub(super) fn check_relative(p: &str) -> Result<(), String> {
    let bad = p.starts_with('/')
        || p.contains('\\')
        || p.contains(':')
        || p.split('/').any(|c| c.is_empty() || c == "." || c == "..");
    if bad {
        return Err(format!(
            "path {} must be relative and stay inside the plotfile directory",
            quote(p)
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO_LEVEL: &str = include_str!("../../../tests/data/two_level_f64/Header");
    const THREE_LEVEL: &str = include_str!("../../../tests/data/three_level_mixed_f32_be/Header");

    #[test]
    fn parses_the_fixtures() {
        let h = PlotHeader::parse(TWO_LEVEL).unwrap();
        assert_eq!(h.fields, ["density", "level_id"]);
        assert_eq!(h.time, 0.5);
        assert_eq!(h.ratios, [[2; 3]]);
        assert_eq!(h.domains[1], IBox::new([0; 3], [32; 3]));
        assert_eq!(h.levels[1].grids, [[[0.25, 0.75]; 3]]);
        assert_eq!(h.levels[1].cell_path, "Level_1/Cell");
        h.check().unwrap();
        let h = PlotHeader::parse(THREE_LEVEL).unwrap();
        assert_eq!(h.ratios, [[2; 3], [4; 3]]);
        assert_eq!(h.prob_lo, [-1.0, -1.5, -2.0]);
        assert_eq!(h.levels[2].grids.len(), 2);
        h.check().unwrap();
    }

    /// The failure of parsing the two-level fixture with `from` replaced by `to`.
    fn fails(from: &str, to: &str) -> Fail {
        assert!(TWO_LEVEL.contains(from), "{from:?}");
        PlotHeader::parse(&TWO_LEVEL.replacen(from, to, 1)).unwrap_err()
    }

    #[test]
    fn parse_errors_name_the_line() {
        let e = fails("0.0625 0.0625 0.0625", "0.0625 abc 0.0625");
        assert_eq!(e.line, 13);
        assert!(e.what.contains("\"abc\""), "{}", e.what);
        assert!(fails("level_id\n3\n", "level_id\n2\n").what.contains("3-D"));
        assert_eq!(fails("HyperCLaw", "Hyper").line, 1);
        assert!(
            fails("Level_1/Cell", "../../etc/Cell")
                .what
                .contains("inside")
        );
        let huge = fails("\n1\n0 0 0", "\n99999999999\n0 0 0");
        assert!(huge.what.contains("finest level"), "{}", huge.what);
        assert!(fails("level_id", "density").what.contains("twice"));
    }

    #[test]
    fn check_finds_disagreeing_numbers() {
        let mut h = PlotHeader::parse(TWO_LEVEL).unwrap();
        h.domains[1] = IBox::new([0; 3], [30; 3]);
        assert!(h.check().unwrap_err().contains("refined"));
        let mut h = PlotHeader::parse(TWO_LEVEL).unwrap();
        h.dx[1] = [0.1; 3];
        assert!(h.check().unwrap_err().contains("cell size"));
        let mut h = PlotHeader::parse(TWO_LEVEL).unwrap();
        h.coord_sys = 1;
        assert!(h.check().unwrap_err().contains("cylindrical"));
    }
}
