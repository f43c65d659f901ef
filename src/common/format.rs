//! Numbers as people read them in tables, notes, errors and CSV cells.

/// Whole numbers as such, others to six significant digits, without exponent clutter for
/// ordinary magnitudes.
pub fn fmt_value(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e6 {
        return format!("{v:.0}");
    }
    if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
        let digits = (5 - v.abs().log10().floor().max(-3.0) as i32).max(0) as usize;
        format!("{v:.digits$}")
    } else {
        format!("{v:.5e}")
    }
}

/// `v` in a short round-trip form: the exponent form where it saves two characters or more
/// over the plain decimal (`1e308`, not 309 digits; `1e6`, not `1000000`; `1e-4`), else the
/// plain one (`0.25`, `1500`, `5000`, `0.001`). Both forms parse back to exactly `v`.
pub fn short(v: f64) -> String {
    let plain = v.to_string();
    // The exponent form saves two characters only over a run of three zeros ("0.0001",
    // "1000000"): the digits are the same, and "e" with the exponent costs at least two.
    if !plain.contains("000") {
        return plain;
    }
    let exp = format!("{v:e}");
    if exp.len() + 2 <= plain.len() {
        exp
    } else {
        plain
    }
}

#[cfg(test)]
mod tests {
    use super::short;

    #[test]
    fn short_forms_round_trip_and_stay_short() {
        for (v, text) in [
            (1e308, "1e308"),
            (1e-308, "1e-308"),
            (1e6, "1e6"),
            (1e3, "1000"),
            (5000.0, "5000"),
            (1e4, "1e4"),
            (1e-3, "0.001"),
            (1e-4, "1e-4"),
            (0.25, "0.25"),
            (1500.0, "1500"),
            (-2.5e-7, "-2.5e-7"),
            (0.0, "0"),
            (f64::MAX, "1.7976931348623157e308"),
        ] {
            assert_eq!(short(v), text);
            assert_eq!(short(v).parse::<f64>(), Ok(v));
        }
        assert_eq!(short(f64::NAN), "NaN");
        assert_eq!(short(f64::NEG_INFINITY), "-inf");
    }

    /// The shortcut (plain unless it holds "000") picks what comparing both forms picks.
    #[test]
    fn the_zero_run_shortcut_picks_what_comparing_both_forms_picks() {
        let both = |v: f64| {
            let (plain, exp) = (v.to_string(), format!("{v:e}"));
            if exp.len() + 2 <= plain.len() {
                exp
            } else {
                plain
            }
        };
        for e in -40..=40 {
            for m in [
                1.0, 1.5, 2.25, 12.3, 123.0, 1.0001, 9.99, 100.5, 2.71, 7.0e-3,
            ] {
                for sign in [1.0, -1.0] {
                    let v = sign * m * 10f64.powi(e);
                    assert_eq!(short(v), both(v), "{v:?}");
                }
            }
        }
    }
}
