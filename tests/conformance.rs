//! Conformance against the independent 50-digit oracle (`scripts/oracle.py`): every case of
//! `tests/vectors/conformance.json`, on the f64 pixel path and on the f32 flat path.

use std::path::Path;
use std::process::Command;

use deepcut::ops::{self, composite_flat, composite_pixel_f64};
use deepcut::{Channel, Coincidence, DeepImage, Model, Options, Part, Window};

/// A JSON value: just enough of JSON for the vectors file.
#[derive(Debug)]
enum Json {
    /// `true`, `false` or `null` (the vectors use none).
    Literal,
    Num(f64),
    Str(String),
    Arr(Vec<Json>),
    Obj(Vec<(String, Json)>),
}

impl Json {
    fn get(&self, key: &str) -> Option<&Json> {
        match self {
            Json::Obj(fields) => fields.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }

    fn field(&self, key: &str) -> &Json {
        self.get(key)
            .unwrap_or_else(|| panic!("vectors: missing field {key}"))
    }

    fn str(&self) -> &str {
        match self {
            Json::Str(s) => s,
            other => panic!("vectors: expected a string, found {other:?}"),
        }
    }

    fn arr(&self) -> &[Json] {
        match self {
            Json::Arr(a) => a,
            other => panic!("vectors: expected an array, found {other:?}"),
        }
    }

    fn obj(&self) -> &[(String, Json)] {
        match self {
            Json::Obj(o) => o,
            other => panic!("vectors: expected an object, found {other:?}"),
        }
    }

    fn num(&self) -> f64 {
        match self {
            Json::Num(n) => *n,
            other => panic!("vectors: expected a number, found {other:?}"),
        }
    }
}

/// A recursive-descent JSON reader over bytes (UTF-8 passes through strings untouched).
struct Reader<'a> {
    s: &'a [u8],
    i: usize,
}

impl Reader<'_> {
    fn parse(text: &str) -> Json {
        let mut r = Reader {
            s: text.as_bytes(),
            i: 0,
        };
        let v = r.value();
        r.ws();
        assert_eq!(r.i, r.s.len(), "vectors: trailing data at byte {}", r.i);
        v
    }

    fn ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }

    fn peek(&mut self) -> u8 {
        self.ws();
        *self
            .s
            .get(self.i)
            .unwrap_or_else(|| panic!("vectors: unexpected end"))
    }

    fn expect(&mut self, b: u8) {
        let got = self.peek();
        assert_eq!(
            got as char, b as char,
            "vectors: unexpected byte at {}",
            self.i
        );
        self.i += 1;
    }

    fn literal(&mut self, word: &str) -> Json {
        assert!(
            self.s[self.i..].starts_with(word.as_bytes()),
            "vectors: bad literal at byte {}",
            self.i
        );
        self.i += word.len();
        Json::Literal
    }

    fn value(&mut self) -> Json {
        match self.peek() {
            b'{' => {
                self.i += 1;
                let mut fields = Vec::new();
                if self.peek() == b'}' {
                    self.i += 1;
                    return Json::Obj(fields);
                }
                loop {
                    let key = self.string();
                    self.expect(b':');
                    fields.push((key, self.value()));
                    match self.peek() {
                        b',' => self.i += 1,
                        _ => break,
                    }
                }
                self.expect(b'}');
                Json::Obj(fields)
            }
            b'[' => {
                self.i += 1;
                let mut items = Vec::new();
                if self.peek() == b']' {
                    self.i += 1;
                    return Json::Arr(items);
                }
                loop {
                    items.push(self.value());
                    match self.peek() {
                        b',' => self.i += 1,
                        _ => break,
                    }
                }
                self.expect(b']');
                Json::Arr(items)
            }
            b'"' => Json::Str(self.string()),
            b't' => self.literal("true"),
            b'f' => self.literal("false"),
            b'n' => self.literal("null"),
            _ => {
                let start = self.i;
                while self.i < self.s.len() && b"+-.0123456789eE".contains(&self.s[self.i]) {
                    self.i += 1;
                }
                let text = std::str::from_utf8(&self.s[start..self.i]).unwrap();
                Json::Num(
                    text.parse()
                        .unwrap_or_else(|_| panic!("vectors: bad number {text:?}")),
                )
            }
        }
    }

    fn hex4(&mut self) -> u32 {
        let h = std::str::from_utf8(&self.s[self.i..self.i + 4]).unwrap();
        self.i += 4;
        u32::from_str_radix(h, 16).expect("vectors: bad \\u escape")
    }

    fn string(&mut self) -> String {
        self.expect(b'"');
        let mut out = Vec::new();
        loop {
            let b = self.s[self.i];
            self.i += 1;
            match b {
                b'"' => break,
                b'\\' => {
                    let e = self.s[self.i];
                    self.i += 1;
                    let c = match e {
                        b'"' => '"',
                        b'\\' => '\\',
                        b'/' => '/',
                        b'b' => '\u{8}',
                        b'f' => '\u{c}',
                        b'n' => '\n',
                        b'r' => '\r',
                        b't' => '\t',
                        b'u' => {
                            let mut u = self.hex4();
                            if (0xd800..0xdc00).contains(&u) {
                                assert_eq!(&self.s[self.i..self.i + 2], b"\\u");
                                self.i += 2;
                                u = 0x10000 + ((u - 0xd800) << 10) + (self.hex4() - 0xdc00);
                            }
                            char::from_u32(u).expect("vectors: bad code point")
                        }
                        _ => panic!("vectors: bad escape at byte {}", self.i),
                    };
                    let mut buf = [0u8; 4];
                    out.extend_from_slice(c.encode_utf8(&mut buf).as_bytes());
                }
                _ => out.push(b),
            }
        }
        String::from_utf8(out).expect("vectors: strings are UTF-8")
    }
}

