//! End to end under Xvfb (issue 16's Tests): `amray view --synth data1` in a virtual X
//! server, a screenshot with the viewer's own key (S), a mouse drag with xdotool,
//! another screenshot, which must be lit and differ from the first, then the scene saved
//! (Ctrl+S), which `amray render --scene` must turn into the second screenshot again.
//!
//! A second case starts the viewer on a missing path: the window opens anyway with the
//! library's message (printed as `error: ...`), stays up, and exits when killed.
//!
//! Every wait is bounded and the processes started here are ended by their ids (when
//! the test ends, fails or panics). Skipped with a note when Xvfb, xdotool or the
//! `amray` binary (built by `cargo build --release -p amray-cli`, or named by
//! `AMRAY_BIN`) are missing, unless `AMRAY_REQUIRE_GPU=1`.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::{Duration, Instant};

/// A child process ended by its id when dropped: asked first (SIGTERM, so that Xvfb
/// removes its socket and lock), killed after a bounded wait.
struct Started(Child);

impl Drop for Started {
    fn drop(&mut self) {
        if let Ok(Some(_)) = self.0.try_wait() {
            return;
        }
        let _ = Command::new("kill").arg(self.0.id().to_string()).status();
        let end = Instant::now() + Duration::from_secs(5);
        while Instant::now() < end {
            if let Ok(Some(_)) = self.0.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn required() -> bool {
    std::env::var("AMRAY_REQUIRE_GPU").as_deref() == Ok("1")
}

fn skip(why: &str) {
    assert!(!required(), "AMRAY_REQUIRE_GPU=1 but {why}");
    eprintln!("note: skipping the viewer's end-to-end test: {why}");
}

fn on_path(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// The `amray` binary: `AMRAY_BIN`, else beside this test's target directory.
fn amray_bin() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("AMRAY_BIN") {
        return Some(PathBuf::from(p));
    }
    // target/<profile>/deps/view_e2e-... -> target/<profile>/amray
    let exe = std::env::current_exe().ok()?;
    let bin = exe.parent()?.parent()?.join("amray");
    bin.is_file().then_some(bin)
}

/// Run `cmd` to completion within `limit`, killed by its id otherwise.
fn run_bounded(cmd: &mut Command, limit: Duration) -> std::process::Output {
    let child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let id = child.id();
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        let _ = tx.send(child.wait_with_output());
    });
    match rx.recv_timeout(limit) {
        Ok(out) => out.expect("wait"),
        Err(_) => {
            let _ = Command::new("kill").arg(id.to_string()).status();
            panic!("{cmd:?} ran past {limit:?}; killed");
        }
    }
}

fn xdotool(display: &str, args: &[&str]) -> String {
    let out = run_bounded(
        Command::new("xdotool").args(args).env("DISPLAY", display),
        Duration::from_secs(10),
    );
    // A step needs time to arrive (VIEWER-NOTES: >= 0.3 s between steps).
    std::thread::sleep(Duration::from_millis(350));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The rest of the next stdout line of the viewer starting with `prefix`, within
/// `limit`; `None` when the viewer exited first.
fn next_line(lines: &Receiver<String>, prefix: &str, limit: Duration) -> Option<String> {
    let end = Instant::now() + limit;
    loop {
        let left = end.saturating_duration_since(Instant::now());
        match lines.recv_timeout(left) {
            Ok(l) if l.starts_with(prefix) => return Some(l[prefix.len()..].trim().to_string()),
            Ok(_) => {}
            Err(RecvTimeoutError::Disconnected) => return None,
            Err(RecvTimeoutError::Timeout) => {
                panic!("no line starting {prefix:?} from the viewer within {limit:?}")
            }
        }
    }
}

/// [`next_line`], the viewer still running.
fn wait_line(lines: &Receiver<String>, prefix: &str, limit: Duration) -> String {
    next_line(lines, prefix, limit)
        .unwrap_or_else(|| panic!("the viewer exited before a line starting {prefix:?}"))
}

fn read_png(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

/// A free display number: no socket and no lock file.
fn free_display() -> u32 {
    (90..200)
        .find(|n| {
            !Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
                && !Path::new(&format!("/tmp/.X{n}-lock")).exists()
        })
        .expect("a free X display number")
}

/// A virtual X server on a free display, with an `XDG_RUNTIME_DIR` for the viewer
/// under `dir`; `None` (skipped) when Xvfb, xdotool or the `amray` binary are missing.
struct Screen {
    amray: PathBuf,
    display: String,
    runtime: PathBuf,
    _xvfb: Started,
    /// The tests pick free display numbers: one at a time (dropped after Xvfb ends).
    _serial: std::sync::MutexGuard<'static, ()>,
}

static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn screen(dir: &Path) -> Option<Screen> {
    let serial = SERIAL
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    for tool in ["Xvfb", "xdotool"] {
        if !on_path(tool) {
            skip(&format!("{tool} is not installed"));
            return None;
        }
    }
    let Some(amray) = amray_bin() else {
        skip("the amray binary is not built (cargo build --release -p amray-cli)");
        return None;
    };
    let runtime = dir.join("xdg");
    std::fs::create_dir(&runtime).unwrap();
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).unwrap();
    }
    let n = free_display();
    let display = format!(":{n}");
    let xvfb = Started(
        Command::new("Xvfb")
            .args([
                display.as_str(),
                "-screen",
                "0",
                "1280x800x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start Xvfb"),
    );
    let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
    let end = Instant::now() + Duration::from_secs(15);
    while !socket.exists() {
        assert!(Instant::now() < end, "Xvfb made no socket within 15 s");
        std::thread::sleep(Duration::from_millis(100));
    }
    Some(Screen {
        _serial: serial,
        amray,
        display,
        runtime,
        _xvfb: xvfb,
    })
}

/// `amray view ARGS` on `screen`: the process and its stdout's lines.
fn start_viewer(screen: &Screen, args: &[&std::ffi::OsStr]) -> (Started, Receiver<String>) {
    let mut viewer = Command::new(&screen.amray);
    viewer
        .arg("view")
        .args(args)
        .env("DISPLAY", &screen.display)
        .env("XDG_RUNTIME_DIR", &screen.runtime)
        .env("WGPU_BACKEND", "vulkan")
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit());
    let lvp = Path::new("/usr/share/vulkan/icd.d/lvp_icd.x86_64.json");
    if lvp.exists() && std::env::var_os("VK_ICD_FILENAMES").is_none() {
        viewer.env("VK_ICD_FILENAMES", lvp);
    }
    let mut child = Started(viewer.spawn().expect("start amray view"));
    let stdout = child.0.stdout.take().unwrap();
    let (tx, lines) = channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            eprintln!("viewer: {line}");
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    (child, lines)
}

#[test]
fn a_missing_path_is_a_message_in_a_window_that_stays_up() {
    let dir = tempfile::tempdir().unwrap();
    let Some(screen) = screen(dir.path()) else {
        return;
    };
    let missing = dir.path().join("no_such_plotfile");
    let (mut child, lines) = start_viewer(
        &screen,
        &[
            "--out-dir".as_ref(),
            dir.path().as_os_str(),
            missing.as_os_str(),
        ],
    );
    // The window opens with the library's message, printed for scripts as well.
    let Some(error) = next_line(&lines, "error: ", Duration::from_secs(120)) else {
        return skip("amray view exited before it opened a window (see its stderr)");
    };
    assert!(error.contains("no_such_plotfile"), "{error}");
    // Still up a while later: the message is no crash.
    std::thread::sleep(Duration::from_secs(3));
    assert!(
        child.0.try_wait().unwrap().is_none(),
        "the viewer exited after showing the error"
    );
    let _ = Command::new("kill").arg(child.0.id().to_string()).status();
    let end = Instant::now() + Duration::from_secs(10);
    while child.0.try_wait().unwrap().is_none() {
        assert!(
            Instant::now() < end,
            "the viewer did not exit within 10 s of SIGTERM"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn drag_screenshot_and_saved_scene_under_xvfb() {
    let dir = tempfile::tempdir().unwrap();
    let Some(screen) = screen(dir.path()) else {
        return;
    };
    let (amray, display) = (screen.amray.clone(), screen.display.clone());
    let out = dir.path().join("out");
    let (child, lines) = start_viewer(
        &screen,
        &[
            "--synth".as_ref(),
            "data1".as_ref(),
            "--window".as_ref(),
            "800x600".as_ref(),
            "--out-dir".as_ref(),
            out.as_os_str(),
        ],
    );
    // The backend line comes first: `backend gpu: ...` or `backend cpu: ...`.
    // A viewer that exits first found no window device (no Vulkan, no display).
    let Some(backend) = next_line(&lines, "backend ", Duration::from_secs(120)) else {
        return skip("amray view exited before it opened a window (see its stderr)");
    };
    let backend = backend.split(':').next().unwrap().to_string();

    let end = Instant::now() + Duration::from_secs(30);
    let window = loop {
        // Only once mapped: focusing an unmapped window is an X error.
        let found = xdotool(
            &display,
            &["search", "--onlyvisible", "--name", "amray view"],
        );
        if let Some(id) = found.lines().next() {
            break id.trim().to_string();
        }
        assert!(Instant::now() < end, "no viewer window within 30 s");
    };
    xdotool(&display, &["windowfocus", "--sync", &window]);
    // The default scene of data1 is dark at exposure 1: auto exposure (E) lights it.
    xdotool(&display, &["key", "--clearmodifiers", "e"]);
    // The first full frames (seconds on lavapipe on a busy 2-core machine).
    std::thread::sleep(Duration::from_secs(5));
    xdotool(&display, &["key", "--clearmodifiers", "s"]);
    let before = PathBuf::from(wait_line(&lines, "screenshot: ", Duration::from_secs(60)));

    // Drag across the picture (right of the side panel).
    xdotool(&display, &["mousemove", "--window", &window, "500", "300"]);
    xdotool(&display, &["mousedown", "1"]);
    for x in [540, 580, 620, 660] {
        xdotool(
            &display,
            &["mousemove", "--window", &window, &x.to_string(), "320"],
        );
    }
    xdotool(&display, &["mouseup", "1"]);
    // The full frame after the motion stops.
    std::thread::sleep(Duration::from_secs(5));
    xdotool(&display, &["key", "--clearmodifiers", "s"]);
    let after = PathBuf::from(wait_line(&lines, "screenshot: ", Duration::from_secs(60)));
    xdotool(&display, &["key", "--clearmodifiers", "ctrl+s"]);
    let scene = PathBuf::from(wait_line(&lines, "scene: ", Duration::from_secs(60)));
    drop(child);

    let (a, b) = (read_png(&before), read_png(&after));
    let lit = |img: &image::RgbImage| img.pixels().filter(|p| p.0.iter().any(|&c| c > 32)).count();
    assert!(lit(&a) > 100 && lit(&b) > 100, "a screenshot is blank");
    assert_eq!(a.dimensions(), b.dimensions());
    let differ = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(differ > 100, "the drag changed only {differ} pixels");

    let rendered = dir.path().join("rendered.png");
    let out = run_bounded(
        Command::new(&amray)
            .args(["render", "--backend", &backend, "--scene"])
            .arg(&scene)
            .arg("-o")
            .arg(&rendered)
            .env("WGPU_BACKEND", "vulkan"),
        Duration::from_secs(300),
    );
    assert!(
        out.status.success(),
        "amray render --scene failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = read_png(&rendered);
    assert_eq!(
        r.dimensions(),
        b.dimensions(),
        "the saved scene's image size"
    );
    let worst = r
        .pixels()
        .zip(b.pixels())
        .flat_map(|(p, q)| (0..3).map(move |c| p.0[c].abs_diff(q.0[c])))
        .max()
        .unwrap();
    assert!(
        worst <= 1,
        "render --scene differs from the screenshot by {worst}/255"
    );
}
