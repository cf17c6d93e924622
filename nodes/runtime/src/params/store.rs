//! A node's parameters: values and descriptors behind the parameter services, the start-up
//! resolution (declared defaults < file wildcard < file node-specific < `-p`), and the
//! lock-free read path of the node loop.

use std::collections::BTreeMap;
use std::marker::PhantomData;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use crossbeam_channel::{Receiver, Sender};

use super::decl::{check_value, Param, ParamDescriptor, ParamView, Validator};
use super::yaml::FileSection;
use super::{type_name, ParamType, ParamValue};
use crate::args::ParamRule;
use crate::errors::ParamError;

/// An accepted change, as sent to [`ParamStore::subscribe`] receivers.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamChange {
    pub name: String,
    pub value: ParamValue,
}

/// Scalar types with a lock-free cell.
/// A type a declared parameter can be read as ([`ParamStore::value`]).
pub trait DeclaredValue: Sized {
    const TYPE: ParamType;
    fn from_param(v: ParamValue) -> Option<Self>;
}

macro_rules! declared_value {
    ($t:ty, $ty:ident, $variant:ident) => {
        impl DeclaredValue for $t {
            const TYPE: ParamType = ParamType::$ty;
            fn from_param(v: ParamValue) -> Option<Self> {
                match v {
                    ParamValue::$variant(x) => Some(x),
                    _ => None,
                }
            }
        }
    };
}
declared_value!(f64, Double, Double);
declared_value!(i64, Integer, Integer);
declared_value!(bool, Bool, Boolean);
declared_value!(String, String, String);
declared_value!(Vec<f64>, DoubleArray, DoubleArray);
declared_value!(Vec<i64>, IntegerArray, IntegerArray);
declared_value!(Vec<bool>, BoolArray, BooleanArray);
declared_value!(Vec<String>, StringArray, StringArray);

pub trait CellValue: Copy + Send + Sync + 'static {
    const TYPE: ParamType;
    fn to_bits(self) -> u64;
    fn from_bits(b: u64) -> Self;
    fn from_value(v: &ParamValue) -> Option<Self>;
}
impl CellValue for f64 {
    const TYPE: ParamType = ParamType::Double;
    fn to_bits(self) -> u64 {
        f64::to_bits(self)
    }
    fn from_bits(b: u64) -> Self {
        f64::from_bits(b)
    }
    fn from_value(v: &ParamValue) -> Option<Self> {
        match v {
            ParamValue::Double(x) => Some(*x),
            _ => None,
        }
    }
}
impl CellValue for i64 {
    const TYPE: ParamType = ParamType::Integer;
    fn to_bits(self) -> u64 {
        self as u64
    }
    fn from_bits(b: u64) -> Self {
        b as i64
    }
    fn from_value(v: &ParamValue) -> Option<Self> {
        match v {
            ParamValue::Integer(x) => Some(*x),
            _ => None,
        }
    }
}
impl CellValue for bool {
    const TYPE: ParamType = ParamType::Bool;
    fn to_bits(self) -> u64 {
        self as u64
    }
    fn from_bits(b: u64) -> Self {
        b != 0
    }
    fn from_value(v: &ParamValue) -> Option<Self> {
        match v {
            ParamValue::Boolean(x) => Some(*x),
            _ => None,
        }
    }
}

/// Lock-free handle on a scalar parameter: `get()` is one atomic load, no allocation.
/// Accepted sets (services or local) are visible at the next `get()`.
#[derive(Clone)]
pub struct ParamCell<T: CellValue> {
    bits: Arc<AtomicU64>,
    _t: PhantomData<T>,
}

impl<T: CellValue> ParamCell<T> {
    pub fn get(&self) -> T {
        T::from_bits(self.bits.load(Ordering::Acquire))
    }
}

/// Tells a node loop, without locking or allocating, that some parameter changed.
pub struct ParamWatcher {
    store: Arc<ParamStore>,
    seen: u64,
}

impl ParamWatcher {
    /// True once after each batch of accepted changes.
    pub fn changed(&mut self) -> bool {
        let g = self.store.generation.load(Ordering::Acquire);
        if g != self.seen {
            self.seen = g;
            true
        } else {
            false
        }
    }
}

