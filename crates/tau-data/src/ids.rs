//! Joining the point ids of a tracker export and a controller log that write them otherwise:
//! `CAL::P002` against `P002`, `P2` against `P002`, `Pt_002_a` against `2`.
//!
//! An [`IdRule`] turns each id into its key: the id itself, or with `--id-pattern REGEX` the
//! text of the pattern's capture group 1 (the whole match where it has no group); an id the
//! pattern does not match is refused. Keys that meet exactly join. Where they do not, tau
//! tries, in this order, dropping group prefixes (the key's last `::` part), dropping zero
//! padding (every run of digits read as its number: `P002` is `P2`), and both; the first that
//! joins every point of both files one to one is used, and said in a note. Otherwise nothing
//! is joined, and the message shows the first ids of each file side by side and, where one of
//! a few patterns would join them (`(\d+)`, `(\d+)\D*$`, `([^:]+)$`), that pattern.

use std::collections::HashMap;

/// How point ids become the keys they are joined by.
#[derive(Clone, Debug, Default)]
pub struct IdRule {
    pattern: Option<(regex::Regex, String)>,
}

impl IdRule {
    /// Ids as they are (and the automatic forms of the module docs).
    pub fn exact() -> IdRule {
        IdRule::default()
    }

    /// Ids through `pattern`: capture group 1, else the whole match. A pattern that does not
    /// compile is refused with the regex crate's reason.
    pub fn pattern(pattern: &str) -> Result<IdRule, String> {
        let re = regex::Regex::new(pattern)
            .map_err(|e| format!("--id-pattern {pattern:?} is not a regular expression: {e}"))?;
        Ok(IdRule {
            pattern: Some((re, pattern.to_string())),
        })
    }

    /// The pattern as given, if any.
    pub fn source(&self) -> Option<&str> {
        self.pattern.as_ref().map(|(_, s)| s.as_str())
    }

    /// The key of `id`; `None` where the pattern does not match it.
    pub fn key<'a>(&self, id: &'a str) -> Option<&'a str> {
        match &self.pattern {
            None => Some(id),
            Some((re, _)) => {
                let c = re.captures(id)?;
                c.get(1).or_else(|| c.get(0)).map(|m| m.as_str())
            }
        }
    }
}

/// A form ids are compared in when they do not meet as they are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Form {
    Prefix,
    Padding,
    Both,
}

fn without_prefix(s: &str) -> &str {
    s.rsplit("::").next().unwrap_or(s)
}

fn without_padding(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut digits = String::new();
    let flush = |digits: &mut String, out: &mut String| {
        if !digits.is_empty() {
            let t = digits.trim_start_matches('0');
            out.push_str(if t.is_empty() { "0" } else { t });
            digits.clear();
        }
    };
    for ch in s.chars() {
        if ch.is_ascii_digit() {
            digits.push(ch);
        } else {
            flush(&mut digits, &mut out);
            out.push(ch);
        }
    }
    flush(&mut digits, &mut out);
    out
}

impl Form {
    fn apply(self, s: &str) -> String {
        match self {
            Form::Prefix => without_prefix(s).to_string(),
            Form::Padding => without_padding(s),
            Form::Both => without_padding(without_prefix(s)),
        }
    }

    fn says(self) -> &'static str {
        match self {
            Form::Prefix => "dropping group prefixes",
            Form::Padding => "dropping zero padding",
            Form::Both => "dropping group prefixes and zero padding",
        }
    }
}

