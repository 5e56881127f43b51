//! The window: winit events, the wgpu surface and the frame loop, on the desktop and in a
//! browser page alike. The simulation runs in fixed steps inside [`Session::advance`], apart
//! from the frame rate.
//!
//! The two differ only in how the window starts: the desktop opens its GPU device at once and
//! runs the event loop until the window closes ([`open`]); a page cannot block, so it opens the
//! device asynchronously and hands the loop to the browser ([`open_in_page`], docs/web.md).

use std::sync::Arc;
use web_time::{Duration, Instant};

use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowAttributes, WindowId};

use super::Composer;
use crate::control::UserLaw;
use crate::render::{DeviceLost, Gpu, GpuError, OffscreenTarget, Renderer};
use crate::scenario::Scenario;
use crate::sim::Session;
use crate::ui::Host;

/// Why the window could not run.
#[derive(Debug, thiserror::Error)]
pub enum WindowError {
    /// No X11 or Wayland display.
    #[error(
        "cannot open a window: {0}. Without a display, use `skidpad run SCENARIO` for a headless \
         run with CSV, or `skidpad shot SCENARIO --at T --out FILE.png` for a screenshot"
    )]
    NoDisplay(String),
    /// No usable GPU adapter or device.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// The windowing system failed.
    #[error("the window system failed: {0}")]
    Platform(String),
    /// A window beside the thread that steps cannot start: no display, a second event loop in
    /// the process, or a platform without X11 or Wayland.
    #[error("{0}")]
    Unavailable(String),
}

/// Why winit's event loop could not start: a second loop in one process (winit allows one), or
/// no display (winit's reason without its source-file location: "neither WAYLAND_DISPLAY nor …
/// is set").
pub(super) fn loop_problem(e: &winit::error::EventLoopError) -> WindowError {
    if matches!(e, winit::error::EventLoopError::RecreationAttempt) {
        return WindowError::Unavailable(
            "winit allows one event loop per process and this process has started one (a \
             window opened before, or a Gymnasium render_mode=\"human\" window): open this one \
             in a new process"
                .into(),
        );
    }
    let text = e.to_string();
    let reason = text.rsplit(": ").next().unwrap_or(&text);
    WindowError::NoDisplay(reason.trim_end_matches('.').to_string())
}

/// Opens the window on `scenario` and runs until it is closed.
///
/// `interrupted` is asked every [`WATCH`] whether a signal asks the window to close. If it says
/// yes, the session is saved (see [`super::rescue`]) and the window closes.
pub fn open(scenario: Scenario, interrupted: &dyn Fn() -> bool) -> Result<Closed, WindowError> {
    open_with(scenario, None, interrupted)
}

/// How often an idle window looks at whether it was interrupted.
pub const WATCH: Duration = Duration::from_millis(100);

/// How the window ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Closed {
    /// The user closed it.
    ByUser,
    /// A signal closed it; what was saved, and where, for the user.
    Interrupted(String),
}

/// Opens the window on `scenario` with the user's own law driving the robot (where given), and
/// runs until it is closed or `interrupted` (as [`open`]).
pub fn open_with(
    scenario: Scenario,
    user: Option<Arc<dyn UserLaw>>,
    interrupted: &dyn Fn() -> bool,
) -> Result<Closed, WindowError> {
    let event_loop = EventLoop::<GpuReady>::with_user_event()
        .build()
        .map_err(|e| loop_problem(&e))?;
    let attributes = Window::default_attributes()
        .with_title(format!("skidpad · {}", scenario.name))
        .with_inner_size(PhysicalSize::new(1600, 900))
        .with_min_inner_size(PhysicalSize::new(320, 240));
    let mut session = Session::with_user_law(scenario, user.clone());
    session.set_playing(true);
    let mut app = App {
        opening: Some(Opening {
            user_plots: user.is_some(),
            ..Opening::new(session)
        }),
        attributes,
        pending: None,
        #[cfg(target_arch = "wasm32")]
        proxy: None,
        running: None,
        error: None,
        interrupted,
        closed: Closed::ByUser,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| WindowError::Platform(e.to_string()))?;
    app.error.map_or(Ok(app.closed), Err)
}

