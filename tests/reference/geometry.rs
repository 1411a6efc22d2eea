//! The 6-link machine's parameters, read from and written to tau's geometry JSON.
//!
//! Semantics (docs/model.md, section 2; docs/formats.md, "6-link geometry"), metres:
//!
//! ```text
//! cart a:            c_a = o_a + q_a u_a,    u_a = direction_a / |direction_a|
//! link j of arm a:   |c_a + b_j - t - R p_j| = L_j
//! platform point:    t + R p               (p: tool or reflector offset, platform frame)
//! encoder reading:   q_a + encoder_offset_a
//! ```
//!
//! The reader walks a `serde_json::Value`: `tracks[a].origin`, `direction`, optional `range`
//! and `encoder_offset`; `links[j].arm`, `base`, `platform`, `length`; optional `tool` and
//! `targets` (`[{"name", "offset"}]`). Any other top-level key (`name`, `units`,
//! `covariance`, ...) is ignored, so a calibrated geometry reads as it is. Written here, not
//! taken from tau-kin, so that a misreading in tau's reader shows up as a disagreement.

use super::V3;
use serde_json::{Value, json};

/// One linear track.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// Cart position 0, metres.
    pub origin: V3,
    /// Unit direction of motion (normalised when read).
    pub direction: V3,
    /// Optional `[qmin, qmax]` of the true cart position, metres.
    pub range: Option<[f64; 2]>,
    /// The encoder reads `q + encoder_offset`, metres.
    pub encoder_offset: f64,
}

/// One link between a cart and the platform.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Track index, 0-based (the file's `arm` minus 1).
    pub arm: usize,
    /// Base joint relative to the cart, metres.
    pub base: V3,
    /// Platform joint relative to the TCP, platform frame, metres.
    pub platform: V3,
    /// Length between the joints' centres, metres.
    pub length: f64,
}

/// A named reflector on the platform.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// Its name in the tracker export (`R1`, ...).
    pub name: String,
    /// Offset from the TCP, platform frame, metres.
    pub offset: V3,
}

/// A 6-link Gantry-Tau machine: three tracks, six links (arm 1 one, arm 2 two, arm 3 three,
/// in any order in the file), an optional tool and reflectors.
#[derive(Clone, Debug, PartialEq)]
pub struct Machine {
    /// Tracks 1, 2, 3.
    pub tracks: [Track; 3],
    /// Links in file order (tau's numbering: L1, L2_1, L2_2, L3_1, L3_2, L3_3).
    pub links: [Link; 6],
    /// Tool point offset, platform frame, metres.
    pub tool: Option<V3>,
    /// Reflectors on the platform; empty when the tracker measures the TCP itself.
    pub targets: Vec<Target>,
}

fn field<'a>(v: &'a Value, key: &str, path: &str) -> Result<&'a Value, String> {
    v.get(key).ok_or_else(|| format!("{path}.{key}: missing"))
}

fn number(v: &Value, path: &str) -> Result<f64, String> {
    v.as_f64()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("{path}: expected a finite number, got {v}"))
}

fn numbers<const N: usize>(v: &Value, path: &str) -> Result<[f64; N], String> {
    let a = v
        .as_array()
        .filter(|a| a.len() == N)
        .ok_or_else(|| format!("{path}: expected {N} numbers, got {v}"))?;
    let mut out = [0.0; N];
    for (i, x) in a.iter().enumerate() {
        out[i] = number(x, &format!("{path}[{i}]"))?;
    }
    Ok(out)
}

fn vector(v: &Value, path: &str) -> Result<V3, String> {
    Ok(V3::from(numbers::<3>(v, path)?))
}

fn list<'a>(v: &'a Value, key: &str) -> Result<&'a Vec<Value>, String> {
    field(v, key, "(top)")?
        .as_array()
        .ok_or_else(|| format!("{key}: expected a list"))
}

fn round_trip(x: f64) -> Value {
    json!(x)
}

fn array(v: &V3) -> Value {
    Value::Array(v.iter().map(|&x| round_trip(x)).collect())
}

impl Machine {
    /// Reads a 6-link geometry document (see the module documentation).
    pub fn from_json(text: &str) -> Result<Machine, String> {
        let v: Value = serde_json::from_str(text).map_err(|e| format!("not JSON: {e}"))?;
        Machine::from_value(&v)
    }

