//! The page's address: what it asks for, and the link that shares a scenario.
//!
//! - `?scenario=NAME&set=KEY=VALUE&set=…` opens a built-in with `key=value` edits, as
//!   `skidpad open NAME --set KEY=VALUE` does;
//! - `#toml=…` carries a whole scenario: its TOML text, deflated and in URL-safe base64;
//! - `&t=SECONDS` runs the scenario to that time at once, pauses, and writes the run's summary
//!   into `<pre id="skidpad-summary">` (for tests).

use base64::Engine;
use base64::engine::general_purpose::URL_SAFE_NO_PAD;
use skidpad::ui::Shared;

/// What the address asks for.
#[derive(Debug, Default)]
pub struct Request {
    /// `?scenario=`: a built-in's name.
    pub scenario: Option<String>,
    /// Every `&set=`, in order.
    pub sets: Vec<String>,
    /// `&t=`: run to this time [s] and write the summary.
    pub t: Option<f64>,
    /// `#toml=`: a whole scenario's text.
    pub toml: Option<String>,
    /// What could not be read (a `t` that is no time, a `#toml` that Share did not write): the
    /// page says so, and opens without it.
    pub problem: Option<String>,
}

/// The longest a `#toml=` may inflate to: far more than any scenario, far less than a page's
/// memory.
const MAX_TOML: usize = 1 << 20;

impl Request {
    /// Reads the page's address. A value that cannot be read (a `t` that is no time, a `#toml`
    /// that is not what Share writes) is left out, and [`Request::problem`] names it.
    pub fn of_page() -> Result<Self, String> {
        let location = web_sys::window().ok_or("no window")?.location();
        let search = location
            .search()
            .map_err(|_| "cannot read the page's address")?;
        let hash = location
            .hash()
            .map_err(|_| "cannot read the page's address")?;
        let params = web_sys::UrlSearchParams::new_with_str(&search)
            .map_err(|_| format!("the address's query {search} cannot be read"))?;
        let mut problem = None;
        let t = params.get("t").and_then(|text| {
            let t = text
                .parse::<f64>()
                .ok()
                .filter(|t| t.is_finite() && *t >= 0.0);
            if t.is_none() {
                problem = Some(format!(
                    "the address's t={text} is not a time: give seconds ≥ 0, such as t=5"
                ));
            }
            t
        });
        let sets = params
            .get_all("set")
            .iter()
            .filter_map(|v| v.as_string())
            .collect();
        let toml = hash
            .strip_prefix("#toml=")
            .and_then(|packed| unpack(packed).map_err(|e| problem = Some(e)).ok());
        Ok(Self {
            scenario: params.get("scenario"),
            sets,
            t,
            toml,
            problem,
        })
    }
}

/// The address of this page opened on `what`.
pub fn link(what: &Shared) -> Result<String, String> {
    let location = web_sys::window().ok_or("no window")?.location();
    let base = format!(
        "{}{}",
        location
            .origin()
            .map_err(|_| "cannot read the page's address")?,
        location
            .pathname()
            .map_err(|_| "cannot read the page's address")?
    );
    Ok(match what {
        Shared::Builtin { name, sets } => {
            let params = web_sys::UrlSearchParams::new().map_err(|_| "no URLSearchParams")?;
            params.append("scenario", name);
            for set in sets {
                params.append("set", set);
            }
            format!("{base}?{}", String::from(params.to_string()))
        }
        Shared::Toml(text) => format!("{base}#toml={}", pack(text)),
    })
}

/// A scenario's text, deflated and in URL-safe base64.
fn pack(text: &str) -> String {
    URL_SAFE_NO_PAD.encode(miniz_oxide::deflate::compress_to_vec(text.as_bytes(), 9))
}

/// The text that [`pack`] made.
fn unpack(packed: &str) -> Result<String, String> {
    let bad = |why: &str| format!("the address's #toml= {why}: make the link with Share");
    let bytes = URL_SAFE_NO_PAD
        .decode(packed.trim_end_matches('='))
        .map_err(|_| bad("is not URL-safe base64"))?;
    let text = miniz_oxide::inflate::decompress_to_vec_with_limit(&bytes, MAX_TOML)
        .map_err(|_| bad("is not a deflated scenario"))?;
    String::from_utf8(text).map_err(|_| bad("is not UTF-8 text"))
}