/// What a window opens on: its session and what its host does.
pub struct Opening {
    /// The session it shows, as it is (run to a time, playing or paused).
    pub session: Session,
    /// Where its files go and come from.
    pub host: Box<dyn Host>,
    /// A first status message (such as why the page's address was refused).
    pub message: Option<String>,
    /// The built-in and the `key=value` edits the scenario was opened with, for Share.
    pub origin: Option<(String, Vec<String>)>,
    /// The user's own law drives the robot: pick the plots for it.
    pub(super) user_plots: bool,
    /// Show the scene alone, fitted, without the overlay's panels (a watch window).
    pub(super) scene_only: bool,
    /// Only show the session (a watch window): no controls (see [`crate::ui::UiState`]).
    pub(super) view_only: bool,
}

impl Opening {
    /// The window on `session`, its files on the desktop's file system.
    pub fn new(session: Session) -> Self {
        Self {
            session,
            host: Box::new(crate::ui::Disk),
            message: None,
            origin: None,
            user_plots: false,
            scene_only: false,
            view_only: false,
        }
    }
}

/// Opens the window in a browser page on the canvas that `attributes` name (docs/web.md), and
/// returns at once: the browser runs the event loop. A failure to start is shown on the page
/// by `failed`.
#[cfg(target_arch = "wasm32")]
pub fn open_in_page(
    opening: Opening,
    attributes: WindowAttributes,
    failed: Box<dyn Fn(String)>,
) -> Result<(), WindowError> {
    let event_loop = EventLoop::<GpuReady>::with_user_event()
        .build()
        .map_err(|e| WindowError::Platform(e.to_string()))?;
    let app = App {
        opening: Some(opening),
        attributes,
        pending: None,
        proxy: Some(event_loop.create_proxy()),
        running: None,
        error: None,
        interrupted: &never,
        closed: Closed::ByUser,
    };
    use winit::platform::web::EventLoopExtWebSys;
    event_loop.spawn_app(PageApp { app, failed });
    Ok(())
}

/// A page is never interrupted by a signal.
#[cfg(target_arch = "wasm32")]
fn never() -> bool {
    false
}

/// The page's application: the window's, with its start-up failures shown on the page.
#[cfg(target_arch = "wasm32")]
struct PageApp {
    app: App<'static>,
    failed: Box<dyn Fn(String)>,
}

#[cfg(target_arch = "wasm32")]
impl PageApp {
    fn report(&mut self) {
        if let Some(e) = self.app.error.take() {
            (self.failed)(e.to_string());
        }
    }
}

#[cfg(target_arch = "wasm32")]
impl ApplicationHandler<GpuReady> for PageApp {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        self.app.resumed(event_loop);
        self.report();
    }

    fn user_event(&mut self, event_loop: &ActiveEventLoop, event: GpuReady) {
        self.app.user_event(event_loop, event);
        self.report();
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, id: WindowId, event: WindowEvent) {
        self.app.window_event(event_loop, id, event);
        self.report();
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        self.app.about_to_wait(event_loop);
    }
}

