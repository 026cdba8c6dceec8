//! Dotted paths into a scenario's TOML: what a study sweeps or solves for.
//!
//! `plant.site.latitude_deg` names a key; in a list (`noise_cases`, `algorithms`, a
//! number array) a segment is `*` (every element), an index (`0`) or a name (a case's
//! `name`, an algorithm's label or kind). After an algorithm, its kind's table may be left
//! out (`algorithms.kalman.update_s`). A last segment `scale` on a noise case or a noise
//! table multiplies every noise level in it by the value (`GyroNoiseConfig::scaled`). A path that
//! ends elsewhere than on numbers, or runs into the plant's noise while noise cases replace
//! it, is refused with the reason.

use gyroalign_platform::sensor::{AccelNoiseConfig, GyroNoiseConfig};
use toml::{Table, Value};

fn is_noise_table(t: &Table) -> bool {
    t.contains_key("arw_deg_per_sqrt_h") || t.contains_key("vrw_m_per_s_per_sqrt_h")
}

/// Multiplies every level of noise table `t` (a gyro's or an accelerometer's) by `k`: the
/// typed config's `scaled`, so that what a level is is written once.
fn scale_noise(t: &mut Table, k: f64) -> Result<(), String> {
    fn via<T: serde::de::DeserializeOwned + serde::Serialize>(
        t: &Table,
        scaled: impl Fn(&T) -> T,
    ) -> Result<Table, String> {
        let cfg: T = Value::Table(t.clone())
            .try_into()
            .map_err(|e: toml::de::Error| e.message().to_string())?;
        Table::try_from(scaled(&cfg)).map_err(|e| e.to_string())
    }
    *t = if t.contains_key("arw_deg_per_sqrt_h") {
        via(t, |g: &GyroNoiseConfig| g.scaled(k))?
    } else {
        via(t, |a: &AccelNoiseConfig| a.scaled(k))?
    };
    Ok(())
}

/// Checks that `path` addresses at least one number of `root` (a scenario as TOML); the
/// reason if not.
pub fn check(root: &Table, path: &str) -> Result<(), String> {
    let mut probe = root.clone();
    set(&mut probe, path, 1.0)
}

/// Sets every number `path` addresses in `root` to `value` (for `scale`: multiplies the
/// levels by it). The reason when the path is not one.
pub fn set(root: &mut Table, path: &str, value: f64) -> Result<(), String> {
    if path.is_empty() {
        return Err("must be a dotted path into the scenario, e.g. plant.site.latitude_deg".into());
    }
    let segments: Vec<&str> = path.split('.').collect();
    if segments[0] == "plant"
        && matches!(segments.get(1), Some(&"gyro") | Some(&"accel"))
        && segments.get(2) == Some(&"noise")
        && root
            .get("noise_cases")
            .and_then(Value::as_array)
            .is_some_and(|a| !a.is_empty())
    {
        return Err(format!(
            "the plant's {} noise is replaced by each noise case's: address noise_cases.*.{}.{} instead",
            segments[1],
            segments[1],
            segments[3..].join(".")
        ));
    }
    let mut root_value = Value::Table(std::mem::take(root));
    let r = set_in(&mut root_value, &segments, "", value);
    if let Value::Table(t) = root_value {
        *root = t;
    }
    r
}

/// Sets the leaf `node` (at path `at`) to `value`.
fn set_leaf(node: &mut Value, at: &str, value: f64) -> Result<(), String> {
    match node {
        // An integer key (runs, seed) stays an integer where the value is one.
        Value::Integer(_) if value.fract() == 0.0 && value.abs() < 9e15 => {
            *node = Value::Integer(value as i64);
            Ok(())
        }
        Value::Float(_) | Value::Integer(_) => {
            *node = Value::Float(value);
            Ok(())
        }
        Value::Array(_) => Err(format!(
            "{at} is a list: address its elements with .0, .1, … or .*"
        )),
        Value::Table(_) => Err(format!(
            "{at} is a table: go on to one of its keys ({})",
            keys(node)
        )),
        other => Err(format!("{at} is {}, not a number", other.type_str())),
    }
}