/// The position in `tracker` of each of `encoders`' keys where the two join one to one as
/// they are or in one of the automatic forms, with the form used.
fn join_keys(tracker: &[&str], encoders: &[&str]) -> Option<(Vec<usize>, Option<Form>)> {
    let attempt = |form: Option<Form>| -> Option<Vec<usize>> {
        let f = |s: &str| form.map_or_else(|| s.to_string(), |f| f.apply(s));
        let mut at: HashMap<String, usize> = HashMap::with_capacity(tracker.len());
        for (i, k) in tracker.iter().enumerate() {
            if at.insert(f(k), i).is_some() {
                return None;
            }
        }
        if encoders.len() != tracker.len() {
            return None;
        }
        let mut used = vec![false; tracker.len()];
        let mut out = Vec::with_capacity(encoders.len());
        for k in encoders {
            let &i = at.get(&f(k))?;
            if std::mem::replace(&mut used[i], true) {
                return None;
            }
            out.push(i);
        }
        Some(out)
    };
    if let Some(v) = attempt(None) {
        return Some((v, None));
    }
    [Form::Prefix, Form::Padding, Form::Both]
        .into_iter()
        .find_map(|f| attempt(Some(f)).map(|v| (v, Some(f))))
}

/// How the ids of two files joined.
pub(crate) struct Joined {
    /// For each controller-log row, the tracker point it joins.
    pub tracker_of: Vec<usize>,
    /// What was done beyond the ids as they are, for a note.
    pub note: Option<String>,
}

/// The patterns a message offers when ids do not meet.
const CANDIDATES: [&str; 3] = [r"(\d+)", r"(\d+)\D*$", r"([^:]+)$"];

/// Joins `tracker` ids with `encoders` ids by `rule` (see the module docs); `files` names the
/// two files in the note and the hint. The error is the hint: the first ids side by side and
/// the pattern that would join them.
pub(crate) fn join(
    tracker: &[&str],
    encoders: &[&str],
    rule: &IdRule,
    files: [&str; 2],
) -> Result<Joined, String> {
    try_join(tracker, encoders, rule, files).ok_or_else(|| hint(tracker, encoders, rule, files))
}

/// [`join`] without the hint: `None` where the keys do not join one to one (or the pattern
/// does not match an id).
fn try_join(
    tracker: &[&str],
    encoders: &[&str],
    rule: &IdRule,
    files: [&str; 2],
) -> Option<Joined> {
    let tr: Vec<&str> = tracker
        .iter()
        .map(|id| rule.key(id))
        .collect::<Option<_>>()?;
    let er: Vec<&str> = encoders
        .iter()
        .map(|id| rule.key(id))
        .collect::<Option<_>>()?;
    if let Some((tracker_of, form)) = join_keys(&tr, &er) {
        let example = |i: usize| {
            let t = tracker[tracker_of[i]];
            let e = encoders[i];
            (t != e).then(|| format!("`{t}` = `{e}`"))
        };
        let shown = (0..encoders.len()).find_map(example);
        let how = match (rule.source(), form) {
            (Some(p), None) => Some(format!("by --id-pattern '{p}'")),
            (Some(p), Some(f)) => Some(format!("by --id-pattern '{p}', {}", f.says())),
            (None, Some(f)) => Some(format!("after {}", f.says())),
            (None, None) => None,
        };
        let note = how.map(|how| {
            format!(
                "{} and {}: {} point ids joined one to one {how}{}",
                files[0],
                files[1],
                encoders.len(),
                shown.map_or_else(String::new, |s| format!(" ({s})"))
            )
        });
        return Some(Joined { tracker_of, note });
    }
    None
}

/// How many ids of each file the side-by-side listing shows.
const SIDE_BY_SIDE: usize = 5;