struct State {
    descriptors: BTreeMap<String, ParamDescriptor>,
    values: BTreeMap<String, ParamValue>,
}

type ChangeHook = Box<dyn Fn(&[ParamChange]) + Send + Sync>;

/// Parameters of one node.
pub struct ParamStore {
    node: String,
    state: Mutex<State>,
    validator: Option<Box<Validator>>,
    generation: AtomicU64,
    cells: BTreeMap<String, Arc<AtomicU64>>,
    listeners: Mutex<Vec<Sender<ParamChange>>>,
    hook: Mutex<Option<ChangeHook>>,
}

impl std::fmt::Debug for ParamStore {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParamStore")
            .field("node", &self.node)
            .field("values", &self.state.lock().unwrap().values)
            .finish()
    }
}

/// Built-in parameter of every node.
pub const USE_SIM_TIME: &str = "use_sim_time";

impl ParamStore {
    /// Resolves the start-up values of node `fqn` (original name `original` for `-p node:`
    /// rules): declared defaults, then wildcard file sections, then node-specific sections
    /// (files in command-line order), then `-p`. Then runs the validator.
    pub fn build(
        fqn: &str,
        names_for_rules: &[&str],
        decls: Vec<Param>,
        validator: Option<Box<Validator>>,
        files: &[FileSection],
        cli: &[ParamRule],
    ) -> Result<ParamStore, ParamError> {
        Self::build_with(fqn, names_for_rules, decls, validator, files, cli, false)
    }

    /// As [`ParamStore::build`]; with `skip_unknown_in_wildcard`, parameters of wildcard
    /// sections (`/**`) that this node does not declare are skipped instead of refused
    /// (one file shared by the different nodes of a container). Unknown parameters in
    /// sections naming this node, and wrong types or ranges anywhere, stay errors.
    pub fn build_with(
        fqn: &str,
        names_for_rules: &[&str],
        decls: Vec<Param>,
        validator: Option<Box<Validator>>,
        files: &[FileSection],
        cli: &[ParamRule],
        skip_unknown_in_wildcard: bool,
    ) -> Result<ParamStore, ParamError> {
        let mut descriptors = BTreeMap::new();
        let mut values = BTreeMap::new();
        let mut all = decls;
        if !all.iter().any(|p| p.name() == USE_SIM_TIME) {
            all.push(
                Param::bool(USE_SIM_TIME, false).description(
                    "Follow /clock (rosgraph_msgs/msg/Clock) instead of the wall clock",
                ),
            );
        }
        for p in all {
            let name = p.descriptor.name.clone();
            if descriptors.contains_key(&name) {
                return Err(ParamError::Duplicate {
                    node: fqn.to_string(),
                    param: name,
                });
            }
            check_value(&p.descriptor, &p.default).map_err(|reason| ParamError::Declaration {
                node: fqn.to_string(),
                param: name.clone(),
                reason: format!("default value: {reason}"),
            })?;
            values.insert(name.clone(), p.default);
            descriptors.insert(name, p.descriptor);
        }
        let mut sources: Vec<String> = vec![];
        let ordered = files
            .iter()
            .filter(|s| s.is_wildcard())
            .chain(files.iter().filter(|s| !s.is_wildcard()));
        for sec in ordered {
            if !sec.matches(fqn) {
                continue;
            }
            let src = sec.file.display().to_string();
            if !sources.contains(&src) {
                sources.push(src);
            }
            for (name, v) in &sec.params {
                let err = |reason: String| ParamError::FileValue {
                    file: sec.file.clone(),
                    node: fqn.to_string(),
                    param: name.clone(),
                    reason: format!("{reason} (section '{}')", sec.pattern),
                };
                let d = match descriptors.get(name) {
                    Some(d) => d,
                    None if skip_unknown_in_wildcard && sec.is_wildcard() => continue,
                    None => return Err(err(undeclared_reason(&descriptors))),
                };
                check_value(d, v).map_err(err)?;
                values.insert(name.clone(), v.clone());
            }
        }
        for rule in cli {
            if let Some(n) = &rule.node {
                if !names_for_rules.contains(&n.as_str()) {
                    continue;
                }
            }
            let err = |reason: String| ParamError::CliValue {
                node: fqn.to_string(),
                param: rule.name.clone(),
                reason,
            };
            let d = descriptors
                .get(&rule.name)
                .ok_or_else(|| err(undeclared_reason(&descriptors)))?;
            check_value(d, &rule.value).map_err(err)?;
            values.insert(rule.name.clone(), rule.value.clone());
            if !sources.iter().any(|s| s == "-p") {
                sources.push("-p".to_string());
            }
        }
        if let Some(v) = &validator {
            let view = ParamView {
                current: &values,
                proposed: &[],
            };
            v(&view).map_err(|reason| ParamError::Validation {
                node: fqn.to_string(),
                sources: if sources.is_empty() {
                    "the declared defaults".to_string()
                } else {
                    sources.join(", ")
                },
                reason,
            })?;
        }
        let mut cells = BTreeMap::new();
        for (name, v) in &values {
            let bits = match v {
                ParamValue::Double(x) => Some(x.to_bits()),
                ParamValue::Integer(x) => Some(*x as u64),
                ParamValue::Boolean(x) => Some(*x as u64),
                _ => None,
            };
            if let Some(b) = bits {
                cells.insert(name.clone(), Arc::new(AtomicU64::new(b)));
            }
        }
        Ok(ParamStore {
            node: fqn.to_string(),
            state: Mutex::new(State {
                descriptors,
                values,
            }),
            validator,
            generation: AtomicU64::new(0),
            cells,
            listeners: Mutex::new(vec![]),
            hook: Mutex::new(None),
        })
    }

