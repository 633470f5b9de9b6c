//! A scene field named by its dotted path, set in the scene's TOML tree.

use toml::Value;

/// Why a dotted path could not be set.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{path}`: {reason}")]
pub struct PathError {
    /// The path as given.
    pub path: String,
    /// What is wrong.
    pub reason: String,
    /// Whether the value is at fault (its type is not the one it replaces), not the path.
    pub wrong_type: bool,
}

/// Sets the field at the dotted `path` of the TOML tree `root` to `value`, and tells whether
/// the field was already written (`true`) or is added (`false`).
///
/// Each segment is a key of a table, or, in an array (of tables), the element whose `name`
/// is the segment or, for a number, the element of that index (from 0): in a scene,
/// `materials.rock.elastic.young`, `bodies.0.spacing`. A key missing from a table is
/// added (tables on the way included), so that an optional field the base scene leaves out
/// can be set; whether the scene takes it is for the scene's own validation to say. A value
/// of another type than the one it replaces is refused, except an integer for a float (it
/// is converted) and a float with no fractional part for an integer.
///
/// ```
/// use talus_scenarios::sweep::set_path;
///
/// let mut scene: toml::Value = toml::from_str(
///     "[time]\nduration = 2.0\n[[materials]]\nname = \"rock\"\ndensity = 2000.0\n",
/// )
/// .unwrap();
/// set_path(&mut scene, "time.duration", toml::Value::Integer(1)).unwrap();
/// set_path(&mut scene, "materials.rock.density", 2500.0.into()).unwrap();
/// assert_eq!(scene["time"]["duration"].as_float(), Some(1.0));
/// assert_eq!(scene["materials"][0]["density"].as_float(), Some(2500.0));
/// let err = set_path(&mut scene, "materials.granite.density", 1.0.into()).unwrap_err();
/// assert!(err.to_string().contains("named `granite`"), "{err}");
/// ```
pub fn set_path(root: &mut Value, path: &str, value: Value) -> Result<bool, PathError> {
    let fail = |reason: String| PathError {
        path: path.to_owned(),
        reason,
        wrong_type: false,
    };
    let mistyped = |reason: String| PathError {
        wrong_type: true,
        ..fail(reason)
    };
    let segments: Vec<&str> = path.split('.').collect();
    if segments
        .iter()
        .any(|s| s.trim().is_empty() || s.trim() != *s)
    {
        return Err(fail(
            "is not a dotted path of keys, names or indices, such as `time.duration` or \
             `materials.rock.elastic.young`"
                .into(),
        ));
    }
    let mut node = root;
    let mut walked = String::new();
    for (k, seg) in segments.iter().enumerate() {
        let last = k + 1 == segments.len();
        let here = if walked.is_empty() {
            "the scene".to_owned()
        } else {
            format!("`{walked}`")
        };
        node = match node {
            Value::Table(table) => {
                if last {
                    let existed = table.contains_key(*seg);
                    let new = match table.get(*seg) {
                        Some(old) => coerce(old, value).map_err(mistyped)?,
                        None => value,
                    };
                    table.insert((*seg).to_owned(), new);
                    return Ok(existed);
                }
                table
                    .entry((*seg).to_owned())
                    .or_insert_with(|| Value::Table(toml::Table::new()))
            }
            Value::Array(items) => {
                let i = element(items, seg).map_err(|reason| fail(format!("{here} {reason}")))?;
                if last {
                    items[i] = coerce(&items[i], value).map_err(mistyped)?;
                    return Ok(true);
                }
                &mut items[i]
            }
            other => {
                return Err(fail(format!(
                    "{here} is {} {}, not a table: it has no field `{seg}`",
                    article(other.type_str()),
                    other.type_str()
                )));
            }
        };
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(seg);
    }
    unreachable!("a path has at least one segment")
}