/// The first ids of each file side by side, and the pattern that would join them, if one of
/// [`CANDIDATES`] does.
fn hint(tracker: &[&str], encoders: &[&str], rule: &IdRule, files: [&str; 2]) -> String {
    let width = tracker
        .iter()
        .take(SIDE_BY_SIDE)
        .map(|s| s.chars().count())
        .chain([files[0].chars().count()])
        .max()
        .unwrap_or(0);
    let mut s = String::from("\nthe first ids of each file:");
    s += &format!("\n  {:width$}  {}", files[0], files[1]);
    for k in 0..SIDE_BY_SIDE.min(tracker.len().max(encoders.len())) {
        let t = tracker.get(k).copied().unwrap_or("");
        let e = encoders.get(k).copied().unwrap_or("");
        s += &format!("\n  {t:width$}  {e}");
    }
    let joins = CANDIDATES.iter().find(|p| {
        rule.source() != Some(**p)
            && IdRule::pattern(p).is_ok_and(|r| try_join(tracker, encoders, &r, files).is_some())
    });
    match joins {
        Some(p) => {
            s += &format!(
                "\n--id-pattern '{p}' joins all {} one to one (capture group 1 is the id)",
                encoders.len()
            );
        }
        None => {
            s += "\nno simple pattern joins them: give --id-pattern REGEX whose capture group 1 \
                  is the part the two files share";
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ids(prefix: &str, pad: usize, n: usize) -> Vec<String> {
        (1..=n).map(|k| format!("{prefix}{k:0pad$}")).collect()
    }

    fn refs(v: &[String]) -> Vec<&str> {
        v.iter().map(String::as_str).collect()
    }

    #[test]
    fn prefixes_and_padding_join_when_one_to_one() {
        let t = ids("CAL::P", 3, 120);
        let e: Vec<String> = ids("P", 0, 120).into_iter().rev().collect();
        let j = join(&refs(&t), &refs(&e), &IdRule::exact(), ["T", "E"])
            .ok()
            .unwrap();
        // Each encoder row k (reversed) joins the tracker point of the same number.
        for (k, &i) in j.tracker_of.iter().enumerate() {
            assert_eq!(i, 119 - k);
        }
        assert_eq!(
            j.note.unwrap(),
            "T and E: 120 point ids joined one to one after dropping group prefixes and zero \
             padding (`CAL::P120` = `P120`)"
        );
        // Exact ids join with no note.
        let j = join(&refs(&t), &refs(&t), &IdRule::exact(), ["T", "E"])
            .ok()
            .unwrap();
        assert!(j.note.is_none());
        assert_eq!(j.tracker_of, (0..120).collect::<Vec<_>>());
    }

    #[test]
    fn a_form_that_merges_two_ids_is_not_used() {
        // `A::P1` and `B::P1` are one id without the prefix: no one-to-one join.
        let t = ["A::P1", "B::P1"];
        let e = ["P1", "P2"];
        let h = join(&t, &e, &IdRule::exact(), ["T", "E"]).err().unwrap();
        assert!(h.contains("no simple pattern joins them"), "{h}");
    }

    #[test]
    fn a_pattern_joins_and_a_message_offers_one() {
        let t = ["Pt_002_a", "Pt_003_a", "Pt_010_a"];
        let e = ["10", "2", "3"];
        let h = join(&t, &e, &IdRule::exact(), ["T.csv", "E.csv"])
            .err()
            .unwrap();
        assert_eq!(
            h,
            "\nthe first ids of each file:\n  T.csv     E.csv\n  Pt_002_a  10\n  Pt_003_a  2\n  \
             Pt_010_a  3\n--id-pattern '(\\d+)' joins all 3 one to one (capture group 1 is the id)"
        );
        let rule = IdRule::pattern(r"(\d+)").unwrap();
        let j = join(&t, &e, &rule, ["T.csv", "E.csv"]).ok().unwrap();
        assert_eq!(j.tracker_of, [2, 0, 1]);
        assert!(
            j.note
                .unwrap()
                .contains("by --id-pattern '(\\d+)', dropping zero padding")
        );
        assert!(try_join(&t, &["10", "x", "3"], &rule, ["T", "E"]).is_none());
    }

    #[test]
    fn a_bad_pattern_is_refused_with_the_reason() {
        let e = IdRule::pattern("(P").unwrap_err();
        assert!(
            e.starts_with("--id-pattern \"(P\" is not a regular expression: "),
            "{e}"
        );
        assert_eq!(IdRule::pattern("P(\\d)").unwrap().key("xP7y"), Some("7"));
        assert_eq!(IdRule::pattern("P\\d").unwrap().key("xP7y"), Some("P7"));
    }

    #[test]
    fn padding_keeps_zero_and_every_run() {
        assert_eq!(without_padding("P007-00-10"), "P7-0-10");
        assert_eq!(without_padding("abc"), "abc");
        assert_eq!(without_prefix("A::B::P1"), "P1");
    }
}
