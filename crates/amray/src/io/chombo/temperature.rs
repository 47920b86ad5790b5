//! Gas temperature of outputs that store density and pressure but no temperature
//! (Chombo, PLUTO): `T = μ m_H p / (ρ k_B)`, the ideal gas law with the mean molecular
//! weight μ (0.6, as for Enzo runs without chemistry) and Enzo's values of `m_H` and
//! `k_B`, in CGS: the values are taken in g/cm³ and erg/cm³, the code units yt assumes
//! for these files.

use crate::FieldArray;
use crate::io::enzo::temperature::{DEFAULT_MU, K_B, M_H};

/// Names a density component goes by.
const DENSITY: &[&str] = &["density", "rho", "dens", "Density"];
/// Names a pressure component goes by.
const PRESSURE: &[&str] = &["pressure", "prs", "pres", "Pressure"];
/// Names under which a temperature is already stored.
pub const STORED: &[&str] = &["temperature", "temp", "T", "Temperature"];

/// How to derive the temperature from stored fields.
#[derive(Clone, Debug, PartialEq)]
pub struct Recipe {
    /// Index of the density field.
    pub density: usize,
    /// Index of the pressure field.
    pub pressure: usize,
    /// `μ m_H / k_B`.
    pub factor: f64,
    /// The formula with its numbers, for the user.
    pub note: String,
}

impl Recipe {
    /// The recipe for the stored `fields`, or why there is none.
    pub fn new(fields: &[String]) -> std::result::Result<Recipe, String> {
        let find = |names: &[&str]| fields.iter().position(|f| names.contains(&f.as_str()));
        let (Some(density), Some(pressure)) = (find(DENSITY), find(PRESSURE)) else {
            return Err(format!(
                "it needs a density ({}) and a pressure ({})",
                DENSITY.join(", "),
                PRESSURE.join(", ")
            ));
        };
        let note = format!(
            "temperature derived: T = mu m_H p / (rho k_B) from {} and {}, mu = {DEFAULT_MU}, \
             in CGS (code units taken as 1 cm, 1 g, 1 s)",
            fields[pressure], fields[density]
        );
        Ok(Recipe {
            density,
            pressure,
            factor: DEFAULT_MU * M_H / K_B,
            note,
        })
    }

    /// Temperatures from density and pressure values of one patch (equal lengths), in
    /// f64 arithmetic; f32 when both inputs were f32.
    pub fn apply(&self, density: &FieldArray, pressure: &FieldArray) -> FieldArray {
        let t = |i: usize| self.factor * pressure.get(i) / density.get(i);
        let n = density.len().min(pressure.len());
        match (density, pressure) {
            (FieldArray::F32(_), FieldArray::F32(_)) => {
                FieldArray::F32((0..n).map(|i| t(i) as f32).collect())
            }
            _ => FieldArray::F64((0..n).map(t).collect()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temperature_of_a_known_state() {
        let names: Vec<String> = ["rho", "vx", "prs"].map(String::from).to_vec();
        let r = Recipe::new(&names).unwrap();
        assert_eq!((r.density, r.pressure), (0, 2));
        let t = r.apply(&FieldArray::F64(vec![1e-24]), &FieldArray::F64(vec![1e-12]));
        let want = 0.6 * M_H * 1e-12 / (1e-24 * K_B);
        assert!((t.get(0) - want).abs() <= 1e-12 * want);
        assert!(Recipe::new(&names[..2]).unwrap_err().contains("pressure"));
    }
}
