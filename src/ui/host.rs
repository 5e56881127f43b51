//! What the window's host does differently on the desktop and in a browser: where saved files go,
//! where opened ones come from, and the link that shares a scenario. The desktop's host is
//! [`Disk`]; the web build (web/) brings its own, with downloads, a file picker and the page's
//! address.

/// The host of the window.
pub trait Host {
    /// Saves `bytes` as the file `name` (a path on the desktop, a download in a browser) and
    /// says where it went, for the status line.
    fn save(&self, name: &str, bytes: Vec<u8>) -> Result<String, String>;

    /// Whether the host takes screenshots itself (a browser, from its canvas) rather than the
    /// window reading the frame back from the GPU and saving it through [`Host::save`].
    fn takes_screenshots(&self) -> bool {
        false
    }

    /// Where [`Host::takes_screenshots`], saves the frame just drawn as `name` and says where.
    fn screenshot(&self, name: &str) -> Result<String, String> {
        Err(format!(
            "cannot save the screenshot {name}: this host has no canvas"
        ))
    }

    /// Called once a frame has been drawn (a page marks its first one for the tests).
    fn frame_drawn(&self) {}

    /// Whether the window is a page: it then offers "Open…" (a file picker, or a file dropped
    /// on the page) and "Share" (a link to the page on the scenario).
    fn is_page(&self) -> bool {
        false
    }

    /// Opens the host's file picker; the file arrives later through [`Host::take_opened`].
    fn pick_file(&self) {}

    /// A file the user opened (picked or dropped): its name and text.
    fn take_opened(&self) -> Option<(String, String)> {
        None
    }

    /// Whether the host has something for the window's next frame (a file that arrived), so
    /// that a paused window draws one.
    fn wants_frame(&self) -> bool {
        false
    }

    /// The address of the page opened on `what`, where the window is a page; it is also put on
    /// the clipboard. `None` on the desktop.
    fn share(&self, _what: &Shared) -> Option<String> {
        None
    }
}

/// The desktop's host: files are written to the path given, relative to the working folder.
#[derive(Debug, Default, Clone, Copy)]
pub struct Disk;

impl Host for Disk {
    fn save(&self, name: &str, bytes: Vec<u8>) -> Result<String, String> {
        std::fs::write(name, bytes)
            .map(|()| name.to_string())
            .map_err(|e| format!("cannot save {name}: {e}"))
    }
}

/// What a share link opens.
#[derive(Debug, Clone, PartialEq)]
pub enum Shared {
    /// A built-in scenario with `key=value` edits (`?scenario=NAME&set=KEY=VALUE&…`).
    Builtin {
        /// The built-in's name.
        name: String,
        /// Its edits, in order.
        sets: Vec<String>,
    },
    /// A whole scenario as TOML (`#toml=…`, compressed).
    Toml(String),
}
