//! Reading a planner's parameters (or configuration) from a JSON object, with errors that
//! name the parameter, its value and what is accepted.

use serde_json::{Map, Value};

use crate::error::PlannerError;

/// The largest `clearance`, m: the gap every planner here leaves between the palm and the
/// object (or the face it approaches) along the approach, in `[0, MAX_CLEARANCE]`.
pub const MAX_CLEARANCE: f64 = 0.1;

/// The parameters of one planner, checked against the names it knows.
#[derive(Debug, Clone, Copy)]
pub struct Params<'a> {
    map: &'a Map<String, Value>,
}

impl<'a> Params<'a> {
    /// Wraps `map`, rejecting any name not in `known` (a misspelt parameter would
    /// otherwise be silently ignored).
    ///
    /// # Errors
    /// The first unknown name (in the map's order), listing the known ones.
    pub fn new(map: &'a Map<String, Value>, known: &[&str]) -> Result<Self, PlannerError> {
        if let Some((name, value)) = map.iter().find(|(name, _)| !known.contains(&name.as_str())) {
            return Err(PlannerError::invalid_parameter(
                name.as_str(),
                value,
                format!("unknown parameter; this planner takes {}", known.join(", ")),
            ));
        }
        Ok(Self { map })
    }

    /// Number `name`, or `default` if absent.
    ///
    /// # Errors
    /// Not a number.
    pub fn number(&self, name: &str, default: f64) -> Result<f64, PlannerError> {
        match self.map.get(name) {
            None => Ok(default),
            Some(value) => value
                .as_f64()
                .ok_or_else(|| PlannerError::invalid_parameter(name, value, "expected a number")),
        }
    }

    /// Non-negative integer `name`, or `default` if absent.
    ///
    /// # Errors
    /// Not a non-negative integer.
    pub fn count(&self, name: &str, default: usize) -> Result<usize, PlannerError> {
        match self.map.get(name) {
            None => Ok(default),
            Some(value) => value
                .as_u64()
                .and_then(|n| usize::try_from(n).ok())
                .ok_or_else(|| {
                    PlannerError::invalid_parameter(name, value, "expected a non-negative integer")
                }),
        }
    }

    /// Number `name` (or `default`) in `[low, high]`; `unit` follows the range in the error.
    ///
    /// # Errors
    /// Not a number, or out of the range.
    pub fn number_in(
        &self,
        name: &str,
        default: f64,
        (low, high): (f64, f64),
        unit: &str,
    ) -> Result<f64, PlannerError> {
        check(
            name,
            self.number(name, default)?,
            |v| (low..=high).contains(&v),
            &format!("must lie in [{low}, {high}]{unit}"),
        )
    }

    /// Integer `name` (or `default`) in `[low, high]`.
    ///
    /// # Errors
    /// Not a non-negative integer, or out of the range.
    pub fn count_in(
        &self,
        name: &str,
        default: usize,
        (low, high): (usize, usize),
    ) -> Result<usize, PlannerError> {
        check(
            name,
            self.count(name, default)?,
            |n| (low..=high).contains(&n),
            &format!("must lie in [{low}, {high}]"),
        )
    }

    /// `clearance` (or `default`), m, in `[0, MAX_CLEARANCE]`.
    ///
    /// # Errors
    /// Not a number, or out of the range.
    pub fn clearance(&self, default: f64) -> Result<f64, PlannerError> {
        self.number_in("clearance", default, (0.0, MAX_CLEARANCE), " m")
    }

    /// Integer `name` (or `default`) of at least `min`.
    ///
    /// # Errors
    /// Not a non-negative integer, or below `min`.
    pub fn count_at_least(
        &self,
        name: &str,
        default: usize,
        min: usize,
    ) -> Result<usize, PlannerError> {
        check(
            name,
            self.count(name, default)?,
            |n| n >= min,
            &format!("must be at least {min}"),
        )
    }

    /// The value named by string `name` among `choices` (each a name and its value), or
    /// `default` if absent.
    ///
    /// # Errors
    /// Not a string, or none of the names ("must be \"a\" or \"b\"").
    pub fn choice<T: Copy + PartialEq>(
        &self,
        name: &str,
        default: T,
        choices: &[(&str, T)],
    ) -> Result<T, PlannerError> {
        let default_name = choices
            .iter()
            .find(|(_, value)| *value == default)
            .map_or("", |(text, _)| *text);
        let given = self.text(name, default_name)?;
        match choices.iter().find(|(text, _)| *text == given) {
            Some(&(_, value)) => Ok(value),
            None => {
                let names: Vec<String> = choices
                    .iter()
                    .map(|(text, _)| format!("\"{text}\""))
                    .collect();
                let listed = match names.split_last() {
                    Some((last, [])) => last.clone(),
                    Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
                    None => String::new(),
                };
                Err(PlannerError::invalid_parameter(
                    name,
                    format!("\"{given}\""),
                    format!("must be {listed}"),
                ))
            }
        }
    }

