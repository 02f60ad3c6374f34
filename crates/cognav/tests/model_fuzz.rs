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

/// A cheap deterministic generator (xorshift64*), so a million inputs cost
/// little beyond the loads themselves and any input can be made again from
/// its number.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn pick<'a>(&mut self, from: &[&'a str]) -> &'a str {
        from[self.below(from.len())]
    }
}

/// The conformance kit's models: realistic files to mutate.
fn kit_models() -> Vec<String> {
    let dir = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/conformance/models"
    );
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .expect("the conformance models")
        .map(|e| e.expect("a directory entry").path())
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| std::fs::read_to_string(p).expect("a model file"))
        .collect()
}

const NUMBERS: &[&str] = &[
    "0",
    "-1",
    "1",
    "0.0001",
    "1e9",
    "-1e9",
    "1e39",
    "99999999999999999999",
    "1/0",
    "2/3",
    "nan",
];
const BYTES: &[u8] = b"()\"|;#\\:=+-*@?!<>.'`, 0123456789abcxyz\n\t\x00";

/// One mutation of a model's text: a few edits at random places.
fn mutate(rng: &mut Rng, base: &str) -> String {
    let mut b: Vec<u8> = base.as_bytes().to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(b.len() + 1);
        match rng.below(9) {
            0 => {
                let end = (at + 1 + rng.below(16)).min(b.len());
                b.drain(at..end);
            }
            1 => {
                let tok = format!(" {} ", rng.pick(TOKENS));
                b.splice(at..at, tok.bytes());
            }
            2 => {
                let end = (at + rng.below(64)).min(b.len());
                let piece = b[at..end].to_vec();
                let to = rng.below(b.len() + 1);
                b.splice(to..to, piece);
            }
            3 if at < b.len() => b[at] = BYTES[rng.below(BYTES.len())],
            4 => {
                // A number replaced: the digits at or after `at`.
                if let Some(start) = b[at..].iter().position(u8::is_ascii_digit) {
                    let start = at + start;
                    let len = b[start..].iter().take_while(|c| c.is_ascii_digit()).count();
                    let n = rng.pick(NUMBERS);
                    b.splice(start..start + len, n.bytes());
                }
            }
            5 => b.truncate(at),
            6 => {
                let tok = format!(" {} ", rng.pick(ODDITIES));
                b.splice(at..at, tok.bytes());
            }
            7 => {
                // A whole form (from this `(` to its `)`) dropped or doubled.
                if let Some(open) = b[at..].iter().position(|&c| c == b'(') {
                    let open = at + open;
                    let mut depth = 0usize;
                    let close = b[open..].iter().position(|&c| {
                        depth = match c {
                            b'(' => depth + 1,
                            b')' => depth.saturating_sub(1),
                            _ => depth,
                        };
                        depth == 0
                    });
                    if let Some(close) = close {
                        let form = b[open..=open + close].to_vec();
                        if rng.below(2) == 0 {
                            b.drain(open..=open + close);
                        } else {
                            b.splice(open..open, form);
                        }
                    }
                }
            }
            _ => {
                let n = 1 + rng.below(30);
                let soup: Vec<&str> = (0..n).map(|_| rng.pick(TOKENS)).collect();
                let text = format!("\n{}\n", soup.join(" "));
                b.splice(at..at, text.bytes());
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// Input `i` of the mass fuzz run: mostly a mutated kit model, sometimes a
/// soup of tokens after the prelude, sometimes raw bytes.
fn fuzz_input(i: u64, kit: &[String]) -> String {
    let mut rng = Rng::new(i);
    match rng.below(16) {
        0 => {
            let n = rng.below(80);
            let soup: Vec<&str> = (0..n).map(|_| rng.pick(TOKENS)).collect();
            format!("{PRELUDE}{})\n(run 1)\n", balance(&soup.join(" ")))
        }
        1 => {
            let n = rng.below(256);
            let bytes: Vec<u8> = (0..n).map(|_| rng.next() as u8).collect();
            String::from_utf8_lossy(&bytes).into_owned()
        }
        _ => {
            let base = &kit[rng.below(kit.len())];
            mutate(&mut rng, base)
        }
    }
}

#[derive(Default)]
struct Tally {
    loaded: u64,
    read_errors: u64,
    load_errors: u64,
    bad_positions: u64,
    panics: Vec<u64>,
}

/// Inputs `first, first + step, …` below `n`, loaded in this thread.
fn fuzz_share(first: u64, step: u64, n: u64, kit: &[String]) -> Tally {
    let mut t = Tally::default();
    let mut i = first;
    // Names each input before its load, to find one that aborts the process
    // (running out of memory is an abort, not a panic).
    let trace = std::env::var_os("COGNAV_FUZZ_TRACE").is_some();
    while i < n {
        let source = fuzz_input(i, kit);
        if trace {
            eprintln!("fuzz input {i}");
        }
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let mut engine = Engine::new(Output::sink());
            // Most inputs without the trace (faster), some with it.
            engine.options.quiet = !i.is_multiple_of(4);
            engine.options.max_run_seconds = Some(20.0);
            engine.load_str(&source)
        }));
        match outcome {
            Ok(result) => {
                if check_position(&source, &result).is_err() {
                    t.bad_positions += 1;
                }
                match result {
                    Ok(()) => t.loaded += 1,
                    Err(EngineError::Read(_)) => t.read_errors += 1,
                    Err(_) => t.load_errors += 1,
                }
            }
            Err(_) => t.panics.push(i),
        }
        i += step;
    }
    t
}