/// An input number: decimal or "inf", the f32 the oracle computed with. The oracle writes
/// decimals that read as the same f32 directly or via f64; both readings are checked.
fn input_value(s: &str) -> f32 {
    let direct: f32 = s
        .parse()
        .unwrap_or_else(|_| panic!("vectors: bad input number {s:?}"));
    let via: f64 = s.parse().unwrap();
    assert_eq!(direct, via as f32, "vectors: {s} reads as two f32 values");
    direct
}

fn model(name: &str) -> Model {
    Model::from_name(name).unwrap_or_else(|| panic!("vectors: unknown model {name}"))
}

fn options(case: &Json) -> Options {
    let model = model(case.field("model").str());
    let coincidence = match case.field("coincidence").str() {
        "symmetric" => Coincidence::Symmetric,
        "midpoint" => Coincidence::Midpoint,
        "log" => Coincidence::Log,
        "ordered" => Coincidence::Ordered,
        c => panic!("vectors: unknown coincidence policy {c}"),
    };
    Options {
        model,
        coincidence,
        ..Default::default()
    }
}

/// The case's inputs as one-pixel deep images with their parts.
fn inputs(case: &Json) -> Vec<(DeepImage, Part)> {
    case.field("inputs")
        .arr()
        .iter()
        .map(|inp| {
            let part = match inp.field("part").str() {
                "element" => Part::Element,
                "holdout" => Part::Holdout,
                p => panic!("vectors: unknown part {p}"),
            };
            let names: Vec<&str> = inp.field("channels").arr().iter().map(Json::str).collect();
            let rows = inp.field("samples").arr();
            let mut columns = vec![Vec::with_capacity(rows.len()); names.len()];
            for row in rows {
                let row = row.arr();
                assert_eq!(row.len(), names.len(), "vectors: row width");
                for (col, v) in columns.iter_mut().zip(row) {
                    col.push(input_value(v.str()));
                }
            }
            let channels = names
                .iter()
                .zip(columns)
                .map(|(n, c)| Channel::float(*n, c))
                .collect();
            let img = DeepImage::new(Window::new(0, 0, 0, 0), &[rows.len() as u32], channels)
                .unwrap_or_else(|e| panic!("{}: image refused: {e}", case.field("name").str()));
            // An input naming its model records it; the others are read under the case's.
            let img = img.with_volume_model(inp.get("model").map(|m| model(m.str())));
            // A case with a slice composites what of its inputs lies in [near, far).
            let img = match case.get("slice") {
                Some(s) => {
                    let s = s.arr();
                    let (near, far) = (input_value(s[0].str()), input_value(s[1].str()));
                    ops::slice(&img, near, far, &options(case)).unwrap_or_else(|e| {
                        panic!("{}: slice refused: {e}", case.field("name").str())
                    })
                }
                None => img,
            };
            (img, part)
        })
        .collect()
}

/// Errors of one path against the expected values.
#[derive(Default)]
struct Errors {
    /// Largest |got - want| / |want| over channels with want ≠ 0.
    relative: f64,
    /// Largest |got - want| over channels with want = 0.
    at_zero: f64,
    /// Channels outside the allowance, described.
    outside: Vec<String>,
}

