//! A `vfc solve` problem file: parse it and, when it is small, solve it with
//! both backends. Nothing panics; an unsolved problem commands zero.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vfc::optimizer::{BackendKind, ControlOptimizer, problem};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(tableau) = problem::parse(text) else {
        return;
    };
    if tableau.n() + tableau.dims().ns() > 64 {
        return;
    }
    for kind in BackendKind::ALL {
        let mut opt = ControlOptimizer::new(tableau.n(), kind);
        if opt.load(&tableau).is_err() {
            continue;
        }
        let sol = opt.solve();
        if !sol.status.is_optimal() {
            assert!(sol.x.iter().all(|v| *v == 0.0), "hold still: {:?}", sol.status);
        }
    }
});