/// `at.seg` (or `seg` at the root).
fn join(at: &str, seg: &str) -> String {
    if at.is_empty() {
        seg.to_string()
    } else {
        format!("{at}.{seg}")
    }
}

fn set_in(node: &mut Value, rest: &[&str], at: &str, value: f64) -> Result<(), String> {
    let Some((&seg, rest)) = rest.split_first() else {
        return set_leaf(node, at, value);
    };
    match node {
        Value::Table(t) => set_in_table(t, seg, rest, at, value),
        Value::Array(items) => {
            for i in pick(items, seg, at)? {
                set_in(&mut items[i], rest, &join(at, seg), value)?;
            }
            Ok(())
        }
        _ => Err(format!(
            "{at} is a number: the path cannot go on to {seg:?}"
        )),
    }
}

/// [`set_in`] at a table: a key, a `scale` of a noise case or table, or a key of an
/// algorithm entry's kind table.
fn set_in_table(
    t: &mut Table,
    seg: &str,
    rest: &[&str],
    at: &str,
    value: f64,
) -> Result<(), String> {
    if seg == "scale" && rest.is_empty() {
        if is_noise_table(t) {
            return scale_noise(t, value);
        }
        let noise = |k: &str| {
            t.get(k)
                .and_then(Value::as_table)
                .is_some_and(is_noise_table)
        };
        if noise("gyro") && noise("accel") {
            for side in ["gyro", "accel"] {
                if let Some(Value::Table(n)) = t.get_mut(side) {
                    scale_noise(n, value)?;
                }
            }
            return Ok(());
        }
    }
    if let Some(child) = t.get_mut(seg) {
        return set_in(child, rest, &join(at, seg), value);
    }
    // An algorithm entry: its kind's table may be left out of the path.
    let kinds: Vec<String> = t
        .iter()
        .filter(|(k, v)| v.is_table() && *k != "label")
        .map(|(k, _)| k.clone())
        .collect();
    if let [kind] = kinds.as_slice()
        && at.starts_with("algorithms")
        && t[kind].get(seg).is_some()
    {
        let again: Vec<&str> = std::iter::once(seg).chain(rest.iter().copied()).collect();
        let table = t.get_mut(kind).expect("just found");
        return set_in(table, &again, &join(at, kind), value);
    }
    Err(format!(
        "{} has no key {seg:?}; its keys: {}",
        if at.is_empty() { "the scenario" } else { at },
        t.keys().cloned().collect::<Vec<_>>().join(", ")
    ))
}

/// The elements of the list `items` (at `at`) that segment `seg` picks: `*`, an index or a
/// name.
fn pick(items: &[Value], seg: &str, at: &str) -> Result<Vec<usize>, String> {
    let picked: Vec<usize> = if seg == "*" {
        (0..items.len()).collect()
    } else if let Ok(i) = seg.parse::<usize>() {
        if i >= items.len() {
            return Err(format!(
                "{at} has {} elements: index {i} is past its end",
                items.len()
            ));
        }
        vec![i]
    } else {
        let matching = |names: fn(&Value) -> Vec<String>| -> Vec<usize> {
            (0..items.len())
                .filter(|&i| names(&items[i]).iter().any(|n| n == seg))
                .collect()
        };
        // A label first (an unlabelled entry's is its kind), then a kind: `kalman` is the
        // `kalman` row even beside a `carousel` of kind kalman.
        let mut named = matching(element_label);
        if named.len() != 1 {
            named = matching(element_names);
        }
        if named.len() != 1 {
            let mut names: Vec<String> = Vec::new();
            for n in items.iter().flat_map(element_names) {
                if !names.contains(&n) {
                    names.push(n);
                }
            }
            return Err(format!(
                "{at} is a list: the next segment must be `*` (every element), an index 0..{} or {}{}; not {seg:?}",
                items.len(),
                if names.is_empty() {
                    ""
                } else {
                    "one of the names "
                },
                names.join(", ")
            ));
        }
        named
    };
    if picked.is_empty() {
        return Err(format!("{at} is an empty list: the path addresses nothing"));
    }
    Ok(picked)
}

