//! Field data and the lazy source trait behind it. A reader implements
//! [`FieldSource`]; nothing is read from disk until a patch's field is asked for
//! (the paper's on-demand loading).

use crate::Result;

/// The values of one field on one patch, x fastest, in the precision they were stored.
#[derive(Clone, Debug, PartialEq)]
pub enum FieldArray {
    /// Single precision values.
    F32(Vec<f32>),
    /// Double precision values (kept so that readers can be checked exactly).
    F64(Vec<f64>),
}

impl FieldArray {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            FieldArray::F32(v) => v.len(),
            FieldArray::F64(v) => v.len(),
        }
    }

    /// True when there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `i` widened to f64.
    pub fn get(&self, i: usize) -> f64 {
        match self {
            FieldArray::F32(v) => v[i] as f64,
            FieldArray::F64(v) => v[i],
        }
    }

    /// The values as f32, the renderer's precision.
    pub fn into_f32(self) -> Vec<f32> {
        match self {
            FieldArray::F32(v) => v,
            FieldArray::F64(v) => v.into_iter().map(|x| x as f32).collect(),
        }
    }

    /// Sum of all values in f64.
    pub fn sum(&self) -> f64 {
        match self {
            FieldArray::F32(v) => v.iter().map(|&x| x as f64).sum(),
            FieldArray::F64(v) => v.iter().sum(),
        }
    }
}

/// Where a hierarchy's field data come from. Implemented by every reader and by the
/// synthetic generator.
pub trait FieldSource: Send + Sync + std::fmt::Debug {
    /// Read field number `field` (an index into the hierarchy's field names) of patch
    /// `patch` on level `level`: one value per sample, x fastest.
    fn read(&self, level: usize, patch: usize, field: usize) -> Result<FieldArray>;
}

/// Summary statistics of one field over the whole hierarchy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldStats {
    /// Smallest finite value (`+inf` when there is none).
    pub min: f64,
    /// Largest finite value (`-inf` when there is none).
    pub max: f64,
    /// Count of NaN and infinite values.
    pub non_finite: u64,
    /// Count of all values.
    pub count: u64,
}

impl FieldStats {
    /// Statistics of no values.
    pub const EMPTY: FieldStats = FieldStats {
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
        non_finite: 0,
        count: 0,
    };

    /// Statistics of one array.
    pub fn of(values: &FieldArray) -> FieldStats {
        let mut s = FieldStats::EMPTY;
        for i in 0..values.len() {
            s.push(values.get(i));
        }
        s
    }

    fn push(&mut self, v: f64) {
        self.count += 1;
        if v.is_finite() {
            self.min = self.min.min(v);
            self.max = self.max.max(v);
        } else {
            self.non_finite += 1;
        }
    }

    /// Statistics of the union of two sets of values.
    pub fn merge(self, o: FieldStats) -> FieldStats {
        FieldStats {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
            non_finite: self.non_finite + o.non_finite,
            count: self.count + o.count,
        }
    }
}
