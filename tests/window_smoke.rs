//! The real window under Xvfb: it opens, runs a scenario for 3 s, shows the scene and the plots,
//! and exits 0 when the window is closed. CI installs `xvfb` and `mesa-vulkan-drivers`.

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use x11rb::connection::Connection;
use x11rb::protocol::xproto::{
    AtomEnum, ClientMessageEvent, ConnectionExt, EventMask, ImageFormat, InputFocus, Window,
};
use x11rb::protocol::xtest::ConnectionExt as _;

/// Kills the child when dropped, so that a failing test leaves no server behind.
struct Guard(Child);

impl Drop for Guard {
    /// SIGTERM first, so that Xvfb removes its lock file; SIGKILL if it lingers.
    fn drop(&mut self) {
        let _ = Command::new("kill")
            .args(["-TERM", &self.0.id().to_string()])
            .stderr(Stdio::null())
            .status();
        let deadline = Instant::now() + Duration::from_secs(2);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.0.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The window tests run one at a time: two Xvfb servers started at once race for a display.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Starts Xvfb on the first free display from :60 and returns it with its number.
fn start_xvfb() -> (Guard, u32) {
    for display in 60..100 {
        if PathBuf::from(format!("/tmp/.X{display}-lock")).exists() {
            continue;
        }
        let child = Command::new("Xvfb")
            .args([
                &format!(":{display}"),
                "-screen",
                "0",
                "1600x900x24",
                "-nolisten",
                "tcp",
                // Without it the server resets when its last client leaves, and a connection
                // made during that reset is dropped: the probe below is such a last client.
                "-noreset",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb runs (apt-get install xvfb; .ci/run installs it)");
        let mut guard = Guard(child);
        let socket = PathBuf::from(format!("/tmp/.X11-unix/X{display}"));
        let started = Instant::now();
        while started.elapsed() < Duration::from_secs(15) {
            if let Ok(Some(_)) = guard.0.try_wait() {
                break; // this display was taken after all: try the next one
            }
            if socket.exists() && x11rb::connect(Some(&format!(":{display}"))).is_ok() {
                return (guard, display);
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        drop(guard);
    }
    panic!("Xvfb did not start on any display from :60 to :99");
}

/// The top-level window whose name contains "skidpad".
fn find_window(conn: &impl Connection, root: Window) -> Option<Window> {
    let tree = conn.query_tree(root).ok()?.reply().ok()?;
    tree.children.into_iter().find(|&w| {
        conn.get_property(false, w, AtomEnum::WM_NAME, AtomEnum::STRING, 0, 256)
            .ok()
            .and_then(|c| c.reply().ok())
            .is_some_and(|p| String::from_utf8_lossy(&p.value).contains("skidpad"))
    })
}

fn count_near(pixels: &[[u8; 3]], target: [u8; 3], tolerance: i32) -> usize {
    pixels
        .iter()
        .filter(|p| (0..3).all(|i| (i32::from(p[i]) - i32::from(target[i])).abs() <= tolerance))
        .count()
}

fn distinct(pixels: &[[u8; 3]]) -> usize {
    let mut set: Vec<[u8; 3]> = pixels.to_vec();
    set.sort_unstable();
    set.dedup();
    set.len()
}

/// Moves the pointer to `at` and presses and releases the key with `keysym`, through XTEST.
fn press_key(conn: &impl Connection, root: Window, keysym: u32, at: (u16, u16)) {
    let code = keycode(conn, keysym);
    // Event types of XTEST's FakeInput: 2 key press, 3 key release, 6 motion.
    conn.xtest_fake_input(6, 0, 0, root, at.0 as i16, at.1 as i16, 0)
        .unwrap();
    conn.xtest_fake_input(2, code, 0, root, 0, 0, 0).unwrap();
    conn.xtest_fake_input(3, code, 0, root, 0, 0, 0).unwrap();
    conn.flush().unwrap();
}

/// The app on `display` with `args`, and its top-level window once it appears.
struct Launched {
    app: Guard,
    conn: x11rb::rust_connection::RustConnection,
    screen: x11rb::protocol::xproto::Screen,
    window: Window,
}

/// Starts `skidpad ARGS` on `display` in `workdir`, with a private runtime directory, and waits
/// for its window.
fn launch(display: u32, args: &[&str], workdir: &std::path::Path) -> Launched {
    let runtime = workdir.join("xdg-runtime");
    std::fs::create_dir_all(&runtime).unwrap();
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).unwrap();
    }
    let app = Command::new(env!("CARGO_BIN_EXE_skidpad"))
        .args(args)
        .current_dir(workdir)
        .env("DISPLAY", format!(":{display}"))
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_RUNTIME_DIR", &runtime)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut app = Guard(app);
    let (conn, screen_num) = x11rb::connect(Some(&format!(":{display}"))).unwrap();
    let screen = conn.setup().roots[screen_num].clone();
    let started = Instant::now();
    let window = loop {
        if let Some(w) = find_window(&conn, screen.root) {
            break w;
        }
        if let Ok(Some(status)) = app.0.try_wait() {
            panic!("skidpad exited early with {status}");
        }
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "no skidpad window appeared"
        );
        std::thread::sleep(Duration::from_millis(100));
    };
    Launched {
        app,
        conn,
        screen,
        window,
    }
}

/// The keycode of `keysym` on this server's keyboard.
fn keycode(conn: &impl Connection, keysym: u32) -> u8 {
    let setup = conn.setup();
    let (min, max) = (setup.min_keycode, setup.max_keycode);
    let map = conn
        .get_keyboard_mapping(min, max - min + 1)
        .unwrap()
        .reply()
        .unwrap();
    let per = usize::from(map.keysyms_per_keycode);
    let index = map
        .keysyms
        .chunks(per)
        .position(|syms| syms.contains(&keysym))
        .expect("the keyboard has the key");
    min + index as u8
}

/// CPU time the process has used so far [s] (utime + stime of /proc/PID/stat, at 100 ticks/s).
fn cpu_seconds(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    let after_name = &stat[stat.rfind(')').unwrap() + 2..];
    let fields: Vec<&str> = after_name.split(' ').collect();
    let ticks: f64 = fields[11].parse::<f64>().unwrap() + fields[12].parse::<f64>().unwrap();
    ticks / 100.0
}

/// A finished run leaves the window idle (no frames drawn while nothing changes), and Ctrl+Q
/// quits with exit status 0.
#[test]
fn a_finished_window_idles_and_ctrl_q_quits() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (_xvfb, display) = start_xvfb();
    let workdir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("window_idle");
    std::fs::create_dir_all(&workdir).unwrap();
    let Launched {
        mut app,
        conn,
        screen,
        window,
    } = launch(
        display,
        &["open", "seed000_s1", "--set", "duration=0.5"],
        &workdir,
    );
    // The 0.5 s run is over well within 4 s; then nothing changes.
    std::thread::sleep(Duration::from_secs(4));
    let pid = app.0.id();
    let before = cpu_seconds(pid);
    std::thread::sleep(Duration::from_secs(2));
    let used = cpu_seconds(pid) - before;
    assert!(used < 0.2, "the idle window used {used} s of CPU in 2 s");
    conn.set_input_focus(InputFocus::PARENT, window, x11rb::CURRENT_TIME)
        .unwrap();
    conn.flush().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let (ctrl, q) = (keycode(&conn, 0xFFE3), keycode(&conn, 0x71));
    // XTEST FakeInput: 2 key press, 3 key release. All four go at once, so Ctrl is up again
    // before the app draws the frame that sees the Q: the chord must be read from the key event.
    for (kind, code) in [(2, ctrl), (2, q), (3, q), (3, ctrl)] {
        conn.xtest_fake_input(kind, code, 0, screen.root, 0, 0, 0)
            .unwrap();
    }
    conn.flush().unwrap();
    let status = exit_status(&mut app, Duration::from_secs(10));
    assert!(status.success(), "Ctrl+Q quits: exit status {status}");
}

#[test]
fn the_window_shows_the_scene_and_plots_and_closes_cleanly() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (_xvfb, display) = start_xvfb();
    let workdir = fresh_workdir("window_smoke");
    let Launched {
        mut app,
        conn,
        screen,
        window,
    } = launch(display, &["open", "seed000_s1"], &workdir);
    std::thread::sleep(Duration::from_secs(3));

    let (w, h) = (screen.width_in_pixels, screen.height_in_pixels);
    let image = conn
        .get_image(ImageFormat::Z_PIXMAP, screen.root, 0, 0, w, h, !0)
        .unwrap()
        .reply()
        .unwrap();
    let pixels: Vec<[u8; 3]> = image
        .data
        .chunks_exact(4)
        .map(|p| [p[2], p[1], p[0]])
        .collect();
    // Keep the grab for a person to look at when this test fails.
    let grab = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("window_smoke.png");
    let rgb: Vec<u8> = pixels.iter().flatten().copied().collect();
    image::RgbImage::from_raw(u32::from(w), u32::from(h), rgb)
        .unwrap()
        .save(&grab)
        .unwrap();
    let region = |x0: usize, x1: usize| -> Vec<[u8; 3]> {
        (0..h as usize)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .map(|(x, y)| pixels[y * w as usize + x])
            .collect()
    };
    // Not blank: a real frame has many colours (anti-aliased text, lines, gradients).
    assert!(
        distinct(&pixels) > 200,
        "only {} colours on screen",
        distinct(&pixels)
    );
    // The scene, between the panels: the ground for μ = 1 and the blue reference path.
    let scene = region(500, 1100);
    let ground = skidpad::render::palette::mu_color(1.0);
    let ground = count_near(&scene, [ground.r(), ground.g(), ground.b()], 3);
    assert!(ground > 50_000, "the ground covers {ground} scene pixels");
    let blue = skidpad::render::palette::BLUE;
    assert!(
        count_near(&scene, [blue.r(), blue.g(), blue.b()], 40) > 100,
        "no reference path"
    );
    // The plots, right panel: orange and blue series lines.
    let plots = region(1200, 1600);
    let orange = skidpad::render::palette::ORANGE;
    assert!(
        count_near(&plots, [orange.r(), orange.g(), orange.b()], 30) > 100,
        "no plot lines"
    );
    assert!(distinct(&plots) > 50, "the plot panel is flat");

    // F12 saves a screenshot of the frame into the working directory.
    // Without a window manager nobody gives the window focus: do it as one would.
    conn.set_input_focus(InputFocus::PARENT, window, x11rb::CURRENT_TIME)
        .unwrap();
    conn.flush().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    press_key(&conn, screen.root, 0xFFC9, (w / 2, h / 2));
    let shot_started = Instant::now();
    let shot = loop {
        let found = std::fs::read_dir(&workdir)
            .unwrap()
            .filter_map(Result::ok)
            .map(|e| e.path())
            .find(|p| p.extension().is_some_and(|x| x == "png"));
        if let Some(path) = found {
            break path;
        }
        assert!(
            shot_started.elapsed() < Duration::from_secs(10),
            "F12 wrote no PNG"
        );
        std::thread::sleep(Duration::from_millis(100));
    };
    std::thread::sleep(Duration::from_millis(300));
    let png = image::open(&shot)
        .expect("the screenshot is a PNG")
        .to_rgb8();
    assert_eq!(png.dimensions(), (1600, 900), "{}", shot.display());
    let png_pixels: Vec<[u8; 3]> = png.pixels().map(|p| p.0).collect();
    assert!(distinct(&png_pixels) > 200, "the screenshot is blank");

    // Close the window as a window manager would: WM_DELETE_WINDOW.
    let protocols = conn
        .intern_atom(false, b"WM_PROTOCOLS")
        .unwrap()
        .reply()
        .unwrap()
        .atom;
    let delete = conn
        .intern_atom(false, b"WM_DELETE_WINDOW")
        .unwrap()
        .reply()
        .unwrap()
        .atom;
    let event = ClientMessageEvent::new(32, window, protocols, [delete, 0, 0, 0, 0]);
    conn.send_event(false, window, EventMask::NO_EVENT, event)
        .unwrap();
    conn.flush().unwrap();
    let status = exit_status(&mut app, Duration::from_secs(15));
    let mut stderr = String::new();
    if let Some(mut e) = app.0.stderr.take() {
        use std::io::Read;
        let _ = e.read_to_string(&mut stderr);
    }
    assert!(status.success(), "exit status {status}: {stderr}");
}

#[test]
fn without_a_display_open_says_what_to_use_instead() {
    let out = Command::new(env!("CARGO_BIN_EXE_skidpad"))
        .args(["open", "seed000_s1"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains("skidpad run") && err.contains("skidpad shot"),
        "{err}"
    );
    assert!(
        err.contains("DISPLAY is set"),
        "says what is missing: {err}"
    );
    assert!(
        !err.contains(".cargo") && !err.contains(".rs:"),
        "no source paths: {err}"
    );
}

/// Clicks at `at` (screen pixels) with the left button, through XTEST.
fn click(conn: &impl Connection, root: Window, at: (f64, f64)) {
    let (x, y) = (at.0.round() as i16, at.1.round() as i16);
    // Event types of XTEST's FakeInput: 4 button press, 5 button release, 6 motion.
    conn.xtest_fake_input(6, 0, 0, root, x, y, 0).unwrap();
    conn.flush().unwrap();
    std::thread::sleep(Duration::from_millis(150));
    conn.xtest_fake_input(4, 1, 0, root, 0, 0, 0).unwrap();
    conn.flush().unwrap();
    std::thread::sleep(Duration::from_millis(80));
    conn.xtest_fake_input(5, 1, 0, root, 0, 0, 0).unwrap();
    conn.flush().unwrap();
    std::thread::sleep(Duration::from_millis(400));
}

/// Where the widgets the tune test clicks sit in a 1600 × 900 window of `scenario`: the same
/// overlay code laid out by egui's test harness, at one pixel per point as under Xvfb.
fn tune_widgets(scenario: &skidpad::scenario::Scenario) -> [(f64, f64); 5] {
    use egui::accesskit::Role;
    use egui_kittest::kittest::{NodeT as _, Queryable};
    let mut session = skidpad::sim::Session::new(scenario.clone());
    let mut state = skidpad::ui::UiState::new(scenario);
    state.tune.open = true;
    let mut harness = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1600.0, 900.0))
        .with_pixels_per_point(1.0)
        .with_accessibility_check(false)
        .build_ui(move |ui| {
            skidpad::ui::draw(ui, &mut state, &mut session);
        });
    harness.run();
    let centre = |node: egui_kittest::Node<'_>| {
        let b = node
            .accesskit_node()
            .bounding_box()
            .expect("a laid-out widget");
        ((b.x0 + b.x1) / 2.0, (b.y0 + b.y1) / 2.0)
    };
    [
        centre(harness.get_by_role_and_label(Role::Button, "Tune")),
        centre(harness.get_by_role_and_label(Role::CheckBox, "ω_o")),
        centre(harness.get_by_role_and_label(Role::Button, "Start")),
        centre(harness.get_by_role_and_label(Role::Button, "Apply")),
        centre(harness.get_by_role_and_label(Role::Button, "Save TOML")),
    ]
}

