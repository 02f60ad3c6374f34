//! Three mechanisms that held-out models caught wrong (issue 12), each in
//! a small model of our own, asserting the reference's behaviour as the
//! specs state it.

use crate::{line, run};

/// Under `:ol nil` the reference list is a chunk's whole history, so
/// `sdp :reference-list` after `set-all-base-levels` leaves the count equal
/// to the list's length (the `:act` trace's "from N references").
#[test]
fn a_reference_list_set_under_ol_nil_sets_the_count() {
    let r = run("
(clear-all)
(define-model ledger
  (sgp :esc t :bll 0.5 :ol nil :act t :trace-detail low)
  (chunk-type entry page)
  (chunk-type task step)
  (add-dm (e1 isa entry page 1))
  (set-all-base-levels 4 -10)
  (sdp e1 :reference-list (-1 -3))
  (define-chunks (t1 isa task step 1))
  (p look =goal> step 1 ==> =goal> step 2 +retrieval> page 1)
  (goal-focus t1))
(sdp e1 :reference-count :reference-list)
(run 1)
");
    let text = r.text();
    assert!(
        text.starts_with(
            "Declarative parameters for chunk E1:\n :REFERENCE-COUNT  2\n :REFERENCE-LIST (-1.000 -3.000)\n"
        ),
        "{text}"
    );
    assert!(
        text.contains("Computing base-level from 2 references (-1.000 -3.000)"),
        "{text}"
    );
}

/// Under `:ol k` older references are only counted: setting the list
/// keeps the count (ref-ledger's E3).
#[test]
fn a_reference_list_set_under_ol_k_keeps_the_count() {
    let r = run("
(clear-all)
(define-model ledger
  (sgp :esc t :bll 0.5 :ol 2)
  (chunk-type entry page)
  (add-dm (e1 isa entry page 1))
  (set-all-base-levels 6 -10)
  (sdp e1 :reference-list (-1 -3)))
(sdp e1 :reference-count :reference-list)
");
    assert_eq!(
        r.text(),
        "Declarative parameters for chunk E1:\n :REFERENCE-COUNT  6\n :REFERENCE-LIST (-1.000 -3.000)\n"
    );
}

/// When the attended item has moved out of reach by the time it is
/// re-encoded, the vision module still reports the re-encoding of the
/// attended location (`Encoding-complete LOCATION NIL`), then finds nothing.
#[test]
fn re_encoding_a_feature_that_is_gone_names_the_attended_location() {
    let r = run("
(clear-all)
(define-model gone
  (sgp :trace-detail high)
  (chunk-type watch step)
  (define-chunks (w1 isa watch step 1))
  (add-visicon-features '(screen-x 50 screen-y 50 kind text value \"dot\" color red))
  (p look =goal> step 1 =visual-location> kind text ?visual> state free
     ==> =goal> step 2 +visual> cmd move-attention screen-pos =visual-location)
  (p seen =goal> step 2 =visual> value =v ==> =goal> step 3)
  (p lost =goal> step 3 ?visual> state error ==> =goal> step 4)
  (goal-focus w1))
(run 1)
(modify-visicon-features '(visicon-id0 screen-x 300))
(run 1)
");
    let text = r.text();
    let lines: Vec<&str> = text.lines().collect();
    let at = |ms: u64, details: &str| {
        lines
            .iter()
            .position(|l| *l == line(ms, "VISION", details))
            .unwrap_or_else(|| panic!("no {details} at {ms}:\n{text}"))
    };
    // Attended at 0.050, encoded at 0.135, SEEN fires at 0.185 (the run
    // ends there); the move is processed at 0.185 and re-encoded at 0.270.
    let encoded = at(270, "Encoding-complete CHUNK0-0 NIL");
    assert_eq!(
        lines.get(encoded + 1).copied(),
        Some(line(270, "VISION", "No visual-object found").as_str())
    );
    assert!(text.contains("PRODUCTION-FIRED LOST"), "{text}");
}

/// At one millisecond, a production fired (priority 0, scheduled at its
/// selection 50 ms earlier) and its actions run before the imaginal
/// module's delayed buffer setting (goal-style priority -100, scheduled
/// 200 ms earlier): FIVE's `-imaginal>` clears the still empty buffer,
/// then the new chunk arrives, so SAW-NOTE is selected, not NO-NOTE.
#[test]
fn a_production_fired_goes_before_the_imaginal_setting_of_the_same_millisecond() {
    let r = run("
(clear-all)
(define-model order
  (sgp :trace-detail high)
  (chunk-type task step)
  (chunk-type note kind)
  (define-chunks fresh (t1 isa task step 1))
  (p start =goal> step 1 ==> =goal> step 2 +imaginal> kind fresh)
  (p two =goal> step 2 ==> =goal> step 3)
  (p three =goal> step 3 ==> =goal> step 4)
  (p four =goal> step 4 ==> =goal> step 5)
  (p five =goal> step 5 ==> =goal> step 6 -imaginal>)
  (p saw-note =goal> step 6 =imaginal> kind fresh ==> =goal> step 7)
  (p no-note =goal> step 6 ?imaginal> buffer empty ==> =goal> step 7)
  (goal-focus t1))
(run 1)
");
    let text = r.text();
    let at_250: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("     0.250"))
        .map(|l| &l[13..])
        .collect();
    assert_eq!(
        at_250,
        [
            "PROCEDURAL             PRODUCTION-FIRED FIVE",
            "PROCEDURAL             MOD-BUFFER-CHUNK GOAL",
            "PROCEDURAL             CLEAR-BUFFER IMAGINAL",
            "IMAGINAL               SET-BUFFER-CHUNK-FROM-SPEC IMAGINAL ",
            "PROCEDURAL             CONFLICT-RESOLUTION",
            "PROCEDURAL             PRODUCTION-SELECTED SAW-NOTE",
            "PROCEDURAL             BUFFER-READ-ACTION GOAL",
            "PROCEDURAL             BUFFER-READ-ACTION IMAGINAL",
        ],
        "{text}"
    );
    assert_eq!(r.warnings.text(), "");
}
