//! The window backend under Xvfb: a real winit window with a GLX (or EGL) context.

use crate::support::{read_png, run, scratch, skip_or_fail, text};
use std::process::{Child, Command, Stdio};

/// An Xvfb server on a free display, killed on drop.
pub struct Xvfb {
    child: Child,
    /// Its `DISPLAY` value.
    pub display: String,
}

impl Xvfb {
    /// Starts one with an 800×600 screen.
    pub fn start() -> Option<Self> {
        Self::start_sized("800x600x24")
    }

    /// Starts one with a screen of `geometry` (`WxHxDEPTH`).
    pub fn start_sized(geometry: &str) -> Option<Self> {
        for n in 90..400 {
            let lock = format!("/tmp/.X{n}-lock");
            let socket = format!("/tmp/.X11-unix/X{n}");
            if std::path::Path::new(&lock).exists() {
                // A lock whose server is gone (killed without cleanup) is stale: reuse the display.
                let pid = std::fs::read_to_string(&lock)
                    .ok()
                    .and_then(|s| s.trim().parse::<u32>().ok());
                let alive =
                    pid.is_some_and(|p| std::path::Path::new(&format!("/proc/{p}")).exists());
                if alive {
                    continue;
                }
                let _ = std::fs::remove_file(&lock);
                let _ = std::fs::remove_file(&socket);
            } else if std::path::Path::new(&socket).exists() {
                continue;
            }
            let display = format!(":{n}");
            let child = match Command::new("Xvfb")
                .args([
                    display.as_str(),
                    "-screen",
                    "0",
                    geometry,
                    "-nolisten",
                    "tcp",
                ])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
            {
                Ok(c) => c,
                Err(e) => {
                    skip_or_fail(&format!("Xvfb cannot start ({e})"));
                    return None;
                }
            };
            let mut x = Xvfb { child, display };
            for _ in 0..100 {
                if let Ok(Some(_)) = x.child.try_wait() {
                    // Lost the display to another server (tests start them in parallel).
                    break;
                }
                // The socket may be another test's server that won the same display number:
                // ours is up only when the lock names our pid.
                let ours = std::fs::read_to_string(&lock)
                    .ok()
                    .and_then(|s| s.trim().parse::<u32>().ok())
                    == Some(x.child.id());
                if ours && std::path::Path::new(&socket).exists() {
                    return Some(x);
                }
                std::thread::sleep(std::time::Duration::from_millis(50));
            }
            let _ = x.child.kill();
            let _ = x.child.wait();
        }
        skip_or_fail("no free X display for Xvfb");
        None
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        // SIGTERM lets Xvfb remove its lock and socket; SIGKILL only if it does not go.
        let _ = Command::new("kill")
            .arg("-TERM")
            .arg(self.child.id().to_string())
            .status();
        for _ in 0..50 {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

#[test]
fn window_backend_renders_what_headless_renders() {
    let Some(x) = Xvfb::start() else { return };
    let dir = scratch("window");
    let env = [("DISPLAY", x.display.as_str())];
    let d = run(&["doctor", "--window", "--json"], &env);
    assert!(d.status.success(), "{}", text(&d));
    let v: serde_json::Value = serde_json::from_slice(&d.stdout).unwrap();
    let w = v["gl"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["backend"] == "window")
        .cloned()
        .unwrap();
    assert_eq!(w["ok"], true, "{w}");
    assert!(w["info"]["version_number"][0].as_u64().unwrap() >= 3);

    let args = |gl: &'static str, out: &std::path::Path| {
        vec![
            "--gl".to_string(),
            gl.to_string(),
            "render".into(),
            "--demo".into(),
            "10".into(),
            "--brick-size".into(),
            "64".into(),
            "--sample-rate".into(),
            "0.5".into(),
            "--size".into(),
            "128x96".into(),
            "-o".into(),
            out.display().to_string(),
        ]
    };
    let win_png = dir.join("window.png");
    let egl_png = dir.join("egl.png");
    for (gl, out) in [("window", &win_png), ("egl", &egl_png)] {
        let a = args(gl, out);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let o = run(&a, &env);
        assert!(o.status.success(), "{gl}: {}", text(&o));
        assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("GL: {gl}")));
    }
    let (ww, wh, wpx) = read_png(&win_png);
    let (ew, eh, epx) = read_png(&egl_png);
    assert_eq!((ww, wh), (ew, eh));
    // The window path blits the float target into the 8-bit back buffer; GL rounds that
    // conversion itself, so allow 1 LSB against our own rounding of the same floats.
    let worst = wpx
        .iter()
        .zip(&epx)
        .map(|(a, b)| (*a as i32 - *b as i32).abs())
        .max()
        .unwrap();
    assert!(worst <= 1, "window and EGL images differ by up to {worst}");
    let lit = wpx
        .chunks_exact(4)
        .filter(|p| p[0].max(p[1]).max(p[2]) > 30)
        .count();
    assert!(lit > 150, "window image nearly empty ({lit} lit pixels)");
}
