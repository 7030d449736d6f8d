//! What differs between native and web: share URLs, saving files, the URL fragment.

/// The URL that restores `fragment` (web: this page; native: the default local web address).
pub fn share_url(fragment: &str) -> String {
    #[cfg(target_arch = "wasm32")]
    {
        if let Some(loc) = web_sys::window().map(|w| w.location()) {
            let base = format!(
                "{}{}{}",
                loc.origin().unwrap_or_default(),
                loc.pathname().unwrap_or_default(),
                loc.search().unwrap_or_default()
            );
            return format!("{base}#{fragment}");
        }
    }
    format!("http://127.0.0.1:8080/#{fragment}")
}

/// Saves a text file (CSV) as [`save_bytes`] does. Returns where it went.
pub fn save_text(name: &str, text: &str) -> Result<String, String> {
    save_bytes(name, text.as_bytes(), "text/csv")
}

/// Directory of the files saved natively (`None`: the current directory).
#[cfg(not(target_arch = "wasm32"))]
static SAVE_DIR: std::sync::Mutex<Option<std::path::PathBuf>> = std::sync::Mutex::new(None);

/// Natively, saves go to `dir` from now on instead of the current directory (the UI tests
/// point it to a temporary directory). No effect on the web, which downloads.
pub fn set_save_dir(dir: std::path::PathBuf) {
    #[cfg(not(target_arch = "wasm32"))]
    if let Ok(mut d) = SAVE_DIR.lock() {
        *d = Some(dir);
    }
    #[cfg(target_arch = "wasm32")]
    let _ = dir;
}

/// Saves a binary file (`mime`: its type, for the web download): native writes `name` in the
/// current directory (or the one of [`set_save_dir`]), the web downloads it. Returns where it
/// went.
pub fn save_bytes(name: &str, bytes: &[u8], mime: &str) -> Result<String, String> {
    #[cfg(target_arch = "wasm32")]
    {
        download_bytes(name, bytes, mime)?;
        Ok(format!("download {name}"))
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        let _ = mime;
        let dir = match SAVE_DIR.lock().ok().and_then(|d| d.clone()) {
            Some(d) => d,
            None => std::env::current_dir().map_err(|e| e.to_string())?,
        };
        let path = dir.join(name);
        std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(path.display().to_string())
    }
}

/// The URL fragment the page was opened with (web), if any.
pub fn initial_fragment() -> Option<String> {
    #[cfg(target_arch = "wasm32")]
    {
        let hash = web_sys::window()?.location().hash().ok()?;
        let hash = hash.trim_start_matches('#');
        if !hash.is_empty() {
            return Some(hash.to_owned());
        }
    }
    None
}

/// Keeps the page's URL fragment equal to the settings (web only; no-op natively).
pub fn set_fragment(fragment: &str) {
    #[cfg(target_arch = "wasm32")]
    {
        if let Some(w) = web_sys::window()
            && let Ok(h) = w.history()
        {
            let _ = h.replace_state_with_url(
                &wasm_bindgen::JsValue::NULL,
                "",
                Some(&format!("#{fragment}")),
            );
        }
    }
    let _ = fragment;
}

#[cfg(target_arch = "wasm32")]
/// Offers `bytes` (of type `mime`) as a file download named `name`.
fn download_bytes(name: &str, bytes: &[u8], mime: &str) -> Result<(), String> {
    use wasm_bindgen::{JsCast, JsValue};
    let err = |e: JsValue| format!("{e:?}");
    let window = web_sys::window().ok_or("no window")?;
    let document = window.document().ok_or("no document")?;
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes));
    let opts = web_sys::BlobPropertyBag::new();
    opts.set_type(mime);
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &opts).map_err(err)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(err)?;
    let a: web_sys::HtmlAnchorElement = document
        .create_element("a")
        .map_err(err)?
        .dyn_into()
        .map_err(|_| "not an anchor")?;
    a.set_href(&url);
    a.set_download(name);
    a.click();
    web_sys::Url::revoke_object_url(&url).map_err(err)?;
    Ok(())
}