    /// Fully qualified name of the node.
    pub fn node_name(&self) -> &str {
        &self.node
    }

    /// Lock-free handle on a scalar parameter (f64, i64, bool).
    pub fn cell<T: CellValue>(&self, name: &str) -> Result<ParamCell<T>, ParamError> {
        let st = self.state.lock().unwrap();
        match (st.descriptors.get(name), self.cells.get(name)) {
            (Some(d), Some(bits)) if d.ty == T::TYPE => Ok(ParamCell {
                bits: Arc::clone(bits),
                _t: PhantomData,
            }),
            _ => Err(ParamError::Handle {
                node: self.node.clone(),
                param: name.to_string(),
                expected: type_name(T::TYPE),
            }),
        }
    }

    /// A watcher telling the loop that something changed.
    pub fn watcher(self: &Arc<Self>) -> ParamWatcher {
        ParamWatcher {
            store: Arc::clone(self),
            seen: self.generation.load(Ordering::Acquire),
        }
    }

    /// A channel receiving every accepted change (poll it with `try_recv`, which does not
    /// block or allocate when empty).
    pub fn subscribe(&self) -> Receiver<ParamChange> {
        let (tx, rx) = crossbeam_channel::unbounded();
        self.listeners.lock().unwrap().push(tx);
        rx
    }

    pub(crate) fn set_hook(&self, hook: ChangeHook) {
        *self.hook.lock().unwrap() = Some(hook);
    }

    /// The current value of the declared parameter `name` as a `T`. The declaration holds the parameter's
    /// one default, so a node reads `p.value::<f64>("ts")?` and writes no second default beside it; a
    /// name that is not declared as a `T` is an error (naming the node, the parameter and the type).
    /// Allocates: for set-up, not for the per-cycle path (use cells there).
    pub fn value<T: DeclaredValue>(&self, name: &str) -> Result<T, crate::RuntimeError> {
        self.get(name).and_then(T::from_param).ok_or_else(|| {
            ParamError::Handle {
                node: self.node.clone(),
                param: name.to_string(),
                expected: type_name(T::TYPE),
            }
            .into()
        })
    }

    /// Current value (allocates: not for the per-cycle path; use cells there).
    pub fn get(&self, name: &str) -> Option<ParamValue> {
        self.state.lock().unwrap().values.get(name).cloned()
    }

    pub fn get_f64(&self, name: &str) -> Option<f64> {
        f64::from_value(&self.get(name)?)
    }
    pub fn get_i64(&self, name: &str) -> Option<i64> {
        i64::from_value(&self.get(name)?)
    }
    pub fn get_bool(&self, name: &str) -> Option<bool> {
        bool::from_value(&self.get(name)?)
    }
    pub fn get_string(&self, name: &str) -> Option<String> {
        match self.get(name)? {
            ParamValue::String(s) => Some(s),
            _ => None,
        }
    }
    pub fn get_f64_array(&self, name: &str) -> Option<Vec<f64>> {
        match self.get(name)? {
            ParamValue::DoubleArray(s) => Some(s),
            _ => None,
        }
    }

