//! skidpad in the browser (docs/web.md): the library's window on the page's canvas, with the
//! scenario taken from the page's address. Nothing here simulates or draws: the scenario, the
//! session, the plant, the controllers and the window are the library's. This crate holds only
//! what a page does differently: reading its address ([`address`]), downloads, the file picker
//! and the clipboard ([`page`]), and the numbers it writes for tests.
#![cfg(target_arch = "wasm32")]

mod address;
mod page;

use skidpad::app::Opening;
use skidpad::scenario::{self, Scenario};
use skidpad::sim::Session;
use wasm_bindgen::prelude::*;
use winit::platform::web::WindowAttributesExtWebSys;

/// The scenario the page opens when its address names none, or names one that cannot load.
const DEFAULT: &str = "ellipse_ice";

/// The page's entry point, called by the JS glue once the module has loaded.
#[wasm_bindgen(start)]
pub fn start() {
    page::install_panic_hook();
    page::install_logger();
    if let Err(e) = open() {
        page::show_error(&e);
    }
}

fn open() -> Result<(), String> {
    let asked = address::Request::of_page()?;
    if let Some(problem) = &asked.problem {
        page::show_error(problem);
    }
    let (scenario, origin, message) = match load(&asked) {
        Ok((scenario, origin)) => (
            scenario,
            origin,
            asked.problem.as_ref().map(|_| {
                "part of the link was refused (the reason is above the window)".to_string()
            }),
        ),
        Err(e) => {
            // Never a blank page: the default scenario, with the reason shown.
            page::show_error(&e);
            let fallback = scenario::load(DEFAULT, &[]).map_err(|e| e.to_string())?;
            let message = format!(
                "opened {DEFAULT}: the link's scenario was refused (the reason is above the window)"
            );
            (
                fallback,
                Some((DEFAULT.to_string(), Vec::new())),
                Some(message),
            )
        }
    };
    let mut session = Session::new(scenario.clone());
    match asked.t {
        // The numbers a test reads: the run to `t` as `skidpad run --duration t` makes it, then
        // the window paused at `t`.
        Some(t) => {
            match scenario.with_overrides(&[format!("duration={t}")]) {
                Ok(to_t) => {
                    let summary = serde_json::Value::Object(skidpad::sim::run_summary(&to_t));
                    page::write_summary(&summary.to_string());
                }
                Err(e) => page::show_error(&format!("the address's t={t}: {e}")),
            }
            session.run_until(t);
        }
        None => session.set_playing(true),
    }
    let mut opening = Opening::new(session);
    opening.host = Box::new(page::PageHost::new()?);
    opening.message = message;
    opening.origin = origin;
    let attributes = winit::window::Window::default_attributes()
        .with_title("skidpad")
        .with_canvas(Some(page::canvas()?))
        .with_prevent_default(true);
    skidpad::app::open_in_page(opening, attributes, Box::new(|e| page::show_error(&e)))
        .map_err(|e| e.to_string())
}

/// The scenario the address asks for, and what Share starts from (a built-in and its edits).
type Loaded = (Scenario, Option<(String, Vec<String>)>);

/// Loads what the address names: a whole scenario (`#toml=`), or a built-in with its edits.
/// The error is the CLI's message, naming the key and the allowed values.
fn load(asked: &address::Request) -> Result<Loaded, String> {
    match &asked.toml {
        Some(text) => {
            let scenario = scenario::from_file_text("the link's scenario", text)
                .and_then(|s| s.with_overrides(&asked.sets))
                .map_err(|e| e.to_string())?;
            Ok((scenario, None))
        }
        None => {
            let name = asked.scenario.as_deref().unwrap_or(DEFAULT);
            let source = format!("{}{name}", scenario::BUILTIN_PREFIX);
            let scenario = scenario::load(&source, &asked.sets).map_err(|e| e.to_string())?;
            Ok((scenario, Some((name.to_string(), asked.sets.clone()))))
        }
    }
}
