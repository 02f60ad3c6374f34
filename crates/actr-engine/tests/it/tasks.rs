//! Tasks written in Rust: the choice-reaction example of docs/engine.md,
//! run as the engine's users would run it.

#[path = "../../examples/choice_reaction.rs"]
mod choice_reaction;

use actr_engine::Output;

#[test]
fn the_model_answers_every_letter_with_its_key() {
    let trials = choice_reaction::run_experiment(12, Output::sink()).expect("the example runs");
    assert_eq!(trials.len(), 12);
    for t in &trials {
        let want = if t.stimulus == "X" { "f" } else { "j" };
        assert_eq!(t.key, want, "{t:?}");
    }
    assert!(trials.iter().any(|t| t.stimulus == "X") && trials.iter().any(|t| t.stimulus == "O"));
}

#[test]
fn response_times_follow_the_motor_preparation() {
    // Attend (50 ms) + encode (85) + press-key fires (50) + preparation
    // (50 per feature) + initiation (50) + key closure (10): 3 features for
    // the first punch, none for the same key again, 2 for the other hand.
    // From the second trial on, the letter appears where attention stayed
    // after the failed re-encoding of the cleared window: vision re-encodes
    // it first (85 ms busy), as ACT-R does, before `attend` can fire.
    let trials = choice_reaction::run_experiment(12, Output::sink()).expect("the example runs");
    for (i, t) in trials.iter().enumerate() {
        let (features, reencoding) = match i {
            0 => (3, 0),
            _ if trials[i - 1].key == t.key => (0, 85),
            _ => (2, 85),
        };
        assert_eq!(
            t.rt_ms,
            245 + reencoding + 50 * features,
            "trial {i}: {t:?}"
        );
    }
}
