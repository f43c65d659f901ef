//! `--set PATH=RON` overrides. The scene file is taken to a JSON tree (enums externally tagged),
//! the value is placed at the path, and the tree is read back into a [`SceneFile`], so the
//! schema's own checks apply to the result. Paths may pass through the active enum variant:
//! `maneuver.brake.torque` reaches the `torque` of `Constant(torque: …)`.

use super::fields::{self, Slot};
use super::{SceneError, SceneFile};
use serde_json::{Map, Value};

/// One `PATH=VALUE` override: a dotted field path and a value in RON syntax.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Dotted path, e.g. `environment.slope_deg` or `maneuver.brake.torque`.
    pub path: String,
    /// The new value, parsed from RON.
    value: RonValue,
}

impl Override {
    /// Parses `PATH=RON`.
    pub fn parse(spec: &str) -> Result<Override, SceneError> {
        let (path, value) = spec.split_once('=').ok_or_else(|| SceneError::Override {
            path: spec.to_string(),
            message: "expected PATH=VALUE, e.g. environment.slope_deg=15".into(),
        })?;
        Override::new(path.trim(), value.trim())
    }

    /// An override of `path` with the RON text `value`.
    pub fn new(path: &str, value: &str) -> Result<Override, SceneError> {
        let err = |message: String| SceneError::Override {
            path: path.to_string(),
            message,
        };
        let mut p = Parser {
            s: value.as_bytes(),
            i: 0,
        };
        let v = p
            .value()
            .map_err(|m| err(format!("value `{value}`: {m}")))?;
        p.ws();
        if p.i != p.s.len() {
            return Err(err(format!(
                "value `{value}`: unexpected text at {}",
                p.i + 1
            )));
        }
        Ok(Override {
            path: path.to_string(),
            value: v,
        })
    }

    /// The value, when it is a plain number.
    pub fn number_value(&self) -> Option<f64> {
        match self.value {
            RonValue::Number(x) => Some(x),
            RonValue::Integer(n) => Some(n as f64),
            _ => None,
        }
    }

    /// An override of `path` with a number.
    pub fn number(path: &str, value: f64) -> Override {
        Override {
            path: path.to_string(),
            value: RonValue::Number(value),
        }
    }
}

/// Returns `file` with the overrides applied in order: a number into a numeric field in
/// place ([`fields::slot`]), anything else through the file's JSON tree (the file schema
/// only, a few hundred bytes, never the loaded terrain).
pub(super) fn apply(mut file: SceneFile, overrides: &[Override]) -> Result<SceneFile, SceneError> {
    for o in overrides {
        if !set_number(&mut file, o) {
            file = apply_tree(file, o)?;
        }
    }
    Ok(file)
}

/// Sets a plain number into the numeric field `o.path` names; false when `o` is not that
/// (the JSON route then applies it, or says why it cannot).
fn set_number(file: &mut SceneFile, o: &Override) -> bool {
    match (fields::slot(file, &o.path), &o.value) {
        // A non-finite number takes the JSON route, which refuses it with its message.
        (_, RonValue::Number(v)) if !v.is_finite() => return false,
        (Some(Slot::Number(x)), RonValue::Number(v)) => *x = *v,
        (Some(Slot::Number(x)), RonValue::Integer(n)) => *x = *n as f64,
        (Some(Slot::Optional(x)), RonValue::Number(v)) => *x = Some(*v),
        (Some(Slot::Optional(x)), RonValue::Integer(n)) => *x = Some(*n as f64),
        (Some(Slot::Integer(x)), RonValue::Integer(n)) => *x = *n,
        _ => return false,
    }
    true
}

/// One override through the JSON tree: the schema's own checks apply to the result.
fn apply_tree(file: SceneFile, o: &Override) -> Result<SceneFile, SceneError> {
    let mut tree = serde_json::to_value(&file).map_err(|e| SceneError::Override {
        path: String::new(),
        message: e.to_string(),
    })?;
    check_option_shape(&tree, o)?;
    set_path(&mut tree, o)?;
    serde_json::from_value(tree).map_err(|e| SceneError::Override {
        path: o.path.clone(),
        message: e.to_string(),
    })
}