    /// Values for `names`; `NotSet` for unknown names.
    pub fn get_many(&self, names: &[String]) -> Vec<ParamValue> {
        let st = self.state.lock().unwrap();
        names
            .iter()
            .map(|n| st.values.get(n).cloned().unwrap_or(ParamValue::NotSet))
            .collect()
    }

    /// Types for `names`; NOT_SET (0) for unknown names.
    pub fn types(&self, names: &[String]) -> Vec<u8> {
        let st = self.state.lock().unwrap();
        names
            .iter()
            .map(|n| st.descriptors.get(n).map(|d| d.ty as u8).unwrap_or(0))
            .collect()
    }

    /// Descriptors for `names`; unknown names get a NOT_SET descriptor.
    pub fn describe(&self, names: &[String]) -> Vec<ParamDescriptor> {
        let st = self.state.lock().unwrap();
        names
            .iter()
            .map(|n| {
                st.descriptors.get(n).cloned().unwrap_or(ParamDescriptor {
                    name: n.clone(),
                    ty: ParamType::NotSet,
                    description: String::new(),
                    additional_constraints: String::new(),
                    one_of: vec![],
                    read_only: false,
                    range: super::NumericRange::None,
                })
            })
            .collect()
    }

    /// All names, sorted.
    pub fn names(&self) -> Vec<String> {
        self.state.lock().unwrap().values.keys().cloned().collect()
    }

    /// `list_parameters` with rclcpp's semantics: without prefixes, names with fewer than
    /// `depth` separators (0: all); with prefixes, names equal to a prefix or under
    /// `prefix.` within `depth` levels. Also returns the distinct namespaces of the names.
    pub fn list(&self, prefixes: &[String], depth: u64) -> (Vec<String>, Vec<String>) {
        let within = |s: &str| depth == 0 || (s.matches('.').count() as u64) < depth;
        let mut names = vec![];
        let mut spaces: Vec<String> = vec![];
        for name in self.state.lock().unwrap().values.keys() {
            let all = prefixes.is_empty() && within(name);
            let by_prefix = prefixes.iter().any(|p| {
                name == p
                    || name
                        .strip_prefix(p.as_str())
                        .and_then(|r| r.strip_prefix('.'))
                        .is_some_and(|r| within(&format!(".{r}")))
            });
            if all || by_prefix {
                names.push(name.clone());
                if let Some((ns, _)) = name.rsplit_once('.') {
                    if !spaces.iter().any(|s| s == ns) {
                        spaces.push(ns.to_string());
                    }
                }
            }
        }
        (names, spaces)
    }

    fn check_one(st: &State, name: &str, value: &ParamValue) -> Result<(), String> {
        let d = st
            .descriptors
            .get(name)
            .ok_or_else(|| format!("parameter '{name}' has not been declared"))?;
        if d.read_only {
            return Err(format!(
                "parameter '{name}' cannot be set because it is read-only"
            ));
        }
        if matches!(value, ParamValue::NotSet) {
            return Err(format!(
                "parameter '{name}' cannot be undeclared: it is statically typed"
            ));
        }
        check_value(d, value)
    }

    /// Sets one parameter (`set_parameters` applies each entry like this).
    pub fn set(&self, name: &str, value: ParamValue) -> Result<(), String> {
        self.set_atomically(vec![(name.to_string(), value)])
    }

