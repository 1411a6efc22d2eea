//! Configurations: which of the two roots each arm takes.

use crate::KinError;
use std::fmt;
use std::str::FromStr;

/// One configuration bit per arm, in the thesis convention (docs/thesis-findings.md, item 9):
/// bit 0 takes the `+sqrt` root of Eq. 3.6-3.8 (the cart ahead of the platform joint along the
/// track direction), bit 1 the `-sqrt` root.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Config([u8; 3]);

impl Config {
    /// The configuration of every printed calibration run: `1,1,1`.
    pub const THESIS_DEFAULT: Config = Config([1, 1, 1]);

    /// A configuration from three bits, each 0 or 1.
    pub fn new(bits: [u8; 3]) -> Result<Self, KinError> {
        for (i, &b) in bits.iter().enumerate() {
            if b > 1 {
                return Err(KinError::InvalidConfig {
                    arm: i + 1,
                    value: b.to_string(),
                });
            }
        }
        Ok(Config(bits))
    }

    /// The eight configurations, from `0,0,0` to `1,1,1` (arm 1 the most significant bit).
    pub fn all() -> [Config; 8] {
        std::array::from_fn(|k| Config([(k >> 2) as u8 & 1, (k >> 1) as u8 & 1, k as u8 & 1]))
    }

    /// The three bits.
    pub fn bits(self) -> [u8; 3] {
        self.0
    }

    /// The sign of the square root taken by arm `arm` (0-based): +1 for bit 0, -1 for bit 1.
    pub fn sign(self, arm: usize) -> f64 {
        if self.0[arm] == 0 { 1.0 } else { -1.0 }
    }

    /// The same configuration with arm `arm` (0-based) set to `bit` (0 or 1).
    pub fn with_bit(self, arm: usize, bit: u8) -> Result<Config, KinError> {
        let mut bits = self.0;
        bits[arm] = bit;
        Config::new(bits)
    }
}

impl Default for Config {
    fn default() -> Self {
        Config::THESIS_DEFAULT
    }
}

impl fmt::Display for Config {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{},{},{}", self.0[0], self.0[1], self.0[2])
    }
}

impl FromStr for Config {
    type Err = KinError;

    /// Parses `1,1,0` (commas or spaces between the bits).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let parts: Vec<&str> = s
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|p| !p.is_empty())
            .collect();
        if parts.len() != 3 {
            return Err(KinError::InvalidConfig {
                arm: parts.len().clamp(1, 3),
                value: format!("{s:?} (expected three bits such as 1,1,1)"),
            });
        }
        let mut bits = [0u8; 3];
        for (i, p) in parts.iter().enumerate() {
            bits[i] = match *p {
                "0" => 0,
                "1" => 1,
                other => {
                    return Err(KinError::InvalidConfig {
                        arm: i + 1,
                        value: other.to_string(),
                    });
                }
            };
        }
        Ok(Config(bits))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_lists_eight_distinct_configurations_in_binary_order() {
        let all = Config::all();
        assert_eq!(all[0].bits(), [0, 0, 0]);
        assert_eq!(all[6].bits(), [1, 1, 0]);
        assert_eq!(all[7].bits(), [1, 1, 1]);
        let mut sorted = all.to_vec();
        sorted.dedup();
        assert_eq!(sorted.len(), 8);
    }

    #[test]
    fn parses_and_prints() {
        let c: Config = "1, 0 ,1".parse().unwrap();
        assert_eq!(c.bits(), [1, 0, 1]);
        assert_eq!(c.to_string(), "1,0,1");
        assert_eq!(c.sign(0), -1.0);
        assert_eq!(c.sign(1), 1.0);
    }

    #[test]
    fn rejects_bits_other_than_zero_and_one() {
        let e = "1,2,1".parse::<Config>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "configuration bit of arm 2 is 2; it must be 0 or 1"
        );
        assert!("1,1".parse::<Config>().is_err());
        assert!(Config::new([0, 0, 3]).is_err());
    }
}
