//! Error messages that never echo a huge input back (a pasted 1 MB controller, a long URL).

/// Longest quoted piece of user input an error message repeats (characters).
pub const MAX_QUOTE_CHARS: usize = 100;
/// Longest error message returned to JavaScript (characters).
pub const MAX_ERROR_CHARS: usize = 600;

/// `message` with every quoted piece (between backticks, double or single quotes) longer
/// than [`MAX_QUOTE_CHARS`] cut to its start, and the whole cut to [`MAX_ERROR_CHARS`]: an
/// error never echoes a 1 MB input back.
pub fn elide_input(message: &str) -> String {
    let chars: Vec<char> = message.chars().collect();
    let mut out = String::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let close = matches!(c, '`' | '"' | '\'')
            .then(|| chars[i + 1..].iter().position(|&d| d == c))
            .flatten();
        match close {
            Some(len) if len > MAX_QUOTE_CHARS => {
                out.push(c);
                out.extend(&chars[i + 1..i + 1 + MAX_QUOTE_CHARS]);
                out.push_str(&format!("... ({len} characters)"));
                out.push(c);
                i += len + 2;
            }
            _ => {
                out.push(c);
                i += 1;
            }
        }
    }
    let n = out.chars().count();
    if n > MAX_ERROR_CHARS {
        let mut cut: String = out.chars().take(MAX_ERROR_CHARS).collect();
        cut.push_str(&format!(
            "... ({} characters left out)",
            n - MAX_ERROR_CHARS
        ));
        cut
    } else {
        out
    }
}
