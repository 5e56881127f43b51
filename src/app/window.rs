//! The desktop window: winit events, the wgpu surface and the frame loop. The simulation runs
//! in fixed steps inside [`Session::advance`], apart from the frame rate.

use std::sync::Arc;
use std::time::{Duration, Instant};

use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use super::Composer;
use crate::control::UserLaw;
use crate::render::{DeviceLost, Gpu, GpuError, OffscreenTarget, Renderer};
use crate::scenario::Scenario;
use crate::sim::Session;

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
}

/// winit's reason without its source-file location: "neither WAYLAND_DISPLAY nor … is set".
fn display_problem(e: &winit::error::EventLoopError) -> String {
    let text = e.to_string();
    let reason = text.rsplit(": ").next().unwrap_or(&text);
    reason.trim_end_matches('.').to_string()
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
    let event_loop = EventLoop::new().map_err(|e| WindowError::NoDisplay(display_problem(&e)))?;
    let mut app = App {
        user,
        scenario: Some(scenario),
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

struct App<'a> {
    user: Option<Arc<dyn UserLaw>>,
    scenario: Option<Scenario>,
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

struct Running {
    window: Arc<Window>,
    gpu: Gpu,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    renderer: Renderer,
    egui_winit: egui_winit::State,
    builder: Composer,
    session: Session,
    last_frame: Instant,
    /// Set by wgpu when the GPU device is lost (driver reset, GPU removed).
    device_lost: DeviceLost,
}

impl ApplicationHandler for App<'_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_some() {
            return;
        }
        let Some(scenario) = self.scenario.take() else {
            return;
        };
        match Running::new(event_loop, scenario, self.user.clone()) {
            Ok(running) => self.running = Some(running),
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
        if running.session.playing {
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
    fn new(
        event_loop: &ActiveEventLoop,
        scenario: Scenario,
        user: Option<Arc<dyn UserLaw>>,
    ) -> Result<Self, WindowError> {
        let attributes = Window::default_attributes()
            .with_title(format!("skidpad · {}", scenario.name))
            .with_inner_size(PhysicalSize::new(1600, 900))
            .with_min_inner_size(PhysicalSize::new(320, 240));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| WindowError::Platform(e.to_string()))?,
        );
        let instance = Gpu::instance_for_display(Box::new(event_loop.owned_display_handle()));
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| WindowError::Platform(format!("cannot create a drawing surface: {e}")))?;
        let gpu = Gpu::new(instance, Some(&surface))?;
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
        let mut builder = Composer::new(&scenario);
        if user.is_some() && scenario.view.plots.is_none() {
            builder.ui.plots = crate::ui::user_law_plots(&scenario);
        }
        let egui_winit = egui_winit::State::new(
            builder.ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        let mut session = Session::with_user_law(scenario, user);
        session.set_playing(true);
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
        })
    }

    fn resize(&mut self, size: PhysicalSize<u32>) {
        // A minimised window has size 0 × 0: keep the old configuration until it comes back.
        if size.width > 0 && size.height > 0 {
            self.config.width = size.width;
            self.config.height = size.height;
            self.surface.configure(&self.gpu.device, &self.config);
        }
    }

    fn redraw(&mut self) {
        let now = Instant::now();
        let wall = now.duration_since(self.last_frame).as_secs_f64();
        self.last_frame = now;
        self.session.advance(wall);
        let input = self.egui_winit.take_egui_input(&self.window);
        let frame = self.builder.build(input, &mut self.session);
        self.egui_winit
            .handle_platform_output(&self.window, frame.platform);
        let size = self.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return;
        }
        let texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.gpu.device, &self.config);
                return;
            }
            other => {
                log::warn!("skipping a frame: {other:?}");
                return;
            }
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
        if std::mem::take(&mut self.builder.ui.screenshot_request) {
            self.builder.ui.message = Some(self.screenshot(&texture.texture));
        }
        self.window.pre_present_notify();
        self.gpu.queue.present(texture);
    }

    /// Saves the frame just drawn as a PNG named after the scenario and time.
    fn screenshot(&self, texture: &wgpu::Texture) -> String {
        if !self.config.usage.contains(wgpu::TextureUsages::COPY_SRC) {
            return "screenshots need a surface that can be copied; use `skidpad shot`".into();
        }
        let name = format!(
            "{}_t{:.3}.png",
            self.session.scenario.name,
            self.session.time()
        );
        match OffscreenTarget::read_texture(&self.gpu, texture, self.config.format)
            .and_then(|image| image.save(&name).map_err(|e| e.to_string()))
        {
            Ok(()) => format!("screenshot saved to {name}"),
            Err(e) => format!("cannot save the screenshot {name}: {e}"),
        }
    }
}
