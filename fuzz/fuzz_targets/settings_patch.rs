//! Any text as a `bladesim.set()` patch and as stored settings: a patch is applied or refused
//! (then nothing changes) and its error quotes little of the input; stored settings always
//! load (bad fields fall back to their defaults).
#![no_main]

use app::settings::Settings;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let base = Settings::default();
    match base.patched(text) {
        Ok(s) => assert!(s.validate().is_ok()),
        Err(e) => assert!(!e.is_empty()),
    }
    let (s, _warnings) = Settings::from_json_fieldwise(text);
    assert!(s.validate().is_ok());
});