/// The Tune panel in the real window: Start, wait, Apply, and the saved scenario holds the
/// gain that `skidpad tune` reports for the same search.
#[test]
fn the_tune_panel_finds_applies_and_saves_the_reported_gain() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let workdir = fresh_workdir("window_tune");
    // The lesson's scenario, 6 s a run, so that a 40-candidate search takes seconds.
    let text = skidpad::scenario::builtin_source("lesson_tune_worst_case")
        .unwrap()
        .replace("duration = 25.0", "duration = 6.0");
    let file = workdir.join("tune_me.toml");
    std::fs::write(&file, text).unwrap();
    let scenario = skidpad::scenario::load(file.to_str().unwrap(), &[]).unwrap();
    let [tune, omega_o, start, apply, save] = tune_widgets(&scenario);
    // The CLI's answer for the panel's defaults: the slider's box, seeds 0, 1, 2, the mean,
    // 40 candidates.
    let cli_out = workdir.join("cli.toml");
    let cli = Command::new(env!("CARGO_BIN_EXE_skidpad"))
        .args([
            "tune",
            file.to_str().unwrap(),
            "--param",
            "controller.omega_o=1:1000:log",
        ])
        .args(["--over", "sensors.seed=0,1,2", "--budget", "40", "--out"])
        .arg(&cli_out)
        .output()
        .unwrap();
    assert!(
        cli.status.success(),
        "{}",
        String::from_utf8_lossy(&cli.stderr)
    );
    let reported = skidpad::scenario::load(cli_out.to_str().unwrap(), &[])
        .unwrap()
        .controller
        .omega_o;

    let (_xvfb, display) = start_xvfb();
    let Launched {
        mut app,
        conn,
        screen,
        ..
    } = launch(display, &["open", "tune_me.toml"], &workdir);
    std::thread::sleep(Duration::from_secs(3));
    let root = screen.root;
    click(&conn, root, tune);
    click(&conn, root, omega_o);
    click(&conn, root, start);
    // 40 candidates × 3 runs of 6 s: a few seconds on two cores; the window draws on.
    std::thread::sleep(Duration::from_secs(20));
    let (w, h) = (screen.width_in_pixels, screen.height_in_pixels);
    let image = conn
        .get_image(ImageFormat::Z_PIXMAP, root, 0, 0, w, h, !0)
        .unwrap()
        .reply()
        .unwrap();
    let rgb: Vec<u8> = image
        .data
        .chunks_exact(4)
        .flat_map(|p| [p[2], p[1], p[0]])
        .collect();
    let grab = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("window_tune.png");
    image::RgbImage::from_raw(u32::from(w), u32::from(h), rgb)
        .unwrap()
        .save(&grab)
        .unwrap();
    click(&conn, root, apply);
    click(&conn, root, save);
    let saved = workdir.join("lesson_tune_worst_case_edited.toml");
    let deadline = Instant::now() + Duration::from_secs(10);
    while !saved.exists() {
        assert!(
            Instant::now() < deadline,
            "Save TOML wrote nothing (see {})",
            grab.display()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_millis(300));
    let applied = skidpad::scenario::load(saved.to_str().unwrap(), &[])
        .unwrap()
        .controller
        .omega_o;
    assert_eq!(
        applied,
        reported,
        "the window applied what the CLI reports ({})",
        grab.display()
    );
    assert_ne!(applied, scenario.controller.omega_o, "the gain changed");
    drop(app.0.kill());
}

