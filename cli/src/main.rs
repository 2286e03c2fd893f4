//! The `vfc` command. It installs the counting allocator, whose per-thread count
//! `vfc bench` reports as allocations per cycle, and hands over to [`vfc_cli::main`].

#[global_allocator]
static ALLOCATOR: vfc::alloc_counter::CountingAllocator = vfc::alloc_counter::CountingAllocator;

fn main() -> std::process::ExitCode {
    vfc_cli::main()
}
