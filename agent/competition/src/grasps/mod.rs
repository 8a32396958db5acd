//! Where grasps come from: a planner plugin, the grasp database, or a top grasp; and which of
//! them a hand can use in a scene ([`filter`]).

mod database;
pub mod filter;
pub mod heading;
mod planner;
mod top;

pub use database::{DbGrasps, grasps_of, item_pose, open_db_for, pose_array};
pub use filter::{GraspFilter, MAX_BACK_OFF, WayIn, backed_off, clears_scenery};
pub use heading::narrowest_heading;
pub use planner::PlannerGrasps;
pub use top::TopGrasp;

use std::path::PathBuf;

use grasp_geometry::ObjectModel;
use grasp_sim::hand::model::HandModel;
use nalgebra::Isometry3;

use crate::error::Result;

/// Where grasps come from: a planner, the grasp database, or the built-in top grasp.
pub trait GraspSource {
    fn name(&self) -> String;
    /// World poses of the hand's grasp frame for `object` at `pose`, best first.
    fn grasps(
        &mut self,
        object: &ObjectModel,
        pose: &Isometry3<f64>,
    ) -> Result<Vec<Isometry3<f64>>>;
}

/// A grasp source by name, as `agent compete` builds it: `top`, a planner plugin, or (with a
/// database) the database's grasps falling back to the named source. Through a shelf's front ([`WayIn`]), grasps are
/// planned toward the shelf's open side (+y) rather than from above.
pub fn grasp_source(
    planner: &str,
    plugin_dirs: &[PathBuf],
    model: &HandModel,
    way_in: WayIn,
    seed: u64,
    databases: &[PathBuf],
) -> Result<Box<dyn GraspSource>> {
    let fallback: Box<dyn GraspSource> = match planner {
        "top" => Box::new(TopGrasp {
            reach: model.reach_along_approach(),
            off_centre: way_in == WayIn::ShelfFront,
        }),
        name => Box::new(PlannerGrasps {
            planner: plugin_host::PlannerChoice {
                name: name.to_string(),
                plugin_dirs: plugin_dirs.to_vec(),
                config: serde_json::Map::new(),
            }
            .create()?,
            name: name.to_string(),
            approach: if way_in == WayIn::ShelfFront {
                nalgebra::Vector3::new(0.0, 1.0, 0.0)
            } else {
                nalgebra::Vector3::new(0.0, 0.0, -1.0)
            },
            hand: model.clone(),
            params: serde_json::Map::new(),
            seed,
        }),
    };
    // The first database's grasps, then the next one's, ..., then the fallback's.
    let mut source = fallback;
    for path in databases.iter().rev() {
        source = Box::new(DbGrasps {
            store: open_db_for(path, &model.description.name)?,
            fallback: Some(source),
        });
    }
    Ok(source)
}