    /// Reads a parsed 6-link geometry document.
    pub fn from_value(v: &Value) -> Result<Machine, String> {
        let tracks_v = list(v, "tracks")?;
        if tracks_v.len() != 3 {
            return Err(format!("tracks: expected 3, got {}", tracks_v.len()));
        }
        let mut tracks = Vec::with_capacity(3);
        for (a, tv) in tracks_v.iter().enumerate() {
            let path = format!("tracks[{a}]");
            let origin = vector(field(tv, "origin", &path)?, &format!("{path}.origin"))?;
            let dir = vector(field(tv, "direction", &path)?, &format!("{path}.direction"))?;
            let norm = dir.norm();
            if norm == 0.0 {
                return Err(format!("{path}.direction: must not be zero"));
            }
            let range = match tv.get("range") {
                None | Some(Value::Null) => None,
                Some(r) => Some(numbers::<2>(r, &format!("{path}.range"))?),
            };
            let encoder_offset = match tv.get("encoder_offset") {
                None | Some(Value::Null) => 0.0,
                Some(e) => number(e, &format!("{path}.encoder_offset"))?,
            };
            // A direction already unit to rounding is kept as written, so that a file this
            // module wrote reads back bit for bit.
            let direction = if (norm - 1.0).abs() <= 4.0 * f64::EPSILON {
                dir
            } else {
                dir / norm
            };
            tracks.push(Track {
                origin,
                direction,
                range,
                encoder_offset,
            });
        }
        let links_v = list(v, "links")?;
        if links_v.len() != 6 {
            return Err(format!("links: expected 6, got {}", links_v.len()));
        }
        let mut links = Vec::with_capacity(6);
        let mut per_arm = [0usize; 3];
        for (j, lv) in links_v.iter().enumerate() {
            let path = format!("links[{j}]");
            let arm = field(lv, "arm", &path)?
                .as_u64()
                .filter(|a| (1..=3).contains(a))
                .ok_or_else(|| format!("{path}.arm: expected 1, 2 or 3"))?
                as usize
                - 1;
            per_arm[arm] += 1;
            let length = number(field(lv, "length", &path)?, &format!("{path}.length"))?;
            if length <= 0.0 {
                return Err(format!("{path}.length: must be positive, got {length}"));
            }
            links.push(Link {
                arm,
                base: vector(field(lv, "base", &path)?, &format!("{path}.base"))?,
                platform: vector(field(lv, "platform", &path)?, &format!("{path}.platform"))?,
                length,
            });
        }
        if let Some(a) = per_arm.iter().position(|&n| n == 0) {
            return Err(format!("links: arm {} has no link", a + 1));
        }
        let tool = match v.get("tool") {
            None | Some(Value::Null) => None,
            Some(t) => Some(vector(t, "tool")?),
        };
        let mut targets = Vec::new();
        if let Some(tv) = v.get("targets").filter(|t| !t.is_null()) {
            let items = tv.as_array().ok_or("targets: expected a list")?;
            for (k, item) in items.iter().enumerate() {
                let path = format!("targets[{k}]");
                let name = field(item, "name", &path)?
                    .as_str()
                    .ok_or_else(|| format!("{path}.name: expected text"))?
                    .to_string();
                let offset = vector(field(item, "offset", &path)?, &format!("{path}.offset"))?;
                targets.push(Target { name, offset });
            }
        }
        Ok(Machine {
            tracks: tracks.try_into().expect("three tracks"),
            links: links.try_into().expect("six links"),
            tool,
            targets,
        })
    }

    /// The repository's nominal geometry, `data/gantry-tau-links.json`.
    pub fn nominal() -> Machine {
        Machine::from_json(&super::nominal_links_json()).expect("nominal geometry")
    }

    /// The geometry document in tau's 6-link format, with `name`, `units` "m", `tool` when
    /// set, `targets` when there are any; `range` and `encoder_offset` when set / non-zero.
    /// Numbers in the shortest form that reads back to the same `f64`.
    pub fn to_json(&self, name: &str) -> String {
        let tracks: Vec<Value> = self
            .tracks
            .iter()
            .map(|t| {
                let mut o = json!({ "origin": array(&t.origin), "direction": array(&t.direction) });
                if let Some([lo, hi]) = t.range {
                    o["range"] = json!([lo, hi]);
                }
                if t.encoder_offset != 0.0 {
                    o["encoder_offset"] = round_trip(t.encoder_offset);
                }
                o
            })
            .collect();
        let links: Vec<Value> = self
            .links
            .iter()
            .map(|l| {
                json!({
                    "arm": l.arm + 1,
                    "base": array(&l.base),
                    "platform": array(&l.platform),
                    "length": l.length,
                })
            })
            .collect();
        let mut doc = json!({ "name": name, "units": "m", "tracks": tracks, "links": links });
        if let Some(t) = &self.tool {
            doc["tool"] = array(t);
        }
        if !self.targets.is_empty() {
            doc["targets"] = Value::Array(
                self.targets
                    .iter()
                    .map(|t| json!({ "name": t.name, "offset": array(&t.offset) }))
                    .collect(),
            );
        }
        let mut s = serde_json::to_string_pretty(&doc).expect("geometry serialises");
        s.push('\n');
        s
    }

