//! Parameter names that changed: the one table of old name -> current name, by error model
//! ([`renamed`]). Every reader of a file that names parameters (a result file, a geometry
//! file's covariance, a bounds file) passes the names through it.

use super::ErrorModelKind;
use super::kinds::link6;
use tau_kin::Machine;

/// The arms of links 1..6 of `machine`, or of the nominal 6-link machine when it is `None`
/// or not a 6-link machine.
fn arms(machine: Option<&Machine>) -> Vec<usize> {
    let of = |m: &Machine| match m {
        Machine::Links(m) => Some(m.geometry().links.iter().map(|l| l.arm).collect()),
        Machine::Thesis(_) => None,
    };
    machine
        .and_then(of)
        .or_else(|| of(&Machine::links_nominal()))
        .unwrap_or_default()
}

/// The renamed parameters of error model `kind` on `machine`: each old name with its current
/// one; empty for a model whose names never changed. Every reader of a file that names
/// parameters (a result file, a geometry file's covariance, a bounds file) applies it, so a
/// file written before a rename reads, is reported and compares as one written after.
///
/// | error models | old names | current names |
/// |---|---|---|
/// | `link6`, `link6-enc` | `L1`, `L2_1`, `L2_2`, `L3_1`, `L3_2`, `L3_3` (by arm) | `link1.length` .. `link6.length` (by link, as `full`) |
///
/// The old link names were by arm, `L{a}` for the one link of an arm and `L{a}_{k}` for the
/// k-th link (in link order) of an arm with several, so which link an old name means depends
/// on the arms of the machine's links: the table is made for `machine`, or for the nominal
/// 6-link machine (the Gantry-Tau's arms 1, 2, 2, 3, 3, 3 in tau's link order, as in every
/// geometry tau ships) when it is `None`. `thesis3` keeps `L1`, `L2_1`, `L3_1` (the thesis's
/// names) and `arm3` its arm lengths `L1`, `L2`, `L3`: an old name is renamed only in a file
/// of a model it belonged to.
pub fn renamed(kind: ErrorModelKind, machine: Option<&Machine>) -> Vec<(String, String)> {
    match kind {
        ErrorModelKind::Link6 | ErrorModelKind::Link6Enc => link6::old_names(&arms(machine))
            .into_iter()
            .enumerate()
            .map(|(j, old)| (old, format!("link{}.length", j + 1)))
            .collect(),
        _ => Vec::new(),
    }
}

/// The current name of the parameter that a file of error model `kind` on `machine` calls
/// `name`: its new name if it was renamed ([`renamed`]), else `name`.
pub fn current_name(kind: ErrorModelKind, machine: Option<&Machine>, name: &str) -> String {
    Renames::new(kind, machine).current(name).to_string()
}

/// The table of [`renamed`] for one model and machine, to rename many names.
#[derive(Clone, Debug)]
pub(crate) struct Renames(Vec<(String, String)>);

impl Renames {
    pub(crate) fn new(kind: ErrorModelKind, machine: Option<&Machine>) -> Renames {
        Renames(renamed(kind, machine))
    }

    /// The current name of `name`.
    pub(crate) fn current<'a>(&'a self, name: &'a str) -> &'a str {
        self.0
            .iter()
            .find(|(old, _)| old == name)
            .map_or(name, |(_, new)| new.as_str())
    }

    /// The old names in a text written with them (a warning, a fixed parameter's reason)
    /// replaced by the new ones, in place: each maximal run of letters, digits and `_` that
    /// is an old name; whether it changed.
    pub(crate) fn rename_in_text(&self, text: &mut String) -> bool {
        if self.0.is_empty() {
            return false;
        }
        let word = |c: char| c.is_ascii_alphanumeric() || c == '_';
        let mut out = String::with_capacity(text.len() + 16);
        let mut rest = text.as_str();
        while let Some(start) = rest.find(word) {
            out.push_str(&rest[..start]);
            let run = &rest[start..];
            let end = run.find(|c: char| !word(c)).unwrap_or(run.len());
            out.push_str(self.current(&run[..end]));
            rest = &run[end..];
        }
        out.push_str(rest);
        if out == *text {
            return false;
        }
        *text = out;
        true
    }

