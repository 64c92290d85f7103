//! Mutations of a case table: every key (leaf values, arrays and their elements, tables and
//! array-of-tables entries) replaced by a value of the wrong type, NaN, ±inf, a negative number,
//! zero, 1e30, 1e-30 (and for integers a huge integer), or deleted; and an unknown key added to
//! every table. Each mutation knows which key an error about it has to name.

use std::fmt;

/// One segment of a key path.
#[derive(Debug, Clone, PartialEq)]
pub enum Seg {
    /// A table key.
    Key(String),
    /// An array position.
    Index(usize),
}

/// A key path, shown as the case errors show keys (`member[0].section.width_m`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Path(pub Vec<Seg>);

impl fmt::Display for Path {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, s) in self.0.iter().enumerate() {
            match s {
                Seg::Key(k) if i == 0 => write!(f, "{k}")?,
                Seg::Key(k) => write!(f, ".{k}")?,
                Seg::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

impl Path {
    fn child(&self, s: Seg) -> Path {
        let mut p = self.clone();
        p.0.push(s);
        p
    }

    /// Whether the path lies in a solver's own options (`fluid.options`, `structure.options`),
    /// which the coordinator passes on unread and each solver's `--check` reads.
    pub fn in_solver_options(&self) -> bool {
        matches!(self.0.as_slice(), [Seg::Key(a), Seg::Key(b), ..]
            if (a == "fluid" || a == "structure") && b == "options")
    }
}

/// What a mutation does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A value of another type (a string; for a string, an integer).
    WrongType,
    /// `nan`.
    Nan,
    /// `inf`.
    Inf,
    /// `-inf`.
    NegInf,
    /// A negative number (minus the value, or −1).
    Negative,
    /// Zero.
    Zero,
    /// 1e30.
    Huge,
    /// 1e-30 (a size that makes counts explode).
    Tiny,
    /// An integer beyond any count (2^40), for integer keys.
    HugeInt,
    /// The key removed (an array entry: the entry removed).
    Deleted,
    /// An unknown key added to a table.
    UnknownKey,
}

/// The key an unknown-key mutation adds.
pub const UNKNOWN: &str = "zz_not_a_key";

/// One mutation of a case.
#[derive(Debug, Clone)]
pub struct Mutation {
    /// The mutated key (for `UnknownKey`, the added key).
    pub path: Path,
    /// What was done.
    pub kind: Kind,
    /// Whether the mutated key is an element of an array of plain values (`start_m[1]`): an
    /// error may name the array.
    pub element: bool,
    /// For a deleted entry with a `name`, the name in backticks: the references to it that are
    /// left dangling name it (``no [[material]] named `wood` ``).
    pub entry_name: Option<String>,
}

impl Mutation {
    /// What an error line has to contain to name this mutation: the key, or for an array
    /// element the array, or for a deleted named entry its name.
    pub fn names(&self) -> Vec<String> {
        let mut names = vec![self.path.to_string()];
        if self.element {
            let mut parent = self.path.clone();
            let _ = parent.0.pop();
            names.push(parent.to_string());
        }
        if self.kind == Kind::Deleted && matches!(self.path.0.last(), Some(Seg::Index(_))) {
            // An entry removed from an array: the array now lacks it (`needs at least one
            // [[member]]`).
            let mut parent = self.path.clone();
            let _ = parent.0.pop();
            names.push(parent.to_string());
        }
        names.extend(self.entry_name.clone());
        names
    }