impl Errors {
    fn add(&mut self, channel: &str, got: Option<f64>, want: f64, allowed: f64) {
        let Some(got) = got else {
            self.outside
                .push(format!("{channel}: missing from the output"));
            return;
        };
        let err = (got - want).abs();
        if want != 0.0 {
            self.relative = self.relative.max(err / want.abs());
        } else {
            self.at_zero = self.at_zero.max(err);
        }
        // NaN fails too.
        if err.is_nan() || err > allowed {
            self.outside.push(format!(
                "{channel}: got {got:e}, want {want:e}, error {err:.3e} > allowed {allowed:.3e}"
            ));
        }
    }

    fn show(&self) -> String {
        if self.at_zero > 0.0 {
            format!("{:9.2e} (|err| at 0: {:.1e})", self.relative, self.at_zero)
        } else {
            format!("{:9.2e}", self.relative)
        }
    }
}

fn vectors() -> Json {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/vectors/conformance.json");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    Reader::parse(&text)
}

#[test]
fn deepcut_matches_the_oracle() {
    let doc = vectors();
    let cases = doc.field("cases").arr();
    assert!(!cases.is_empty());
    let mut failures = Vec::new();
    let mut known = Vec::new();
    println!(
        "{:<48} {:>9} {:>9} {:>9}",
        "case", "f64 rel", "bound", "f32 rel"
    );
    for case in cases {
        let name = case.field("name").str();
        let opts = options(case);
        let images = inputs(case);
        let refs: Vec<(&DeepImage, Part)> = images.iter().map(|(i, p)| (i, *p)).collect();
        let bound = case.field("bound");
        let (rel, abs) = (bound.field("relative").num(), bound.field("absolute").num());
        let mut f64_errors = Errors::default();
        let mut f32_errors = Errors::default();
        match (
            composite_pixel_f64(&refs, 0, 0, &opts),
            composite_flat(&refs, &opts),
        ) {
            (Ok(pixel), Ok(flat)) => {
                for (channel, want) in case.field("expected").obj() {
                    let want: f64 = want.str().parse().expect("vectors: expected value");
                    let allowed = (rel * want.abs()).max(abs);
                    f64_errors.add(channel, pixel.get(channel), want, allowed);
                    let allowed32 =
                        allowed + want.abs() * 2f64.powi(-24) + f64::from(f32::MIN_POSITIVE);
                    let got32 = flat.value(0, 0, channel).map(f64::from);
                    f32_errors.add(channel, got32, want, allowed32);
                }
            }
            (a, b) => {
                let e = a.err().or(b.err()).unwrap();
                f64_errors.outside.push(format!("composite refused: {e}"));
            }
        }
        let bad: Vec<String> = f64_errors
            .outside
            .iter()
            .map(|s| format!("f64 {s}"))
            .chain(f32_errors.outside.iter().map(|s| format!("f32 {s}")))
            .collect();
        let known_failure = case.get("known_failure").map(Json::str);
        let status = match (bad.is_empty(), known_failure) {
            (true, None) => "ok",
            (true, Some(_)) => "ok (marked known_failure: remove the mark)",
            (false, Some(_)) => "KNOWN FAILURE",
            (false, None) => "FAIL",
        };
        println!(
            "{name:<48} {} {rel:9.1e} {}  {status}",
            f64_errors.show(),
            f32_errors.show()
        );
        if !bad.is_empty() {
            let text = format!("{name}: {}", bad.join("; "));
            match known_failure {
                Some(why) => known.push(format!("{text} [known: {why}]")),
                None => failures.push(text),
            }
        }
    }
    for k in &known {
        println!("known failure: {k}");
    }
    assert!(
        failures.is_empty(),
        "{} case(s) outside their bound:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn vectors_match_a_fresh_oracle_run() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let has_mpmath = Command::new("python3")
        .args(["-c", "import mpmath"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !has_mpmath {
        println!(
            "skip: python3 with mpmath not found; install with \
             pip install -r scripts/requirements-oracle.txt to check the vectors"
        );
        return;
    }
    let out = Command::new("python3")
        .args(["scripts/oracle.py", "--check"])
        .current_dir(dir)
        .output()
        .expect("python3 runs");
    print!("{}", String::from_utf8_lossy(&out.stdout));
    assert!(
        out.status.success(),
        "scripts/oracle.py --check failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
