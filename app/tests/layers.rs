//! The app's modules point one way (lib.rs): each imports only modules below it, so there is
//! no import circle. Read from the source: every `crate::<module>` path outside tests and
//! comments; every module of src/ must have its place in the order.

use std::path::Path;

#[path = "../../tests/crate_imports.rs"]
mod crate_imports;
use crate_imports::imports;

/// Bottom to top.
const ORDER: [&str; 18] = [
    "elide",
    "lessons",
    "settings",
    "engine",
    "design_worker",
    "control",
    "robustness",
    "lesson_numbers",
    "model",
    "challenges",
    "sound",
    "platform",
    "export",
    "panels",
    "shared",
    "web_api",
    "app",
    "web",
];

fn rank(m: &str) -> Option<usize> {
    ORDER.iter().position(|o| *o == m)
}

/// (file, module it imports against the order) and the modules missing from the order.
fn scan(dir: &Path, root: &Path, wrong: &mut Vec<(String, String)>, unplaced: &mut Vec<String>) {
    for entry in std::fs::read_dir(dir).expect("read src") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            scan(&path, root, wrong, unplaced);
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
        if top == "lib" || top == "main" {
            continue;
        }
        let Some(r) = rank(&top) else {
            unplaced.push(top);
            continue;
        };
        let text = std::fs::read_to_string(&path).expect("read file");
        for m in imports(&text) {
            if m != top && rank(&m).is_none_or(|rm| rm >= r) {
                wrong.push((rel.display().to_string(), m));
            }
        }
    }
}

#[test]
fn every_app_module_imports_only_modules_below_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let (mut wrong, mut unplaced) = (Vec::new(), Vec::new());
    scan(&root, &root, &mut wrong, &mut unplaced);
    wrong.sort();
    wrong.dedup();
    unplaced.sort();
    unplaced.dedup();
    assert!(
        unplaced.is_empty(),
        "modules without a place in ORDER: {unplaced:?}"
    );
    assert!(
        wrong.is_empty(),
        "imports against the layers (a circle): {wrong:?}"
    );
    // The scan sees imports at all (one that finds nothing would pass trivially).
    let model = std::fs::read_to_string(root.join("model.rs")).expect("model");
    assert!(imports(&model).iter().any(|m| m == "engine"));
}