    /// Sets several parameters all-or-nothing. On refusal nothing changes and the reason
    /// is returned.
    pub fn set_atomically(&self, changes: Vec<(String, ParamValue)>) -> Result<(), String> {
        let mut st = self.state.lock().unwrap();
        for (n, v) in &changes {
            Self::check_one(&st, n, v)?;
        }
        if let Some(val) = &self.validator {
            let view = ParamView {
                current: &st.values,
                proposed: &changes,
            };
            val(&view)?;
        }
        for (n, v) in &changes {
            if let Some(bits) = self.cells.get(n) {
                let b = match v {
                    ParamValue::Double(x) => x.to_bits(),
                    ParamValue::Integer(x) => *x as u64,
                    ParamValue::Boolean(x) => *x as u64,
                    _ => unreachable!("cells exist only for scalar types, checked above"),
                };
                bits.store(b, Ordering::Release);
            }
            st.values.insert(n.clone(), v.clone());
        }
        drop(st);
        self.generation.fetch_add(1, Ordering::AcqRel);
        let list: Vec<ParamChange> = changes
            .into_iter()
            .map(|(name, value)| ParamChange { name, value })
            .collect();
        self.listeners
            .lock()
            .unwrap()
            .retain(|tx| list.iter().all(|c| tx.send(c.clone()).is_ok()));
        if let Some(h) = &*self.hook.lock().unwrap() {
            h(&list);
        }
        Ok(())
    }
}

fn undeclared_reason(d: &BTreeMap<String, ParamDescriptor>) -> String {
    let names: Vec<&str> = d.keys().map(String::as_str).collect();
    format!(
        "not a parameter of this node (declared: {})",
        names.join(", ")
    )
}