    /// Cart position in space of track `a` at true cart position `q`: `o_a + q u_a`.
    pub fn cart(&self, a: usize, q: f64) -> V3 {
        self.tracks[a].origin + q * self.tracks[a].direction
    }

    /// Encoder readings of true cart positions: `q_a + encoder_offset_a`.
    pub fn readings(&self, q: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|a| q[a] + self.tracks[a].encoder_offset)
    }

    /// True cart positions of encoder readings: `reading_a - encoder_offset_a`.
    pub fn carts(&self, readings: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|a| readings[a] - self.tracks[a].encoder_offset)
    }

    /// The offset of the reflector named `name`.
    pub fn target(&self, name: &str) -> Option<V3> {
        self.targets
            .iter()
            .find(|t| t.name == name)
            .map(|t| t.offset)
    }

    /// The offsets the tracker measures: each reflector's, or the TCP's (zero) when there is
    /// none; with names (`None` for the TCP).
    pub fn measured_offsets(&self) -> Vec<(Option<String>, V3)> {
        if self.targets.is_empty() {
            vec![(None, V3::zeros())]
        } else {
            self.targets
                .iter()
                .map(|t| (Some(t.name.clone()), t.offset))
                .collect()
        }
    }

    /// Whether every true cart position lies in its track's `range` (when it has one).
    pub fn in_range(&self, q: [f64; 3]) -> bool {
        (0..3).all(|a| match self.tracks[a].range {
            Some([lo, hi]) => (lo..=hi).contains(&q[a]),
            None => true,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_nominal_file_as_written() {
        let m = Machine::nominal();
        assert_eq!(m.links[0].arm, 0);
        assert_eq!(m.links[2].arm, 1);
        assert_eq!(m.links[5].arm, 2);
        assert_eq!(m.links[3].base, V3::new(0.0, 0.19, 0.188));
        assert_eq!(m.links[4].platform, V3::new(0.056308, -0.0325, -0.065));
        assert_eq!(m.links[1].length, 1.09);
        assert_eq!(m.tracks[1].direction, V3::x());
        assert_eq!(m.tool, None);
        assert!(m.targets.is_empty());
        assert_eq!(m.measured_offsets(), vec![(None, V3::zeros())]);
    }

    #[test]
    fn optional_fields_and_unknown_keys() {
        let mut v: Value = serde_json::from_str(&crate::reference::nominal_links_json()).unwrap();
        v["tracks"][1]["direction"] = json!([2.0, 0.0, 0.0]);
        v["tracks"][1]["range"] = json!([-0.2, 2.0]);
        v["tracks"][2]["encoder_offset"] = json!(0.0003);
        v["tool"] = json!([0.0, 0.0, -0.15]);
        v["targets"] = json!([{ "name": "R1", "offset": [0.03, -0.02, 0.08] }]);
        v["covariance"] = json!({ "matrix": [[1.0]] });
        v["something_new"] = json!(3);
        let m = Machine::from_value(&v).unwrap();
        assert_eq!(m.tracks[1].direction, V3::x());
        assert_eq!(m.tracks[1].range, Some([-0.2, 2.0]));
        assert_eq!(m.tracks[2].encoder_offset, 0.0003);
        assert_eq!(m.tool, Some(V3::new(0.0, 0.0, -0.15)));
        assert_eq!(m.target("R1"), Some(V3::new(0.03, -0.02, 0.08)));
        assert_eq!(m.readings([1.0, 2.0, 3.0])[2], 3.0003);
        assert_eq!(m.carts(m.readings([1.0, 2.0, 0.25])), [1.0, 2.0, 0.25]);
        // Written and read back: the same machine, bit for bit.
        let back = Machine::from_json(&m.to_json("round trip")).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn malformed_documents_name_the_field() {
        let mut v: Value = serde_json::from_str(&crate::reference::nominal_links_json()).unwrap();
        v["links"][3]["length"] = json!(-1.0);
        assert!(
            Machine::from_value(&v)
                .unwrap_err()
                .contains("links[3].length")
        );
        let mut v: Value = serde_json::from_str(&crate::reference::nominal_links_json()).unwrap();
        v["links"][0]["arm"] = json!(2);
        assert!(
            Machine::from_value(&v)
                .unwrap_err()
                .contains("arm 1 has no link")
        );
        let mut v: Value = serde_json::from_str(&crate::reference::nominal_links_json()).unwrap();
        v["tracks"][0]["direction"] = json!([0.0, 0.0, 0.0]);
        assert!(
            Machine::from_value(&v)
                .unwrap_err()
                .contains("tracks[0].direction")
        );
    }
}