/// The name an element of a list goes by: a case's name, an algorithm's label (its kind
/// when it has none).
fn element_label(v: &Value) -> Vec<String> {
    let names = element_names(v);
    let labelled = v
        .as_table()
        .is_some_and(|t| t.contains_key("label") || t.contains_key("name"));
    names
        .into_iter()
        .take(if labelled { 1 } else { usize::MAX })
        .collect()
}

/// The names an element of a list answers to: a case's name, an algorithm's label and
/// kind.
fn element_names(v: &Value) -> Vec<String> {
    let Some(t) = v.as_table() else {
        return Vec::new();
    };
    let mut names: Vec<String> = ["name", "label"]
        .iter()
        .filter_map(|k| t.get(*k).and_then(Value::as_str).map(str::to_string))
        .collect();
    if t.contains_key("gyro") {
        return names; // a noise case: its name only
    }
    names.extend(
        t.iter()
            .filter(|(k, v)| v.is_table() && *k != "label")
            .map(|(k, _)| k.clone()),
    );
    names.dedup();
    names
}

fn keys(v: &Value) -> String {
    v.as_table()
        .map(|t| t.keys().cloned().collect::<Vec<_>>().join(", "))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> Table {
        toml::from_str(&crate::preset("paper").unwrap().to_toml()).unwrap()
    }

    #[test]
    fn paths_reach_keys_lists_names_kinds_and_scales() {
        let mut t = paper();
        set(&mut t, "plant.site.latitude_deg", 30.0).unwrap();
        assert_eq!(t["plant"]["site"]["latitude_deg"].as_float(), Some(30.0));
        set(&mut t, "noise_cases.*.gyro.arw_deg_per_sqrt_h", 0.5).unwrap();
        let cases = t["noise_cases"].as_array().unwrap();
        assert!(
            cases
                .iter()
                .all(|c| c["gyro"]["arw_deg_per_sqrt_h"].as_float() == Some(0.5))
        );
        set(&mut t, "algorithms.kalman.update_s", 2.0).unwrap();
        let algs = t["algorithms"].as_array().unwrap();
        assert_eq!(algs[3]["kalman"]["update_s"].as_float(), Some(2.0));
        // The label `kalman` picks the kalman row, not the carousel (of kind kalman).
        assert_eq!(algs[4]["kalman"]["update_s"].as_float(), Some(1.0));
        set(&mut t, "algorithms.carousel.carousel_rate_deg_per_s", 3.0).unwrap();
        let algs = t["algorithms"].as_array().unwrap();
        assert_eq!(
            algs[4]["kalman"]["carousel_rate_deg_per_s"].as_float(),
            Some(3.0)
        );
        let before = t["noise_cases"][3]["gyro"]["rrw_deg_per_h_per_sqrt_h"]
            .as_float()
            .unwrap();
        let shape = t["noise_cases"][3]["gyro"]["flicker_low_hz"].clone();
        set(&mut t, "noise_cases.red.scale", 10.0).unwrap();
        let red = &t["noise_cases"][3];
        assert_eq!(red["name"].as_str(), Some("red"));
        assert_eq!(
            red["gyro"]["rrw_deg_per_h_per_sqrt_h"].as_float(),
            Some(before * 10.0)
        );
        assert_eq!(red["gyro"]["flicker_low_hz"], shape);
    }

    #[test]
    fn bad_paths_say_why() {
        let t = paper();
        for (path, want) in [
            (
                "plant.site.latitud_deg",
                "plant.site has no key \"latitud_deg\"; its keys: ",
            ),
            (
                "noise_cases.gyro.arw_deg_per_sqrt_h",
                "noise_cases is a list: the next segment must be `*`",
            ),
            ("noise_cases.9.name", "index 9 is past its end"),
            (
                "noise_cases.white.name",
                "noise_cases.white.name is string, not a number",
            ),
            (
                "plant.gyro.noise.arw_deg_per_sqrt_h",
                "replaced by each noise case's",
            ),
            ("plant.site", "plant.site is a table"),
            (
                "plant.gyro.bias_deg_per_h",
                "is a list: address its elements",
            ),
            ("", "must be a dotted path"),
        ] {
            let e = check(&t, path).unwrap_err();
            assert!(e.contains(want), "{path}: {e}");
        }
        check(&t, "plant.gyro.bias_deg_per_h.*").unwrap();
    }
}
