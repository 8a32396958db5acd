//! One module per subcommand: its options and what it does.

pub mod bench;
pub mod compare;
pub mod compete;
pub mod db;
pub mod hands;
pub mod plan;
pub mod planners;
pub mod replay;
pub mod trial;
