//! Non-finite floats: TOML can spell `nan`, `inf` and `-inf`, and no key of a case means any of
//! them, so they are refused wherever they appear (solver options included), naming the key.

/// Every non-finite float in `table` with its key path (`output.reference[0].compare_to_s`,
/// `member[1].start_m[2]`), in the table's key order.
pub fn non_finite_floats(table: &toml::Table) -> Vec<(String, f64)> {
    let mut found = Vec::new();
    for (key, value) in table {
        walk(value, key.clone(), &mut found);
    }
    found
}

/// The reason given for a non-finite value.
pub fn reason(value: f64) -> String {
    format!("must be a finite number, got {value}")
}

fn walk(value: &toml::Value, path: String, found: &mut Vec<(String, f64)>) {
    match value {
        toml::Value::Float(x) if !x.is_finite() => found.push((path, *x)),
        toml::Value::Table(t) => {
            for (key, v) in t {
                walk(v, format!("{path}.{key}"), found);
            }
        }
        toml::Value::Array(items) => {
            for (i, v) in items.iter().enumerate() {
                walk(v, format!("{path}[{i}]"), found);
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_non_finite_float_is_found_with_its_path() {
        let t: toml::Table = toml::from_str(
            "a = 1.0\nb = nan\n[c]\nd = [1.0, -inf, 2]\n[[e]]\nf = 1.0\n[[e]]\nf = inf\n",
        )
        .unwrap();
        let found: Vec<String> = non_finite_floats(&t).into_iter().map(|(k, _)| k).collect();
        assert_eq!(found, ["b", "c.d[1]", "e[1].f"]);
    }
}
