//! Reading and writing the 6-link geometry file.
//!
//! The file is walked by hand from a `serde_json::Value` rather than derived, so that every
//! error can name the full path of the field (`links[3].length`), which a derived
//! deserialiser does not report for nested fields.

use super::geometry::{Link, LinkGeometry, N_ARMS, N_LINKS, Track};
use crate::{KinError, Vec3};
use serde_json::{Map, Value};

type Obj = Map<String, Value>;

fn invalid(field: impl Into<String>, reason: impl Into<String>) -> KinError {
    KinError::InvalidGeometry {
        field: field.into(),
        reason: reason.into(),
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn object<'a>(v: &'a Value, path: &str, allowed: &[&str]) -> Result<&'a Obj, KinError> {
    let m = v.as_object().ok_or_else(|| {
        invalid(
            if path.is_empty() { "(top level)" } else { path },
            format!("expected an object, got {}", kind(v)),
        )
    })?;
    for k in m.keys() {
        if !allowed.contains(&k.as_str()) {
            return Err(invalid(
                join(path, k),
                format!("unknown field; expected one of {}", allowed.join(", ")),
            ));
        }
    }
    Ok(m)
}

fn required<'a>(m: &'a Obj, path: &str, key: &str) -> Result<&'a Value, KinError> {
    m.get(key)
        .ok_or_else(|| invalid(join(path, key), "missing field"))
}

fn number(v: &Value, path: &str) -> Result<f64, KinError> {
    let x = v
        .as_f64()
        .ok_or_else(|| invalid(path, format!("expected a number, got {}", kind(v))))?;
    if !x.is_finite() {
        return Err(invalid(path, format!("must be finite, got {x}")));
    }
    Ok(x)
}

fn numbers<const N: usize>(v: &Value, path: &str) -> Result<[f64; N], KinError> {
    let a = v.as_array().ok_or_else(|| {
        invalid(
            path,
            format!("expected an array of {N} numbers, got {}", kind(v)),
        )
    })?;
    if a.len() != N {
        return Err(invalid(
            path,
            format!("expected {N} numbers, got {}", a.len()),
        ));
    }
    let mut out = [0.0; N];
    for (i, x) in a.iter().enumerate() {
        out[i] = number(x, &format!("{path}[{i}]"))?;
    }
    Ok(out)
}

fn vec3(v: &Value, path: &str) -> Result<Vec3, KinError> {
    let [x, y, z] = numbers::<3>(v, path)?;
    Ok(Vec3::new(x, y, z))
}

fn array<'a>(v: &'a Value, path: &str, n: usize, what: &str) -> Result<&'a [Value], KinError> {
    let a = v.as_array().ok_or_else(|| {
        invalid(
            path,
            format!("expected an array of {n} {what}, got {}", kind(v)),
        )
    })?;
    if a.len() != n {
        return Err(invalid(
            path,
            format!("expected {n} {what}, got {}", a.len()),
        ));
    }
    Ok(a)
}

fn track(v: &Value, path: &str) -> Result<Track, KinError> {
    let m = object(v, path, &["origin", "direction", "range", "encoder_offset"])?;
    let range = match m.get("range") {
        None => None,
        Some(r) => Some(numbers::<2>(r, &join(path, "range"))?),
    };
    let encoder_offset = match m.get("encoder_offset") {
        None => 0.0,
        Some(e) => number(e, &join(path, "encoder_offset"))?,
    };
    Ok(Track {
        origin: vec3(required(m, path, "origin")?, &join(path, "origin"))?,
        direction: vec3(required(m, path, "direction")?, &join(path, "direction"))?,
        range,
        encoder_offset,
    })
}

fn link(v: &Value, path: &str) -> Result<Link, KinError> {
    let m = object(v, path, &["arm", "base", "platform", "length"])?;
    let arm_path = join(path, "arm");
    let arm_v = required(m, path, "arm")?;
    let arm = match arm_v.as_u64() {
        Some(a @ 1..=3) => a as usize,
        _ => {
            return Err(invalid(
                arm_path,
                format!("must be the integer 1, 2 or 3, got {arm_v}"),
            ));
        }
    };
    Ok(Link {
        arm,
        base: vec3(required(m, path, "base")?, &join(path, "base"))?,
        platform: vec3(required(m, path, "platform")?, &join(path, "platform"))?,
        length: number(required(m, path, "length")?, &join(path, "length"))?,
    })
}

