//! The MVBB planner's parameters: their names, defaults, ranges and how they are read.

use planner_api::PlannerError;
use planner_api::params::{Params, check};
use serde_json::{Map, Value};

use crate::bbox::BoxFitting;
use crate::decompose::DecomposeParams;
use crate::poses::Alignment;

/// Leaves of the decomposition at most; the boxes past [`Settings::boxes`] are reported
/// but get no candidates.
pub const MAX_LEAVES: usize = 32;

/// The MVBB planner's parameters, read from a request's `params` (or a plugin's
/// configuration, as defaults for its requests). Every name is optional:
///
/// | name | default | range | meaning |
/// |---|---|---|---|
/// | `t` | 0.93 | (0, 1] | Algorithm 1's stop parameter: a split is kept if the children's volume over the parent's is below `t` (larger: more boxes) |
/// | `boxes` | 5 | ≥ 1 | the first (outermost) boxes that get candidates |
/// | `per_box` | 40 | ≥ 1 | candidates per box: the nominal pose and `per_box − 1` variations |
/// | `points` | 4000 | ≥ 4 | surface points sampled for the decomposition |
/// | `fitting` | `"refined"` | `"refined"`, `"pca"` | box fitting: PCA refined by minimum-area rectangles, or the paper's plain PCA |
/// | `min_points` | 150 | ≥ 4 | fewest points a box may hold (150 of the 4000: no box under about 4 % of the surface, so that a curved object is not cut into boxes smaller than a finger) |
/// | `clearance` | 0.005 | [0, 0.1] m | gap between the palm and the box face it approaches |
/// | `max_shift` | 1.0 | [0, 1] | variations translate along the box's longest side by up to this fraction of its half length |
/// | `max_roll_deg` | 45 | [0, 90] | variations turn about the box's longest side by up to this angle |
/// | `align` | `"approach"` | `"approach"`, `"longest"` | the hand's approach follows the box axis nearest the preferred approach even when that is the longest one (x then takes the second longest), or, as in the paper, x always takes the longest side (a tall object then gets side grasps only) |
///
/// The defaults are those that split the YCB mug's handle off its body (see the crate
/// documentation); unknown names are an error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Algorithm 1's stop parameter.
    pub t: f64,
    /// How many of the outermost boxes get candidates.
    pub boxes: usize,
    /// Candidates per box (variation 0 is the nominal pose).
    pub per_box: usize,
    /// Surface sample points for the decomposition.
    pub points: usize,
    /// How boxes are fitted.
    pub fitting: BoxFitting,
    /// Fewest points per box.
    pub min_points: usize,
    /// Palm-to-box gap, m.
    pub clearance: f64,
    /// Largest shift along the longest side, as a fraction of its half length.
    pub max_shift: f64,
    /// Largest turn about the longest side, rad.
    pub max_roll: f64,
    /// How the hand is aligned to a box.
    pub align: Alignment,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            t: 0.93,
            boxes: 5,
            per_box: 40,
            points: 4000,
            fitting: BoxFitting::PcaRefined,
            min_points: 150,
            clearance: 0.005,
            max_shift: 1.0,
            max_roll: 45f64.to_radians(),
            align: Alignment::Approach,
        }
    }
}

const NAMES: [&str; 10] = [
    "t",
    "boxes",
    "per_box",
    "points",
    "fitting",
    "min_points",
    "clearance",
    "max_shift",
    "max_roll_deg",
    "align",
];

/// Most sample points accepted: far beyond what the decomposition needs, and a guard
/// against a request that would take minutes.
const MAX_POINTS: usize = 1_000_000;

/// Most candidates accepted (`boxes × per_box`).
const MAX_CANDIDATES: usize = 100_000;

/// The names of the box fittings in the `fitting` parameter.
const FITTING_NAMES: [(&str, BoxFitting); 2] = [
    ("refined", BoxFitting::PcaRefined),
    ("pca", BoxFitting::Pca),
];

