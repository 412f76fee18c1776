//! The arguments and return values of remote calls, as CBOR values, and
//! the errors of a call in CoppeliaSim's words (`MESSAGE (in function
//! 'sim.NAME')`).

use ciborium::Value;

/// Why a call failed: the text of the `err` reply.
#[derive(Debug, Clone, PartialEq)]
pub struct CallError(pub String);

impl CallError {
    /// `message (in function 'func')`, as CoppeliaSim words its errors.
    pub fn new(func: &str, message: impl std::fmt::Display) -> Self {
        CallError(format!("{message} (in function '{func}')"))
    }
}

/// The result of one call: its return values.
pub type CallResult = Result<Vec<Value>, CallError>;

/// A call's arguments, read one by one with errors that name the function
/// and the argument.
#[derive(Debug)]
pub struct Args<'a> {
    func: &'a str,
    values: &'a [Value],
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a number",
        Value::Text(_) => "a string",
        Value::Bytes(_) => "a buffer",
        Value::Bool(_) => "a boolean",
        Value::Null => "nil",
        Value::Array(_) => "a table (array)",
        Value::Map(_) => "a table (map)",
        Value::Tag(_, _) => "a tagged value",
        _ => "an unknown value",
    }
}

impl<'a> Args<'a> {
    /// The arguments of `func`.
    pub fn new(func: &'a str, values: &'a [Value]) -> Self {
        Self { func, values }
    }

    /// An error of this call.
    pub fn error(&self, message: impl std::fmt::Display) -> CallError {
        CallError::new(self.func, message)
    }

    fn get(&self, i: usize, what: &str) -> Result<&'a Value, CallError> {
        match self.values.get(i) {
            Some(Value::Null) | None => Err(self.error(format!("argument #{} ({what}) is missing", i + 1))),
            Some(v) => Ok(v),
        }
    }

    fn wrong(&self, i: usize, what: &str, expected: &str, v: &Value) -> CallError {
        self.error(format!("argument #{} ({what}) must be {expected}, not {}", i + 1, kind(v)))
    }

    /// The raw value of argument `i`, when given.
    pub fn value(&self, i: usize) -> Option<&'a Value> {
        self.values.get(i)
    }

    /// Whether argument `i` is given (not missing nor nil).
    pub fn has(&self, i: usize) -> bool {
        !matches!(self.values.get(i), None | Some(Value::Null))
    }

    /// An integer (a handle).
    pub fn int(&self, i: usize, what: &str) -> Result<i64, CallError> {
        match self.get(i, what)? {
            Value::Integer(n) => {
                i64::try_from(*n).map_err(|_| self.error(format!("argument #{} is out of range", i + 1)))
            }
            // Lua and some clients send whole floats for integers.
            Value::Float(f) if f.fract() == 0.0 && f.abs() < 1e15 => Ok(*f as i64),
            v => Err(self.wrong(i, what, "an integer", v)),
        }
    }

    /// A finite number.
    pub fn number(&self, i: usize, what: &str) -> Result<f64, CallError> {
        let v = match self.get(i, what)? {
            Value::Integer(n) => i128::from(*n) as f64,
            Value::Float(f) => *f,
            v => return Err(self.wrong(i, what, "a number", v)),
        };
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.error(format!("argument #{} ({what}) must be finite, not {v}", i + 1)))
        }
    }

    /// A boolean (numbers count as in Lua's C API: non-zero is true).
    pub fn boolean(&self, i: usize, what: &str) -> Result<bool, CallError> {
        match self.get(i, what)? {
            Value::Bool(b) => Ok(*b),
            Value::Integer(n) => Ok(i128::from(*n) != 0),
            v => Err(self.wrong(i, what, "a boolean", v)),
        }
    }

    /// A string.
    pub fn text(&self, i: usize, what: &str) -> Result<&'a str, CallError> {
        match self.get(i, what)? {
            Value::Text(s) => Ok(s),
            v => Err(self.wrong(i, what, "a string", v)),
        }
    }

    /// A list of exactly `n` finite numbers (`None`: any length).
    pub fn numbers(&self, i: usize, what: &str, n: Option<usize>) -> Result<Vec<f64>, CallError> {
        let items = match self.get(i, what)? {
            Value::Array(items) => items,
            v => return Err(self.wrong(i, what, "a list of numbers", v)),
        };
        if let Some(n) = n.filter(|n| *n != items.len()) {
            return Err(self.error(format!("argument #{} ({what}) must have {n} numbers, not {}", i + 1, items.len())));
        }
        items
            .iter()
            .enumerate()
            .map(|(k, v)| {
                let x = match v {
                    Value::Integer(n) => i128::from(*n) as f64,
                    Value::Float(f) => *f,
                    other => {
                        return Err(self.error(format!(
                            "argument #{} ({what}): item {} must be a number, not {}",
                            i + 1,
                            k + 1,
                            kind(other)
                        )));
                    }
                };
                if x.is_finite() {
                    Ok(x)
                } else {
                    Err(self.error(format!("argument #{} ({what}): item {} must be finite, not {x}", i + 1, k + 1)))
                }
            })
            .collect()
    }

    /// An integer, or `default` when not given.
    pub fn int_or(&self, i: usize, what: &str, default: i64) -> Result<i64, CallError> {
        if self.has(i) { self.int(i, what) } else { Ok(default) }
    }

    /// A number, or `default` when not given.
    pub fn number_or(&self, i: usize, what: &str, default: f64) -> Result<f64, CallError> {
        if self.has(i) { self.number(i, what) } else { Ok(default) }
    }
}

/// A number as a return value.
pub fn num(x: f64) -> Value {
    Value::Float(x)
}

/// An integer as a return value.
pub fn int(x: i64) -> Value {
    Value::Integer(x.into())
}

/// A list of numbers.
pub fn list(xs: impl IntoIterator<Item = f64>) -> Value {
    Value::Array(xs.into_iter().map(Value::Float).collect())
}

/// A text.
pub fn text(s: impl Into<String>) -> Value {
    Value::Text(s.into())
}

/// A map with text keys.
pub fn map(entries: Vec<(&str, Value)>) -> Value {
    Value::Map(entries.into_iter().map(|(k, v)| (Value::Text(k.to_string()), v)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arguments_are_checked_and_named() {
        let values = vec![int(3), Value::Text("x".into()), num(f64::NAN), Value::Array(vec![num(1.0), int(2)])];
        let a = Args::new("sim.setJointTargetVelocity", &values);
        assert_eq!(a.int(0, "handle"), Ok(3));
        assert_eq!(
            a.int(1, "handle").unwrap_err().0,
            "argument #2 (handle) must be an integer, not a string (in function 'sim.setJointTargetVelocity')"
        );
        assert!(a.number(2, "velocity").unwrap_err().0.contains("must be finite"));
        assert_eq!(a.numbers(3, "positions", Some(2)), Ok(vec![1.0, 2.0]));
        assert!(a.numbers(3, "positions", Some(3)).unwrap_err().0.contains("must have 3 numbers, not 2"));
        assert!(a.int(7, "handle").unwrap_err().0.contains("argument #8 (handle) is missing"));
        assert_eq!(a.int_or(7, "handle", -1), Ok(-1));
    }
}
