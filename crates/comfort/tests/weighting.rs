//! The weightings against the standard's own table (ISO 2631-1 Table 3, `iso2631_table.csv`).

use roverdyn_comfort::{WD, WK};

/// (nominal frequency, Wk, Wd) of the table, the factors ×1000 as printed.
fn table() -> Vec<(f64, f64, f64)> {
    include_str!("iso2631_table.csv")
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("frequency"))
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().expect("a number")).collect();
            (v[0], v[1], v[2])
        })
        .collect()
}

/// Every entry within 1 %, at the table's nominal frequencies (its values are computed there:
/// at the exact band centre 10^(k/10) Hz the steep low-frequency slope would differ by 1.5 %
/// at 0.125 Hz).
#[test]
fn weightings_reproduce_the_standards_table_within_one_percent() {
    let rows = table();
    assert_eq!(rows.len(), 37);
    let mut worst: f64 = 0.0;
    for (k, (nominal, wk, wd)) in rows.iter().enumerate() {
        let exact = 10f64.powf((k as f64 - 10.0) / 10.0);
        assert!(
            (exact / nominal - 1.0).abs() < 0.03,
            "band {k}: {exact} vs {nominal}"
        );
        let f = *nominal;
        for (weighting, printed) in [(WK, wk), (WD, wd)] {
            let value = 1000.0 * weighting.magnitude(f);
            if weighting.name == "Wd" && (f - 10.0).abs() < 1e-9 {
                // The table prints 212 here, but Wd falls as 1/f above 4 Hz and its neighbours
                // say 253 × 8/10 = 202 and 161 × 12.5/10 = 201: a misprint of 202, which the
                // transfer function gives (201.7).
                assert!((value / 202.0 - 1.0).abs() < 0.01, "Wd at 10 Hz: {value}");
                assert!((value / (253.0 * 0.8) - 1.0).abs() < 0.01);
                continue;
            }
            let error = (value / printed - 1.0).abs();
            worst = worst.max(error);
            assert!(
                error < 0.01,
                "{} at {nominal} Hz: {value:.4} vs the table's {printed}",
                weighting.name
            );
        }
    }
    println!("largest deviation from the table: {:.3} %", 100.0 * worst);
}