/// The GPU device of a page's window, opened asynchronously, or why not.
struct GpuReady(Result<(Gpu, wgpu::Surface<'static>), WindowError>);

struct App<'a> {
    opening: Option<Opening>,
    attributes: WindowAttributes,
    /// A page's window while its device opens.
    pending: Option<Arc<Window>>,
    /// Where a page's device arrives; `None` on the desktop, which opens it at once.
    #[cfg(target_arch = "wasm32")]
    proxy: Option<winit::event_loop::EventLoopProxy<GpuReady>>,
    running: Option<Running>,
    error: Option<WindowError>,
    interrupted: &'a dyn Fn() -> bool,
    closed: Closed,
}

/// Saves the session of a window that must close now, and says where (or why not).
fn rescued(session: &Session) -> String {
    let dir = std::env::current_dir().unwrap_or_else(|_| std::path::PathBuf::from("."));
    super::rescue::describe(session, &super::rescue::rescue(session, &dir))
}

/// A window's GPU surface, overlay and session, drawn a frame at a time.
pub(super) struct Running {
    pub(super) window: Arc<Window>,
    gpu: Gpu,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    renderer: Renderer,
    pub(super) egui_winit: egui_winit::State,
    builder: Composer,
    pub(super) session: Session,
    last_frame: Instant,
    /// Set by wgpu when the GPU device is lost (driver reset, GPU removed).
    device_lost: DeviceLost,
    /// The scenario the window's title names.
    titled: String,
    /// The scene alone, fitted to the window (see [`Opening`]).
    scene_only: bool,
}

impl App<'_> {
    /// Makes the window and, on the desktop, its device; a page's device comes later, as a
    /// [`GpuReady`] event.
    fn start(&mut self, event_loop: &ActiveEventLoop) -> Result<(), WindowError> {
        let window = Arc::new(
            event_loop
                .create_window(self.attributes.clone())
                .map_err(|e| WindowError::Platform(e.to_string()))?,
        );
        #[cfg(target_arch = "wasm32")]
        if let Some(proxy) = self.proxy.clone() {
            self.pending = Some(window.clone());
            open_device_later(window, proxy);
            return Ok(());
        }
        let instance = Gpu::instance_for_display(Box::new(event_loop.owned_display_handle()));
        let surface = surface_of(&instance, &window)?;
        let gpu = Gpu::new(instance, Some(&surface))?;
        self.finish(window, gpu, surface)
    }

    fn finish(
        &mut self,
        window: Arc<Window>,
        gpu: Gpu,
        surface: wgpu::Surface<'static>,
    ) -> Result<(), WindowError> {
        let Some(opening) = self.opening.take() else {
            return Ok(());
        };
        self.running = Some(Running::new(window, gpu, surface, opening)?);
        Ok(())
    }
}

pub(super) fn surface_of(
    instance: &wgpu::Instance,
    window: &Arc<Window>,
) -> Result<wgpu::Surface<'static>, WindowError> {
    instance
        .create_surface(window.clone())
        .map_err(|e| WindowError::Platform(format!("cannot create a drawing surface: {e}")))
}

/// Opens a page's device without blocking (WebGPU where the browser has it, WebGL2
/// otherwise), and sends it to the event loop.
#[cfg(target_arch = "wasm32")]
fn open_device_later(window: Arc<Window>, proxy: winit::event_loop::EventLoopProxy<GpuReady>) {
    wasm_bindgen_futures::spawn_local(async move {
        let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle();
        descriptor.backends = wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL;
        let instance = wgpu::util::new_instance_with_webgpu_detection(descriptor).await;
        let ready = match surface_of(&instance, &window) {
            Ok(surface) => Gpu::for_page(&surface, instance)
                .await
                .map(|gpu| (gpu, surface))
                .map_err(WindowError::from),
            Err(e) => Err(e),
        };
        let _ = proxy.send_event(GpuReady(ready));
    });
}

