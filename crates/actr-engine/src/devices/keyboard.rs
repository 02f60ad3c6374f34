//! The keyboard device (`'("motor" "keyboard")`, trace column KEYBOARD):
//! ACT-R's key layout in key units, the movement `press-key` makes for each
//! key, and the `output-key` signal when a finger strikes a key.

use crate::kernel::Kernel;
use crate::module::{Module, ModuleId};

/// A hand of the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Hand {
    Left,
    Right,
}

impl Hand {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Hand::Left => "LEFT",
            Hand::Right => "RIGHT",
        }
    }
    pub(crate) fn from_name(s: &str) -> Option<Hand> {
        match s {
            "LEFT" => Some(Hand::Left),
            "RIGHT" => Some(Hand::Right),
            _ => None,
        }
    }
}

/// A finger, in the order of the hands' offset tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Finger {
    Index = 0,
    Middle = 1,
    Ring = 2,
    Pinkie = 3,
    Thumb = 4,
}

impl Finger {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Finger::Index => "INDEX",
            Finger::Middle => "MIDDLE",
            Finger::Ring => "RING",
            Finger::Pinkie => "PINKIE",
            Finger::Thumb => "THUMB",
        }
    }
    pub(crate) fn from_name(s: &str) -> Option<Finger> {
        Some(match s {
            "INDEX" => Finger::Index,
            "MIDDLE" => Finger::Middle,
            "RING" => Finger::Ring,
            "PINKIE" => Finger::Pinkie,
            "THUMB" => Finger::Thumb,
            _ => return None,
        })
    }
}

/// Finger offsets from the hand's location (index, middle, ring, pinkie, thumb).
pub(crate) type Offsets = [(f64, f64); 5];

/// Where a hand rests on the keyboard.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Home {
    pub at: (f64, f64),
    pub offsets: Offsets,
}

pub(crate) const LEFT_HOME: Home = Home {
    at: (4.0, 4.0),
    offsets: [
        (0.0, 0.0),
        (-1.0, 0.0),
        (-2.0, 0.0),
        (-3.0, 0.0),
        (1.0, 2.0),
    ],
};
pub(crate) const RIGHT_HOME: Home = Home {
    at: (7.0, 4.0),
    offsets: [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 0.0), (-1.0, 2.0)],
};
pub(crate) const KEYPAD: Home = Home {
    at: (19.0, 4.0),
    offsets: [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 1.0), (0.0, 2.0)],
};

/// The movement `press-key` makes for a key.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Stroke {
    Punch(Hand, Finger),
    PeckRecoil(Hand, Finger, f64, f64),
}

use Finger::{Index as I, Middle as M, Pinkie as P, Ring as R, Thumb as T};
use Hand::{Left as L, Right as Rt};

const fn punch(h: Hand, f: Finger, home: Home) -> Option<(Stroke, Home)> {
    Some((Stroke::Punch(h, f), home))
}
const fn recoil(h: Hand, f: Finger, r: f64, theta: f64, home: Home) -> Option<(Stroke, Home)> {
    Some((Stroke::PeckRecoil(h, f, r, theta), home))
}

/// One key: its cell, its names (the first is printed), whether the names
/// find this cell (otherwise the cell only names the key), and its stroke.
type KeyDef = (
    u8,
    u8,
    &'static [&'static str],
    bool,
    Option<(Stroke, Home)>,
);

const LH: Home = LEFT_HOME;
const RH: Home = RIGHT_HOME;
const KP: Home = KEYPAD;

