//! The command line's integration tests, in one binary, and the library tests
//! that need the benchmark's problem generators.

#[global_allocator]
static ALLOC: vfc::alloc_counter::CountingAllocator = vfc::alloc_counter::CountingAllocator;

// The library's test helpers (tableaux, the KKT check, the 7-joint test arm).
#[path = "../../../tests/it/common/mod.rs"]
mod common;

mod cli;

/// The workspace's top folder, where `fixtures/`, `examples/` and `docs/` are.
pub const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

mod allocation;
mod cli_solve;
mod dense_options;
mod dsl_corpus;
mod run_cli;