impl ApplicationHandler<GpuReady> for App<'_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_some() || self.pending.is_some() || self.opening.is_none() {
            return;
        }
        if let Err(e) = self.start(event_loop) {
            self.error = Some(e);
            event_loop.exit();
        }
    }

    fn user_event(&mut self, event_loop: &ActiveEventLoop, event: GpuReady) {
        let Some(window) = self.pending.take() else {
            return;
        };
        let started = event
            .0
            .and_then(|(gpu, surface)| self.finish(window.clone(), gpu, surface));
        match started {
            Ok(()) => window.request_redraw(),
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(running) = self.running.as_mut() else {
            return;
        };
        let response = running.egui_winit.on_window_event(&running.window, &event);
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => running.resize(size),
            WindowEvent::RedrawRequested => {
                // A lost device cannot draw again: save nothing half-done, say why, exit.
                if let Some(why) = running.device_lost.reason() {
                    self.error = Some(WindowError::Platform(format!(
                        "the GPU device was lost ({why}); {}. Restart skidpad, or use \
                         `skidpad run` headless",
                        rescued(&running.session)
                    )));
                    event_loop.exit();
                } else {
                    running.redraw();
                    if running.builder.ui.quit_request {
                        event_loop.exit();
                    } else if running.builder.ctx.has_requested_repaint() {
                        running.window.request_redraw();
                    }
                }
            }
            _ => {
                if response.repaint {
                    running.window.request_redraw();
                }
            }
        }
    }

    /// Frames are drawn while the simulation runs; paused or finished, the window idles until
    /// an input (or egui) asks for one, waking every [`WATCH`] only to look for a signal.
    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(running) = &self.running else {
            return;
        };
        if (self.interrupted)() {
            self.closed = Closed::Interrupted(rescued(&running.session));
            event_loop.exit();
            return;
        }
        if running.session.playing || running.builder.ui.host.wants_frame() {
            running.window.request_redraw();
        }
        event_loop.set_control_flow(ControlFlow::WaitUntil(Instant::now() + WATCH));
    }
}

/// Prefers a non-sRGB format: egui and the scene write sRGB-encoded colours themselves.
fn pick_format(formats: &[wgpu::TextureFormat]) -> Option<wgpu::TextureFormat> {
    formats
        .iter()
        .copied()
        .find(|f| {
            !f.is_srgb()
                && matches!(
                    f,
                    wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Rgba8Unorm
                )
        })
        .or_else(|| formats.first().copied())
}

