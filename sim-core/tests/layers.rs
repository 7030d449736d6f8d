//! The crate's layers point one way (lib.rs): each module imports only modules below it, the
//! LTI toolkit nothing, and the physical models (blade, actuator, aero, power) not each other.
//! Read from the source: every `crate::<module>` path outside tests and comments.

use std::path::Path;

#[path = "../../tests/crate_imports.rs"]
mod crate_imports;
use crate_imports::imports;

/// Bottom to top.
const ORDER: [&str; 11] = [
    "validate",
    "lti",
    "blade",
    "actuator",
    "aero",
    "power",
    "plant",
    "synthesis",
    "sim",
    "scenario",
    "figures",
];
/// Models on one floor: none imports another.
const PEERS: [&str; 4] = ["blade", "actuator", "aero", "power"];

fn rank(m: &str) -> Option<usize> {
    ORDER.iter().position(|o| *o == m)
}

fn visit(dir: &Path, found: &mut Vec<(String, String)>, root: &Path) {
    for entry in std::fs::read_dir(dir).expect("read src") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            if path.file_name().is_some_and(|n| n != "bin") {
                visit(&path, found, root);
            }
            continue;
        }
        if path.extension().is_none_or(|e| e != "rs") {
            continue;
        }
        let rel = path.strip_prefix(root).expect("under src");
        let top = rel
            .components()
            .next()
            .and_then(|c| c.as_os_str().to_str())
            .unwrap_or("")
            .trim_end_matches(".rs")
            .to_owned();
        let Some(r) = rank(&top) else {
            continue;
        };
        let text = std::fs::read_to_string(&path).expect("read file");
        for m in imports(&text) {
            let Some(rm) = rank(&m) else {
                continue;
            };
            let peer = PEERS.contains(&top.as_str()) && PEERS.contains(&m.as_str());
            if m != top && (rm >= r || peer) {
                found.push((rel.display().to_string(), m));
            }
        }
    }
}

#[test]
fn every_module_imports_only_modules_below_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut wrong = Vec::new();
    visit(&root, &mut wrong, &root);
    wrong.sort();
    wrong.dedup();
    assert!(wrong.is_empty(), "imports against the layers: {wrong:?}");
    // The check sees imports at all (a scan that finds nothing would pass trivially).
    let plant = std::fs::read_to_string(root.join("plant/model.rs")).expect("plant");
    assert!(imports(&plant).iter().any(|m| m == "blade"));
}