/// An empty folder `name` under the tests' scratch folder.
fn fresh_workdir(name: &str) -> PathBuf {
    let workdir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&workdir);
    std::fs::create_dir_all(&workdir).unwrap();
    workdir
}

/// Waits for the app to exit on its own, for at most `limit`.
fn exit_status(app: &mut Guard, limit: Duration) -> std::process::ExitStatus {
    let started = Instant::now();
    loop {
        if let Some(status) = app.0.try_wait().unwrap() {
            return status;
        }
        assert!(started.elapsed() < limit, "the window did not close");
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// A signal to a running window (Ctrl-C in its terminal, SIGTERM) closes it with its session
/// saved in a new file, which `skidpad replay` runs again; a second time, the first file stays.
#[test]
fn a_signal_closes_the_window_and_saves_its_session() {
    use std::io::Read;
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let (_xvfb, display) = start_xvfb();
    let workdir = fresh_workdir("window_rescue");
    let first = workdir.join("seed000_s0.rescued.session.toml");
    let mut saved = Vec::new();
    for (signal, code, file) in [
        ("-INT", 130, first.clone()),
        (
            "-TERM",
            143,
            workdir.join("seed000_s0.rescued-2.session.toml"),
        ),
    ] {
        let Launched { mut app, .. } = launch(display, &["open", "seed000_s0"], &workdir);
        // It plays in real time: a second and a half of it.
        std::thread::sleep(Duration::from_millis(1500));
        Command::new("kill")
            .args([signal, &app.0.id().to_string()])
            .status()
            .unwrap();
        let status = exit_status(&mut app, Duration::from_secs(10));
        let mut stderr = String::new();
        app.0
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut stderr)
            .unwrap();
        assert_eq!(status.code(), Some(code), "{signal}: {stderr}");
        assert!(
            stderr.contains(&format!(
                "saved in {}",
                file.file_name().unwrap().to_string_lossy()
            )) || stderr.contains(&format!("saved in {}", file.display())),
            "{stderr}"
        );
        saved.push(std::fs::read(&file).unwrap());
        let csv = workdir.join("replayed.csv");
        let replay = Command::new(env!("CARGO_BIN_EXE_skidpad"))
            .args([
                "replay",
                file.to_str().unwrap(),
                "--csv",
                csv.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert!(replay.status.success(), "{}", text(&replay.stderr));
        let rows = std::fs::read_to_string(&csv).unwrap().lines().count() - 1;
        assert!(rows > 500, "the replay holds what ran: {rows} rows");
    }
    assert_eq!(
        std::fs::read(&first).unwrap(),
        saved[0],
        "the first file stays"
    );
    assert_ne!(saved[0], saved[1], "two sessions, two records");
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}
