//! Number formatting of the report's tables: fixed decimals, `n/a` when not finite.

/// A number with `digits` decimals, `n/a` when not finite.
pub(crate) fn fmt_num(v: f64, digits: usize) -> String {
    f(v, digits)
}

pub(super) fn f(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "n/a".into()
    }
}

pub(super) fn v3(v: &[f64; 3], d: usize) -> String {
    format!("({}, {}, {})", f(v[0], d), f(v[1], d), f(v[2], d))
}
