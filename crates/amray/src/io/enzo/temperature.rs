//! Gas temperature for runs that did not write it (`OutputTemperature = 0`):
//! `T = (γ − 1) μ m_H e / k_B`, with `e` the specific internal energy in CGS.
//!
//! `e` is `GasEnergy` in dual-energy runs, `TotalEnergy` itself for ZEUS hydro
//! (`HydroMethod = 2`, whose energy field is internal), and otherwise
//! `TotalEnergy − (vx² + vy² + vz²)/2`; code energies are converted with the velocity
//! unit squared, `(LengthUnits / TimeUnits)²`. `m_H` and `k_B` are the values of Enzo's
//! `phys_constants.h`, so that the result is what Enzo itself would have written. `γ`
//! is the file's `Gamma` (Enzo's default 5/3 when absent); `μ` is the caller's, else
//! the file's `Mu`, else 0.6 (as yt does for runs without chemistry).

use super::params::{COSMOLOGY_KEYS, Parameters};
use crate::FieldArray;

/// Hydrogen mass in g, as Enzo's `phys_constants.h` gives it (`mh`).
pub const M_H: f64 = 1.67262171e-24;
/// Boltzmann constant in erg/K, as Enzo's `phys_constants.h` gives it (`kboltz`).
pub const K_B: f64 = 1.3806504e-16;
/// Mean molecular weight used when neither the caller nor the file gives one.
pub const DEFAULT_MU: f64 = 0.6;

/// Which stored fields the internal energy comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Energy {
    /// `e` is one stored field (`GasEnergy`, or ZEUS's `TotalEnergy`).
    Internal(usize),
    /// `e = TotalEnergy − v²/2` from the total energy and three velocity fields.
    TotalMinusKinetic {
        /// Index of `TotalEnergy`.
        total: usize,
        /// Indices of `x-velocity`, `y-velocity`, `z-velocity`.
        velocity: [usize; 3],
    },
}

/// How to derive the temperature: the inputs and the factor that turns code energy into K.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Recipe {
    /// Where `e` comes from.
    pub energy: Energy,
    /// `(γ − 1) μ m_H (LengthUnits/TimeUnits)² / k_B`.
    pub factor: f64,
    /// The formula with its numbers, for the user.
    pub note: String,
}

impl Recipe {
    /// The recipe for these parameters and stored fields, or why there is none.
    pub fn new(
        p: &Parameters,
        stored: &[String],
        mu: Option<f64>,
    ) -> std::result::Result<Recipe, String> {
        let find = |name: &str| stored.iter().position(|s| s == name);
        let (energy, e_text) = if let (true, Some(g)) = (p.dual_energy, find("GasEnergy")) {
            (Energy::Internal(g), "GasEnergy".to_string())
        } else if let (Some(2), Some(t)) = (p.hydro_method, find("TotalEnergy")) {
            (
                Energy::Internal(t),
                "TotalEnergy (ZEUS: internal energy)".into(),
            )
        } else if let (Some(total), Some(x), Some(y), Some(z)) = (
            find("TotalEnergy"),
            find("x-velocity"),
            find("y-velocity"),
            find("z-velocity"),
        ) {
            let velocity = [x, y, z];
            let e = Energy::TotalMinusKinetic { total, velocity };
            (e, "TotalEnergy - v^2/2".to_string())
        } else if let Some(g) = find("GasEnergy") {
            (Energy::Internal(g), "GasEnergy".to_string())
        } else {
            return Err("it needs GasEnergy, or TotalEnergy and x-, y-, z-velocity".into());
        };
        if p.comoving && !p.units_given {
            return Err(format!(
                "the run is comoving and the parameter file does not give its cosmology \
                 (it needs {})",
                COSMOLOGY_KEYS.join(", ")
            ));
        }
        let gamma = p.gamma.unwrap_or(5.0 / 3.0);
        let mu = mu.or(p.mu).unwrap_or(DEFAULT_MU);
        let v = p.units.velocity;
        let unit = match p.cosmology {
            Some(c) => format!(
                "the velocity unit of the cosmology (h = {}, Omega_m = {}, box {} Mpc/h, \
                 z_initial = {})",
                c.hubble, c.omega_matter, c.box_size, c.initial_redshift
            ),
            None => "LengthUnits/TimeUnits".to_string(),
        };
        let factor = (gamma - 1.0) * mu * M_H * v * v / K_B;
        if !(factor.is_finite() && factor > 0.0) {
            return Err(format!(
                "the conversion factor (Gamma - 1) mu m_H v_unit^2 / k_B is {factor} with \
                 Gamma = {gamma}, mu = {mu}, v_unit = {v} cm/s ({unit})"
            ));
        }
        let note = format!(
            "Temperature derived: T = (gamma - 1) mu m_H e / k_B, gamma = {gamma}, mu = {mu}, \
             e = {e_text} in ({v:.5e} cm/s)^2, {unit}"
        );
        Ok(Recipe {
            energy,
            factor,
            note,
        })
    }