impl super::decl::ParamRead for ParamStore {
    type Error = crate::RuntimeError;
    fn read<T: DeclaredValue>(&self, name: &str) -> Result<T, crate::RuntimeError> {
        self.value(name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::yaml::parse_file;
    use std::path::Path;

    fn decls() -> Vec<Param> {
        vec![
            Param::f64("stiffness", 200.0).range(0.0, 1000.0, 0.0),
            Param::f64("damping", 20.0).range(0.0, 500.0, 0.0),
            Param::i64("rate", 100).read_only(),
            Param::string("frame", "world"),
        ]
    }

    fn validator() -> Box<Validator> {
        Box::new(|v: &ParamView| {
            let k = v.f64("stiffness").unwrap();
            let d = v.f64("damping").unwrap();
            if k > 0.0 && d * d < 0.01 * k {
                Err(format!("stiffness {k} with damping {d} is unstable"))
            } else {
                Ok(())
            }
        })
    }

    const F: &str = "/**:\n  ros__parameters:\n    stiffness: 100.0\n    frame: base\n/arm1/demo:\n  ros__parameters:\n    stiffness: 300.0\n";

    #[test]
    fn precedence_wildcard_specific_cli() {
        let files = parse_file(Path::new("p.yaml"), F).unwrap();
        let s = ParamStore::build("/arm1/demo", &["demo"], decls(), None, &files, &[]).unwrap();
        assert_eq!(s.get_f64("stiffness"), Some(300.0));
        assert_eq!(s.get_string("frame").as_deref(), Some("base"));
        let s = ParamStore::build("/arm2/demo", &["demo"], decls(), None, &files, &[]).unwrap();
        assert_eq!(s.get_f64("stiffness"), Some(100.0));
        let cli = vec![ParamRule {
            node: None,
            name: "stiffness".into(),
            value: ParamValue::Double(400.0),
        }];
        let s = ParamStore::build("/arm1/demo", &["demo"], decls(), None, &files, &cli).unwrap();
        assert_eq!(s.get_f64("stiffness"), Some(400.0));
        let other = vec![ParamRule {
            node: Some("other".into()),
            name: "stiffness".into(),
            value: ParamValue::Double(1.0),
        }];
        let s = ParamStore::build("/arm1/demo", &["demo"], decls(), None, &files, &other).unwrap();
        assert_eq!(s.get_f64("stiffness"), Some(300.0));
    }

    #[test]
    fn startup_errors_name_file_and_parameter() {
        let files = parse_file(
            Path::new("bad.yaml"),
            "/**:\n  ros__parameters:\n    stifness: 1.0\n",
        )
        .unwrap();
        let e = ParamStore::build("/demo", &["demo"], decls(), None, &files, &[]).unwrap_err();
        let t = e.to_string();
        assert!(
            t.contains("bad.yaml") && t.contains("'stifness'") && t.contains("not a parameter"),
            "{t}"
        );
        let files = parse_file(
            Path::new("bad.yaml"),
            "demo:\n  ros__parameters:\n    stiffness: 2000.0\n",
        )
        .unwrap();
        let t = ParamStore::build("/demo", &["demo"], decls(), None, &files, &[])
            .unwrap_err()
            .to_string();
        assert!(
            t.contains("bad.yaml") && t.contains("floating point range"),
            "{t}"
        );
        let files = parse_file(
            Path::new("bad.yaml"),
            "demo:\n  ros__parameters:\n    stiffness: 200\n",
        )
        .unwrap();
        let t = ParamStore::build("/demo", &["demo"], decls(), None, &files, &[])
            .unwrap_err()
            .to_string();
        assert!(
            t.contains("is of type {double}, setting it to {integer}"),
            "{t}"
        );
        let cli = vec![ParamRule {
            node: None,
            name: "damping".into(),
            value: ParamValue::Double(0.1),
        }];
        let e = ParamStore::build("/demo", &["demo"], decls(), Some(validator()), &[], &cli)
            .unwrap_err();
        assert!(matches!(e, ParamError::Validation { .. }), "{e}");
    }

    #[test]
    fn shared_wildcard_sections_can_be_lenient() {
        let f = "/**:\n  ros__parameters:\n    other_nodes_param: 1\n    stiffness: 100.0\n";
        let files = parse_file(Path::new("shared.yaml"), f).unwrap();
        assert!(ParamStore::build("/demo", &["demo"], decls(), None, &files, &[]).is_err());
        let s =
            ParamStore::build_with("/demo", &["demo"], decls(), None, &files, &[], true).unwrap();
        assert_eq!(s.get_f64("stiffness"), Some(100.0));
        let f = "demo:\n  ros__parameters:\n    other_nodes_param: 1\n";
        let files = parse_file(Path::new("own.yaml"), f).unwrap();
        assert!(
            ParamStore::build_with("/demo", &["demo"], decls(), None, &files, &[], true).is_err(),
            "unknown in the node's own section stays an error"
        );
    }

    #[test]
    fn runtime_sets_refused_or_applied() {
        let s = Arc::new(
            ParamStore::build("/demo", &["demo"], decls(), Some(validator()), &[], &[]).unwrap(),
        );
        let cell = s.cell::<f64>("stiffness").unwrap();
        let mut w = s.watcher();
        let rx = s.subscribe();
        assert!(!w.changed());
        let e = s.set("stiffness", ParamValue::Double(5000.0)).unwrap_err();
        assert!(e.contains("floating point range"));
        let e = s.set("damping", ParamValue::Double(0.5)).unwrap_err();
        assert!(e.contains("unstable"), "{e}");
        assert_eq!(s.get_f64("damping"), Some(20.0));
        let e = s.set("rate", ParamValue::Integer(5)).unwrap_err();
        assert_eq!(e, "parameter 'rate' cannot be set because it is read-only");
        let e = s.set("nope", ParamValue::Integer(5)).unwrap_err();
        assert!(e.contains("has not been declared"));
        assert!(!w.changed());
        s.set("stiffness", ParamValue::Double(250.0)).unwrap();
        assert_eq!(cell.get(), 250.0);
        assert!(w.changed());
        assert!(!w.changed());
        assert_eq!(
            rx.try_recv().unwrap(),
            ParamChange {
                name: "stiffness".into(),
                value: ParamValue::Double(250.0)
            }
        );
        // Atomic: all or nothing.
        let e = s.set_atomically(vec![
            ("stiffness".into(), ParamValue::Double(300.0)),
            ("damping".into(), ParamValue::Double(-1.0)),
        ]);
        assert!(e.is_err());
        assert_eq!(cell.get(), 250.0);
        assert!(s.cell::<i64>("stiffness").is_err());
    }

    #[test]
    fn listing_like_rclcpp() {
        let d = vec![
            Param::f64("a", 0.0),
            Param::f64("a.b", 0.0),
            Param::f64("a.b.c", 0.0),
            Param::f64("ab", 0.0),
        ];
        let s = ParamStore::build("/n", &["n"], d, None, &[], &[]).unwrap();
        let (n, p) = s.list(&[], 0);
        assert_eq!(n, ["a", "a.b", "a.b.c", "ab", "use_sim_time"]);
        assert_eq!(p, ["a", "a.b"]);
        assert_eq!(s.list(&[], 1).0, ["a", "ab", "use_sim_time"]);
        assert_eq!(s.list(&["a".into()], 2).0, ["a", "a.b"]);
    }
}
