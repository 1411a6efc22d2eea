//! Random programs of valid words come back byte for byte through the identity map.

use crate::common::{gcode, identity, named};
use proptest::prelude::*;

/// A number as a post-processor may write it: `12.345`, `12`, `12.`, `.5`, `+12.5`, `007.5`.
fn number() -> impl Strategy<Value = String> {
    (any::<bool>(), 0u32..2000, 0usize..=5, 0u64..100_000, 0u8..5).prop_map(
        |(negative, int, decimals, frac, style)| {
            let frac = if decimals == 0 {
                String::new()
            } else {
                format!("{:0decimals$}", frac % 10u64.pow(decimals as u32))
            };
            let sign = if negative { "-" } else { "" };
            match style {
                1 if decimals == 0 => format!("{sign}{int}."),
                2 if decimals > 0 => format!("{sign}.{frac}"),
                3 if !negative => format!("+{int}{}", point(&frac)),
                4 => format!("{sign}00{int}{}", point(&frac)),
                _ => format!("{sign}{int}{}", point(&frac)),
            }
        },
    )
}

fn point(frac: &str) -> String {
    if frac.is_empty() {
        String::new()
    } else {
        format!(".{frac}")
    }
}

/// A separator between words: none, a space or a tab.
fn gap() -> impl Strategy<Value = &'static str> {
    prop_oneof![Just(""), Just(" "), Just(" "), Just("\t")]
}

/// A move: an optional line number and motion word, one to three axis words in any order and
/// case, an optional feed, comments.
fn move_line() -> impl Strategy<Value = String> {
    (
        proptest::option::of(1u32..100_000),
        prop_oneof![Just(""), Just("G0"), Just("G1"), Just("g01"), Just("G00")],
        proptest::sample::subsequence(vec!['X', 'Y', 'Z'], 1..=3).prop_shuffle(),
        proptest::collection::vec((number(), gap(), any::<bool>()), 3),
        proptest::option::of(1u32..5000),
        prop_oneof![Just(""), Just(" (cut)"), Just("(a, b)"), Just(" ; tail X1")],
        gap(),
    )
        .prop_map(|(n, motion, axes, numbers, feed, comment, g)| {
            let mut s = String::new();
            if let Some(n) = n {
                s += &format!("N{n}{g}");
            }
            if !motion.is_empty() {
                s += &format!("{motion}{g}");
            }
            for (letter, (value, gap, lower)) in axes.iter().zip(&numbers) {
                let letter = if *lower {
                    letter.to_ascii_lowercase()
                } else {
                    *letter
                };
                s += &format!("{letter}{value}{gap}");
            }
            if let Some(f) = feed {
                s += &format!("F{f}");
            }
            s + comment
        })
}

/// A move naming all three axes.
fn full_move() -> impl Strategy<Value = String> {
    (
        prop_oneof![Just("G0 "), Just("G1 ")],
        number(),
        number(),
        number(),
    )
        .prop_map(|(g, x, y, z)| format!("{g}X{x} Y{y} Z{z}"))
}

/// One or two lines of a program body.
fn lines() -> impl Strategy<Value = Vec<String>> {
    prop_oneof![
        6 => move_line().prop_map(|l| vec![l]),
        1 => prop_oneof![
            Just("(just a comment)"),
            Just(""),
            Just("M3 S12000"),
            Just("T2 M6"),
            Just("G4 P0.5"),
            Just("G17 G94 G64"),
            Just("; semicolon comment"),
            Just("G20"),
            Just("G21"),
            Just("G90"),
            Just("M8"),
        ]
        .prop_map(|l| vec![l.to_string()]),
        1 => (number(), number(), number(), full_move())
            .prop_map(|(x, y, z, m)| vec![format!("/X{x} Y{y} Z{z}"), m]),
        1 => full_move().prop_map(|m| vec!["G28".to_string(), m]),
    ]
}

/// A whole program: a unit line (or the default), a first move naming every axis, a body,
/// each line ended by LF or CRLF, the last perhaps by nothing.
fn program() -> impl Strategy<Value = String> {
    (
        prop_oneof![Just(""), Just("G21"), Just("G20"), Just("%")],
        full_move(),
        proptest::collection::vec(lines(), 0..40),
        proptest::collection::vec(any::<bool>(), 100),
        any::<bool>(),
    )
        .prop_map(|(head, first, body, crlf, last_end)| {
            let mut all: Vec<String> = Vec::new();
            if !head.is_empty() {
                all.push(head.to_string());
            }
            all.push(first);
            all.extend(body.into_iter().flatten());
            let mut s = String::new();
            let n = all.len();
            for (i, l) in all.into_iter().enumerate() {
                s += &l;
                if i + 1 < n || last_end {
                    s += if crlf[i % crlf.len()] { "\r\n" } else { "\n" };
                }
            }
            s
        })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 400,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_programs_round_trip_through_the_identity(p in program()) {
        let (out, _) = gcode(&p, &named("random.nc"), identity)
            .map_err(|e| TestCaseError::fail(format!("{e}\n{p}")))?;
        prop_assert_eq!(out, p);
    }
}
