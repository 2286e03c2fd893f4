//! A URDF text: read its chain and, when there is one, its pose and Jacobian
//! at zero and at the joints' limits.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vfc::model::Chain;
use vfc::state::Frame;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mut chain) = Chain::from_urdf_str(text, None, None) else {
        return;
    };
    let n = chain.dofs();
    let _ = chain.schema();
    let mut frame = Frame::new(n);
    let upper: Vec<f64> = chain.joints.iter().map(|j| j.upper).collect();
    for q in [vec![0.0; n], upper] {
        chain.update(&q, &[], &mut frame);
    }
});
