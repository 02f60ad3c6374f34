//! The model loader never panics: arbitrary bytes and soups of realistic
//! ACT-R tokens go through `Engine::load_str`; an error is fine, a panic is
//! not, and every load error names a position inside the text.
//!
//! The soups run models only with `(run 1)` or shorter, so a soup that
//! happens to build a model that loops forever still stops at its time
//! limit.

use actr_engine::{Engine, EngineError, Output};
use proptest::prelude::*;

/// Tokens of ACT-R model files, whole forms and fragments. No token starts
/// a `(run …)` with a long or open-ended time, and none sets a parameter
/// (such as :dat 0) that would let a production fire forever in no time.
const TOKENS: &[&str] = &[
    "(clear-all)",
    "(define-model m",
    "(define-model",
    "(p",
    "(p*",
    "(p rule",
    "(p other",
    "=goal>",
    "?goal>",
    "+goal>",
    "-goal>",
    "@goal>",
    "*goal>",
    "=retrieval>",
    "?retrieval>",
    "+retrieval>",
    "-retrieval>",
    "=imaginal>",
    "+imaginal>",
    "?imaginal>",
    "=visual-location>",
    "+visual-location>",
    "=visual>",
    "+visual>",
    "+nothing>",
    "==>",
    "isa",
    "task",
    "t",
    "state",
    "buffer",
    "free",
    "busy",
    "error",
    "full",
    "empty",
    "failure",
    "requested",
    "a",
    "b",
    "x",
    "y",
    "-",
    "<",
    ">",
    "<=",
    ">=",
    "=",
    ":recently-retrieved",
    "(chunk-type task a b)",
    "(chunk-type t a b)",
    "(chunk-type (sub (:include task)) c)",
    "(chunk-type",
    "(add-dm (x isa task a 1))",
    "(add-dm (y isa task a x b 2))",
    "(add-dm",
    "(define-chunks (z a 1))",
    "(sgp :esc t)",
    "(sgp :esc nil :lf 0.5)",
    "(sgp :trace-detail high)",
    "(sgp :seed (1 2))",
    "(sgp :bll 0.5 :ans 0.2 :rt -1)",
    "(sgp :ul t :egs 0.1)",
    "(sgp",
    "(spp rule :u 2)",
    "(spp rule :reward 1)",
    "(spp",
    "(run 1)",
    "(run 0.2)",
    "(run 0)",
    "(run -1)",
    "(run)",
    "(goal-focus x)",
    "(goal-focus y)",
    "(goal-focus",
    "(mod-focus a 2)",
    "(pdisable rule)",
    "(penable rule)",
    "(trigger-reward 5)",
    "(set-similarities (x y -0.5))",
    "(set-base-levels (x 2))",
    "(set-all-base-levels 1)",
    "(sdp x :base-level 1)",
    "0",
    "1",
    "2",
    "-1",
    "0.5",
    "1e3",
    "1/2",
    "nil",
    "(",
    ")",
    ")",
    ")",
    "=x",
    "=y",
    "=goal",
    "=retrieval",
    "!output!",
    "!eval!",
    "!bind!",
    "!stop!",
    "!safe-eval!",
    "(+ =x 1)",
    "(launch-rockets)",
    "\"text\"",
    "\"fmt ~a\"",
    "(\"value ~a\" =x)",
    "'x",
    "#|c|#",
    "; note\n",
    "#\\a",
    ":u",
    ":at",
    "|Odd Name|",
    "\\(",
];

/// Tokens the reader rejects in most places (a lone dot, `#.`) or that
/// need a form after them; only the unbalanced soups use them, so the
/// balanced ones mostly get past the reader.
const ODDITIES: &[&str] = &[
    "#+act-r", "#-act-r", "#+(or)", "#.", ".", "#(", "#p", "`", ",", "#<",
];

fn load(source: &str) -> Result<(), EngineError> {
    let mut engine = Engine::new(Output::sink());
    engine.load_str(source)
}

/// A load error names a line and column that exist in the text.
fn check_position(source: &str, result: &Result<(), EngineError>) -> Result<(), TestCaseError> {
    if let Err(e) = result {
        if let Some(span) = e.span() {
            let lines = source.split('\n').count() as u32;
            prop_assert!(
                span.line >= 1 && span.line <= lines,
                "error {e} names line {} of {lines}",
                span.line
            );
            prop_assert!(span.col >= 1, "error {e} names column 0");
        }
    }
    Ok(())
}

