//! The vision module's lock (ACT-R 7.27.7's `warn-vision`, `lock-vision`,
//! `unlock-vision`; issue 12): from the conflict resolution that selects a
//! production requesting the visual buffer until that request, a change of
//! the visicon is held: its `proc-display` event comes, but stuffing,
//! re-encoding and `visicon-update` wait for the end of the firing's time
//! step (after its conflict resolution).

use crate::{assert_lines_in_order, line, run};

/// The goal selects `look` at 0.000 (it fires at 0.050); at 0.020, between
/// the two, a feature appears.
fn model(request: &str) -> String {
    format!(
        "(clear-all)
(define-model lock
  (sgp :trace-detail high)
  (chunk-type step s)
  (define-chunks (a) (b))
  (add-dm (g isa step s a))
  (goal-focus g)
  (p look =goal> s a ==> =goal> s b {request}))
(run 0.02)
(add-visicon-features '(screen-x 10 screen-y 20 kind text value \"x\"))
(run 1)
"
    )
}

#[test]
fn a_selected_visual_request_holds_a_display_change_until_it_fires() {
    let r = run(&model("+visual> cmd clear"));
    let text = r.text();
    assert_lines_in_order(
        &text,
        &[
            line(0, "PROCEDURAL", "PRODUCTION-SELECTED LOOK"),
            line(20, "VISION", "proc-display"),
            line(50, "PROCEDURAL", "PRODUCTION-FIRED LOOK"),
            line(50, "PROCEDURAL", "MODULE-REQUEST VISUAL"),
            line(50, "PROCEDURAL", "CONFLICT-RESOLUTION"),
            line(50, "VISION", "SET-BUFFER-CHUNK VISUAL-LOCATION CHUNK0 NIL"),
            line(50, "VISION", "visicon-update"),
        ],
    );
    assert!(
        !text.contains("     0.020   VISION                 visicon-update"),
        "{text}"
    );
}

#[test]
fn without_a_visual_request_the_change_is_processed_at_once() {
    for request in ["", "+visual-location> kind text"] {
        let r = run(&model(request));
        let text = r.text();
        assert_lines_in_order(
            &text,
            &[
                line(20, "VISION", "proc-display"),
                line(20, "VISION", "visicon-update"),
                line(50, "PROCEDURAL", "PRODUCTION-FIRED LOOK"),
            ],
        );
    }
}
