//! Tests of the reader as a whole: every construct, positions, errors,
//! round trips, fuzzing and the conformance models.

use proptest::prelude::*;

use crate::{read_all, read_all_with, Number, ReadOptions, Sexpr, SexprKind, Span, MAX_DEPTH};

fn read(src: &str) -> Vec<Sexpr> {
    match read_all(src) {
        Ok(forms) => forms,
        Err(e) => panic!("{src:?}: {e}"),
    }
}

fn read1(src: &str) -> Sexpr {
    let mut forms = read(src);
    assert_eq!(forms.len(), 1, "{src:?} should read as one form");
    forms.remove(0)
}

/// The error text (`line:col: message`) for source that must fail.
fn err(src: &str) -> String {
    match read_all(src) {
        Ok(forms) => panic!("{src:?} should fail, read {forms:?}"),
        Err(e) => e.to_string(),
    }
}

fn sym(name: &str) -> Sexpr {
    Sexpr::symbol(name)
}

fn kw(name: &str) -> Sexpr {
    Sexpr::keyword(name)
}

fn int(i: i64) -> Sexpr {
    Sexpr::number(Number::Integer(i))
}

fn list(items: Vec<Sexpr>) -> Sexpr {
    Sexpr::list(items)
}

fn at(line: u32, col: u32, offset: u32) -> Span {
    Span { line, col, offset }
}

#[test]
fn symbols_fold_case() {
    assert_eq!(read1("goal"), sym("GOAL"));
    assert_eq!(read1("Goal-Focus"), sym("GOAL-FOCUS"));
    assert_eq!(read1("|Foo bar|"), sym("Foo bar"));
    assert_eq!(read1("a|b|c"), sym("AbC"));
    assert_eq!(read1("\\foo"), sym("fOO"));
    assert_eq!(read1("||"), sym(""));
    assert_eq!(read1("||1"), sym("1"));
    assert_eq!(read1("\\1"), sym("1"));
    assert_eq!(read1("a#b"), sym("A#B"));
    assert_eq!(read1("über"), sym("ÜBER"));
    assert_eq!(read1("straße"), sym("STRAßE"));
}

#[test]
fn act_r_syntax_is_symbols() {
    let names = [
        "=goal>",
        "?retrieval>",
        "+visual-location>",
        "-goal>",
        "@imaginal>",
        "*imaginal>",
        "==>",
        "!output!",
        "!eval!",
        "=x",
        "<",
        ">=",
        "-",
        "+",
        "nil",
        "t",
        "1+",
        "1-",
        ".5.5",
        "1-2",
        "-.",
        "...a",
    ];
    for name in names {
        assert_eq!(read1(name), sym(&name.to_uppercase()), "{name}");
    }
}

#[test]
fn packages_and_keywords() {
    assert_eq!(read1(":esc"), kw("ESC"));
    assert_eq!(read1("::esc"), kw("ESC"));
    assert_eq!(read1(":|Esc|"), kw("Esc"));
    assert_eq!(read1(":||"), kw(""));
    assert_eq!(read1(":3"), kw("3"));
    assert_eq!(read1("cl-user::foo"), sym("FOO"));
    assert_eq!(read1("cl:car"), sym("CAR"));
    assert_eq!(read1("keyword:foo"), kw("FOO"));
    assert_eq!(read1("a\\:b"), sym("A:B"));
    assert_eq!(read1("|a:b|"), sym("a:b"));
    assert_eq!(read1("pkg:||"), sym(""));
}

