//! `MemoryBudget`: how many bytes of field data and bricks a renderer may keep, written
//! as people write sizes (`2GiB`, `512 MiB`, `1.5GB`, `4000000`), parsed once for every
//! front end.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The smallest budget accepted: below it the fixed overheads dominate.
pub const MIN_BUDGET: u64 = 64 << 10;

/// Bytes of field data and bricks a renderer keeps resident.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct MemoryBudget(u64);

impl MemoryBudget {
    /// A budget of `bytes`, at least [`MIN_BUDGET`].
    pub fn bytes(bytes: u64) -> Result<MemoryBudget, String> {
        if bytes < MIN_BUDGET {
            return Err(format!(
                "a memory budget of {bytes} B is below the smallest, 64KiB"
            ));
        }
        Ok(MemoryBudget(bytes))
    }

    /// A budget of any size, below [`MIN_BUDGET`] too: for tests that need the eviction
    /// and the many regions of a large dataset on a small one.
    #[doc(hidden)]
    pub fn unchecked(bytes: u64) -> MemoryBudget {
        MemoryBudget(bytes)
    }

    /// The budget in bytes.
    pub fn get(self) -> u64 {
        self.0
    }
}

impl FromStr for MemoryBudget {
    type Err = String;

    fn from_str(s: &str) -> Result<MemoryBudget, String> {
        let t = s.trim();
        let split = t
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(t.len());
        let (number, unit) = (t[..split].trim(), t[split..].trim());
        let value: f64 = number
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| format!("{s:?} is not a size (e.g. 2GiB, 512MiB, 1.5GB)"))?;
        let scale: f64 = match unit.to_ascii_lowercase().as_str() {
            "" | "b" => 1.0,
            "k" | "kb" => 1e3,
            "m" | "mb" => 1e6,
            "g" | "gb" => 1e9,
            "t" | "tb" => 1e12,
            "kib" => 1024.0,
            "mib" => 1024.0f64.powi(2),
            "gib" => 1024.0f64.powi(3),
            "tib" => 1024.0f64.powi(4),
            _ => {
                return Err(format!(
                    "{s:?}: unknown unit {unit:?} (B, KB, MB, GB, TB, KiB, MiB, GiB, TiB)"
                ));
            }
        };
        let bytes = value * scale;
        if bytes >= u64::MAX as f64 {
            return Err(format!("{s:?} is too large"));
        }
        MemoryBudget::bytes(bytes as u64)
    }
}

impl fmt::Display for MemoryBudget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let b = self.0;
        for (unit, size) in [("GiB", 1u64 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)] {
            if b.is_multiple_of(size) {
                return write!(f, "{}{unit}", b / size);
            }
        }
        write!(f, "{b}")
    }
}

impl Serialize for MemoryBudget {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for MemoryBudget {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<MemoryBudget, D::Error> {
        d.deserialize_any(BudgetVisitor)
    }
}

/// A budget written as a size (`"2GiB"`) or a whole number of bytes.
struct BudgetVisitor;

impl serde::de::Visitor<'_> for BudgetVisitor {
    type Value = MemoryBudget;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a size such as \"2GiB\" or a whole number of bytes")
    }

    fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<MemoryBudget, E> {
        s.parse().map_err(E::custom)
    }

    fn visit_u64<E: serde::de::Error>(self, b: u64) -> Result<MemoryBudget, E> {
        MemoryBudget::bytes(b).map_err(E::custom)
    }

    fn visit_i64<E: serde::de::Error>(self, b: i64) -> Result<MemoryBudget, E> {
        match u64::try_from(b) {
            Ok(b) => self.visit_u64(b),
            Err(_) => Err(E::custom(format!("a memory budget of {b} B is negative"))),
        }
    }

    fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<MemoryBudget, E> {
        Err(E::custom(format!(
            "{v} is not a whole number of bytes; write a size such as \"2GiB\""
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_as_written_and_print_back() {
        assert_eq!("2GiB".parse::<MemoryBudget>().unwrap().get(), 2 << 30);
        assert_eq!("512 MiB".parse::<MemoryBudget>().unwrap().get(), 512 << 20);
        assert_eq!(
            "1.5GB".parse::<MemoryBudget>().unwrap().get(),
            1_500_000_000
        );
        assert_eq!("4000000".parse::<MemoryBudget>().unwrap().get(), 4_000_000);
        assert_eq!(MemoryBudget::bytes(3 << 30).unwrap().to_string(), "3GiB");
        let round: MemoryBudget = "96MiB".parse().unwrap();
        assert_eq!(round.to_string().parse::<MemoryBudget>().unwrap(), round);
    }

    #[test]
    fn bad_sizes_say_what_is_wrong() {
        for bad in [
            "",
            "GiB",
            "-1GiB",
            "NaN",
            "inf",
            "2 parsecs",
            "1e400",
            "1000",
            "9999999999TiB",
        ] {
            let e = bad.parse::<MemoryBudget>().unwrap_err();
            assert!(!e.is_empty(), "{bad}");
        }
        assert!(
            "1000"
                .parse::<MemoryBudget>()
                .unwrap_err()
                .contains("smallest")
        );
        assert!(
            "2 parsecs"
                .parse::<MemoryBudget>()
                .unwrap_err()
                .contains("unit")
        );
    }

    #[test]
    fn scene_values_are_sizes_or_whole_bytes_with_messages_that_say_so() {
        #[derive(Deserialize)]
        struct T {
            b: MemoryBudget,
        }
        let parse = |v: &str| toml::from_str::<T>(&format!("b = {v}")).map(|t| t.b);
        assert_eq!(parse("\"2GiB\"").unwrap().get(), 2 << 30);
        assert_eq!(parse("1048576").unwrap().get(), 1 << 20);
        for (bad, says) in [
            ("-5", "negative"),
            ("1e9", "whole number"),
            ("\"lots\"", "lots"),
            ("12", "smallest"),
        ] {
            let e = parse(bad).unwrap_err().to_string();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }
}