/// Parses the file text into a geometry (not yet validated beyond types and counts).
pub(super) fn parse(text: &str) -> Result<LinkGeometry, KinError> {
    let v: Value = serde_json::from_str(text).map_err(|e| {
        let field = path_at(text, e.line(), e.column());
        invalid(
            if field.is_empty() {
                "(file)".to_string()
            } else {
                field
            },
            format!("not valid JSON: {e}"),
        )
    })?;
    let m = object(&v, "", &["name", "units", "tool", "tracks", "links"])?;
    let name = match required(m, "", "name")? {
        Value::String(s) => s.clone(),
        other => {
            return Err(invalid(
                "name",
                format!("expected a string, got {}", kind(other)),
            ));
        }
    };
    match required(m, "", "units")? {
        Value::String(s) if s == "m" => {}
        other => {
            return Err(invalid(
                "units",
                format!("must be \"m\" (metres), got {other}"),
            ));
        }
    }
    let tv = array(required(m, "", "tracks")?, "tracks", N_ARMS, "tracks")?;
    let lv = array(required(m, "", "links")?, "links", N_LINKS, "links")?;
    let mut tracks = [Track {
        origin: Vec3::zeros(),
        direction: Vec3::x(),
        range: None,
        encoder_offset: 0.0,
    }; N_ARMS];
    for (i, t) in tv.iter().enumerate() {
        tracks[i] = track(t, &format!("tracks[{i}]"))?;
    }
    let mut links = [Link {
        arm: 1,
        base: Vec3::zeros(),
        platform: Vec3::zeros(),
        length: 1.0,
    }; N_LINKS];
    for (j, l) in lv.iter().enumerate() {
        links[j] = link(l, &format!("links[{j}]"))?;
    }
    let tool = match m.get("tool") {
        None => None,
        Some(t) => Some(vec3(t, "tool")?),
    };
    Ok(LinkGeometry {
        name,
        tracks,
        links,
        tool,
    })
}

/// The JSON path (`links[3].length`) of the value being read at a 1-based line and column of
/// `text`, found by scanning the (valid) prefix before the syntax error.
fn path_at(text: &str, line: usize, column: usize) -> String {
    enum Frame {
        Obj { key: Option<String>, want_key: bool },
        Arr { index: usize },
    }
    let mut offset = 0;
    for _ in 1..line {
        match text[offset..].find('\n') {
            Some(i) => offset += i + 1,
            None => break,
        }
    }
    let mut end = (offset + column).min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let mut stack: Vec<Frame> = Vec::new();
    let mut chars = text[..end].chars();
    while let Some(c) = chars.next() {
        match c {
            '"' => {
                let mut s = String::new();
                while let Some(d) = chars.next() {
                    match d {
                        '\\' => {
                            if let Some(e) = chars.next() {
                                s.push(e);
                            }
                        }
                        '"' => break,
                        _ => s.push(d),
                    }
                }
                if let Some(Frame::Obj { key, want_key }) = stack.last_mut()
                    && *want_key
                {
                    *key = Some(s);
                    *want_key = false;
                }
            }
            '{' => stack.push(Frame::Obj {
                key: None,
                want_key: true,
            }),
            '[' => stack.push(Frame::Arr { index: 0 }),
            '}' | ']' => {
                stack.pop();
            }
            ',' => match stack.last_mut() {
                Some(Frame::Obj { key, want_key }) => {
                    *key = None;
                    *want_key = true;
                }
                Some(Frame::Arr { index }) => *index += 1,
                None => {}
            },
            _ => {}
        }
    }
    let mut path = String::new();
    for f in &stack {
        match f {
            Frame::Obj { key: Some(k), .. } => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
            }
            Frame::Obj { key: None, .. } => break,
            Frame::Arr { index } => path.push_str(&format!("[{index}]")),
        }
    }
    path
}

fn num(x: f64) -> String {
    // serde_json writes the shortest text that reads back to the same f64; non-finite values
    // cannot occur in a validated geometry and would be written as `null`.
    serde_json::to_string(&x).unwrap_or_else(|_| "null".to_string())
}

fn arr(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|&x| num(x)).collect();
    format!("[{}]", parts.join(", "))
}

/// The file text of a geometry (see [`LinkGeometry::to_json_string`]).
pub(super) fn write(g: &LinkGeometry) -> String {
    let name = serde_json::to_string(&g.name).unwrap_or_else(|_| "\"\"".to_string());
    let mut s = String::new();
    s.push_str("{\n");
    s.push_str(&format!("  \"name\": {name},\n"));
    s.push_str("  \"units\": \"m\",\n");
    if let Some(t) = &g.tool {
        s.push_str(&format!("  \"tool\": {},\n", arr(t.as_slice())));
    }
    s.push_str("  \"tracks\": [\n");
    for (i, t) in g.tracks.iter().enumerate() {
        s.push_str(&format!(
            "    {{ \"origin\": {}, \"direction\": {}",
            arr(t.origin.as_slice()),
            arr(t.direction.as_slice())
        ));
        if let Some(r) = t.range {
            s.push_str(&format!(", \"range\": {}", arr(&r)));
        }
        if t.encoder_offset != 0.0 {
            s.push_str(&format!(", \"encoder_offset\": {}", num(t.encoder_offset)));
        }
        s.push_str(if i + 1 < g.tracks.len() {
            " },\n"
        } else {
            " }\n"
        });
    }
    s.push_str("  ],\n");
    s.push_str("  \"links\": [\n");
    for (j, l) in g.links.iter().enumerate() {
        s.push_str(&format!(
            "    {{ \"arm\": {}, \"base\": {}, \"platform\": {}, \"length\": {} }}",
            l.arm,
            arr(l.base.as_slice()),
            arr(l.platform.as_slice()),
            num(l.length)
        ));
        s.push_str(if j + 1 < g.links.len() { ",\n" } else { "\n" });
    }
    s.push_str("  ]\n}\n");
    s
}