// The angles are the reference's table values (3.14 is not quite π).
#[rustfmt::skip]
#[allow(clippy::approx_constant)]
const KEYS: &[KeyDef] = &[
    (0, 0, &["ESC", "ESCAPE"], true, None),
    (2, 0, &["F1"], true, None), (3, 0, &["f2"], true, None), (4, 0, &["f3"], true, None),
    (5, 0, &["f4"], true, None), (7, 0, &["F5"], true, None), (8, 0, &["f6"], true, None),
    (9, 0, &["f7"], true, None), (10, 0, &["f8"], true, None), (12, 0, &["F9"], true, None),
    (13, 0, &["f10"], true, None), (14, 0, &["f11"], true, None), (15, 0, &["f12"], true, None),
    (17, 0, &["f13", "print-screen"], true, None), (18, 0, &["f14", "scroll-lock"], true, None),
    (19, 0, &["f15", "pause"], true, None),
    (0, 2, &["`", "backquote"], true, recoil(L, P, 2.24, -2.03, LH)),
    (1, 2, &["1"], true, recoil(L, P, 2.0, -1.57, LH)),
    (2, 2, &["2"], true, recoil(L, R, 2.0, -1.57, LH)),
    (3, 2, &["3"], true, recoil(L, M, 2.0, -1.57, LH)),
    (4, 2, &["4"], true, recoil(L, I, 2.0, -1.57, LH)),
    (5, 2, &["5"], true, recoil(L, I, 2.24, -1.11, LH)),
    (6, 2, &["6"], true, recoil(Rt, I, 2.24, -2.03, RH)),
    (7, 2, &["7"], true, recoil(Rt, I, 2.0, -1.57, RH)),
    (8, 2, &["8"], true, recoil(Rt, M, 2.0, -1.57, RH)),
    (9, 2, &["9"], true, recoil(Rt, R, 2.0, -1.57, RH)),
    (10, 2, &["0"], true, recoil(Rt, P, 2.0, -1.57, RH)),
    (11, 2, &["-", "hyphen"], true, recoil(Rt, P, 2.24, -1.11, RH)),
    (12, 2, &["=", "equal"], true, recoil(Rt, P, 2.83, -0.78, RH)),
    (13, 2, &["delete"], true, recoil(Rt, P, 3.6, -0.59, RH)),
    (15, 2, &["help"], true, None), (16, 2, &["home"], true, None), (17, 2, &["pageup"], true, None),
    (19, 2, &["clear"], true, recoil(Rt, I, 2.0, -1.57, KP)),
    (20, 2, &["keypad-=", "keypad-equal"], true, recoil(Rt, M, 2.0, -1.57, KP)),
    (21, 2, &["keypad-/", "keypad-slash", "keypad-divide"], true, recoil(Rt, R, 2.0, -1.57, KP)),
    (22, 2, &["keypad-*", "keypad-asterisk", "keypad-times"], true, recoil(Rt, P, 3.0, -1.57, KP)),
    (0, 3, &["tab"], true, recoil(L, P, 1.41, -2.36, LH)),
    (1, 3, &["q"], true, recoil(L, P, 1.0, -1.57, LH)),
    (2, 3, &["w"], true, recoil(L, R, 1.0, -1.57, LH)),
    (3, 3, &["e"], true, recoil(L, M, 1.0, -1.57, LH)),
    (4, 3, &["r"], true, recoil(L, I, 1.0, -1.57, LH)),
    (5, 3, &["t"], true, recoil(L, I, 1.41, -0.79, LH)),
    (6, 3, &["y"], true, recoil(Rt, I, 1.41, -2.36, RH)),
    (7, 3, &["u"], true, recoil(Rt, I, 1.0, -1.57, RH)),
    (8, 3, &["i"], true, recoil(Rt, M, 1.0, -1.57, RH)),
    (9, 3, &["o"], true, recoil(Rt, R, 1.0, -1.57, RH)),
    (10, 3, &["p"], true, recoil(Rt, P, 1.0, -1.57, RH)),
    (11, 3, &["[", "left-bracket"], true, recoil(Rt, P, 1.41, -0.78, RH)),
    (12, 3, &["]", "right-bracket"], true, recoil(Rt, P, 2.24, -0.46, RH)),
    (13, 3, &["\\", "backslash"], true, recoil(Rt, P, 3.16, -0.32, RH)),
    (15, 3, &["forward-delete", "del"], true, None), (16, 3, &["end"], true, None),
    (17, 3, &["pagedown"], true, None),
    (19, 3, &["keypad-7"], true, recoil(Rt, I, 1.0, -1.57, KP)),
    (20, 3, &["keypad-8"], true, recoil(Rt, M, 1.0, -1.57, KP)),
    (21, 3, &["keypad-9"], true, recoil(Rt, R, 1.0, -1.57, KP)),
    (22, 3, &["keypad--", "keypad-minus", "keypad-hyphen"], true, recoil(Rt, P, 2.0, -1.57, KP)),
    (0, 4, &["caps-lock"], true, recoil(L, P, 1.0, 3.14, LH)),
    (1, 4, &["a"], true, punch(L, P, LH)),
    (2, 4, &["s"], true, punch(L, R, LH)),
    (3, 4, &["d"], true, punch(L, M, LH)),
    (4, 4, &["f"], true, punch(L, I, LH)),
    (5, 4, &["g"], true, recoil(L, I, 1.0, 0.0, LH)),
    (6, 4, &["h"], true, recoil(Rt, I, 1.0, 3.14, RH)),
    (7, 4, &["j"], true, punch(Rt, I, RH)),
    (8, 4, &["k"], true, punch(Rt, M, RH)),
    (9, 4, &["l"], true, punch(Rt, R, RH)),
    (10, 4, &[";", "semicolon"], true, punch(Rt, P, RH)),
    (11, 4, &["'", "quote"], true, recoil(Rt, P, 1.0, 0.0, RH)),
    (12, 4, &["return", "newline"], true, recoil(Rt, P, 2.0, 0.0, RH)),
    (13, 4, &["return", "newline"], false, None),
    (19, 4, &["keypad-4"], true, punch(Rt, I, KP)),
    (20, 4, &["keypad-5"], true, punch(Rt, M, KP)),
    (21, 4, &["keypad-6"], true, punch(Rt, R, KP)),
    (22, 4, &["keypad-+", "keypad-plus"], true, recoil(Rt, P, 1.0, -1.57, KP)),
    (0, 5, &["shift", "left-shift"], true, recoil(L, P, 1.41, 2.36, LH)),
    (1, 5, &["z"], true, recoil(L, P, 1.0, 1.57, LH)),
    (2, 5, &["x"], true, recoil(L, R, 1.0, 1.57, LH)),
    (3, 5, &["c"], true, recoil(L, M, 1.0, 1.57, LH)),
    (4, 5, &["v"], true, recoil(L, I, 1.0, 1.57, LH)),
    (5, 5, &["b"], true, recoil(L, I, 1.41, 0.79, LH)),
    (6, 5, &["n"], true, recoil(Rt, I, 1.41, 2.36, RH)),
    (7, 5, &["m"], true, recoil(Rt, I, 1.0, 1.57, RH)),
    (8, 5, &[",", "comma"], true, recoil(Rt, M, 1.0, 1.57, RH)),
    (9, 5, &[".", "period", "dot"], true, recoil(Rt, R, 1.0, 1.57, RH)),
    (10, 5, &["/", "slash"], true, recoil(Rt, P, 1.0, 1.57, RH)),
    (11, 5, &["right-shift"], true, recoil(Rt, P, 1.41, 0.78, RH)),
    (12, 5, &["right-shift"], false, None), (13, 5, &["right-shift"], false, None),
    (16, 5, &["up-arrow"], true, None),
    (19, 5, &["keypad-1"], true, recoil(Rt, I, 1.0, 1.57, KP)),
    (20, 5, &["keypad-2"], true, recoil(Rt, M, 1.0, 1.57, KP)),
    (21, 5, &["keypad-3"], true, recoil(Rt, R, 1.0, 1.57, KP)),
    (22, 5, &["enter", "keypad-enter"], true, punch(Rt, P, KP)),
    (0, 6, &["control", "left-control"], true, recoil(L, P, 2.24, 2.03, LH)),
    (1, 6, &["option", "left-option"], true, recoil(L, P, 2.0, 1.57, LH)),
    (2, 6, &["command", "left-command"], true, recoil(L, R, 2.0, 1.57, LH)),
    (3, 6, &["space"], false, None), (4, 6, &["space"], false, None),
    (5, 6, &["space"], true, punch(L, T, LH)),
    (6, 6, &["space"], false, None), (7, 6, &["space"], false, None),
    (8, 6, &["space"], false, None), (9, 6, &["space"], false, None),
    (10, 6, &["space"], false, None),
    (11, 6, &["right-command"], true, recoil(Rt, P, 2.24, 1.11, RH)),
    (12, 6, &["right-option"], true, recoil(Rt, P, 2.83, 0.78, RH)),
    (13, 6, &["right-control"], true, recoil(Rt, P, 3.6, 0.59, RH)),
    (15, 6, &["left-arrow"], true, None), (16, 6, &["down-arrow"], true, None),
    (17, 6, &["right-arrow"], true, None),
    (19, 6, &["keypad-0"], true, punch(Rt, T, KP)),
    (20, 6, &["keypad-0"], false, None),
    (21, 6, &["keypad-.", "keypad-dot", "keypad-period"], true, recoil(Rt, R, 2.0, 1.57, KP)),
    (22, 6, &["enter", "keypad-enter"], false, None),
];

