//! A long run keeps what it keeps on purpose (issue 14): a model that
//! retrieves a chunk and harvests it, again and again, makes a buffer copy
//! per retrieval (a production names `=retrieval`), and every copy merges
//! back into its original at the clear. The copies' slots are given back;
//! their records (name, alias) stay (docs/cli.md).

use crate::run;

/// Ten seconds a loop (two firings of `:dat 5`): 10 000 retrievals in
/// 100 000 s of model time.
const LOOP: &str = "(define-model loop
  (sgp :v nil :dat 5)
  (chunk-type fact n)
  (chunk-type task state seen)
  (add-dm (f1 isa fact n 1) (g isa task state ask))
  (p ask
     =goal> state ask
     ?retrieval> state free
  ==>
     =goal> state harvest
     +retrieval> isa fact n 1)
  (p harvest
     =goal> state harvest
     =retrieval> n 1
  ==>
     =goal> state ask seen =retrieval)
  (goal-focus g))
";

#[test]
fn retrieval_copies_merged_back_give_back_their_slots() {
    let short = run(&format!("{LOOP}(run 1000)\n"));
    let long = run(&format!("{LOOP}(run 100000)\n"));
    let (short, long) = (short.model().kernel(), long.model().kernel());
    let store = long.chunks();
    assert!(store.len() > 10_000, "the loop ran: {} chunks", store.len());
    assert!(store.released() >= 9_999, "{} released", store.released());
    assert_eq!(
        store.holding_slots(),
        short.chunks().holding_slots(),
        "100 times the run, the same chunks holding slots ({} of {} after 100 000 s)",
        store.holding_slots(),
        store.len()
    );
    assert_eq!(long.dm().len(), 2, "f1 and g: nothing else is new");
}

#[test]
fn a_released_copy_still_names_the_chunk_it_merged_into() {
    let r = run(&format!("{LOOP}(run 100)\n"));
    let k = r.model().kernel();
    let copy = crate::chunk(k, "F1-0");
    assert!(k.chunks().released() > 0);
    assert_eq!(k.chunk_name(copy), "F1");
    let one = Some(actr_engine::Value::Int(1));
    assert_eq!(k.chunk_slot_value(copy, "n"), one);
    let n = k.names().find_slot("N").expect("slot N");
    assert_eq!(k.chunks().chunk(copy).get(n), one);
    // The goal's slot holds the last copy, which reads as F1 too.
    let goal = crate::chunk(k, "GOAL-CHUNK0");
    let seen = k.chunk_slot_value(goal, "seen").and_then(|v| v.as_chunk());
    let seen = seen.expect("the goal saw a retrieval");
    assert_ne!(seen, copy);
    assert_eq!(k.chunk_name(seen), "F1");
    assert_eq!(k.chunks().chunk(seen).get(n), one);
}

#[test]
fn without_name_normalizing_the_copies_keep_their_slots() {
    let r = run(&format!(
        "{}(run 1000)\n",
        LOOP.replace(":dat 5", ":dat 5 :ncnar nil")
    ));
    let store = r.model().kernel().chunks();
    assert_eq!(store.released(), 0);
    assert_eq!(store.holding_slots(), store.len());
}