    /// String `name`, or `default` if absent.
    ///
    /// # Errors
    /// Not a string.
    pub fn text(&self, name: &str, default: &'a str) -> Result<&'a str, PlannerError> {
        match self.map.get(name) {
            None => Ok(default),
            Some(value) => value
                .as_str()
                .ok_or_else(|| PlannerError::invalid_parameter(name, value, "expected a string")),
        }
    }
}

/// `Ok(value)` if `accept(value)`, else an invalid-parameter error saying `reason`.
///
/// # Errors
/// As described.
pub fn check<T: std::fmt::Display + Copy>(
    name: &str,
    value: T,
    accept: impl FnOnce(T) -> bool,
    reason: &str,
) -> Result<T, PlannerError> {
    if accept(value) {
        Ok(value)
    } else {
        Err(PlannerError::invalid_parameter(name, value, reason))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn map(value: Value) -> Map<String, Value> {
        value.as_object().cloned().unwrap()
    }

    #[test]
    fn values_are_read_with_defaults() {
        let m = map(json!({"t": 0.5, "boxes": 3, "fitting": "pca"}));
        let p = Params::new(&m, &["t", "boxes", "fitting", "points"]).unwrap();
        assert_eq!(p.number("t", 0.9).unwrap(), 0.5);
        assert_eq!(p.count("boxes", 5).unwrap(), 3);
        assert_eq!(p.count("points", 4000).unwrap(), 4000);
        assert_eq!(p.text("fitting", "refined").unwrap(), "pca");
    }

    #[test]
    fn wrong_names_and_types_are_named() {
        let m = map(json!({"tt": 0.5}));
        let error = Params::new(&m, &["t"]).unwrap_err();
        assert!(error.to_string().contains("`tt`"), "{error}");
        let m = map(json!({"boxes": -1, "t": "x"}));
        let p = Params::new(&m, &["t", "boxes"]).unwrap();
        assert!(
            p.count("boxes", 1)
                .unwrap_err()
                .to_string()
                .contains("`boxes` = -1")
        );
        assert!(p.number("t", 1.0).is_err());
        assert!(check("t", 2.0, |t| t <= 1.0, "must be at most 1").is_err());
    }

    #[test]
    fn ranges_are_checked_and_said() {
        let m = map(json!({"clearance": 0.2, "candidates": 0, "offset": 0.1}));
        let p = Params::new(&m, &["clearance", "candidates", "offset"]).unwrap();
        let error = p.clearance(0.005).unwrap_err().to_string();
        assert!(
            error.contains("`clearance` = 0.2: must lie in [0, 0.1] m"),
            "{error}"
        );
        let error = p
            .count_in("candidates", 40, (1, 100_000))
            .unwrap_err()
            .to_string();
        assert!(error.contains("must lie in [1, 100000]"), "{error}");
        assert_eq!(p.number_in("offset", 0.0, (0.0, 0.2), " m").unwrap(), 0.1);
        assert_eq!(p.count_in("points", 7, (4, 10)).unwrap(), 7);
    }

    #[test]
    fn choices_and_lower_bounds_are_read_and_said() {
        let names = [("refined", 1), ("pca", 2)];
        let m = map(json!({"fitting": "pca", "per_box": 0}));
        let p = Params::new(&m, &["fitting", "align", "per_box"]).unwrap();
        assert_eq!(p.choice("fitting", 1, &names).unwrap(), 2);
        assert_eq!(
            p.choice("align", 1, &names).unwrap(),
            1,
            "absent: the default"
        );
        let error = p.count_at_least("per_box", 5, 1).unwrap_err().to_string();
        assert!(
            error.contains("`per_box` = 0: must be at least 1"),
            "{error}"
        );
        let m = map(json!({"fitting": "best"}));
        let p = Params::new(&m, &["fitting"]).unwrap();
        let error = p.choice("fitting", 1, &names).unwrap_err().to_string();
        assert!(
            error.contains(r#"`fitting` = "best": must be "refined" or "pca""#),
            "{error}"
        );
    }
}