    /// The stored fields this recipe reads, in the order [`Recipe::apply`] wants them.
    pub fn inputs(&self) -> Vec<usize> {
        match self.energy {
            Energy::Internal(e) => vec![e],
            Energy::TotalMinusKinetic { total, velocity } => {
                vec![total, velocity[0], velocity[1], velocity[2]]
            }
        }
    }

    /// Temperatures from the inputs (as [`Recipe::inputs`] lists them, all of one
    /// length), in f64 arithmetic; f32 when every input was f32, as Enzo would store it.
    pub fn apply(&self, inputs: &[FieldArray]) -> FieldArray {
        let n = inputs.first().map_or(0, FieldArray::len);
        let t = |i: usize| {
            let e = match self.energy {
                Energy::Internal(_) => inputs[0].get(i),
                Energy::TotalMinusKinetic { .. } => {
                    let v2: f64 = inputs[1..4].iter().map(|v| v.get(i) * v.get(i)).sum();
                    inputs[0].get(i) - 0.5 * v2
                }
            };
            self.factor * e
        };
        if inputs.iter().all(|a| matches!(a, FieldArray::F32(_))) {
            FieldArray::F32((0..n).map(|i| t(i) as f32).collect())
        } else {
            FieldArray::F64((0..n).map(t).collect())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(extra: &str) -> Parameters {
        let text = format!(
            "InitialTime = 0\nTopGridDimensions = 8 8 8\nDomainLeftEdge = 0 0 0\n\
             DomainRightEdge = 1 1 1\nGamma = 1.6666666666666667\n{extra}"
        );
        Parameters::parse(&text).unwrap()
    }

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn chooses_the_energy_the_run_evolved() {
        let all = names(&[
            "Density",
            "TotalEnergy",
            "GasEnergy",
            "x-velocity",
            "y-velocity",
            "z-velocity",
        ]);
        let r = Recipe::new(&params("DualEnergyFormalism = 1\n"), &all, None).unwrap();
        assert_eq!(r.energy, Energy::Internal(2));
        let r = Recipe::new(&params(""), &all, None).unwrap();
        assert_eq!(
            r.energy,
            Energy::TotalMinusKinetic {
                total: 1,
                velocity: [3, 4, 5]
            }
        );
        let r = Recipe::new(&params("HydroMethod = 2\n"), &all, None).unwrap();
        assert_eq!(r.energy, Energy::Internal(1));
        assert!(Recipe::new(&params(""), &names(&["Density"]), None).is_err());
        let comoving = params("ComovingCoordinates = 1\n");
        let err = Recipe::new(&comoving, &all, None).unwrap_err();
        assert!(err.contains("CosmologyCurrentRedshift"), "{err}");
    }

    /// A comoving run's temperature uses the cosmology's velocity unit (Enzo's
    /// `VelocityUnits`), and the note says so.
    #[test]
    fn comoving_temperature_uses_the_cosmology() {
        let p = params(
            "Mu = 1.0\nComovingCoordinates = 1\nCosmologyHubbleConstantNow = 0.7\n\
             CosmologyOmegaMatterNow = 0.3\nCosmologyComovingBoxSize = 0.3\n\
             CosmologyInitialRedshift = 99\nCosmologyCurrentRedshift = 15\n",
        );
        let r = Recipe::new(&p, &names(&["GasEnergy"]), None).unwrap();
        let v = 1.22475e7 * 0.3 * 0.3f64.sqrt() * 100.0f64.sqrt();
        let e = 2.0e-3;
        let want = (2.0 / 3.0) * M_H * e * v * v / K_B;
        let got = r.apply(&[FieldArray::F64(vec![e])]);
        assert!(
            (got.get(0) - want).abs() <= 1e-9 * want,
            "{} {want}",
            got.get(0)
        );
        assert!(r.note.contains("cosmology"), "{}", r.note);
    }

    #[test]
    fn temperature_of_a_known_energy() {
        // With unit code units, T = (2/3) mu m_H e / k_B.
        let p = params("Mu = 1.0\n");
        let r = Recipe::new(&p, &names(&["GasEnergy"]), Some(0.5)).unwrap();
        let e = 3.0e12;
        let want = (2.0 / 3.0) * 0.5 * M_H * e / K_B;
        let got = r.apply(&[FieldArray::F64(vec![e])]);
        assert!((got.get(0) - want).abs() <= 1e-12 * want);
        let r = Recipe::new(
            &p,
            &names(&["TotalEnergy", "x-velocity", "y-velocity", "z-velocity"]),
            None,
        )
        .unwrap();
        let v = |x: f64| FieldArray::F64(vec![x]);
        let got = r.apply(&[v(e + 0.5 * (1.0 + 4.0 + 9.0)), v(1.0), v(2.0), v(3.0)]);
        let want = (2.0 / 3.0) * M_H * e / K_B;
        assert!((got.get(0) - want).abs() <= 1e-12 * want);
    }
}
