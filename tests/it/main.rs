//! The library's integration tests, in one binary (one link instead of fifteen).
//! The counting allocator is installed here for the allocation checks; its
//! counts are per thread, so tests running side by side do not disturb them.

#[global_allocator]
static ALLOC: vfc::alloc_counter::CountingAllocator = vfc::alloc_counter::CountingAllocator;

mod common;

mod avoid;
mod bounds;
mod codes;
mod degenerate;
mod docs;
mod dsl_load;
mod dsl_proptest;
mod empty_regions;
mod examples;
mod expressions;
mod fixture_geometry;
mod fixture_more;
mod fixtures;
mod geometry;
mod hierarchy;
mod infeasible;
mod joint_bounds;
mod kkt_proptest;
mod known_answer;
mod malformed;
mod mounts;
mod one_diagnostic;
mod overshoots;
mod planar_arm;
mod priority;
mod self_collision;
mod shapes;
mod state;
mod urdf;
