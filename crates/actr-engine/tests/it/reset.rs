//! `(reset)`: the model's definition is evaluated again and the clock goes
//! back to 0 (spec §6), so a seeded model runs again exactly as before;
//! commands given after the definition are not repeated.

use crate::run;

const NOISY: &str = "
(clear-all)
(define-model again
  (sgp :esc t :ans 0.4 :rt -2 :seed (4242 0) :trace-detail high)
  (chunk-type fact n)
  (chunk-type g state)
  (add-dm (a isa fact n 1) (b isa fact n 1) (c isa fact n 1) (go isa g state go))
  (p ask =goal> state go ?retrieval> state free buffer empty ==> =goal> state wait +retrieval> n 1)
  (p got =goal> state wait =retrieval> n 1 ==> =goal> state done)
  (goal-focus go))
";

#[test]
fn a_reset_model_runs_again_from_time_zero_with_the_same_stream() {
    let once = run(&format!("{NOISY}(run 2)")).text();
    let twice = run(&format!("{NOISY}(run 2)\n(reset)\n(run 2)")).text();
    assert!(
        once.contains("RETRIEVED-CHUNK"),
        "the model retrieves:\n{once}"
    );
    assert_eq!(twice, format!("{once}{once}"));
}

#[test]
fn commands_after_the_definition_are_not_repeated_by_reset() {
    // The top-level goal-focus is gone after the reset: nothing fires.
    let src = NOISY.replace("(goal-focus go))", ")") + "(goal-focus go)\n(reset)\n(run 1)";
    let r = run(&src);
    assert!(!r.text().contains("PRODUCTION-FIRED"), "{}", r.text());
}
