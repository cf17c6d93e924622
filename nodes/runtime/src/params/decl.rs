//! Parameter declarations: type, default, description, range, read-only, and the
//! node-level validator for cross-parameter checks.

use std::collections::BTreeMap;

use super::store::DeclaredValue;
use super::{type_name, type_of, ParamType, ParamValue};

/// Numeric range of a parameter (rcl_interfaces FloatingPointRange / IntegerRange).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NumericRange {
    None,
    /// `from <= v <= to`; with `step > 0`, `v = from + k step` or `v = to`.
    Float {
        from: f64,
        to: f64,
        step: f64,
    },
    Integer {
        from: i64,
        to: i64,
        step: u64,
    },
}

/// What `describe_parameters` reports for a parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamDescriptor {
    pub name: String,
    pub ty: ParamType,
    pub description: String,
    pub additional_constraints: String,
    pub read_only: bool,
    pub range: NumericRange,
    /// The accepted values of a string parameter (empty: any), as the schema's `one_of<>`.
    pub one_of: Vec<String>,
}

/// A parameter declaration (builder).
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub(crate) descriptor: ParamDescriptor,
    pub(crate) default: ParamValue,
}

impl Param {
    fn new(name: &str, default: ParamValue) -> Param {
        Param {
            descriptor: ParamDescriptor {
                name: name.to_string(),
                ty: type_of(&default),
                description: String::new(),
                additional_constraints: String::new(),
                read_only: false,
                range: NumericRange::None,
                one_of: vec![],
            },
            default,
        }
    }
    pub fn bool(name: &str, default: bool) -> Param {
        Param::new(name, ParamValue::Boolean(default))
    }
    pub fn i64(name: &str, default: i64) -> Param {
        Param::new(name, ParamValue::Integer(default))
    }
    pub fn f64(name: &str, default: f64) -> Param {
        Param::new(name, ParamValue::Double(default))
    }
    pub fn string(name: &str, default: &str) -> Param {
        Param::new(name, ParamValue::String(default.to_string()))
    }
    pub fn f64_array(name: &str, default: &[f64]) -> Param {
        Param::new(name, ParamValue::DoubleArray(default.to_vec()))
    }
    pub fn i64_array(name: &str, default: &[i64]) -> Param {
        Param::new(name, ParamValue::IntegerArray(default.to_vec()))
    }
    pub fn bool_array(name: &str, default: &[bool]) -> Param {
        Param::new(name, ParamValue::BooleanArray(default.to_vec()))
    }
    pub fn string_array(name: &str, default: &[&str]) -> Param {
        Param::new(
            name,
            ParamValue::StringArray(default.iter().map(|s| s.to_string()).collect()),
        )
    }
    pub fn description(mut self, d: &str) -> Param {
        self.descriptor.description = d.to_string();
        self
    }
    pub fn constraints(mut self, c: &str) -> Param {
        self.descriptor.additional_constraints = c.to_string();
        self
    }
    pub fn read_only(mut self) -> Param {
        self.descriptor.read_only = true;
        self
    }
    /// Floating-point range (`step` 0: continuous). For f64 parameters.
    pub fn range(mut self, from: f64, to: f64, step: f64) -> Param {
        self.descriptor.range = NumericRange::Float { from, to, step };
        self
    }
    /// Integer range (`step` 0: any). For i64 parameters.
    pub fn int_range(mut self, from: i64, to: i64, step: u64) -> Param {
        self.descriptor.range = NumericRange::Integer { from, to, step };
        self
    }
    /// The accepted values of a string parameter (`one_of<>`).
    pub fn one_of(mut self, values: &[&str]) -> Param {
        self.descriptor.one_of = values.iter().map(|s| s.to_string()).collect();
        self
    }
    pub fn name(&self) -> &str {
        &self.descriptor.name
    }
}

