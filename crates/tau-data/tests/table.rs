//! Properties of the CSV table reader: any bytes give a table or a clean error, and numbers
//! written as text come back exactly.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use tau_data::{Column, Table};

const COLUMNS: [Column; 4] = [
    Column::required("x"),
    Column::required("y"),
    Column::optional("c1"),
    Column::optional("id"),
];

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(20261212),
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config(2000))]

    #[test]
    fn any_bytes_give_a_table_or_a_located_error(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        match Table::parse("f.csv", &bytes, &COLUMNS) {
            Ok(t) => {
                for row in t.rows() {
                    // Every field read gives a value or an error naming the file and line.
                    for c in ["x", "y"] {
                        if let Err(e) = t.number(row, c, None) {
                            let prefix = format!("f.csv:{}:", row.line());
                            prop_assert!(e.to_string().starts_with(&prefix), "{}", e);
                        }
                    }
                    if let Err(e) = t.bit(row, "c1", 1) {
                        prop_assert!(e.to_string().contains("configuration bit"));
                    }
                }
            }
            Err(e) => prop_assert!(e.to_string().starts_with("f.csv")),
        }
    }

    #[test]
    fn header_shaped_input_gives_a_table_or_a_located_error(
        lines in proptest::collection::vec("[xyc1id,0-9.eE+ -]{0,30}", 0..8)
    ) {
        let text = lines.join("\n");
        if let Err(e) = Table::parse("f.csv", text.as_bytes(), &COLUMNS) {
            prop_assert!(e.to_string().starts_with("f.csv"));
        }
    }
}

proptest! {
    #![proptest_config(config(500))]

    #[test]
    fn written_numbers_read_back_exactly(
        rows in proptest::collection::vec((any::<f64>(), any::<f64>(), 0u8..2), 1..20),
        crlf in any::<bool>(),
    ) {
        let rows: Vec<(f64, f64, u8)> = rows.into_iter().filter(|r| r.0.is_finite() && r.1.is_finite()).collect();
        prop_assume!(!rows.is_empty());
        let end = if crlf { "\r\n" } else { "\n" };
        let mut text = format!("\u{feff}y,c1,x{end}");
        for (x, y, c) in &rows {
            text += &format!("{y},{c},{x}{end}");
        }
        let t = Table::parse("f.csv", text.as_bytes(), &COLUMNS).unwrap();
        prop_assert_eq!(t.rows().len(), rows.len());
        for (k, (row, (x, y, c))) in t.rows().iter().zip(&rows).enumerate() {
            prop_assert_eq!(row.line(), k as u64 + 2);
            prop_assert_eq!(t.number(row, "x", None).unwrap().to_bits(), x.to_bits());
            prop_assert_eq!(t.number(row, "y", None).unwrap().to_bits(), y.to_bits());
            prop_assert_eq!(t.bit(row, "c1", 1).unwrap(), *c);
        }
    }
}
