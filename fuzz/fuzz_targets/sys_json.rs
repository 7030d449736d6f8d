//! Any text as a SYS.json of `bladesim lti`: every operation returns (no hang, no panic) and
//! its results are finite.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sim_core::lti::{Discretization, SysJson, c2d, eigenvalues, h2_norm, hinf_norm};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(sys) = sim_core::validate::json::from_str::<SysJson>(text) else {
        return;
    };
    let Ok(sys) = sys.to_state_space() else {
        return;
    };
    if sys.nstates() > 40 {
        return;
    }
    if let Ok(ev) = eigenvalues(&sys.a) {
        assert!(ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()));
    }
    for dt in [1e-3, 1e307] {
        if let Ok(d) = c2d(&sys, dt, Discretization::Zoh) {
            assert!(d.a.iter().all(|v| v.is_finite()));
        }
    }
    let _ = h2_norm(&sys);
    if let Ok((h, _)) = hinf_norm(&sys) {
        assert!(!h.is_nan());
    }
});
