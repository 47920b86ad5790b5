//! The built-in datasets, named after the paper's: their root resolution, refinement
//! ratios and the thresholds tuned so that their patch counts match the paper's
//! (about 65, 670 and 4100 patches), and a large one beyond the paper's (`data4`, over
//! 40,000 patches like the 48,339 grids of yt's AMR kD-tree benchmark).

use super::berger_rigoutsos::ClusterParams;
use super::flagging::Criteria;
use super::refine::{LevelPlan, Plan};
use crate::{Error, Result};

/// Built-in datasets named after the paper's.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Preset {
    /// 32³ root grid, about 65 patches.
    Data1,
    /// 64³ root grid, about 670 patches.
    Data2,
    /// 128³ root grid, about 4100 patches.
    Data3,
    /// 256³ root grid, over 40,000 patches: the size of yt's AMR kD-tree benchmark
    /// (48,339 grids), for the kD-tree build and the bench suite.
    Data4,
}

/// The tunable knobs of one preset; the per-level plan follows from them.
struct Knobs {
    /// Root cells per axis.
    root: i64,
    /// Refinement ratio of each level to the next.
    ratios: &'static [i64],
    /// Level-0 overdensity threshold.
    overdensity: f64,
    /// The threshold grows as `(dx_0 / dx_l)^exponent`: 3 would keep the refined gas
    /// mass per cell constant (Enzo's criterion); less is "super-Lagrangian" and lets
    /// the halo's cusp be refined deeper.
    exponent: f64,
    /// See [`Criteria`].
    density_jump: f64,
    temperature_jump: f64,
    buffer: i64,
    /// See [`LevelPlan`].
    margin: bool,
    blocking: i64,
    /// See [`ClusterParams`] (sizes in blocks).
    efficiency: f64,
    min_size: i64,
    max_size: i64,
}

impl Preset {
    /// Every preset, smallest first.
    pub const ALL: [Preset; 4] = [Preset::Data1, Preset::Data2, Preset::Data3, Preset::Data4];

    /// The preset's name: `data1` to `data4`.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Data1 => "data1",
            Preset::Data2 => "data2",
            Preset::Data3 => "data3",
            Preset::Data4 => "data4",
        }
    }

    /// The preset called `name` (case-insensitive), or an error listing the names.
    pub fn from_name(name: &str) -> Result<Preset> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name().eq_ignore_ascii_case(name))
            .ok_or_else(|| Error::UnknownName {
                kind: "preset",
                name: name.to_string(),
                choices: Preset::ALL.iter().map(|p| p.name().to_string()).collect(),
            })
    }

    fn knobs(self) -> Knobs {
        // Shared by all presets: Enzo-like buffer zones and nesting margin, AMReX-like
        // blocking, and the jumps that resolve the front to about 1/256 of the box.
        let common = Knobs {
            root: 0,
            ratios: &[],
            overdensity: 0.0,
            exponent: 2.0,
            density_jump: 4.0,
            temperature_jump: 4.0,
            buffer: 1,
            margin: true,
            blocking: 2,
            efficiency: 0.7,
            min_size: 1,
            max_size: 3,
        };
        // Tuned (see examples/synth_report.rs) to the paper's patch counts.
        match self {
            Preset::Data1 => Knobs {
                root: 32,
                ratios: &[2, 2, 2, 4],
                overdensity: 30.0,
                exponent: 1.75,
                max_size: 8,
                ..common
            },
            Preset::Data2 => Knobs {
                root: 64,
                ratios: &[2, 2, 2, 2, 4],
                overdensity: 16.0,
                ..common
            },
            Preset::Data3 => Knobs {
                root: 128,
                ratios: &[2, 2, 2, 2, 2, 4],
                overdensity: 13.0,
                ..common
            },
            Preset::Data4 => Knobs {
                root: 256,
                ratios: &[2, 2, 2, 2, 2, 4],
                // 46,199 patches, generated in about 3.5 s of CPU; 8 gives 36,272.
                overdensity: 7.0,
                ..common
            },
        }
    }

    /// How this preset's levels are built.
    pub(crate) fn plan(self) -> Plan {
        let k = self.knobs();
        let mut refinement: f64 = 1.0;
        let levels = k
            .ratios
            .iter()
            .map(|&ratio| {
                let lp = LevelPlan {
                    ratio,
                    blocking: k.blocking,
                    margin: k.margin,
                    criteria: Criteria {
                        overdensity: k.overdensity * refinement.powf(k.exponent),
                        density_jump: k.density_jump,
                        temperature_jump: k.temperature_jump,
                        buffer: k.buffer,
                    },
                    cluster: ClusterParams {
                        efficiency: k.efficiency,
                        min_size: k.min_size,
                        max_size: k.max_size,
                    },
                };
                refinement *= ratio as f64;
                lp
            })
            .collect();
        Plan {
            root: k.root,
            levels,
        }
    }
}

impl std::fmt::Display for Preset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Preset {
    type Err = Error;

    fn from_str(s: &str) -> Result<Preset> {
        Preset::from_name(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for p in Preset::ALL {
            assert_eq!(Preset::from_name(p.name()).unwrap(), p);
            assert_eq!(p.to_string().parse::<Preset>().unwrap(), p);
        }
        assert_eq!(Preset::from_name("DATA2").unwrap(), Preset::Data2);
        let e = Preset::from_name("data5").unwrap_err();
        assert!(e.to_string().contains("data1, data2, data3, data4"), "{e}");
    }

    /// data4 is the size of yt's kD-tree benchmark (48,339 grids): over 40,000 patches.
    /// Only the boxes are built (fields are lazy), a few seconds in release.
    #[test]
    fn data4_has_over_40000_patches() {
        let (h, report) = Preset::Data4
            .generate_with_report(&crate::synth::SynthOptions::default())
            .unwrap();
        assert!(h.num_patches() >= 40_000, "{report}");
        assert_eq!(report.total_patches(), h.num_patches());
    }

    #[test]
    fn thresholds_rise_with_level() {
        for p in Preset::ALL {
            let plan = p.plan();
            for w in plan.levels.windows(2) {
                assert!(w[1].criteria.overdensity > w[0].criteria.overdensity);
            }
        }
    }
}