#[test]
fn numbers() {
    let cases: &[(&str, Number)] = &[
        ("3", Number::Integer(3)),
        ("-2", Number::Integer(-2)),
        ("+5", Number::Integer(5)),
        ("3.", Number::Integer(3)),
        (".5", Number::Single(0.5)),
        ("-.5", Number::Single(-0.5)),
        ("1.0e3", Number::Single(1000.0)),
        ("1e3", Number::Single(1000.0)),
        ("1.5d0", Number::Double(1.5)),
        ("1.5f0", Number::Single(1.5)),
        ("1.5s0", Number::Single(1.5)),
        ("1/2", Number::Ratio(1, 2)),
        ("4/2", Number::Integer(2)),
        ("-1/3", Number::Ratio(-1, 3)),
        ("#x1F", Number::Integer(31)),
        ("#b-101", Number::Integer(-5)),
        ("#o17", Number::Integer(15)),
        ("#36rZ", Number::Integer(35)),
    ];
    for (src, n) in cases {
        assert_eq!(read1(src).as_number(), Some(n), "{src}");
    }
    assert_eq!(
        read("(3 3. 3.0)"),
        vec![list(vec![
            int(3),
            int(3),
            Sexpr::number(Number::Single(3.0))
        ])]
    );
}

#[test]
fn strings() {
    assert_eq!(read1(r#""hello""#), Sexpr::string("hello"));
    assert_eq!(
        read1(r#""say \"hi\" \\ \n""#),
        Sexpr::string("say \"hi\" \\ n")
    );
    assert_eq!(read1("\"two\nlines\""), Sexpr::string("two\nlines"));
    assert_eq!(read1(r#""a;b(c)#|d""#), Sexpr::string("a;b(c)#|d"));
    assert_eq!(read("\"a\"b"), vec![Sexpr::string("a"), sym("B")]);
}

#[test]
fn characters() {
    let chars = [
        ("#\\a", 'a'),
        ("#\\A", 'A'),
        ("#\\Space", ' '),
        ("#\\space", ' '),
        ("#\\Newline", '\n'),
        ("#\\Tab", '\t'),
        ("#\\(", '('),
        ("#\\)", ')'),
        ("#\\;", ';'),
        ("#\\\"", '"'),
        ("#\\ ", ' '),
        ("#\\é", 'é'),
    ];
    for (src, c) in chars {
        assert_eq!(read1(src).as_char(), Some(c), "{src}");
    }
    assert_eq!(
        read("(#\\a #\\))"),
        vec![list(vec![
            Sexpr::new(SexprKind::Char('a'), Span::default()),
            Sexpr::new(SexprKind::Char(')'), Span::default()),
        ])]
    );
}

#[test]
fn comments() {
    assert_eq!(read("; only a comment"), vec![]);
    assert_eq!(read("a ; comment\nb"), vec![sym("A"), sym("B")]);
    assert_eq!(read("a;comment\n"), vec![sym("A")]);
    assert_eq!(read("#| block |# a"), vec![sym("A")]);
    assert_eq!(
        read("a #| outer #| inner |# still |# b"),
        vec![sym("A"), sym("B")]
    );
    assert_eq!(read("#||# a"), vec![sym("A")]);
    assert_eq!(
        read("(a #| (unbalanced |# b)"),
        vec![list(vec![sym("A"), sym("B")])]
    );
    assert_eq!(read("#|\n; \" |# x"), vec![sym("X")]);
    assert_eq!(read("a#|b|#"), vec![sym("A#b#")]);
}

#[test]
fn quote_function_backquote() {
    assert_eq!(read1("'x"), list(vec![sym("QUOTE"), sym("X")]));
    assert_eq!(read1("' x"), list(vec![sym("QUOTE"), sym("X")]));
    assert_eq!(
        read1("'(a b)"),
        list(vec![sym("QUOTE"), list(vec![sym("A"), sym("B")])])
    );
    assert_eq!(
        read1("''x"),
        list(vec![sym("QUOTE"), list(vec![sym("QUOTE"), sym("X")])])
    );
    assert_eq!(read1("#'f"), list(vec![sym("FUNCTION"), sym("F")]));
    assert_eq!(
        read1("`(a ,b ,@c ,.d)"),
        list(vec![
            sym("QUASIQUOTE"),
            list(vec![
                sym("A"),
                list(vec![sym("UNQUOTE"), sym("B")]),
                list(vec![sym("UNQUOTE-SPLICING"), sym("C")]),
                list(vec![sym("UNQUOTE-SPLICING"), sym("D")]),
            ])
        ])
    );
    assert_eq!(
        read1("``,,x"),
        list(vec![
            sym("QUASIQUOTE"),
            list(vec![
                sym("QUASIQUOTE"),
                list(vec![sym("UNQUOTE"), list(vec![sym("UNQUOTE"), sym("X")])])
            ])
        ])
    );
    assert_eq!(
        read("a'b"),
        vec![sym("A"), list(vec![sym("QUOTE"), sym("B")])]
    );
}

#[test]
fn empty_list_and_nil() {
    let forms = read("() nil ( )");
    assert_eq!(forms, vec![list(vec![]), sym("NIL"), list(vec![])]);
    assert!(forms.iter().all(Sexpr::is_nil));
}

#[test]
fn features() {
    let src = "#+act-r a #-act-r b #+:act-r-7.27 c #+allegro d #-allegro e \
               #+(and act-r (not allegro)) f #+(or allegro sbcl) g #+(or) h #+(and) i \
               #+nil j #-nil k #+() l #+(:and :act-r :common-lisp) m #+ANSI-CL n #+|act-r| o";
    assert_eq!(
        read(src),
        ["A", "C", "E", "F", "I", "K", "M", "N", "O"]
            .map(sym)
            .to_vec()
    );
    let opts = ReadOptions::default().with_feature("sbcl");
    assert_eq!(
        read_all_with("#+sbcl x #-sbcl y #+(or allegro sbcl) z", &opts),
        Ok(vec![sym("X"), sym("Z")])
    );
    let none = ReadOptions { features: vec![] };
    assert_eq!(
        read_all_with("#+act-r x #-act-r y", &none),
        Ok(vec![sym("Y")])
    );
    let lower = ReadOptions {
        features: vec!["my-feature".into()],
    };
    assert_eq!(read_all_with("#+MY-FEATURE x", &lower), Ok(vec![sym("X")]));
}

#[test]
fn skipped_forms_are_read_but_not_interpreted() {
    // Inside an excluded form, Lisp-specific syntax does not cause errors.
    let src = "#+allegro (excl::foo :a b:c:d 99999999999999999999 #p\"x\" #.(x) #(1 2) \
               #\\nosuchchar (a . b) , #:g1 #*101 #c(1 2) #1=x #1# #s(foo)) after";
    assert_eq!(read(src), vec![sym("AFTER")]);
    assert_eq!(read("(a #+allegro b)"), vec![list(vec![sym("A")])]);
    assert_eq!(
        read("(a #-act-r (b c) d)"),
        vec![list(vec![sym("A"), sym("D")])]
    );
    // A skipped form may itself contain comments and conditionals.
    assert_eq!(read("#+allegro (x #| ) |# ; )\n y) z"), vec![sym("Z")]);
    // `#+(or) #+(or) a b` comments out two forms: the outer skip reads the
    // next *object*, and the inner conditional produces none before `b`.
    assert_eq!(read("#+(or) #+(or) a b c"), vec![sym("C")]);
    assert_eq!(read("#+act-r #+act-r a b"), vec![sym("A"), sym("B")]);
    assert_eq!(read("#+act-r #-act-r a b"), vec![sym("B")]);
    assert_eq!(read("#-act-r #+act-r a b"), vec![sym("B")]);
    // Comments between the feature and its form.
    assert_eq!(read("#+act-r ; why\n x"), vec![sym("X")]);
    assert_eq!(read("#-act-r #| why |# x y"), vec![sym("Y")]);
}

#[test]
fn spans_of_nested_forms() {
    let src = "(a\n  (bc \"d\")\n\t'e) :f";
    let forms = read(src);
    let outer = &forms[0];
    assert_eq!(outer.span(), at(1, 1, 0));
    let items = outer.as_list().unwrap_or_default();
    assert_eq!(items[0].span(), at(1, 2, 1));
    assert_eq!(items[1].span(), at(2, 3, 5));
    let inner = items[1].as_list().unwrap_or_default();
    assert_eq!(inner[0].span(), at(2, 4, 6));
    assert_eq!(inner[1].span(), at(2, 7, 9));
    assert_eq!(items[2].span(), at(3, 2, 15));
    let quoted = items[2].as_list().unwrap_or_default();
    assert_eq!(quoted[0].span(), at(3, 2, 15));
    assert_eq!(quoted[1].span(), at(3, 3, 16));
    assert_eq!(forms[1].span(), at(3, 6, 19));
}

#[test]
fn columns_count_chars_not_bytes() {
    let forms = read("\"é\" ü x");
    assert_eq!(forms[1].span(), at(1, 5, 5));
    assert_eq!(forms[2].span(), at(1, 7, 8));
}

#[test]
fn byte_order_mark_is_skipped() {
    let forms = read("\u{feff}(a)");
    assert_eq!(forms, vec![list(vec![sym("A")])]);
    assert_eq!(forms[0].span(), at(1, 1, 3));
}

#[test]
fn errors_name_line_and_column() {
    let cases: &[(&str, &str)] = &[
        ("(a (b)", "1:1: unclosed ( opened here"),
        ("x\n  (a\n(b)", "2:3: unclosed ( opened here"),
        ("(a))", "1:4: unmatched ) with no ( open"),
        ("\n )", "2:2: unmatched ) with no ( open"),
        ("  \"abc", "1:3: unterminated string: the \" here is never closed"),
        ("\"abc\\", "1:1: unterminated string: the \" here is never closed"),
        ("a #| x #| y |#", "1:3: unterminated #| comment opened here (no matching |#)"),
        ("#+", "1:1: #+ needs a feature expression after it, like #+:act-r"),
        ("(#-)", "1:2: #- needs a feature expression after it, like #-:act-r"),
        ("#+act-r", "1:1: #+ACT-R has no form after it"),
        ("(#+allegro)", "1:2: #+ALLEGRO is followed by ) at 1:11 instead of a form"),
        ("#+3 x", "1:3: bad feature expression 3: expected a feature name like :act-r or a list (and ...), (or ...), (not ...)"),
        ("#+\"s\" x", "1:3: bad feature expression \"s\": expected a feature name like :act-r or a list (and ...), (or ...), (not ...)"),
        ("#+(foo a) x", "1:4: bad feature expression (FOO A): a list must start with AND, OR or NOT"),
        ("#+(not a b) x", "1:3: bad feature expression (NOT A B): NOT takes exactly one feature expression"),
        ("#+(and (xor)) x", "1:9: bad feature expression (XOR): a list must start with AND, OR or NOT"),
        ("#+(and", "1:3: unclosed ( opened here"),
        ("foo:", "1:1: symbol foo: has a package marker but no name after it"),
        ("foo::", "1:1: symbol foo:: has a package marker but no name after it"),
        (" :", "1:2: : is a lone package marker, not a symbol"),
        ("::", "1:1: :: is a lone package marker, not a symbol"),
        ("a:b:c", "1:1: symbol a:b:c has too many package markers (:)"),
        ("a:::b", "1:1: symbol a:::b has too many package markers (:)"),
        (":a:b", "1:1: symbol :a:b has too many package markers (:)"),
        ("(a . b)", "1:4: a lone . is only valid in a dotted pair like (a . b), which this reader does not support"),
        (".", "1:1: a lone . is only valid in a dotted pair like (a . b), which this reader does not support"),
        ("...", "1:1: the token ... (only dots) is not valid Lisp syntax"),
        ("123456789012345678901234", "1:1: integer 123456789012345678901234 does not fit in 64 bits (-9223372036854775808 to 9223372036854775807)"),
        ("(x 1/0)", "1:4: ratio 1/0 divides by zero"),
        ("1e39", "1:1: 1e39 is too large for a single-float"),
        ("'", "1:1: quote ' has no form after it"),
        ("(a ')", "1:4: quote ' is followed by ) at 1:5 instead of a form"),
        ("#'", "1:1: #' has no form after it"),
        ("`", "1:1: backquote ` has no form after it"),
        (",x", "1:1: comma , outside a backquote `"),
        ("`(,,x)", "1:4: comma , outside a backquote `"),
        ("`,", "1:2: comma , has no form after it"),
        ("`,@", "1:2: comma-at ,@ has no form after it"),
        ("|abc", "1:1: unterminated |...| in a symbol: the | here is never closed"),
        ("ab|c\\", "1:3: unterminated |...| in a symbol: the | here is never closed"),
        ("ab\\", "1:3: \\ at end of input has nothing to escape"),
        ("#", "1:1: # at end of input, with no dispatch character after it"),
        ("#\\", "1:1: #\\ at end of input, with no character after it"),
        ("#\\foo", "1:1: unknown character name #\\foo"),
        ("#.(+ 1 2)", "1:1: #. (read-time evaluation) is not supported"),
        ("#p\"/tmp\"", "1:1: #p (pathname) is not supported"),
        ("(a #(1 2))", "1:4: #( (vector) is not supported"),
        ("#*101", "1:1: #* (bit vector) is not supported"),
        ("#:g", "1:1: #: (uninterned symbol) is not supported"),
        ("#c(1 2)", "1:1: #c (complex number) is not supported"),
        ("#2a((1))", "1:1: #a (array) is not supported"),
        ("#s(x)", "1:1: #s (structure) is not supported"),
        ("#1=x", "1:1: #n= (object label) is not supported"),
        ("#1#", "1:1: #n# (object label reference) is not supported"),
        ("#<x>", "1:1: #< starts an unreadable object and cannot be read"),
        ("# x", "1:1: # followed by whitespace is not valid syntax"),
        ("(#)", "1:2: #) is not valid syntax"),
        ("#?", "1:1: #? is not a supported reader macro"),
        ("#xZZ", "1:1: \"ZZ\" is not an integer in radix 16"),
        ("#r1", "1:1: #r needs a radix from 2 to 36 before the r, like #16rFF"),
        ("#99r1", "1:1: #r needs a radix from 2 to 36 before the r, like #16rFF"),
        ("#x10000000000000000", "1:1: integer 10000000000000000 does not fit in 64 bits (-9223372036854775808 to 9223372036854775807)"),
        ("#+allegro #<x>", "1:11: #< starts an unreadable object and cannot be read"),
        ("#+allegro \"abc", "1:11: unterminated string: the \" here is never closed"),
        ("#+allegro (a", "1:11: unclosed ( opened here"),
        ("#+allegro", "1:1: #+ALLEGRO has no form after it"),
    ];
    for (src, expected) in cases {
        assert_eq!(err(src), *expected, "for {src:?}");
    }
}

#[test]
fn error_fields() {
    let e = read_all("ok\n  (oops").unwrap_err();
    assert_eq!(e.span, at(2, 3, 5));
    assert_eq!(e.message, "unclosed ( opened here");
}

#[test]
fn nesting_limit() {
    // Run on a thread with a modest stack, like the test harness's, to
    // show the limit keeps recursion within it even in debug builds.
    let ok_depth = MAX_DEPTH - 1;
    let handle = std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || {
            let deep = format!("{}{}", "(".repeat(ok_depth), ")".repeat(ok_depth));
            let ok = read_all(&deep).map(|forms| forms.len());
            let too_deep = "(".repeat(100_000);
            let quotes = format!("{}x", "'".repeat(100_000));
            let features = format!("{}x", "#+act-r ".repeat(100_000));
            (
                ok,
                read_all(&too_deep).map_err(|e| e.message),
                read_all(&quotes).map_err(|e| e.message),
                read_all(&features).map_err(|e| e.message),
            )
        });
    let (ok, deep, quotes, features) = match handle.map(|h| h.join()) {
        Ok(Ok(results)) => results,
        _ => panic!("reader thread failed"),
    };
    assert_eq!(ok, Ok(1));
    let limit = format!("forms nest more than {MAX_DEPTH} levels deep");
    assert_eq!(deep, Err(limit.clone()));
    assert_eq!(quotes, Err(limit.clone()));
    assert_eq!(features, Err(limit));
}

#[test]
fn long_inputs_are_linear() {
    // 200k tokens, a long comment and a long string: quadratic behaviour
    // would make this take minutes.
    let mut src = String::from("(");
    for i in 0..200_000 {
        src.push_str(&format!("a{i} "));
    }
    src.push(')');
    src.push_str(&format!(";{}\n", "x".repeat(1_000_000)));
    src.push_str(&format!("\"{}\"", "y".repeat(1_000_000)));
    let start = std::time::Instant::now();
    let forms = read(&src);
    assert_eq!(forms.len(), 2);
    assert_eq!(forms[0].as_list().map(<[_]>::len), Some(200_000));
    assert!(start.elapsed().as_secs() < 20);
}

#[test]
fn display_round_trips() {
    let sources = [
        "(p start =goal> isa count state nil ==> =goal> state counting +retrieval> isa number)",
        "(sgp :esc t :lf 0.05 :rt -2 :ans 0.3 :seed (31 0) :v nil)",
        "(!output! (\"fetched \\\"~a\\\"\" =x))",
        "'(a #'b `(c ,d ,@e))",
        "(|Mixed Case| |a\\|b| \\1 :|k| || |.| |#x|)",
        "(1/2 -1/3 1.5d0 0.1 2.58 1.0e10 1.5e-5 -0.0 #x10 3.)",
        "(#\\a #\\Space #\\Newline #\\( #\\\\)",
        "(() (()) nil)",
    ];
    for src in sources {
        let forms = read(src);
        let printed: Vec<String> = forms.iter().map(ToString::to_string).collect();
        let reread = read(&printed.join(" "));
        assert_eq!(reread, forms, "{src} printed as {printed:?}");
    }
}

#[test]
fn display_matches_lisp_print() {
    let cases = [
        (
            "(p foo =goal> isa bar ==> -goal>)",
            "(P FOO =GOAL> ISA BAR ==> -GOAL>)",
        ),
        (
            "(sgp :lf .5 :rt 1.0 :x 1.0439999)",
            "(SGP :LF 0.5 :RT 1.0 :X 1.0439999)",
        ),
        ("(a \"b\" 3 4/6 1.5d0)", "(A \"b\" 3 2/3 1.5d0)"),
        ("'x", "'X"),
        ("(quote x y)", "(QUOTE X Y)"),
        ("|foo|", "|foo|"),
    ];
    for (src, printed) in cases {
        assert_eq!(read1(src).to_string(), printed);
    }
}

#[test]
fn reads_a_model() {
    let src = r#"
;;; A counting model.
(clear-all)
#| header
   comment |#
(define-model count
  (sgp :esc t :lf .05 :trace-detail high)
  (chunk-type count-from start end count)
  (add-dm (first-goal ISA count-from start 2 end 4))
  (p start
     =goal>
        ISA         count-from
        start       =num1
        count       nil
   ==>
     =goal>
        count       =num1
     +retrieval>
        ISA         count-order
        first       =num1)
  (p stop
     =goal> ISA count-from count =num end =num
   ?retrieval> state free
   ==>
     -goal>
     !output!       (=num))
  #+:act-r-7 (goal-focus first-goal))
"#;
    let forms = read(src);
    assert_eq!(forms.len(), 2);
    assert!(forms[0]
        .as_list()
        .is_some_and(|l| l[0].is_symbol("clear-all")));
    let model = forms[1].as_list().unwrap_or_default();
    assert!(model[0].is_symbol("define-model"));
    assert_eq!(model.len(), 8);
    assert!(model[7]
        .as_list()
        .is_some_and(|l| l[0].is_symbol("goal-focus")));
    let start = model[5].as_list().unwrap_or_default();
    assert_eq!(start[2].as_symbol(), Some("=GOAL>"));
    assert_eq!(start[2].span(), at(11, 6, 232));
}

#[test]
fn conformance_models_read() {
    let dir = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/conformance/models"
    );
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{dir}: {e}"));
    let mut count = 0;
    for entry in entries.into_iter().flatten().flatten() {
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "lisp") {
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
            match read_all(&text) {
                Ok(forms) => assert!(!forms.is_empty(), "{path:?} has no forms"),
                Err(e) => panic!("{}:{e}", path.display()),
            }
            count += 1;
        }
    }
    assert!(count > 0, "no .lisp files found in {dir}");
}

/// Pieces of Lisp syntax, for building token soups.
fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("(".to_string()),
        Just(")".to_string()),
        Just("\"".to_string()),
        Just("\\".to_string()),
        Just("|".to_string()),
        Just("#|".to_string()),
        Just("|#".to_string()),
        Just("#+".to_string()),
        Just("#-".to_string()),
        Just("#+(or)".to_string()),
        Just("#+(and act-r (not x))".to_string()),
        Just("#\\".to_string()),
        Just("#'".to_string()),
        Just("#".to_string()),
        Just(";".to_string()),
        Just("'".to_string()),
        Just("`".to_string()),
        Just(",".to_string()),
        Just(",@".to_string()),
        Just(":".to_string()),
        Just("::".to_string()),
        Just(".".to_string()),
        Just("\n".to_string()),
        Just(" ".to_string()),
        Just("=goal>".to_string()),
        Just(":act-r".to_string()),
        Just("é".to_string()),
        "[a-z=?+*@<>!-]{1,6}",
        "[+-]?[0-9]{0,25}(\\.[0-9]{0,3})?([eEdDfFsS][+-]?[0-9]{0,4})?",
        "[0-9]{1,3}/[0-9]{1,3}",
    ]
}

fn check_never_panics(src: &str) {
    if let Ok(forms) = read_all(src) {
        // Printing and re-reading must not panic either, and must agree.
        let printed: Vec<String> = forms.iter().map(ToString::to_string).collect();
        let reread = read_all(&printed.join("\n"));
        assert_eq!(reread.as_ref(), Ok(&forms), "printed {printed:?}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        check_never_panics(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn token_soup_never_panics(tokens in proptest::collection::vec(token(), 0..60),
                               spaces in proptest::collection::vec(any::<bool>(), 60)) {
        let mut src = String::new();
        for (tok, space) in tokens.iter().zip(&spaces) {
            src.push_str(tok);
            if *space {
                src.push(' ');
            }
        }
        check_never_panics(&src);
    }

    #[test]
    fn balanced_soups_round_trip(items in proptest::collection::vec(
        prop_oneof![
            "[a-z=?+*@<>!-]{1,6}",
            ":[a-z]{1,5}",
            "[+-]?[0-9]{1,6}",
            "[+-]?[0-9]{0,4}\\.[0-9]{1,4}",
            "[0-9]{1,3}/[1-9][0-9]{0,2}",
            "[a-z \"\\\\]{0,6}".prop_map(|s| format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))),
            Just("()".to_string()),
        ], 0..30)) {
        let src = format!("({})", items.join(" "));
        if let Ok(forms) = read_all(&src) {
            let printed = forms[0].to_string();
            prop_assert_eq!(read_all(&printed), Ok(forms));
        }
    }
}
