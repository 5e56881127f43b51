//! Windows that show a run another thread steps (Gymnasium's `render_mode="human"`): the window's
//! drawing code over a paused [`Session`] that the stepping thread replaces. winit allows one
//! event loop per process, so every watch window of a process lives on one thread of its own,
//! started by the first (X11 and Wayland allow an event loop off the main thread).

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock, PoisonError, mpsc};

use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop, EventLoopProxy};
use winit::window::{Window, WindowId};

use super::Opening;
use super::window::{Running, WindowError, loop_problem, surface_of};
use crate::render::Gpu;
use crate::sim::{Row, Session, Sim};

/// What the window's next frame takes: a session to show in place of the last (a new
/// episode), and where the run shown has gone since (its simulation now, the rows since).
#[derive(Default)]
struct Pending {
    session: Option<Session>,
    run: Option<(Sim, Vec<Row>)>,
}

/// What a watch window and the thread that feeds it share.
#[derive(Default)]
struct Shared {
    /// What the next frame shows.
    latest: Mutex<Pending>,
    /// The window is up: false before it opens, after it was closed, or if it failed.
    open: AtomicBool,
    /// Why it could not open, once it tried.
    failure: Mutex<Option<String>>,
    /// Frames drawn of a session sent since the last one.
    frames: AtomicU64,
}

/// What the feeding threads ask of the window thread.
enum Request {
    Open {
        id: u64,
        size: [u32; 2],
        scene_only: bool,
        session: Box<Session>,
        shared: Arc<Shared>,
    },
    Show(u64),
    Close(u64),
}

/// A window on a run that another thread steps; closed when dropped.
pub struct Watch {
    id: u64,
    proxy: EventLoopProxy<Request>,
    shared: Arc<Shared>,
}

/// The window thread's event loop, started once per process, or why it could not start.
static LOOP: OnceLock<Result<EventLoopProxy<Request>, String>> = OnceLock::new();
static NEXT_ID: AtomicU64 = AtomicU64::new(0);

/// Starts the window thread (once), and returns where to send it requests.
fn event_loop() -> Result<EventLoopProxy<Request>, WindowError> {
    let started = LOOP.get_or_init(|| {
        let (tx, rx) = mpsc::channel();
        let spawned = std::thread::Builder::new()
            .name("skidpad-watch".into())
            .spawn(move || {
                let built = build_event_loop();
                match built {
                    Ok(event_loop) => {
                        let _ = tx.send(Ok(event_loop.create_proxy()));
                        let mut app = WatchApp::default();
                        if let Err(e) = event_loop.run_app(&mut app) {
                            log::error!("the watch windows' event loop stopped: {e}");
                        }
                    }
                    Err(e) => {
                        let _ = tx.send(Err(e));
                    }
                }
            });
        match spawned {
            Ok(_) => rx
                .recv()
                .unwrap_or_else(|_| Err("the window thread stopped at its start".into())),
            Err(e) => Err(format!("cannot start the window thread: {e}")),
        }
    });
    started.clone().map_err(WindowError::Unavailable)
}

#[cfg(all(unix, not(target_vendor = "apple")))]
fn build_event_loop() -> Result<EventLoop<Request>, String> {
    use winit::platform::wayland::EventLoopBuilderExtWayland;
    use winit::platform::x11::EventLoopBuilderExtX11;
    let mut builder = EventLoop::<Request>::with_user_event();
    EventLoopBuilderExtX11::with_any_thread(&mut builder, true);
    EventLoopBuilderExtWayland::with_any_thread(&mut builder, true);
    builder.build().map_err(|e| match loop_problem(&e) {
        WindowError::NoDisplay(reason) => format!("cannot open a window: {reason}"),
        other => other.to_string(),
    })
}

#[cfg(not(all(unix, not(target_vendor = "apple"))))]
fn build_event_loop() -> Result<EventLoop<Request>, String> {
    Err("a window beside the thread that steps needs X11 or Wayland (Linux)".into())
}

