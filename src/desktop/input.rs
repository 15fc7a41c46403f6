//! Synthetic input: the `drag` and `key` script actions become the mouse and key events a
//! person would cause, fed to imgui one per frame, so a script drives the panels through
//! their own input handling (a drag over the view rotates, pans or paints exactly as the
//! mouse does).

/// One input event a script feeds to imgui, as the window system would.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Synthetic {
    /// The mouse moved to this window position.
    Pos([f32; 2]),
    /// A mouse button went down (true) or up.
    Button(imgui::MouseButton, bool),
    /// A key went down (true) or up, with Ctrl and Shift.
    Key(imgui::Key, bool, bool, bool),
}

/// The imgui key of a script's key name.
pub(super) fn key_of(name: &str) -> Option<imgui::Key> {
    use imgui::Key as K;
    let n = name.to_ascii_lowercase();
    Some(match n.as_str() {
        "escape" | "esc" => K::Escape,
        "enter" | "return" => K::Enter,
        "f12" => K::F12,
        _ if n.len() == 1 => {
            let c = n.as_bytes()[0];
            let letters = [
                K::A,
                K::B,
                K::C,
                K::D,
                K::E,
                K::F,
                K::G,
                K::H,
                K::I,
                K::J,
                K::K,
                K::L,
                K::M,
                K::N,
                K::O,
                K::P,
                K::Q,
                K::R,
                K::S,
                K::T,
                K::U,
                K::V,
                K::W,
                K::X,
                K::Y,
                K::Z,
            ];
            let digits = [
                K::Alpha0,
                K::Alpha1,
                K::Alpha2,
                K::Alpha3,
                K::Alpha4,
                K::Alpha5,
                K::Alpha6,
                K::Alpha7,
                K::Alpha8,
                K::Alpha9,
            ];
            match c {
                b'a'..=b'z' => letters[(c - b'a') as usize],
                b'0'..=b'9' => digits[(c - b'0') as usize],
                _ => return None,
            }
        }
        _ => return None,
    })
}

/// The events of a drag from `from` to `to` (view pixels; the view's top-left corner is at
/// `origin` in the window) with `button` held, moved over `steps` frames (1..=1000).
pub(super) fn drag(
    origin: [f32; 2],
    from: [f64; 2],
    to: [f64; 2],
    button: &str,
    steps: u32,
) -> anyhow::Result<Vec<Synthetic>> {
    let b = match button {
        "left" => imgui::MouseButton::Left,
        "right" => imgui::MouseButton::Right,
        "middle" => imgui::MouseButton::Middle,
        other => anyhow::bail!("button {other:?} is not left, right or middle"),
    };
    let at = |p: [f64; 2]| [origin[0] + p[0] as f32, origin[1] + p[1] as f32];
    let n = steps.clamp(1, 1000);
    let mut events = vec![Synthetic::Pos(at(from)), Synthetic::Button(b, true)];
    for i in 1..=n {
        let t = i as f64 / n as f64;
        events.push(Synthetic::Pos(at([
            from[0] + (to[0] - from[0]) * t,
            from[1] + (to[1] - from[1]) * t,
        ])));
    }
    events.push(Synthetic::Button(b, false));
    Ok(events)
}

/// The events of pressing and releasing the key named `name`, with Ctrl and Shift as given.
pub(super) fn key(name: &str, ctrl: bool, shift: bool) -> anyhow::Result<[Synthetic; 2]> {
    match key_of(name) {
        Some(k) => Ok([
            Synthetic::Key(k, true, ctrl, shift),
            Synthetic::Key(k, false, ctrl, shift),
        ]),
        None => anyhow::bail!("{name:?} is not a letter, a digit, escape, enter or f12"),
    }
}

/// Gives one event to imgui, as the platform layer gives a real one.
pub(super) fn feed(io: &mut imgui::Io, ev: Synthetic) {
    match ev {
        Synthetic::Pos(p) => io.add_mouse_pos_event(p),
        Synthetic::Button(b, down) => io.add_mouse_button_event(b, down),
        Synthetic::Key(k, down, ctrl, shift) => {
            io.add_key_event(imgui::Key::ModCtrl, ctrl && down);
            io.add_key_event(imgui::Key::ModShift, shift && down);
            io.add_key_event(k, down);
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn a_drag_presses_moves_in_steps_and_releases() {
        let e = drag([10.0, 20.0], [0.0, 0.0], [4.0, 8.0], "right", 2).unwrap();
        let b = imgui::MouseButton::Right;
        assert_eq!(
            e,
            vec![
                Synthetic::Pos([10.0, 20.0]),
                Synthetic::Button(b, true),
                Synthetic::Pos([12.0, 24.0]),
                Synthetic::Pos([14.0, 28.0]),
                Synthetic::Button(b, false),
            ]
        );
        assert!(drag([0.0; 2], [0.0; 2], [1.0; 2], "thumb", 3).is_err());
    }

    #[test]
    fn keys_by_name() {
        assert_eq!(key_of("Q"), Some(imgui::Key::Q));
        assert_eq!(key_of("7"), Some(imgui::Key::Alpha7));
        assert_eq!(key_of("esc"), Some(imgui::Key::Escape));
        assert_eq!(key_of("f1"), None);
        let [down, up] = key("z", true, false).unwrap();
        assert_eq!(down, Synthetic::Key(imgui::Key::Z, true, true, false));
        assert_eq!(up, Synthetic::Key(imgui::Key::Z, false, true, false));
        assert!(key("space", false, false).is_err());
    }
}
