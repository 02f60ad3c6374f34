//! The printing commands `dm`, `sdm` and `buffer-chunk`, in the reference's
//! formats: a chunk is its name, then `   SLOT  VALUE` per slot in slot
//! order, then a blank line; DM is listed newest slot signature first,
//! newest chunk first; `buffer-chunk` shows `BUFFER: CHUNK [COPIED-FROM]`.

use crate::run;

const MODEL: &str = "
(clear-all)
(define-model printing
  (sgp :v nil)
  (chunk-type pair first second)
  (chunk-type range start end count)
  (add-dm (b isa pair first 1 second 2)
          (c isa pair first 2 second \"two\")
          (g isa range start 2 end 3))
  (goal-focus g)
  (p step =goal> start =s count nil ==> =goal> count =s))
(run 1)
";

#[test]
fn dm_lists_every_chunk_newest_signature_first() {
    let r = run(&format!("{MODEL}(dm)"));
    assert_eq!(
        r.text(),
        "G\n   START  2\n   END  3\n\nC\n   FIRST  2\n   SECOND  \"two\"\n\nB\n   FIRST  1\n   SECOND  2\n\n"
    );
}

#[test]
fn dm_with_names_and_sdm_print_only_those() {
    let r = run(&format!(
        "{MODEL}(dm b)\n(sdm first 2)\n(sdm - first 2 second 2)"
    ));
    assert_eq!(
        r.text(),
        "B\n   FIRST  1\n   SECOND  2\n\nC\n   FIRST  2\n   SECOND  \"two\"\n\nB\n   FIRST  1\n   SECOND  2\n\n"
    );
}

#[test]
fn buffer_chunk_shows_the_copy_and_its_original() {
    let r = run(&format!("{MODEL}(buffer-chunk goal retrieval)"));
    assert_eq!(
        r.text(),
        "GOAL: GOAL-CHUNK0 [G]\nGOAL-CHUNK0\n   START  2\n   END  3\n   COUNT  2\n\nRETRIEVAL: NIL \n"
    );
}

/// `:ignore-buffers`: a cleared goal does not enter declarative memory.
#[test]
fn ignored_buffers_keep_their_cleared_chunks_out_of_dm() {
    let model = |param: &str| {
        format!(
            "(clear-all)
(define-model m
  (sgp :v nil {param})
  (chunk-type task step)
  (define-chunks (g isa task step 1))
  (p done =goal> step 1 ==> =goal> step 2 -goal>)
  (goal-focus g))
(run 1)
(dm)"
        )
    };
    let kept = crate::run(&model("")).text();
    assert!(kept.contains("GOAL-CHUNK0-0"), "{kept}");
    let ignored = crate::run(&model(":ignore-buffers (goal)")).text();
    assert!(!ignored.contains("GOAL-CHUNK0"), "{ignored}");
}