    /// `name` renamed in place; whether it changed.
    pub(crate) fn rename(&self, name: &mut String) -> bool {
        let new = self.current(name);
        if new == name.as_str() {
            return false;
        }
        *name = new.to_string();
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ErrorModel;
    use tau_kin::AngleReading;

    #[test]
    fn the_old_link_names_read_as_the_full_models_names() {
        let nominal = Machine::links_nominal();
        let link6 = ErrorModel::new(ErrorModelKind::Link6, &nominal).unwrap();
        let full = ErrorModel::new(ErrorModelKind::Full, &nominal).unwrap();
        let old = ["L1", "L2_1", "L2_2", "L3_1", "L3_2", "L3_3"];
        for kind in [ErrorModelKind::Link6, ErrorModelKind::Link6Enc] {
            for machine in [None, Some(&nominal)] {
                let table = renamed(kind, machine);
                let olds: Vec<&str> = table.iter().map(|(o, _)| o.as_str()).collect();
                assert_eq!(olds, old);
                for (j, (o, new)) in table.iter().enumerate() {
                    assert_eq!(new, &link6.param_names()[j]);
                    assert!(full.index_of(new).is_some(), "{new}");
                    assert_eq!(&current_name(kind, machine, o), new);
                }
            }
            assert_eq!(current_name(kind, None, "link3.length"), "link3.length");
            assert_eq!(
                current_name(kind, None, "track1.encoder_offset"),
                "track1.encoder_offset"
            );
        }
        // The thesis's names and arm3's are their own.
        for kind in [ErrorModelKind::Thesis3, ErrorModelKind::Arm3] {
            assert!(renamed(kind, None).is_empty());
            assert_eq!(current_name(kind, None, "L2_1"), "L2_1");
            assert_eq!(current_name(kind, None, "L1"), "L1");
        }
        let thesis = Machine::thesis(AngleReading::Radians);
        let names = ErrorModel::new(ErrorModelKind::Thesis3, &thesis).unwrap();
        assert_eq!(names.param_names(), ["L1", "L2_1", "L3_1"]);
    }

    #[test]
    fn texts_written_with_the_old_names_take_the_new_ones() {
        let renames = Renames::new(ErrorModelKind::Link6, None);
        let mut w =
            "`L2_1` is poorly determined: standard deviation 1.12e-3 m exceeds 1e-3".to_string();
        assert!(renames.rename_in_text(&mut w));
        assert_eq!(
            w,
            "`link2.length` is poorly determined: standard deviation 1.12e-3 m exceeds 1e-3"
        );
        let mut r =
            "linear combination of L1 (0.5), L3_3 (-1), track1.encoder_offset (1)".to_string();
        assert!(renames.rename_in_text(&mut r));
        assert_eq!(
            r,
            "linear combination of link1.length (0.5), link6.length (-1), \
             track1.encoder_offset (1)"
        );
        let mut current = r.clone();
        assert!(!renames.rename_in_text(&mut current));
        assert_eq!(current, r);
        let mut thesis = "`L2_1` is poorly determined".to_string();
        assert!(!Renames::new(ErrorModelKind::Thesis3, None).rename_in_text(&mut thesis));
    }

    #[test]
    fn the_old_names_follow_the_machines_arms() {
        let mut g = match Machine::links_nominal() {
            Machine::Links(m) => m.geometry().clone(),
            Machine::Thesis(_) => unreachable!(),
        };
        // Links in the order of arms 3, 3, 3, 2, 2, 1.
        g.links.reverse();
        let machine = Machine::Links(tau_kin::links::LinkModel::new(g).unwrap());
        let table = renamed(ErrorModelKind::Link6, Some(&machine));
        assert_eq!(table[0], ("L3_1".to_string(), "link1.length".to_string()));
        assert_eq!(table[5], ("L1".to_string(), "link6.length".to_string()));
    }
}