/// The first key that each name (lower case) finds, and the first key of
/// each cell: built once, so that a key press costs a lookup, not a scan of
/// the table.
struct KeyIndex {
    /// Fx-hashed: a press looks its key up by a name of a letter or two.
    by_name: crate::symbols::FxHashMap<String, usize>,
    /// `cells[y][x]`: the index of the first key at the cell.
    cells: [[Option<u8>; 23]; 7],
}

fn key_index() -> &'static KeyIndex {
    static INDEX: std::sync::OnceLock<KeyIndex> = std::sync::OnceLock::new();
    INDEX.get_or_init(|| {
        let mut index = KeyIndex {
            by_name: crate::symbols::FxHashMap::default(),
            cells: [[None; 23]; 7],
        };
        for (i, k) in KEYS.iter().enumerate() {
            let cell = &mut index.cells[usize::from(k.1)][usize::from(k.0)];
            if cell.is_none() {
                *cell = Some(i as u8);
            }
            if k.3 {
                for n in k.2 {
                    index.by_name.entry(n.to_ascii_lowercase()).or_insert(i);
                }
            }
        }
        index
    })
}

/// The first key (that names find) named `name`, case-insensitively.
fn key_named(name: &str) -> Option<&'static KeyDef> {
    let index = key_index();
    let found = if name.bytes().any(|b| b.is_ascii_uppercase()) {
        index.by_name.get(&name.to_ascii_lowercase())
    } else {
        index.by_name.get(name)
    };
    found.map(|&i| &KEYS[i])
}