impl Running {
    pub(super) fn new(
        window: Arc<Window>,
        gpu: Gpu,
        surface: wgpu::Surface<'static>,
        opening: Opening,
    ) -> Result<Self, WindowError> {
        let caps = surface.get_capabilities(&gpu.adapter);
        let format = pick_format(&caps.formats).ok_or_else(|| {
            WindowError::Platform(format!(
                "the adapter {} cannot draw to this window",
                gpu.adapter_name()
            ))
        })?;
        let size = window.inner_size();
        let usage = if caps.usages.contains(wgpu::TextureUsages::COPY_SRC) {
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC
        } else {
            wgpu::TextureUsages::RENDER_ATTACHMENT
        };
        let config = wgpu::SurfaceConfiguration {
            usage,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&gpu.device, &config);
        log::info!(
            "window on {} with {format:?}, surface usages {:?}",
            gpu.adapter_name(),
            caps.usages
        );
        let device_lost = gpu.watch_device_lost();
        let renderer = Renderer::new(&gpu.device, format);
        let session = opening.session;
        let scene_only = opening.scene_only;
        let scenario = &session.scenario;
        let mut builder = Composer::new(scenario);
        if opening.user_plots && scenario.view.plots.is_none() {
            builder.ui.plots = crate::ui::user_law_plots(scenario);
        }
        builder.ui.host = opening.host;
        builder.ui.view_only = opening.view_only;
        builder.ui.message = opening.message;
        builder.ui.origin = opening.origin;
        let egui_winit = egui_winit::State::new(
            builder.ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        Ok(Self {
            window,
            gpu,
            surface,
            config,
            renderer,
            egui_winit,
            builder,
            session,
            last_frame: Instant::now(),
            device_lost,
            titled: String::new(),
            scene_only,
        })
    }

    pub(super) fn resize(&mut self, size: PhysicalSize<u32>) {
        // A minimised window has size 0 × 0: keep the old configuration until it comes back.
        if size.width > 0 && size.height > 0 {
            self.config.width = size.width;
            self.config.height = size.height;
            self.surface.configure(&self.gpu.device, &self.config);
        }
    }

    pub(super) fn redraw(&mut self) {
        let now = Instant::now();
        let wall = now.duration_since(self.last_frame).as_secs_f64();
        self.last_frame = now;
        self.session.advance(wall);
        let input = self.egui_winit.take_egui_input(&self.window);
        let frame = if self.scene_only {
            self.builder.build_scene_only(input, &mut self.session)
        } else {
            self.builder.build(input, &mut self.session)
        };
        // The title follows the scenario shown (a page's is the document's title).
        if self.titled != self.session.scenario.name {
            self.titled.clone_from(&self.session.scenario.name);
            self.window.set_title(&format!("skidpad · {}", self.titled));
        }
        self.egui_winit
            .handle_platform_output(&self.window, frame.platform);
        let size = self.window.inner_size();
        let texture = if size.width == 0 || size.height == 0 {
            None
        } else {
            match self.surface.get_current_texture() {
                wgpu::CurrentSurfaceTexture::Success(t)
                | wgpu::CurrentSurfaceTexture::Suboptimal(t) => Some(t),
                wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                    self.surface.configure(&self.gpu.device, &self.config);
                    None
                }
                other => {
                    log::warn!("skipping a frame: {other:?}");
                    None
                }
            }
        };
        let Some(texture) = texture else {
            // Not drawn, but egui's texture changes must not be lost.
            self.renderer
                .keep_textures(&self.gpu.device, &self.gpu.queue, &frame.egui);
            return;
        };
        let view = texture.texture.create_view(&Default::default());
        let target_size = [self.config.width, self.config.height];
        self.renderer.render(
            &self.gpu.device,
            &self.gpu.queue,
            &view,
            target_size,
            &self.builder.mesh,
            frame.egui,
        );
        let screenshot = std::mem::take(&mut self.builder.ui.screenshot_request);
        if screenshot && let Some(message) = self.screenshot(&texture.texture) {
            self.builder.ui.message = Some(message);
        }
        self.window.pre_present_notify();
        self.gpu.queue.present(texture);
        // A page's host takes its screenshot from the canvas, once the frame is in it.
        if screenshot && self.builder.ui.host.takes_screenshots() {
            let saved = self.builder.ui.host.screenshot(&self.screenshot_name());
            self.builder.ui.message =
                Some(saved.map_or_else(|e| e, |at| format!("screenshot saved to {at}")));
        }
        self.builder.ui.host.frame_drawn();
    }

    /// The screenshot's name: the scenario and the time.
    fn screenshot_name(&self) -> String {
        format!(
            "{}_t{:.3}.png",
            self.session.scenario.name,
            self.session.time()
        )
    }

    /// Saves the frame just drawn as a PNG named after the scenario and time, read back from
    /// the GPU; `None` where the host takes screenshots itself.
    fn screenshot(&self, texture: &wgpu::Texture) -> Option<String> {
        if self.builder.ui.host.takes_screenshots() {
            return None;
        }
        if !self.config.usage.contains(wgpu::TextureUsages::COPY_SRC) {
            return Some(
                "screenshots need a surface that can be copied; use `skidpad shot`".into(),
            );
        }
        let name = self.screenshot_name();
        let png = OffscreenTarget::read_texture(&self.gpu, texture, self.config.format)
            .and_then(|image| {
                let mut bytes = std::io::Cursor::new(Vec::new());
                image
                    .write_to(&mut bytes, image::ImageFormat::Png)
                    .map_err(|e| e.to_string())?;
                Ok(bytes.into_inner())
            })
            .map_err(|e| format!("cannot save the screenshot {name}: {e}"));
        Some(
            match png.and_then(|bytes| self.builder.ui.host.save(&name, bytes)) {
                Ok(at) => format!("screenshot saved to {at}"),
                Err(e) => e,
            },
        )
    }
}
