//! Any text as a scenario file: parsed and validated without panicking; a valid one builds
//! its engine configuration or says why not.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sim_core::scenario::Scenario;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(sc) = Scenario::from_json_str(text)
    {
        let _ = sc.sim_config();
    }
});
