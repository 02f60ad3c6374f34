//! `maze check`: what a maze file means for the robot, and whether it
//! works for it.

use robot::Color;

use crate::geom::Dir;
use crate::maze::{CellKind, Maze, FLOOR, SOLID};
use crate::sim::Body;

/// A problem `maze check` found, with the header key whose value causes it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// `"cell"` or `"patch"`, or `"map"` for the drawing itself.
    pub key: &'static str,
    pub message: String,
}

/// What the maze's geometry means for a robot body.
#[derive(Clone, Debug, PartialEq)]
pub struct Clearances {
    /// Ultrasonic reading at a cell centre facing a wall of the cell.
    pub closed_cm: f64,
    /// The least ultrasonic reading at a cell centre facing an open side.
    pub open_cm: f64,
    /// After the colour sensor first sees a wall-ahead patch, how far the
    /// robot can drive before its bumper touches the wall.
    pub stop_margin_cm: f64,
    /// The same margin as time at the body's speed (s).
    pub stop_margin_s: f64,
    /// White floor between the patches of two neighbouring cells (cm).
    pub gap_cm: f64,
    /// How far short of the cell centre the axle is when the colour sensor
    /// first sees a patch.
    pub sees_patch_before_center_cm: f64,
    /// When to stop after the colour sensor first sees a patch (ms at the
    /// body's speed), `(earliest, latest)`. Stopping `L` cm after the first
    /// sighting leaves the axle `half + ahead − L` short of the centre,
    /// which after a quarter turn is the robot's offset from the next
    /// corridor's centre line: it must not exceed half a patch, or the
    /// sensor passes beside the next patch (earliest: `L ≥ ahead`). The
    /// sensor must still be on the patch when it stops (latest: `L ≤ patch`).
    pub stop_window_ms: (f64, f64),
}

impl Maze {
    /// What this maze's cell and patch sizes mean for `body`.
    pub fn clearances(&self, body: &Body) -> Clearances {
        let c = f64::from(self.cell_cm);
        let half = f64::from(self.patch_cm) / 2.0;
        let stop = c / 2.0 + half + body.color_ahead_cm - body.bumper_ahead_cm;
        Clearances {
            closed_cm: c / 2.0 - body.ultrasonic_ahead_cm,
            open_cm: 1.5 * c - body.ultrasonic_ahead_cm,
            stop_margin_cm: stop,
            stop_margin_s: stop / body.speed_cm_s,
            gap_cm: c - 2.0 * half,
            sees_patch_before_center_cm: half + body.color_ahead_cm,
            stop_window_ms: (
                body.color_ahead_cm / body.speed_cm_s * 1000.0,
                (2.0 * half).min(stop) / body.speed_cm_s * 1000.0,
            ),
        }
    }

    /// Check that the floor markings agree with the walls everywhere they
    /// are sampled, and that the geometry suits `body`: the robot can turn
    /// in a cell, tell a wall from a way with its ultrasonic sensor, see
    /// every patch, and stop on a red patch before it touches the wall.
    pub fn check(&self, body: &Body) -> Vec<Problem> {
        let mut out = Vec::new();
        let c = f64::from(self.cell_cm);
        let half = f64::from(self.patch_cm) / 2.0;
        // Markings: centre shows the cell's marking, the middle of each
        // side shows plain floor.
        for cell in self.cells() {
            let (cx, cy) = self.cell_center(cell);
            let base = if self.kind(cell) == CellKind::Solid {
                SOLID
            } else {
                FLOOR
            };
            let want = self.marking(cell).unwrap_or(base);
            let got = self.floor_color(cx, cy);
            if got != want {
                out.push(Problem {
                    key: "map",
                    message: format!(
                        "cell {cell}: floor at the centre is {got}, the walls say {want}"
                    ),
                });
            }
            for d in Dir::ALL {
                let (dx, dy) = d.delta();
                let e = c / 2.0 - (c / 2.0 - half) / 2.0;
                let got = self.floor_color(cx + dx as f64 * e, cy + dy as f64 * e);
                if got != base {
                    out.push(Problem {
                        key: "patch",
                        message: format!(
                            "cell {cell}: no plain floor between the patch and the {d} side"
                        ),
                    });
                }
            }
            if cell == self.goal && self.marking(cell) != Some(Color::Blue) {
                out.push(Problem {
                    key: "map",
                    message: "the goal is not blue".into(),
                });
            }
        }
        let k = self.clearances(body);
        if body.swing_radius_cm() >= c / 2.0 {
            out.push(Problem {
                key: "cell",
                message: format!(
                    "cells of {c} cm are too small: turning on the spot the bumper sweeps a circle of radius {:.1} cm",
                    body.swing_radius_cm()
                ),
            });
        }
        if k.closed_cm < 3.0 || k.open_cm <= k.closed_cm * 2.0 {
            out.push(Problem {
                key: "cell",
                message: format!(
                    "the ultrasonic sensor cannot tell a wall ({:.0} cm) from an open way (≥ {:.0} cm)",
                    k.closed_cm, k.open_cm
                ),
            });
        }
        // The colour sensor is polled every 50 ms (the paper); a patch or a
        // gap must last two polls at full speed to be seen for sure.
        let seen = body.speed_cm_s * 0.1;
        if 2.0 * half < seen {
            out.push(Problem {
                key: "patch",
                message: format!(
                    "patches of {} cm pass under the sensor in less than two 50 ms polls",
                    self.patch_cm
                ),
            });
        }
        if k.gap_cm < seen {
            out.push(Problem {
                key: "patch",
                message: format!(
                    "only {:.1} cm of plain floor between neighbouring patches: the sensor may miss the change",
                    k.gap_cm
                ),
            });
        }
        if k.stop_window_ms.1 - k.stop_window_ms.0 < 200.0 {
            out.push(Problem {
                key: "patch",
                message: format!(
                    "patches of {} cm leave the robot only {:.0}–{:.0} ms after seeing one to stop on it \
                     and still find the next one after turning",
                    self.patch_cm, k.stop_window_ms.0, k.stop_window_ms.1
                ),
            });
        }
        if k.stop_margin_s < 0.25 {
            out.push(Problem {
                key: "patch",
                message: format!(
                    "after seeing a red patch the robot has only {:.2} s before it touches the wall",
                    k.stop_margin_s
                ),
            });
        }
        out
    }
}
