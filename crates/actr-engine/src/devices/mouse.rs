//! The mouse cursor device (`'("motor" "cursor" "mouse")`, trace column
//! MOUSE): where the cursor is, `move-cursor` and `click-mouse` signals,
//! and clicks on the buttons of the installed window.

use super::{Cursor, Signal, VIEWING_DISTANCE_PX};
use crate::devices::keyboard::Finger;
use crate::kernel::Kernel;
use crate::module::{Module, ModuleId};

/// Where the right hand holds the mouse, in key units.
pub(crate) const MOUSE_AT: (f64, f64) = (28.0, 2.0);

/// `install-device '("motor" "cursor" "mouse")`: the cursor starts at the
/// screen's corner, unless it is installed already.
pub(crate) fn install(k: &mut Kernel) {
    if k.devices.cursor.is_none() {
        k.devices.cursor = Some(Cursor {
            x: 0.0,
            y: 0.0,
            z: VIEWING_DISTANCE_PX,
        });
    }
}

const MOVE: u32 = 1;
const CLICK: u32 = 2;

/// Whole pixels, packed into an event argument (21 bits each).
fn pack(c: Cursor) -> u64 {
    let f = |v: f64| ((v.round_ties_even() as i64) & 0x1f_ffff) as u64;
    f(c.x) | (f(c.y) << 21) | (f(c.z) << 42)
}

fn unpack(a: u64) -> Cursor {
    let f = |v: u64| {
        let v = (v & 0x1f_ffff) as i64;
        (if v >= 0x10_0000 { v - 0x20_0000 } else { v }) as f64
    };
    Cursor {
        x: f(a),
        y: f(a >> 21),
        z: f(a >> 42),
    }
}

fn shown(c: Cursor) -> String {
    format!(
        "({} {} {})",
        c.x.round_ties_even() as i64,
        c.y.round_ties_even() as i64,
        c.z.round_ties_even() as i64
    )
}

impl Kernel {
    /// The motor module moved the cursor to `to` (now).
    pub(crate) fn mouse_move(&mut self, delay: u64, to: Cursor) {
        // Only a line that prints needs the name.
        let model = if self.would_trace(crate::trace::Level::High) {
            self.model_name.to_ascii_uppercase()
        } else {
            String::new()
        };
        self.schedule_device_event(
            crate::modules::column_id("MOUSE"),
            delay,
            MOVE,
            pack(to),
            || format!("move-cursor {model} mouse {}", shown(to)),
        );
    }

    /// A finger presses the mouse button `delay` ms from now.
    pub(crate) fn mouse_click_after(&mut self, delay: u64, finger: Finger) {
        let Some(at) = self.devices.cursor else {
            return;
        };
        // Only a line that prints needs the name.
        let model = if self.would_trace(crate::trace::Level::High) {
            self.model_name.to_ascii_uppercase()
        } else {
            String::new()
        };
        self.schedule_device_event(
            crate::modules::column_id("MOUSE"),
            delay,
            CLICK,
            finger as u64,
            || format!("click-mouse {model} {} {}", shown(at), finger.name()),
        );
    }
}

/// The module of the MOUSE column: carries out moves and clicks, and owns
/// `:needs-mouse` (kept here too, for `sgp` to print).
#[derive(Clone, Default)]
pub(crate) struct MouseDevice {
    needs_mouse: bool,
}

impl Module for MouseDevice {
    fn roots(&self, _roots: &mut crate::module::Roots) -> bool {
        // Holds no chunk; its events carry positions and buttons.
        true
    }
    fn name(&self) -> &str {
        "MOUSE"
    }
    fn event(&mut self, k: &mut Kernel, _me: ModuleId, code: u32, arg: u64) {
        match code {
            MOVE => {
                let to = unpack(arg);
                if k.devices.cursor.is_some() {
                    k.devices.cursor = Some(to);
                }
                k.signal_tasks(Signal::CursorMoved(to));
            }
            CLICK => {
                let Some(at) = k.devices.cursor else { return };
                let finger = [
                    Finger::Index,
                    Finger::Middle,
                    Finger::Ring,
                    Finger::Pinkie,
                    Finger::Thumb,
                ]
                .get(arg as usize)
                .copied()
                .unwrap_or(Finger::Index);
                super::window::click(k, at);
                k.signal_tasks(Signal::Click {
                    cursor: at,
                    finger: finger.name(),
                });
            }
            _ => {}
        }
    }
    fn set_param(
        &mut self,
        k: &mut Kernel,
        name: &str,
        value: &actr_reader::Sexpr,
    ) -> Option<Result<(), String>> {
        match name {
            "NEEDS-MOUSE" => {
                self.needs_mouse = !value.is_nil();
                k.devices.needs_mouse = self.needs_mouse;
                Some(Ok(()))
            }
            _ => None,
        }
    }
    fn get_param(&self, name: &str) -> Option<String> {
        (name == "NEEDS-MOUSE").then(|| if self.needs_mouse { "T" } else { "NIL" }.to_string())
    }
    crate::module_any!();
    crate::module_copy!();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packed_positions_come_back() {
        for c in [
            Cursor {
                x: 470.0,
                y: 430.0,
                z: 1080.0,
            },
            Cursor {
                x: -3.0,
                y: 0.0,
                z: 1080.0,
            },
        ] {
            assert_eq!(unpack(pack(c)), c);
        }
    }
}