    /// The mutated table.
    pub fn apply(&self, base: &toml::Table) -> toml::Table {
        let mut root = toml::Value::Table(base.clone());
        edit(&mut root, &self.path.0, self.kind);
        match root {
            toml::Value::Table(t) => t,
            _ => unreachable!("the root stays a table"),
        }
    }
}

fn replacement(old: &toml::Value, kind: Kind) -> Option<toml::Value> {
    use toml::Value as V;
    Some(match kind {
        Kind::WrongType => match old {
            V::String(_) => V::Integer(7),
            _ => V::String("wrong type".into()),
        },
        Kind::Nan => V::Float(f64::NAN),
        Kind::Inf => V::Float(f64::INFINITY),
        Kind::NegInf => V::Float(f64::NEG_INFINITY),
        Kind::Negative => match old {
            V::Integer(i) => V::Integer(-(i.abs().max(1))),
            V::Float(x) if *x != 0.0 => V::Float(-x.abs()),
            _ => V::Float(-1.0),
        },
        Kind::Zero => match old {
            V::Integer(_) => V::Integer(0),
            _ => V::Float(0.0),
        },
        Kind::Huge => V::Float(1e30),
        Kind::Tiny => V::Float(1e-30),
        Kind::HugeInt => V::Integer(1 << 40),
        Kind::Deleted | Kind::UnknownKey => return None,
    })
}

fn edit(node: &mut toml::Value, path: &[Seg], kind: Kind) {
    let Some((head, rest)) = path.split_first() else {
        return;
    };
    if rest.is_empty() && kind == Kind::UnknownKey {
        // The path ends with the added key: add it to this table.
        if let toml::Value::Table(t) = node {
            let _ = t.insert(UNKNOWN.into(), toml::Value::Integer(1));
        }
        return;
    }
    match (node, head) {
        (toml::Value::Table(t), Seg::Key(k)) => {
            if rest.is_empty() {
                if kind == Kind::Deleted {
                    let _ = t.remove(k);
                } else if let Some(old) = t.get(k)
                    && let Some(new) = replacement(old, kind)
                {
                    let _ = t.insert(k.clone(), new);
                }
            } else if let Some(child) = t.get_mut(k) {
                edit(child, rest, kind);
            }
        }
        (toml::Value::Array(items), Seg::Index(i)) if *i < items.len() => {
            if rest.is_empty() {
                if kind == Kind::Deleted {
                    let _ = items.remove(*i);
                } else if let Some(new) = replacement(&items[*i], kind) {
                    items[*i] = new;
                }
            } else {
                edit(&mut items[*i], rest, kind);
            }
        }
        _ => {}
    }
}

const VALUE_KINDS: [Kind; 9] = [
    Kind::WrongType,
    Kind::Nan,
    Kind::Inf,
    Kind::NegInf,
    Kind::Negative,
    Kind::Zero,
    Kind::Huge,
    Kind::Tiny,
    Kind::Deleted,
];

/// Every mutation of `table`.
pub fn all(table: &toml::Table) -> Vec<Mutation> {
    let mut out = Vec::new();
    out.push(Mutation {
        path: Path(vec![Seg::Key(UNKNOWN.into())]),
        kind: Kind::UnknownKey,
        element: false,
        entry_name: None,
    });
    for (k, v) in table {
        walk(v, Path(vec![Seg::Key(k.clone())]), false, &mut out);
    }
    out
}

fn walk(value: &toml::Value, path: Path, element: bool, out: &mut Vec<Mutation>) {
    let name = value
        .get("name")
        .and_then(toml::Value::as_str)
        .map(|n| format!("`{n}`"));
    for kind in VALUE_KINDS {
        out.push(Mutation {
            path: path.clone(),
            kind,
            element,
            entry_name: if kind == Kind::Deleted {
                name.clone()
            } else {
                None
            },
        });
    }
    match value {
        toml::Value::Integer(_) => out.push(Mutation {
            path: path.clone(),
            kind: Kind::HugeInt,
            element,
            entry_name: None,
        }),
        toml::Value::Table(t) => {
            out.push(Mutation {
                path: path.child(Seg::Key(UNKNOWN.into())),
                kind: Kind::UnknownKey,
                element: false,
                entry_name: None,
            });
            for (k, v) in t {
                walk(v, path.child(Seg::Key(k.clone())), false, out);
            }
        }
        toml::Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                let plain = !matches!(v, toml::Value::Table(_) | toml::Value::Array(_));
                walk(v, path.child(Seg::Index(i)), plain, out);
            }
        }
        _ => {}
    }
}