/// `None` and `Some(x)` only for an `Option` field (one that accepts `None`), and never
/// `Some(Some(..))`: JSON has no `Some`, so without this `Some(3)` would set a number field.
/// An `Option` field also takes a bare `x`, as a sweep's values are.
fn check_option_shape(tree: &Value, o: &Override) -> Result<(), SceneError> {
    let err = |message: &str| SceneError::Override {
        path: o.path.clone(),
        message: message.to_string(),
    };
    match &o.value {
        RonValue::Some(inner) if matches!(**inner, RonValue::Some(_) | RonValue::None) => {
            return Err(err(
                "no scene field is an option of an option: give Some(x) or None",
            ));
        }
        RonValue::Some(_) | RonValue::None => {}
        _ => return Ok(()),
    }
    let mut probe = tree.clone();
    let none = Override {
        path: o.path.clone(),
        value: RonValue::None,
    };
    set_path(&mut probe, &none)?;
    if serde_json::from_value::<SceneFile>(probe).is_err() {
        return Err(err(
            "is not an Option field: give its value without Some(..) or None",
        ));
    }
    Ok(())
}

fn is_variant_tag(key: &str) -> bool {
    key.starts_with(|c: char| c.is_ascii_uppercase())
}

/// The externally tagged variant `{"Variant": inner}`, if `v` is one.
fn variant(v: &Value) -> Option<(&String, &Value)> {
    match v {
        Value::Object(m) if m.len() == 1 => m.iter().next().filter(|(k, _)| is_variant_tag(k)),
        _ => None,
    }
}

fn set_path(tree: &mut Value, o: &Override) -> Result<(), SceneError> {
    let err = |message: String| SceneError::Override {
        path: o.path.clone(),
        message,
    };
    let mut node = tree;
    let mut walked = String::new();
    for part in o.path.split('.') {
        if variant(node).is_some_and(|(tag, _)| tag != part) {
            node = node
                .as_object_mut()
                .into_iter()
                .flat_map(|m| m.values_mut())
                .next()
                .unwrap();
        }
        let here = if walked.is_empty() {
            "the scene".to_string()
        } else {
            format!("`{walked}`")
        };
        node = match node {
            Value::Object(m) => {
                let keys: Vec<String> = m.keys().cloned().collect();
                m.get_mut(part).ok_or_else(|| {
                    err(format!(
                        "{here} has no field `{part}` (it has: {})",
                        keys.join(", ")
                    ))
                })?
            }
            Value::Array(a) => {
                let n = a.len();
                part.parse::<usize>()
                    .ok()
                    .and_then(|i| a.get_mut(i))
                    .ok_or_else(|| {
                        err(format!("{here} is a list of {n}; `{part}` is not an index"))
                    })?
            }
            Value::String(s) => {
                return Err(err(format!("{here} is `{s}`, which has no field `{part}`")));
            }
            other => {
                return Err(err(format!(
                    "{here} is the value {other}, which has no field `{part}`"
                )));
            }
        };
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(part);
    }
    let keep_tag = matches!(node, Value::String(_)) || variant(node).is_some();
    *node = o.value.to_json(keep_tag).map_err(err)?;
    Ok(())
}

/// A RON value, as much of RON as overrides need.
#[derive(Debug, Clone, PartialEq)]
enum RonValue {
    Number(f64),
    /// A literal of digits alone, kept exact (a `u64` seed does not fit an f64).
    Integer(u64),
    Bool(bool),
    Str(String),
    None,
    Some(Box<RonValue>),
    List(Vec<RonValue>),
    Tuple(Vec<RonValue>),
    Struct(Vec<(String, RonValue)>),
    /// `Name`, `Name(..)`, `Name(k: ..)`: an enum variant or a named struct.
    Named(String, Option<Box<RonValue>>),
}