/// Tokens joined by spaces or newlines.
fn soup_of(tokens: Vec<&'static str>) -> impl Strategy<Value = String> {
    prop::collection::vec((prop::sample::select(tokens), any::<bool>()), 0..80).prop_map(|v| {
        let mut s = String::new();
        for (tok, newline) in v {
            s.push_str(tok);
            s.push(if newline { '\n' } else { ' ' });
        }
        s
    })
}

/// Soups of the model tokens only.
fn soup() -> impl Strategy<Value = String> {
    soup_of(TOKENS.to_vec())
}

/// Soups of the model tokens and the reader's oddities.
fn wild_soup() -> impl Strategy<Value = String> {
    soup_of(TOKENS.iter().chain(ODDITIES).copied().collect())
}

/// Balance a soup's parentheses: drop a `)` with nothing open, close what
/// is left open at the end. Knows strings, `|…|`, `\`, `;` and `#|…|#`
/// only as far as the tokens above use them.
fn balance(soup: &str) -> String {
    let mut out = String::new();
    let mut depth = 0usize;
    let mut chars = soup.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' | '|' => {
                out.push(c);
                for d in chars.by_ref() {
                    out.push(d);
                    if d == c {
                        break;
                    }
                }
            }
            '\\' => {
                out.push(c);
                if let Some(d) = chars.next() {
                    out.push(d);
                }
            }
            ';' => {
                out.push(c);
                for d in chars.by_ref() {
                    out.push(d);
                    if d == '\n' {
                        break;
                    }
                }
            }
            '#' if chars.peek() == Some(&'|') => {
                out.push(c);
                out.push(chars.next().unwrap_or('|'));
                let mut prev = ' ';
                for d in chars.by_ref() {
                    out.push(d);
                    if prev == '|' && d == '#' {
                        break;
                    }
                    prev = d;
                }
            }
            '#' if chars.peek() == Some(&'\\') => {
                out.push(c);
                out.push(chars.next().unwrap_or('\\'));
                if let Some(d) = chars.next() {
                    out.push(d);
                }
            }
            '(' => {
                depth += 1;
                out.push(c);
            }
            ')' if depth == 0 => {}
            ')' => {
                depth -= 1;
                out.push(c);
            }
            _ => out.push(c),
        }
    }
    out.push('\n');
    out.push_str(&")".repeat(depth));
    out
}

const PRELUDE: &str = "(clear-all)\n(define-model m\n  (chunk-type task a b)\n  \
                       (add-dm (x isa task a 1 b 2) (y isa task a x))\n  \
                       (p rule =goal> isa task a =v ==> =goal> a 2 !output! (a =v))\n  \
                       (goal-focus x)\n";

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        // No regression files in the shared tree; a failure prints its
        // minimal input.
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn arbitrary_bytes_do_not_panic(bytes in prop::collection::vec(any::<u8>(), 0..512)) {
        let source = String::from_utf8_lossy(&bytes);
        let result = load(&source);
        check_position(&source, &result)?;
    }

    #[test]
    fn arbitrary_text_does_not_panic(source in "\\PC{0,200}") {
        let result = load(&source);
        check_position(&source, &result)?;
    }

    #[test]
    fn token_soups_do_not_panic(source in wild_soup()) {
        let result = load(&source);
        check_position(&source, &result)?;
    }

    #[test]
    fn balanced_soups_inside_a_model_do_not_panic(body in soup()) {
        // Balanced and inside define-model, so the loader (not only the
        // reader) sees the soup's forms.
        let source = format!("{PRELUDE}{})\n", balance(&body));
        let result = load(&source);
        check_position(&source, &result)?;
    }

    #[test]
    fn balanced_soups_after_a_model_do_not_panic(body in soup()) {
        let source = format!("{PRELUDE})\n{}\n(run 1)\n", balance(&body));
        let result = load(&source);
        check_position(&source, &result)?;
    }
}

/// The soups are not vacuous: besides read errors, many reach the loader
/// (load errors) and some load and run without error.
#[test]
fn balanced_soups_reach_the_loader() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let (mut ok, mut read, mut loader) = (0, 0, 0);
    for _ in 0..256 {
        let body = soup().new_tree(&mut runner).expect("a soup").current();
        match load(&format!("{PRELUDE}{})\n", balance(&body))) {
            Ok(()) => ok += 1,
            Err(EngineError::Read(e)) => {
                if read < 5 {
                    eprintln!("{e}");
                }
                read += 1
            }
            Err(_) => loader += 1,
        }
    }
    eprintln!("256 balanced soups: {ok} loaded, {read} read errors, {loader} load errors");
    assert!(
        loader >= 64,
        "only {loader} of 256 soups reached the loader"
    );
}
