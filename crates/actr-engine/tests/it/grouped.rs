//! The end-to-end check of spec §2.3 and §3.5: the unit 5 grouped-recall
//! task (nine items in three groups, partial matching on the position,
//! transient noise 0.15, `:seed (77093543977 39813)`). The reference draws
//! noise 0.11740411 for ITEM6 when the second item of group 2 is asked
//! for (so ITEM6 wins over ITEM5: an error of commission) and −0.5353896
//! for ITEM9 (below the threshold: an error of omission), and recalls
//! 1 2 3 4 6 5 7 8. The productions below are our own wording of the task.

use crate::run;

const GROUPED: &str = r#"
(clear-all)
(define-model grouped-recall
  (sgp :rt -.5 :ans .15 :esc t :mp 1.0 :act t
       :declarative-num-finsts 15 :declarative-finst-span 20
       :trace-detail low)
  (sgp :seed (77093543977 39813))
  (chunk-type task group element list group-position)
  (chunk-type group parent position id)
  (chunk-type item name group position)
  (chunk-type list)
  (add-dm
   (list isa list)
   (first isa chunk) (second isa chunk) (third isa chunk) (fourth isa chunk)
   (group1 isa group parent list position first id group1)
   (group2 isa group parent list position second id group2)
   (group3 isa group parent list position third id group3)
   (item1 isa item name "1" group group1 position first)
   (item2 isa item name "2" group group1 position second)
   (item3 isa item name "3" group group1 position third)
   (item4 isa item name "4" group group2 position first)
   (item5 isa item name "5" group group2 position second)
   (item6 isa item name "6" group group2 position third)
   (item7 isa item name "7" group group3 position first)
   (item8 isa item name "8" group group3 position second)
   (item9 isa item name "9" group group3 position third)
   (task isa task list list))
  (p ask-for-group-one
     =goal> isa task list =list
     ?retrieval> buffer empty state free - state error
   ==>
     =goal> group-position first
     +retrieval> isa group parent =list position first)
  (p begin-group
     =goal> isa task
     =retrieval> isa group id =group
   ==>
     =goal> group =group element first
     +retrieval> isa item :recently-retrieved nil group =group position first)
  (p say-first
     =goal> isa task element first group =group
     =retrieval> isa item name =name
   ==>
     =goal> element second
     +retrieval> isa item group =group position second :recently-retrieved nil
     !output! (=name))
  (p say-second
     =goal> isa task element second group =group
     =retrieval> isa item name =name
   ==>
     =goal> element third
     +retrieval> isa item group =group position third :recently-retrieved nil
     !output! (=name))
  (p say-third
     =goal> isa task element third group =group
     =retrieval> isa item name =name
   ==>
     =goal> element fourth
     +retrieval> isa item group =group position fourth :recently-retrieved nil
     !output! (=name))
  (p ask-for-group-two
     =goal> isa task group-position first list =list
     ?retrieval> state error
   ==>
     =goal> group-position second
     +retrieval> isa group parent =list position second)
  (p ask-for-group-three
     =goal> isa task group-position second list =list
     ?retrieval> state error
   ==>
     =goal> group-position third
     +retrieval> isa group parent =list position third)
  (goal-focus task)
  (set-similarities (first second -0.5) (second third -0.5) (first third -1)))
(run 20)
"#;

/// The transient noise drawn for `chunk` in the activation trace, in order.
fn noises_for(text: &str, chunk: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut current = "";
    for l in text.lines() {
        if let Some(c) = l.strip_prefix("Computing activation for chunk ") {
            current = c.trim();
        } else if let Some(n) = l.strip_prefix("Adding transient noise ") {
            if current == chunk {
                out.push(n.trim().to_string());
            }
        }
    }
    out
}

#[test]
fn grouped_recall_makes_the_reference_errors() {
    let r = run(GROUPED);
    let text = r.text();
    let recalled: Vec<&str> = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix('"')?.strip_suffix('"'))
        .collect();
    assert_eq!(recalled, ["1", "2", "3", "4", "6", "5", "7", "8"]);
    assert!(noises_for(&text, "ITEM6").iter().any(|n| n == "0.11740411"));
    assert!(noises_for(&text, "ITEM9").iter().any(|n| n == "-0.5353896"));
}