/// A key by name (case-insensitive): its stroke and start position.
pub(crate) fn stroke_for(name: &str) -> Option<(Stroke, Home)> {
    key_named(name).and_then(|k| k.4)
}

/// The cell a key's name finds (case-insensitive).
pub(crate) fn location_of(name: &str) -> Option<(f64, f64)> {
    key_named(name).map(|k| (f64::from(k.0), f64::from(k.1)))
}

/// The index in [`KEYS`] of the first key at a cell.
fn key_index_at(x: f64, y: f64) -> Option<usize> {
    let (x, y) = (x.round_ties_even(), y.round_ties_even());
    if !(0.0..23.0).contains(&x) || !(0.0..7.0).contains(&y) {
        return None;
    }
    key_index().cells[y as usize][x as usize].map(usize::from)
}

/// The key at a cell, as the keyboard prints it.
#[cfg(test)]
pub(crate) fn key_at(x: f64, y: f64) -> Option<&'static str> {
    key_index_at(x, y).map(|i| KEYS[i].2[0])
}

/// `install-device '("motor" "keyboard")`. The hands start at home; a
/// hand with no device of its own is on the keyboard once one exists.
pub(crate) fn install(k: &mut Kernel) {
    k.devices.keyboard = true;
}

const OUTPUT_KEY: u32 = 1;

