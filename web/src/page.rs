//! What the page does for the window: downloads for saved files, a file picker and drops for
//! opened ones, the clipboard for share links, the canvas, the clock, and the elements a test
//! reads (`skidpad-summary`, `skidpad-error`, `skidpad-share`, `skidpad-first-frame`).

use std::cell::{Cell, RefCell};
use std::collections::VecDeque;
use std::rc::Rc;

use skidpad::ui::{Host, Shared};
use wasm_bindgen::JsCast;
use wasm_bindgen::prelude::*;

/// The page's document.
fn document() -> Result<web_sys::Document, String> {
    web_sys::window()
        .and_then(|w| w.document())
        .ok_or_else(|| "this page has no document".to_string())
}

/// Milliseconds since the page loaded.
pub fn now() -> f64 {
    web_sys::window()
        .and_then(|w| w.performance())
        .map_or(0.0, |p| p.now())
}

/// The canvas the window draws on (`<canvas id="skidpad-canvas">` in index.html).
pub fn canvas() -> Result<web_sys::HtmlCanvasElement, String> {
    document()?
        .get_element_by_id("skidpad-canvas")
        .and_then(|e| e.dyn_into().ok())
        .ok_or_else(|| "index.html has no <canvas id=\"skidpad-canvas\">".to_string())
}

/// Sets the text of the element `id`, where the page has one.
fn set_text(id: &str, text: &str) {
    if let Some(e) = document().ok().and_then(|d| d.get_element_by_id(id)) {
        e.set_text_content(Some(text));
    }
}

/// Writes the run's summary (the fields of `skidpad run --json`) for tests to read.
pub fn write_summary(json: &str) {
    set_text("skidpad-summary", json);
}

/// Shows an error on the page, above the canvas, and in the console.
pub fn show_error(text: &str) {
    web_sys::console::error_1(&text.into());
    set_text("skidpad-error", text);
}

/// A Rust panic (a bug) shows on the page, not only in the console.
pub fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        show_error(&format!("skidpad stopped: {info}"))
    }));
}

/// `log` to the browser's console: skidpad's info and everyone's warnings.
pub fn install_logger() {
    struct Console;
    impl log::Log for Console {
        fn enabled(&self, m: &log::Metadata) -> bool {
            m.level() <= log::Level::Warn
                || (m.level() <= log::Level::Info && m.target().starts_with("skidpad"))
        }
        fn log(&self, record: &log::Record) {
            if self.enabled(record.metadata()) {
                let text = format!("{}: {}", record.target(), record.args());
                match record.level() {
                    log::Level::Error => web_sys::console::error_1(&text.into()),
                    log::Level::Warn => web_sys::console::warn_1(&text.into()),
                    _ => web_sys::console::log_1(&text.into()),
                }
            }
        }
        fn flush(&self) {}
    }
    static CONSOLE: Console = Console;
    if log::set_logger(&CONSOLE).is_ok() {
        log::set_max_level(log::LevelFilter::Info);
    }
}

/// Offers `bytes` as a download named `name`.
fn download(name: &str, bytes: &[u8], mime: &str) -> Result<(), String> {
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes));
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime);
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options)
        .map_err(|_| format!("cannot make the download {name}"))?;
    download_blob(name, &blob)
}

fn download_blob(name: &str, blob: &web_sys::Blob) -> Result<(), String> {
    let fail = |_| format!("cannot offer the download {name}");
    let url = web_sys::Url::create_object_url_with_blob(blob).map_err(fail)?;
    let document = document()?;
    let a: web_sys::HtmlAnchorElement = document
        .create_element("a")
        .map_err(fail)?
        .dyn_into()
        .map_err(|_| format!("cannot offer the download {name}"))?;
    a.set_href(&url);
    a.set_download(name);
    a.click();
    web_sys::Url::revoke_object_url(&url).map_err(fail)?;
    Ok(())
}

/// The MIME type of a file the window saves, by its extension.
fn mime_of(name: &str) -> &'static str {
    match name.rsplit('.').next() {
        Some("toml") => "application/toml",
        Some("csv") => "text/csv",
        Some("png") => "image/png",
        _ => "application/octet-stream",
    }
}

/// Files the user opened, waiting for the window's next frame.
type Inbox = Rc<RefCell<VecDeque<(String, String)>>>;