impl Watch {
    /// Opens a window of `size` pixels on `session`, titled after its scenario: the scene alone
    /// where `scene_only`, or with the plots beside it (no controls: the window only shows).
    /// Waits until it is up or failed.
    pub fn open(size: [u32; 2], scene_only: bool, session: Session) -> Result<Self, WindowError> {
        let proxy = event_loop()?;
        let id = NEXT_ID.fetch_add(1, Ordering::Relaxed);
        let shared = Arc::new(Shared::default());
        let request = Request::Open {
            id,
            size,
            scene_only,
            session: Box::new(session),
            shared: shared.clone(),
        };
        proxy
            .send_event(request)
            .map_err(|_| WindowError::Platform("the window thread has stopped".into()))?;
        let watch = Self { id, proxy, shared };
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        while !watch.shared.open.load(Ordering::Acquire) {
            if let Some(why) = lock(&watch.shared.failure).clone() {
                return Err(WindowError::Platform(why));
            }
            if std::time::Instant::now() > deadline {
                return Err(WindowError::Platform(
                    "the window did not open within 60 s".into(),
                ));
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        Ok(watch)
    }

    /// Shows `session` in place of the last one (at the window's next frame): a new run.
    /// Returns false once the window is closed (by its user).
    pub fn show(&self, session: Session) -> bool {
        if !self.is_open() {
            return false;
        }
        *lock(&self.shared.latest) = Pending {
            session: Some(session),
            run: None,
        };
        self.proxy.send_event(Request::Show(self.id)).is_ok()
    }

    /// Shows the run of the last session shown where it is now: `sim`, with the `rows` it
    /// logged since the last call (so a frame copies what is new, not the whole episode).
    /// Returns false once the window is closed.
    pub fn catch_up(&self, sim: Sim, rows: &[Row]) -> bool {
        if !self.is_open() {
            return false;
        }
        let mut pending = lock(&self.shared.latest);
        match &mut pending.run {
            Some((latest, kept)) => {
                *latest = sim;
                kept.extend_from_slice(rows);
            }
            None => pending.run = Some((sim, rows.to_vec())),
        }
        drop(pending);
        self.proxy.send_event(Request::Show(self.id)).is_ok()
    }

    /// Whether the window is still up.
    pub fn is_open(&self) -> bool {
        self.shared.open.load(Ordering::Acquire)
    }

    /// Frames the window has drawn of sessions it was sent (at most one for each).
    pub fn frames(&self) -> u64 {
        self.shared.frames.load(Ordering::Relaxed)
    }
}

impl Drop for Watch {
    fn drop(&mut self) {
        let _ = self.proxy.send_event(Request::Close(self.id));
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// One watch window.
struct Viewer {
    id: u64,
    running: Running,
    shared: Arc<Shared>,
}

impl Viewer {
    fn close(self) {
        self.shared.open.store(false, Ordering::Release);
    }
}

/// The window thread: every watch window of the process.
#[derive(Default)]
struct WatchApp {
    viewers: HashMap<WindowId, Viewer>,
}

impl WatchApp {
    fn open(
        event_loop: &ActiveEventLoop,
        size: [u32; 2],
        scene_only: bool,
        session: Session,
    ) -> Result<Running, WindowError> {
        let attributes = Window::default_attributes()
            .with_title(format!("skidpad · {}", session.scenario.name))
            .with_inner_size(PhysicalSize::new(size[0], size[1]))
            .with_min_inner_size(PhysicalSize::new(160, 120));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| WindowError::Platform(e.to_string()))?,
        );
        let instance = Gpu::instance_for_display(Box::new(event_loop.owned_display_handle()));
        let surface = surface_of(&instance, &window)?;
        let gpu = Gpu::new(instance, Some(&surface))?;
        let opening = Opening {
            scene_only,
            view_only: true,
            ..Opening::new(session)
        };
        Running::new(window, gpu, surface, opening)
    }

    fn viewer(&mut self, id: u64) -> Option<&mut Viewer> {
        self.viewers.values_mut().find(|v| v.id == id)
    }
}

impl ApplicationHandler<Request> for WatchApp {
    fn resumed(&mut self, _event_loop: &ActiveEventLoop) {}

    fn user_event(&mut self, event_loop: &ActiveEventLoop, request: Request) {
        match request {
            Request::Open {
                id,
                size,
                scene_only,
                session,
                shared,
            } => match Self::open(event_loop, size, scene_only, *session) {
                Ok(running) => {
                    running.window.request_redraw();
                    shared.open.store(true, Ordering::Release);
                    let window_id = running.window.id();
                    self.viewers.insert(
                        window_id,
                        Viewer {
                            id,
                            running,
                            shared,
                        },
                    );
                }
                Err(e) => *lock(&shared.failure) = Some(e.to_string()),
            },
            Request::Show(id) => {
                if let Some(v) = self.viewer(id) {
                    v.running.window.request_redraw();
                }
            }
            Request::Close(id) => {
                if let Some(window_id) = self.viewer(id).map(|v| v.running.window.id())
                    && let Some(v) = self.viewers.remove(&window_id)
                {
                    v.close();
                }
            }
        }
    }

    fn window_event(&mut self, _event_loop: &ActiveEventLoop, id: WindowId, event: WindowEvent) {
        let Some(viewer) = self.viewers.get_mut(&id) else {
            return;
        };
        let running = &mut viewer.running;
        let _ = running.egui_winit.on_window_event(&running.window, &event);
        match event {
            WindowEvent::CloseRequested => {
                if let Some(v) = self.viewers.remove(&id) {
                    v.close();
                }
            }
            WindowEvent::Resized(size) => running.resize(size),
            WindowEvent::RedrawRequested => {
                let Pending { session, run } = std::mem::take(&mut *lock(&viewer.shared.latest));
                let fresh = session.is_some() || run.is_some();
                if let Some(session) = session {
                    running.session = session;
                }
                if let Some((sim, rows)) = run {
                    running.session.catch_up(sim, &rows);
                }
                if fresh {
                    viewer.shared.frames.fetch_add(1, Ordering::Relaxed);
                }
                running.redraw();
            }
            _ => {}
        }
    }
}