impl Kernel {
    /// A finger strikes the keyboard at `(x, y)`, `delay` ms from now:
    /// `output-key` then.
    pub(crate) fn keyboard_strike_after(&mut self, delay: u64, x: f64, y: f64) {
        match key_index_at(x, y) {
            Some(index) => {
                let key = KEYS[index].2[0];
                let index = index as u64;
                // Only a line that prints needs the name.
        let model = if self.would_trace(crate::trace::Level::High) {
            self.model_name.to_ascii_uppercase()
        } else {
            String::new()
        };
                self.schedule_device_event(
                    keyboard_column(),
                    delay,
                    OUTPUT_KEY,
                    index,
                    || format!("output-key {model} {key}"),
                );
            }
            None => self.warn(&format!(
                "Keyboard device did not get signaled with a valid keyboard location for normal actions: ({x} {y})"
            )),
        }
    }
}

/// The KEYBOARD column's module id, found once in the table of built-in
/// modules (a fixed table: the same id for every model).
fn keyboard_column() -> ModuleId {
    static ID: std::sync::OnceLock<ModuleId> = std::sync::OnceLock::new();
    *ID.get_or_init(|| crate::modules::column_id("KEYBOARD"))
}

/// The module of the KEYBOARD column: delivers `output-key`.
#[derive(Clone, Default)]
pub(crate) struct KeyboardDevice;

impl Module for KeyboardDevice {
    fn roots(&self, _roots: &mut crate::module::Roots) -> bool {
        // Holds no chunk; its events carry keys.
        true
    }
    fn name(&self) -> &str {
        "KEYBOARD"
    }
    fn event(&mut self, k: &mut Kernel, _me: ModuleId, code: u32, arg: u64) {
        if code == OUTPUT_KEY {
            if let Some(key) = KEYS.get(arg as usize) {
                k.signal_tasks(crate::devices::Signal::Key(key.2[0]));
            }
        }
    }
    crate::module_any!();
    crate::module_copy!();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn home_row_keys_are_punches_and_others_recoil() {
        assert_eq!(stroke_for("A").map(|s| s.0), Some(Stroke::Punch(L, P)));
        assert_eq!(
            stroke_for("g").map(|s| s.0),
            Some(Stroke::PeckRecoil(L, I, 1.0, 0.0))
        );
        assert_eq!(stroke_for("no-such-key"), None);
        assert_eq!(stroke_for("F1"), None, "a key without a stroke");
    }

    #[test]
    fn names_find_the_first_key_that_names_find() {
        assert_eq!(location_of("RETURN"), Some((12.0, 4.0)));
        assert_eq!(location_of("Space"), Some((5.0, 6.0)));
        assert_eq!(location_of("enter"), Some((22.0, 5.0)));
        assert_eq!(location_of("keypad-0"), Some((19.0, 6.0)));
        assert_eq!(location_of("F1"), Some((2.0, 0.0)));
        assert_eq!(location_of("no-such-key"), None);
        assert_eq!(key_at(22.0, 6.0), Some("enter"));
        assert_eq!(key_at(22.6, 4.0), None, "past the last column");
        assert_eq!(key_at(-0.4, 0.2), Some("ESC"));
    }

    #[test]
    fn cells_name_their_first_key() {
        assert_eq!(key_at(6.0, 6.0), Some("space"));
        assert_eq!(key_at(13.0, 4.0), Some("return"));
        assert_eq!(key_at(4.02, 1.99), Some("4"));
        assert_eq!(
            key_at(4.0 + 1.41 * (-0.79f64).cos(), 4.0 + 1.41 * (-0.79f64).sin()),
            Some("t")
        );
        assert_eq!(key_at(1.0, 1.0), None);
    }
}