/// Reads `file` as text into `inbox`.
fn read_into(inbox: &Inbox, file: web_sys::File) {
    let inbox = inbox.clone();
    wasm_bindgen_futures::spawn_local(async move {
        let name = file.name();
        match wasm_bindgen_futures::JsFuture::from(file.text()).await {
            Ok(text) => {
                let text = text.as_string().unwrap_or_default();
                inbox.borrow_mut().push_back((name, text));
            }
            Err(_) => show_error(&format!("cannot read the file {name}")),
        }
    });
}

/// The page as the window's host.
pub struct PageHost {
    inbox: Inbox,
    /// The hidden `<input type="file">` behind "Open…".
    picker: web_sys::HtmlInputElement,
    first_frame: Cell<bool>,
}

impl PageHost {
    /// Sets up the file picker and the drop target (the whole page).
    pub fn new() -> Result<Self, String> {
        let document = document()?;
        let inbox: Inbox = Rc::default();
        let picker: web_sys::HtmlInputElement = document
            .create_element("input")
            .ok()
            .and_then(|e| e.dyn_into().ok())
            .ok_or("cannot make a file picker")?;
        picker.set_type("file");
        picker.set_accept(".toml");
        let (from_picker, input) = (inbox.clone(), picker.clone());
        let on_change = Closure::<dyn FnMut()>::new(move || {
            if let Some(file) = input.files().and_then(|f| f.get(0)) {
                read_into(&from_picker, file);
            }
            input.set_value("");
        });
        picker.set_onchange(Some(on_change.as_ref().unchecked_ref()));
        on_change.forget();
        let on_dragover = Closure::<dyn FnMut(web_sys::DragEvent)>::new(|e: web_sys::DragEvent| {
            e.prevent_default();
        });
        let from_drop = inbox.clone();
        let on_drop =
            Closure::<dyn FnMut(web_sys::DragEvent)>::new(move |e: web_sys::DragEvent| {
                e.prevent_default();
                if let Some(file) = e
                    .data_transfer()
                    .and_then(|d| d.files())
                    .and_then(|f| f.get(0))
                {
                    read_into(&from_drop, file);
                }
            });
        let listen = |kind: &str, f: &JsValue| {
            document
                .add_event_listener_with_callback(kind, f.unchecked_ref())
                .map_err(|_| format!("cannot listen for {kind}"))
        };
        listen("dragover", on_dragover.as_ref())?;
        listen("drop", on_drop.as_ref())?;
        on_dragover.forget();
        on_drop.forget();
        Ok(Self {
            inbox,
            picker,
            first_frame: Cell::new(true),
        })
    }
}

impl Host for PageHost {
    fn save(&self, name: &str, bytes: Vec<u8>) -> Result<String, String> {
        download(name, &bytes, mime_of(name))?;
        Ok(format!("{name} (a download)"))
    }

    fn takes_screenshots(&self) -> bool {
        true
    }

    fn screenshot(&self, name: &str) -> Result<String, String> {
        let canvas = canvas()?;
        let name_later = name.to_string();
        let done = Closure::once_into_js(move |blob: Option<web_sys::Blob>| match blob {
            Some(blob) => {
                if let Err(e) = download_blob(&name_later, &blob) {
                    show_error(&e);
                }
            }
            None => show_error(&format!("the canvas gave no picture for {name_later}")),
        });
        canvas
            .to_blob(done.unchecked_ref())
            .map_err(|_| format!("cannot save the screenshot {name}: the canvas refused"))?;
        Ok(format!("{name} (a download)"))
    }

    fn frame_drawn(&self) {
        if self.first_frame.replace(false) {
            set_text("skidpad-first-frame", &format!("{:.0}", now()));
        }
    }

    fn is_page(&self) -> bool {
        true
    }

    fn pick_file(&self) {
        self.picker.click();
    }

    fn take_opened(&self) -> Option<(String, String)> {
        self.inbox.borrow_mut().pop_front()
    }

    fn wants_frame(&self) -> bool {
        !self.inbox.borrow().is_empty()
    }

    fn share(&self, what: &Shared) -> Option<String> {
        let link = match super::address::link(what) {
            Ok(link) => link,
            Err(e) => {
                show_error(&e);
                return None;
            }
        };
        if let Some(window) = web_sys::window() {
            // The promise fails where the page may not write the clipboard; the link is shown.
            let _ = window.navigator().clipboard().write_text(&link);
        }
        set_text("skidpad-share", &link);
        Some(link)
    }
}
