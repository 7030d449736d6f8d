//! A transfer function written as MATLAB or python-control write it: `tf([-1.8e5 0], [1 264
//! 35530])`, `tf([-1.8e5, 0], [1, 264, 35530])`, `control.tf(num, den, dt)`, `tf(num, den,
//! dt=0.0005)`. Hand-written: no crate reads this small grammar.

use super::spec::TransferFunctionJson;

/// Parses a `tf(num, den[, dt])` call; `None` when `text` is not one (then it is read as
/// JSON), `Some(Err)` naming what is wrong when it is one but malformed.
pub fn parse_tf_call(text: &str) -> Option<Result<TransferFunctionJson, String>> {
    let t = text.trim().trim_end_matches(';').trim();
    let t = ["control.", "ct.", "ctl.", "ctrl."]
        .iter()
        .find_map(|p| t.strip_prefix(p))
        .unwrap_or(t);
    let body = t.strip_prefix("tf")?.trim_start().strip_prefix('(')?;
    Some(parse_body(body))
}

fn parse_body(body: &str) -> Result<TransferFunctionJson, String> {
    let err = |what: &str| format!("tf(num, den[, dt]): {what}");
    let inner = body
        .trim_end()
        .strip_suffix(')')
        .ok_or_else(|| err("missing the closing ')'"))?;
    let mut lists = Vec::new();
    let mut rest = inner.trim();
    while let Some(after) = rest.strip_prefix('[') {
        let end = after
            .find(']')
            .ok_or_else(|| err("a '[' without its ']'"))?;
        lists.push(numbers(&after[..end]).map_err(|e| err(&e))?);
        rest = after[end + 1..].trim_start();
        rest = rest.strip_prefix(',').unwrap_or(rest).trim_start();
    }
    let [num, den] = <[Vec<f64>; 2]>::try_from(lists).map_err(|l| {
        err(&format!(
            "{} coefficient lists, expected 2 ([num], [den])",
            l.len()
        ))
    })?;
    let dt_text = rest
        .strip_prefix("dt")
        .map_or(rest, |r| r.trim_start().strip_prefix('=').unwrap_or(r));
    let dt = match dt_text.trim() {
        "" | "0" | "None" => None,
        d => Some(
            d.parse::<f64>()
                .map_err(|_| err(&format!("sample time '{d}' is not a number")))?,
        ),
    };
    Ok(TransferFunctionJson { num, den, dt })
}

/// Numbers separated by commas and/or spaces (MATLAB allows both).
fn numbers(list: &str) -> Result<Vec<f64>, String> {
    list.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<f64>()
                .map_err(|_| format!("coefficient '{s}' is not a number"))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tf(num: &[f64], den: &[f64], dt: Option<f64>) -> TransferFunctionJson {
        TransferFunctionJson {
            num: num.to_vec(),
            den: den.to_vec(),
            dt,
        }
    }

    #[test]
    fn matlab_and_python_control_forms_read_the_same() {
        let want = tf(&[-1.8e5, 0.0], &[1.0, 264.0, 35530.0], None);
        for text in [
            "tf([-1.8e5 0], [1 264 35530])",
            "tf([-1.8e5, 0], [1, 264, 35530])",
            "  control.tf([-1.8e5, 0],[1, 264, 35530]);",
            "ct.tf([-180000 0] , [1  264  35530])",
        ] {
            assert_eq!(parse_tf_call(text), Some(Ok(want.clone())), "{text}");
        }
        assert_eq!(
            parse_tf_call("tf([1], [1 -0.5], 0.0005)"),
            Some(Ok(tf(&[1.0], &[1.0, -0.5], Some(0.0005))))
        );
        assert_eq!(
            parse_tf_call("tf([1], [1, -0.5], dt=0.0005)"),
            Some(Ok(tf(&[1.0], &[1.0, -0.5], Some(0.0005))))
        );
    }

    #[test]
    fn json_is_not_a_call_and_a_bad_call_says_why() {
        assert_eq!(parse_tf_call(r#"{"num": [1], "den": [1, 2]}"#), None);
        let e = parse_tf_call("tf([1 x], [1 2])")
            .and_then(Result::err)
            .unwrap_or_default();
        assert!(e.contains("'x'"), "{e}");
        let e = parse_tf_call("tf([1], [1 2]")
            .and_then(Result::err)
            .unwrap_or_default();
        assert!(e.contains("')'"), "{e}");
        let e = parse_tf_call("tf([1])")
            .and_then(Result::err)
            .unwrap_or_default();
        assert!(e.contains("1 coefficient lists"), "{e}");
    }
}