/// The names of the alignments in the `align` parameter.
const ALIGNMENT_NAMES: [(&str, Alignment); 2] = [
    ("approach", Alignment::Approach),
    ("longest", Alignment::Longest),
];

impl Settings {
    /// `self` with the entries of `map` replacing its values.
    ///
    /// # Errors
    /// An unknown name, a wrong type or a value out of range (see the table above).
    pub fn overridden_by(&self, map: &Map<String, Value>) -> Result<Self, PlannerError> {
        let p = Params::new(map, &NAMES)?;
        let t = check(
            "t",
            p.number("t", self.t)?,
            |t| t > 0.0 && t <= 1.0,
            "must lie in (0, 1]",
        )?;
        let boxes = p.count_at_least("boxes", self.boxes, 1)?;
        let per_box = p.count_at_least("per_box", self.per_box, 1)?;
        if boxes.saturating_mul(per_box) > MAX_CANDIDATES {
            return Err(PlannerError::invalid_parameter(
                "per_box",
                per_box,
                format!("boxes × per_box must be at most {MAX_CANDIDATES}"),
            ));
        }
        let points = p.count_in("points", self.points, (4, MAX_POINTS))?;
        let fitting = p.choice("fitting", self.fitting, &FITTING_NAMES)?;
        let min_points = check(
            "min_points",
            p.count("min_points", self.min_points)?,
            |n| n >= 4,
            "must be at least 4 (the fewest points that span a volume)",
        )?;
        let clearance = p.clearance(self.clearance)?;
        let max_shift = check(
            "max_shift",
            p.number("max_shift", self.max_shift)?,
            |s| (0.0..=1.0).contains(&s),
            "must lie in [0, 1] (a fraction of the box's half length)",
        )?;
        let max_roll_deg = p.number_in(
            "max_roll_deg",
            self.max_roll.to_degrees(),
            (0.0, 90.0),
            " degrees",
        )?;
        let align = p.choice("align", self.align, &ALIGNMENT_NAMES)?;
        Ok(Self {
            align,
            t,
            boxes,
            per_box,
            points,
            fitting,
            min_points,
            clearance,
            max_shift,
            max_roll: max_roll_deg.to_radians(),
        })
    }

    /// The decomposition's parameters.
    pub fn decompose_params(&self) -> DecomposeParams {
        DecomposeParams {
            t: self.t,
            min_points: self.min_points,
            max_boxes: MAX_LEAVES,
            fitting: self.fitting,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn read(value: Value) -> Result<Settings, PlannerError> {
        Settings::default().overridden_by(value.as_object().unwrap())
    }

    #[test]
    fn defaults_and_overrides() {
        assert_eq!(read(json!({})).unwrap(), Settings::default());
        let s = read(json!({"t": 1.0, "fitting": "pca", "per_box": 3})).unwrap();
        assert_eq!((s.t, s.fitting, s.per_box), (1.0, BoxFitting::Pca, 3));
        assert!(
            (read(json!({"max_roll_deg": 45})).unwrap().max_roll - Settings::default().max_roll)
                .abs()
                < 1e-15
        );
    }

    #[test]
    fn out_of_range_values_are_named() {
        for (bad, name) in [
            (json!({"t": 0.0}), "t"),
            (json!({"t": 1.5}), "t"),
            (json!({"t": -0.2}), "t"),
            (json!({"boxes": 0}), "boxes"),
            (json!({"per_box": 2.5}), "per_box"),
            (json!({"points": 3}), "points"),
            (json!({"fitting": "obb"}), "fitting"),
            (json!({"min_points": 2}), "min_points"),
            (json!({"clearance": -0.001}), "clearance"),
            (json!({"max_roll_deg": 91}), "max_roll_deg"),
            (json!({"seed": 3}), "seed"),
        ] {
            match read(bad.clone()) {
                Err(PlannerError::InvalidParameter { name: n, .. }) => assert_eq!(n, name, "{bad}"),
                other => panic!("{bad}: {other:?}"),
            }
        }
    }
}