/// The mass fuzz run: a million inputs (or `COGNAV_FUZZ_INPUTS`) through
/// the reader and the loader in this process, on every core. Run it with
/// `cargo test --release -p cognav --test model_fuzz -- --ignored --nocapture`
/// (see docs/engine.md); it prints the count and fails on any panic.
#[test]
#[ignore = "a million inputs: run with --ignored, in release"]
fn a_million_mutated_models_do_not_panic() {
    let n: u64 = std::env::var("COGNAV_FUZZ_INPUTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1_000_000);
    let kit = std::sync::Arc::new(kit_models());
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get()) as u64;
    let start = std::time::Instant::now();
    let handles: Vec<_> = (0..threads)
        .map(|k| {
            let kit = kit.clone();
            std::thread::spawn(move || fuzz_share(k, threads, n, &kit))
        })
        .collect();
    let mut all = Tally::default();
    for h in handles {
        let t = h.join().expect("a fuzz thread");
        all.loaded += t.loaded;
        all.read_errors += t.read_errors;
        all.load_errors += t.load_errors;
        all.bad_positions += t.bad_positions;
        all.panics.extend(t.panics);
    }
    all.panics.sort_unstable();
    println!(
        "fuzz: {n} inputs in {:.0} s: {} loaded and ran, {} read errors, {} load errors, \
         {} errors outside the text, {} panics",
        start.elapsed().as_secs_f64(),
        all.loaded,
        all.read_errors,
        all.load_errors,
        all.bad_positions,
        all.panics.len()
    );
    for &i in all.panics.iter().take(3) {
        println!("input {i} panicked:\n{}", fuzz_input(i, &kit));
    }
    assert!(
        all.panics.is_empty(),
        "inputs that panicked: {:?}",
        all.panics
    );
    assert_eq!(
        all.bad_positions, 0,
        "errors naming a place outside the text"
    );
    assert!(
        all.load_errors > n / 10 && all.loaded > n / 20,
        "the inputs reach the loader"
    );
}

/// A short run of the mass fuzzer in the ordinary test suite, so that it
/// stays working.
#[test]
fn mutated_kit_models_do_not_panic() {
    let kit = kit_models();
    let t = fuzz_share(0, 1, 300, &kit);
    assert!(t.panics.is_empty(), "inputs that panicked: {:?}", t.panics);
    assert_eq!(t.bad_positions, 0);
    assert!(
        t.loaded > 0 && t.load_errors > 0,
        "{} loaded, {} load errors",
        t.loaded,
        t.load_errors
    );
}
