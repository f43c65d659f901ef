//! Numbers as people read them in tables and notes.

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