/// Checks `value` against a descriptor: type, then range. Reasons as rclcpp words them.
pub fn check_value(d: &ParamDescriptor, value: &ParamValue) -> Result<(), String> {
    let t = type_of(value);
    if t != d.ty {
        return Err(format!(
            "Wrong parameter type, parameter {{{}}} is of type {{{}}}, setting it to {{{}}} is not allowed.",
            d.name,
            type_name(d.ty),
            type_name(t)
        ));
    }
    match (d.range, value) {
        (NumericRange::Float { from, to, step }, ParamValue::Double(v)) => {
            let v = *v;
            let tol = 1e-9 * (1.0 + from.abs().max(to.abs()));
            let inside = v >= from - tol && v <= to + tol;
            let on_step = step <= 0.0 || (v - to).abs() <= tol || {
                let k = (v - from) / step;
                (k - k.round()).abs() * step <= tol
            };
            if !(inside && on_step) {
                return Err(format!(
                    "Parameter {{{}}} doesn't comply with floating point range: {v} is not in [{from}, {to}]{}.",
                    d.name,
                    if step > 0.0 { format!(" with step {step}") } else { String::new() }
                ));
            }
        }
        (NumericRange::Integer { from, to, step }, ParamValue::Integer(v)) => {
            let v = *v;
            let on_step = step == 0 || v == to || ((v as i128 - from as i128) % step as i128 == 0);
            if !(v >= from && v <= to && on_step) {
                return Err(format!(
                    "Parameter {{{}}} doesn't comply with integer range: {v} is not in [{from}, {to}]{}.",
                    d.name,
                    if step > 0 { format!(" with step {step}") } else { String::new() }
                ));
            }
        }
        _ => {}
    }
    if let (false, ParamValue::String(s)) = (d.one_of.is_empty(), value) {
        if !d.one_of.contains(s) {
            return Err(format!(
                "{} must be one of {}, got '{s}'",
                d.name,
                d.one_of
                    .iter()
                    .map(|v| format!("'{v}'"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
    }
    Ok(())
}

/// The parameters a validator sees: the current values with the proposed changes on top.
pub struct ParamView<'a> {
    pub(crate) current: &'a BTreeMap<String, ParamValue>,
    pub(crate) proposed: &'a [(String, ParamValue)],
}

impl<'a> ParamView<'a> {
    /// Value after the change.
    pub fn get(&self, name: &str) -> Option<&'a ParamValue> {
        self.proposed
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v)
            .or_else(|| self.current.get(name))
    }
    /// Is this parameter among the proposed changes?
    pub fn is_changing(&self, name: &str) -> bool {
        self.proposed.iter().any(|(n, _)| n == name)
    }
    pub fn f64(&self, name: &str) -> Option<f64> {
        match self.get(name)? {
            ParamValue::Double(v) => Some(*v),
            _ => None,
        }
    }
    pub fn i64(&self, name: &str) -> Option<i64> {
        match self.get(name)? {
            ParamValue::Integer(v) => Some(*v),
            _ => None,
        }
    }
    pub fn bool(&self, name: &str) -> Option<bool> {
        match self.get(name)? {
            ParamValue::Boolean(v) => Some(*v),
            _ => None,
        }
    }
    pub fn str(&self, name: &str) -> Option<&'a str> {
        match self.get(name)? {
            ParamValue::String(v) => Some(v.as_str()),
            _ => None,
        }
    }
    /// The value after the change, typed as declared; the reason when it is not a `T`.
    pub fn value<T: DeclaredValue>(&self, name: &str) -> Result<T, String> {
        self.get(name)
            .cloned()
            .and_then(T::from_param)
            .ok_or_else(|| {
                format!(
                    "parameter '{name}' is not a declared {}",
                    type_name(T::TYPE)
                )
            })
    }
    pub fn f64_array(&self, name: &str) -> Option<&'a [f64]> {
        match self.get(name)? {
            ParamValue::DoubleArray(v) => Some(v.as_slice()),
            _ => None,
        }
    }
}

/// Where a node's typed parameters (the generated `Params` of its schema) are read from: its store
/// (start-up) or the state a validator is asked to accept.
pub trait ParamRead {
    type Error;
    /// The parameter's value, typed as declared.
    fn read<T: DeclaredValue>(&self, name: &str) -> Result<T, Self::Error>;
}

impl ParamRead for ParamView<'_> {
    type Error = String;
    fn read<T: DeclaredValue>(&self, name: &str) -> Result<T, String> {
        self.value(name)
    }
}

/// Node-level validation (cross-parameter checks). Gets the proposed state, returns the
/// reason for a refusal.
pub type Validator = dyn Fn(&ParamView<'_>) -> Result<(), String> + Send + Sync;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_and_range_checks() {
        let p = Param::f64("stiffness", 200.0).range(0.0, 1000.0, 0.0);
        assert!(check_value(&p.descriptor, &ParamValue::Double(1000.0)).is_ok());
        let e = check_value(&p.descriptor, &ParamValue::Double(1000.5)).unwrap_err();
        assert!(
            e.contains("{stiffness} doesn't comply with floating point range"),
            "{e}"
        );
        let e = check_value(&p.descriptor, &ParamValue::Integer(3)).unwrap_err();
        assert_eq!(e, "Wrong parameter type, parameter {stiffness} is of type {double}, setting it to {integer} is not allowed.");
        let s = Param::f64("s", 0.5).range(0.0, 1.0, 0.25);
        assert!(check_value(&s.descriptor, &ParamValue::Double(0.75)).is_ok());
        assert!(check_value(&s.descriptor, &ParamValue::Double(0.7)).is_err());
        let i = Param::i64("n", 2).int_range(0, 10, 2);
        assert!(check_value(&i.descriptor, &ParamValue::Integer(4)).is_ok());
        assert!(check_value(&i.descriptor, &ParamValue::Integer(5)).is_err());
        assert!(check_value(&i.descriptor, &ParamValue::Integer(-2)).is_err());
        let m = Param::string("mode", "lockstep").one_of(&["lockstep", "realtime"]);
        assert!(check_value(&m.descriptor, &ParamValue::String("realtime".into())).is_ok());
        assert_eq!(
            check_value(&m.descriptor, &ParamValue::String("fast".into())).unwrap_err(),
            "mode must be one of 'lockstep', 'realtime', got 'fast'"
        );
    }

    #[test]
    fn view_overlays_proposed() {
        let mut cur = BTreeMap::new();
        cur.insert("a".to_string(), ParamValue::Double(1.0));
        cur.insert("b".to_string(), ParamValue::Double(2.0));
        let prop = vec![("a".to_string(), ParamValue::Double(5.0))];
        let v = ParamView {
            current: &cur,
            proposed: &prop,
        };
        assert_eq!(v.f64("a"), Some(5.0));
        assert_eq!(v.f64("b"), Some(2.0));
        assert!(v.is_changing("a") && !v.is_changing("b"));
        assert_eq!(v.i64("a"), None);
    }
}