/// The index of the element of `items` that `seg` names: by its `name` field, or by index.
fn element(items: &[Value], seg: &str) -> Result<usize, String> {
    if let Ok(i) = seg.parse::<usize>() {
        return if i < items.len() {
            Ok(i)
        } else {
            Err(format!(
                "has {} element{}: there is no index {i}",
                items.len(),
                if items.len() == 1 { "" } else { "s" }
            ))
        };
    }
    let name = |v: &Value| v.get("name").and_then(Value::as_str).map(str::to_owned);
    if let Some(i) = items.iter().position(|v| name(v).as_deref() == Some(seg)) {
        return Ok(i);
    }
    let names: Vec<String> = items.iter().filter_map(name).collect();
    Err(if names.is_empty() {
        format!("has no element named `{seg}` (its elements have no names: use an index)")
    } else {
        format!(
            "has no element named `{seg}` (the names are {})",
            names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    })
}

/// `new` in the type of `old`, which it replaces.
fn coerce(old: &Value, new: Value) -> Result<Value, String> {
    Ok(match (old, new) {
        (Value::Float(_), Value::Integer(i)) => Value::Float(i as f64),
        (Value::Integer(_), Value::Float(f))
            if f.fract() == 0.0 && f.abs() < 9.0e15 && f.is_finite() =>
        {
            Value::Integer(f as i64)
        }
        (Value::Array(olds), Value::Array(news)) => match olds.first() {
            Some(first) => Value::Array(
                news.into_iter()
                    .map(|v| coerce(first, v))
                    .collect::<Result<_, _>>()?,
            ),
            None => Value::Array(news),
        },
        (old, new) if old.same_type(&new) => new,
        (old, new) => {
            return Err(format!(
                "is {} {} in the base scene, not {} {}",
                article(old.type_str()),
                old.type_str(),
                article(new.type_str()),
                new.type_str()
            ));
        }
    })
}

fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree() -> Value {
        toml::from_str(
            r#"
gravity = [0.0, -10.0]
[time]
dt = 0.01
[[materials]]
name = "rock"
density = 2000.0
elastic = { young = 1.0e9, poisson = 0.2 }
[[materials]]
name = "sand"
density = 1800.0
[[bodies]]
name = "block"
spacing = 0.25
[mesh]
steps = 3
"#,
        )
        .unwrap()
    }

    #[test]
    fn tables_named_elements_and_indices_are_walked() {
        let mut t = tree();
        assert!(set_path(&mut t, "time.dt", 0.02.into()).unwrap());
        assert!(set_path(&mut t, "materials.sand.density", 1900.0.into()).unwrap());
        assert!(set_path(&mut t, "materials.rock.elastic.young", Value::Integer(2)).unwrap());
        assert!(set_path(&mut t, "bodies.0.spacing", 0.5.into()).unwrap());
        assert!(set_path(&mut t, "materials.1.name", "gravel".into()).unwrap());
        assert!(set_path(&mut t, "mesh.steps", 4.0.into()).unwrap());
        assert!(
            set_path(
                &mut t,
                "gravity",
                Value::Array(vec![Value::Integer(0), Value::Integer(-9)])
            )
            .unwrap()
        );
        assert_eq!(t["time"]["dt"].as_float(), Some(0.02));
        assert_eq!(t["materials"][1]["density"].as_float(), Some(1900.0));
        assert_eq!(t["materials"][1]["name"].as_str(), Some("gravel"));
        assert_eq!(t["materials"][0]["elastic"]["young"].as_float(), Some(2.0));
        assert_eq!(t["bodies"][0]["spacing"].as_float(), Some(0.5));
        assert_eq!(t["mesh"]["steps"].as_integer(), Some(4));
        assert_eq!(t["gravity"][1].as_float(), Some(-9.0));
    }

    #[test]
    fn missing_keys_are_added() {
        let mut t = tree();
        assert!(!set_path(&mut t, "output.checkpoint_interval", 5.0.into()).unwrap());
        assert_eq!(t["output"]["checkpoint_interval"].as_float(), Some(5.0));
        assert!(!set_path(&mut t, "materials.rock.plastic", 1.0.into()).unwrap());
    }

    #[test]
    fn bad_paths_are_refused_with_the_path() {
        let mut t = tree();
        let err = |t: &mut Value, p: &str, v: Value| set_path(t, p, v).unwrap_err().to_string();
        let e = err(&mut t, "materials.granite.density", 1.0.into());
        assert!(e.starts_with("`materials.granite.density`"), "{e}");
        assert!(
            e.contains("`materials` has no element named `granite`"),
            "{e}"
        );
        assert!(e.contains("`rock`, `sand`"), "{e}");
        let e = err(&mut t, "materials.7.density", 1.0.into());
        assert!(e.contains("has 2 elements: there is no index 7"), "{e}");
        let e = err(&mut t, "time.dt.value", 1.0.into());
        assert!(e.contains("`time.dt` is a float, not a table"), "{e}");
        let e = err(&mut t, "time..dt", 1.0.into());
        assert!(e.contains("not a dotted path"), "{e}");
        let e = err(&mut t, "", 1.0.into());
        assert!(e.contains("not a dotted path"), "{e}");
        let e = err(&mut t, "time.dt", "fast".into());
        assert!(
            e.contains("is a float in the base scene, not a string"),
            "{e}"
        );
        let e = err(&mut t, "mesh.steps", 2.5.into());
        assert!(
            e.contains("an integer in the base scene, not a float"),
            "{e}"
        );
    }
}