impl RonValue {
    /// JSON in serde's externally tagged shape; `keep_tag` keeps a name as a variant tag.
    fn to_json(&self, keep_tag: bool) -> Result<Value, String> {
        Ok(match self {
            RonValue::Number(x) => serde_json::Number::from_f64(*x)
                .map(Value::Number)
                .ok_or_else(|| format!("{x} is not a finite number"))?,
            RonValue::Integer(n) => Value::Number((*n).into()),
            RonValue::Bool(b) => Value::Bool(*b),
            RonValue::Str(s) => Value::String(s.clone()),
            RonValue::None => Value::Null,
            RonValue::Some(v) => v.to_json(keep_tag)?,
            RonValue::List(xs) | RonValue::Tuple(xs) => Value::Array(
                xs.iter()
                    .map(|x| x.to_json(true))
                    .collect::<Result<_, _>>()?,
            ),
            RonValue::Struct(fields) => {
                let mut m = Map::new();
                for (k, v) in fields {
                    m.insert(k.clone(), v.to_json(true)?);
                }
                Value::Object(m)
            }
            RonValue::Named(name, None) => Value::String(name.clone()),
            RonValue::Named(name, Some(inner)) => {
                let inner = match inner.as_ref() {
                    RonValue::Tuple(xs) if xs.len() == 1 => xs[0].to_json(true)?,
                    other => other.to_json(true)?,
                };
                if keep_tag {
                    let mut m = Map::new();
                    m.insert(name.clone(), inner);
                    Value::Object(m)
                } else if inner.is_object() {
                    // A named struct, `Contact(stiffness: ..)`: the name is only decoration.
                    inner
                } else {
                    return Err(format!(
                        "`{name}(..)` is an enum variant, but this field takes no variant"
                    ));
                }
            }
        })
    }
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.ws();
        self.s.get(self.i).copied()
    }

    fn eat(&mut self, c: u8) -> bool {
        if self.peek() == Some(c) {
            self.i += 1;
            true
        } else {
            false
        }
    }

    fn ident(&mut self) -> String {
        let start = self.i;
        while self.i < self.s.len()
            && (self.s[self.i].is_ascii_alphanumeric() || self.s[self.i] == b'_')
        {
            self.i += 1;
        }
        String::from_utf8_lossy(&self.s[start..self.i]).into_owned()
    }

    fn value(&mut self) -> Result<RonValue, String> {
        match self.peek() {
            None => Err("missing value".into()),
            Some(b'[') => {
                self.i += 1;
                Ok(RonValue::List(self.items(b']')?))
            }
            Some(b'(') => {
                self.i += 1;
                self.group()
            }
            Some(b'"') => self.string(),
            Some(c) if c.is_ascii_digit() || c == b'-' || c == b'+' || c == b'.' => self.number(),
            Some(c) if c.is_ascii_alphabetic() || c == b'_' => {
                let name = self.ident();
                match name.as_str() {
                    "true" => return Ok(RonValue::Bool(true)),
                    "false" => return Ok(RonValue::Bool(false)),
                    "None" => return Ok(RonValue::None),
                    "inf" | "NaN" => return Err(format!("{name} is not a finite number")),
                    _ => {}
                }
                if self.eat(b'(') {
                    let inner = self.group()?;
                    if name == "Some" {
                        let v = match inner {
                            RonValue::Tuple(mut xs) if xs.len() == 1 => xs.remove(0),
                            _ => return Err("Some takes one value".into()),
                        };
                        return Ok(RonValue::Some(Box::new(v)));
                    }
                    Ok(RonValue::Named(name, Some(Box::new(inner))))
                } else {
                    Ok(RonValue::Named(name, None))
                }
            }
            Some(c) => Err(format!("unexpected `{}`", c as char)),
        }
    }

    /// After `(`: `k: v, ...` as a struct, or `v, ...` as a tuple, up to `)`.
    fn group(&mut self) -> Result<RonValue, String> {
        let save = self.i;
        self.ws();
        let key = self.ident();
        let is_struct = !key.is_empty() && self.peek() == Some(b':');
        if !is_struct {
            self.i = save;
            return Ok(RonValue::Tuple(self.items(b')')?));
        }
        self.i = save;
        let mut fields = Vec::new();
        loop {
            if self.eat(b')') {
                return Ok(RonValue::Struct(fields));
            }
            self.ws();
            let k = self.ident();
            if k.is_empty() || !self.eat(b':') {
                return Err("expected `field: value`".into());
            }
            fields.push((k, self.value()?));
            if !self.eat(b',') && self.peek() != Some(b')') {
                return Err("expected `,` or `)`".into());
            }
        }
    }

    fn items(&mut self, close: u8) -> Result<Vec<RonValue>, String> {
        let mut xs = Vec::new();
        loop {
            if self.eat(close) {
                return Ok(xs);
            }
            xs.push(self.value()?);
            if !self.eat(b',') && self.peek() != Some(close) {
                return Err(format!("expected `,` or `{}`", close as char));
            }
        }
    }

    /// A string literal with RON's escapes (`\"`, `\\`, `\n`, `\u{e9}`, …), decoded by ron
    /// itself so that `--set` reads a string as a scene file does.
    fn string(&mut self) -> Result<RonValue, String> {
        let start = self.i;
        self.i += 1;
        while self.i < self.s.len() && self.s[self.i] != b'"' {
            self.i += if self.s[self.i] == b'\\' { 2 } else { 1 };
        }
        if self.i >= self.s.len() {
            return Err("unterminated string".into());
        }
        self.i += 1;
        let literal = String::from_utf8_lossy(&self.s[start..self.i]);
        ron::from_str::<String>(&literal)
            .map(RonValue::Str)
            .map_err(|e| format!("{literal}: {}", e.code))
    }

    fn number(&mut self) -> Result<RonValue, String> {
        let start = self.i;
        while self.i < self.s.len()
            && (self.s[self.i].is_ascii_alphanumeric() || b"+-._".contains(&self.s[self.i]))
        {
            self.i += 1;
        }
        let text: String = String::from_utf8_lossy(&self.s[start..self.i]).replace('_', "");
        if let Some(n) = text
            .parse::<u64>()
            .ok()
            .filter(|_| text.bytes().all(|c| c.is_ascii_digit()))
        {
            return Ok(RonValue::Integer(n));
        }
        let x: f64 = text
            .parse()
            .map_err(|_| format!("`{text}` is not a number"))?;
        if !x.is_finite() {
            return Err(format!("{text} is not a finite number"));
        }
        Ok(RonValue::Number(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ron_values_take_serde_shapes() {
        let v = Override::new("x", "Constant(torque: 2.0)").unwrap().value;
        assert_eq!(
            v.to_json(true).unwrap(),
            serde_json::json!({"Constant": {"torque": 2.0}})
        );
        let v = Override::new("x", "Some(1e-4)").unwrap().value;
        assert_eq!(v.to_json(false).unwrap(), serde_json::json!(1e-4));
        let v = Override::new("x", "Polyline([(0, 0), (1.5, -2)])")
            .unwrap()
            .value;
        assert_eq!(
            v.to_json(true).unwrap(),
            serde_json::json!({"Polyline": [[0, 0], [1.5, -2.0]]})
        );
        let v = Override::new("x", "Time(30)").unwrap().value;
        assert_eq!(v.to_json(true).unwrap(), serde_json::json!({"Time": 30}));
        // Digits alone stay exact: a u64 seed above 2^53.
        let v = Override::new("x", "18446744073709551557").unwrap().value;
        assert_eq!(
            v.to_json(false).unwrap(),
            serde_json::json!(18446744073709551557u64)
        );
        assert!(Override::new("x", "NaN").is_err());
        assert!(Override::new("x", "(a: 1").is_err());
    }

    /// Every numeric leaf of a scene that has all of them (found by walking its JSON tree,
    /// through variants as paths do) is set in place, with the same result as the JSON route.
    #[test]
    fn numbers_set_in_place_as_the_json_route_sets_them() {
        let text = r#"Scene(
            hopper: (mass: 2.3, inertia: 0.013, flywheel_inertia: 9.5e-4, spike_length: 0.168,
                     spike_angle_deg: 45.0, body_radius: Some(0.09)),
            environment: (gravity: 5.8e-3, slope_deg: 5.0, start_x: 1.0,
                start_height: Some(0.5), start_velocity: (0.1, -0.2), start_angle_deg: 10.0,
                start_rate_radps: 0.3,
                terrain: Generated(length: 50.0, spacing: 0.05, seed: 3,
                    roughness: Some((rms: 0.01, correlation: 0.5, hurst: 0.8)),
                    boulders: Some((density: 0.2, d_min: 0.05, d_max: 0.5, exponent: 3.0))),
                contact: (stiffness: 1e4, damping: 1e3, friction: 0.8, restitution: Some(0.3))),
            maneuver: (flywheel_rpm: 1500.0, brake: Constant(torque: 6.0), spin_up: Some(1e-3),
                       hold_s: 1.0,
                       motor: (max_torque: Some(0.1), max_rpm: Some(3000.0), max_power: Some(2.0))),
            simulation: (initial_penetration: Some(1e-4), output_interval: Some(0.1)),
        )"#;
        let file = SceneFile::from_ron(text, "test").unwrap();
        fn leaves(v: &Value, path: String, out: &mut Vec<(String, bool)>) {
            match v {
                Value::Object(m) => {
                    for (k, x) in m {
                        if is_variant_tag(k) {
                            // A newtype variant's number (`Time(30)`) is set whole.
                            if x.is_object() {
                                leaves(x, path.clone(), out);
                            }
                        } else {
                            let p = if path.is_empty() {
                                k.clone()
                            } else {
                                format!("{path}.{k}")
                            };
                            leaves(x, p, out);
                        }
                    }
                }
                Value::Array(a) => {
                    for (i, x) in a.iter().enumerate() {
                        leaves(x, format!("{path}.{i}"), out);
                    }
                }
                Value::Number(n) => out.push((path, n.is_u64() && !n.is_f64())),
                _ => {}
            }
        }
        let mut found = Vec::new();
        leaves(
            &serde_json::to_value(&file).unwrap(),
            String::new(),
            &mut found,
        );
        assert!(found.len() > 30, "{found:?}");
        for (path, integer) in found {
            let mut fast = file.clone();
            let o = Override::new(&path, if integer { "7" } else { "1.25" }).unwrap();
            assert!(set_number(&mut fast, &o), "{path} has no in-place setter");
            assert_eq!(fast, apply_tree(file.clone(), &o).unwrap(), "{path}");
        }
    }
}
