//! The one scan behind both crates' layer tests (sim-core/tests/layers.rs,
//! app/tests/layers.rs), included by `#[path]`: which modules a source file imports.

/// The `crate::<module>` names a source text uses (comments and `#[cfg(test)]` blocks cut).
pub fn imports(text: &str) -> Vec<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    let mut out = Vec::new();
    for line in code.lines() {
        let line = line.split("//").next().unwrap_or("");
        let mut rest = line;
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + "crate::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.push(name);
            }
        }
    }
    out
}
