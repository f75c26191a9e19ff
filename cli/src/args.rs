//! The command line on clap: each command's options are defined beside the command (clap's
//! derive), the option groups several commands share in `groups.rs`, flattened in. Here: why
//! a command stopped, clap's errors as one line in this command's words (with clap's
//! suggestion for a misspelling), and the parsers of values clap has no type for.

use std::fmt;

/// Why the command stopped: a usage error (exit 2) or a failure of the work (exit 1).
#[derive(Debug)]
pub enum Failure {
    Usage(String),
    Run(String),
}

impl From<deepcut::Error> for Failure {
    fn from(e: deepcut::Error) -> Self {
        Failure::Run(e.to_string())
    }
}

/// A usage error of command `cmd`, with the pointer to its help.
pub fn usage(cmd: &str, m: impl fmt::Display) -> Failure {
    Failure::Usage(format!("{cmd}: {m} (see deepcut {cmd} --help)"))
}

/// A value that is not what an option takes: the message says what it takes
/// ("--cull \"2\": expected an alpha between 0 and 1").
#[derive(Debug)]
pub struct Expected(pub &'static str);

impl fmt::Display for Expected {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "expected {}", self.0)
    }
}

impl std::error::Error for Expected {}

/// A value refused for a reason of its own: the message is the whole reason.
#[derive(Debug)]
pub struct Refused(pub String);

impl fmt::Display for Refused {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Refused {}

/// How an option names itself in messages: `--model` of `--model <MODEL>`.
fn flag_of(arg: &str) -> &str {
    arg.split(['=', ' ']).next().unwrap_or_default()
}

/// "a, b or c".
fn either(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [rest @ .., last] => format!("{} or {last}", rest.join(", ")),
    }
}

/// clap's error as one line in this command's words. `known` tells whether a spelling is an
/// option of some other command (it then "does not apply here").
pub fn clap_message(e: &clap::Error, known: &dyn Fn(&str) -> bool) -> String {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    let context = |kind| match e.get(kind) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        Some(ContextValue::Strings(v)) => v.first().cloned(),
        _ => None,
    };
    let arg = context(ContextKind::InvalidArg).unwrap_or_default();
    let flag = flag_of(&arg).to_string();
    let value = context(ContextKind::InvalidValue);
    match e.kind() {
        ErrorKind::UnknownArgument if !flag.starts_with('-') => {
            format!("unexpected argument {flag:?}")
        }
        ErrorKind::UnknownArgument if known(&flag) => format!("option {flag} does not apply here"),
        ErrorKind::UnknownArgument => {
            let tip = context(ContextKind::SuggestedArg)
                .map(|s| format!(", did you mean {s}?"))
                .unwrap_or_default();
            format!("unknown option {flag}{tip}")
        }
        ErrorKind::InvalidValue if value.as_deref().is_none_or(str::is_empty) => {
            format!("{flag} needs a value")
        }
        ErrorKind::InvalidValue => {
            let valid = match e.get(ContextKind::ValidValue) {
                Some(ContextValue::Strings(v)) => either(v),
                _ => String::new(),
            };
            format!("{flag} {:?}: expected {valid}", value.unwrap_or_default())
        }
        ErrorKind::ValueValidation => {
            let value = value.unwrap_or_default();
            let source = std::error::Error::source(e);
            match source.and_then(|s| s.downcast_ref::<Refused>()) {
                Some(r) => r.0.clone(),
                None => match source {
                    Some(s) => format!("{flag} {value:?}: {s}"),
                    None => format!("{flag} {value:?}: not a value it takes"),
                },
            }
        }
        ErrorKind::NoEquals | ErrorKind::TooManyValues => format!("{flag} takes no value"),
        ErrorKind::ArgumentConflict => {
            let prior = context(ContextKind::PriorArg).unwrap_or_default();
            format!("{} and {flag} exclude each other", flag_of(&prior))
        }
        ErrorKind::MissingRequiredArgument => {
            let missing: Vec<String> = match e.get(ContextKind::InvalidArg) {
                Some(ContextValue::Strings(v)) => {
                    v.iter().map(|a| a.replace(['<', '>'], "")).collect()
                }
                _ => Vec::new(),
            };
            let verb = if missing.len() > 1 { "are" } else { "is" };
            format!("{} {verb} required", missing.join(" and "))
        }
        _ => {
            let text = e.to_string();
            let first = text.lines().next().unwrap_or_default();
            first.trim_start_matches("error: ").to_string()
        }
    }
}

/// Levenshtein distance between two short strings.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitution = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

/// The settings of `--consolidate DZ[:DA]`: how far behind a run's front a point may lie, and
/// how much the run may raise the accumulated alpha (1: no limit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Consolidation {
    pub depth: f64,
    pub alpha: f64,
}

/// A number in `[0, 1]` (NaN is not).
pub fn fraction(text: &str) -> Result<f64, Expected> {
    let x: f64 = text.parse().map_err(|_| Expected(FRACTION))?;
    (0.0..=1.0)
        .contains(&x)
        .then_some(x)
        .ok_or(Expected(FRACTION))
}

const FRACTION: &str = "an alpha between 0 and 1";

/// `DZ` or `DZ:DA`: a depth of 0 or more (infinity gathers every run of points) and an alpha
/// in `[0, 1]`, 1 when absent.
pub fn consolidation(text: &str) -> Result<Consolidation, Expected> {
    let bad = Expected("DZ[:DA], a depth of 0 or more and an alpha in [0, 1]");
    let (dz, da) = match text.split_once(':') {
        Some((dz, da)) => (dz, Some(da)),
        None => (text, None),
    };
    let depth: f64 = dz
        .parse()
        .ok()
        .filter(|d: &f64| *d >= 0.0)
        .ok_or(Expected(bad.0))?;
    let alpha = match da {
        Some(da) => fraction(da).map_err(|_| Expected(bad.0))?,
        None => 1.0,
    };
    Ok(Consolidation { depth, alpha })
}

/// A data window: inclusive bounds `XMIN,YMIN,XMAX,YMAX` (as EXR's dataWindow), or
/// oiiotool's geometry `WxH+X+Y` (offsets signed: `WxH-X-Y` too; `WxH` at the origin).
pub fn window(value: &str) -> Result<deepcut::Window, Expected> {
    window_of(value).ok_or(Expected(
        "XMIN,YMIN,XMAX,YMAX (inclusive) or WxH+X+Y, within 32-bit pixels",
    ))
}

fn window_of(value: &str) -> Option<deepcut::Window> {
    let bounds: Vec<&str> = value.split(',').collect();
    if let [x0, y0, x1, y1] = bounds[..] {
        let n = |t: &str| t.trim().parse::<i32>().ok();
        let w = deepcut::Window::new(n(x0)?, n(y0)?, n(x1)?, n(y1)?);
        return (!w.is_empty()).then_some(w);
    }
    let (w, rest) = value.split_once('x')?;
    let cut = rest.find(['+', '-']).unwrap_or(rest.len());
    let (h, offsets) = rest.split_at(cut);
    let (x, y) = if offsets.is_empty() {
        (0, 0)
    } else {
        let second = offsets[1..].find(['+', '-'])? + 1;
        let (x, y) = offsets.split_at(second);
        let signed = |t: &str| t.strip_prefix('+').unwrap_or(t).parse::<i32>().ok();
        (signed(x)?, signed(y)?)
    };
    let size = |t: &str| t.parse::<u32>().ok().filter(|&n| n > 0);
    deepcut::Window::from_origin(x, y, size(w)?, size(h)?).ok()
}

/// A depth: a number, `inf` or `-inf` (not NaN).
pub fn depth(value: &str) -> Result<f32, Expected> {
    match value {
        "inf" | "+inf" => Ok(f32::INFINITY),
        "-inf" => Ok(f32::NEG_INFINITY),
        v => v
            .parse::<f32>()
            .ok()
            .filter(|z| !z.is_nan())
            .ok_or(Expected("a depth (a number, inf or -inf)")),
    }
}

/// A flattened depth where nothing is seen: a number, or `inf`.
pub fn empty_depth(value: &str) -> Result<f32, Expected> {
    match value {
        "inf" | "+inf" => Ok(f32::INFINITY),
        v => v
            .parse::<f32>()
            .ok()
            .filter(|z| !z.is_nan())
            .ok_or(Expected("a depth (a number, or inf)")),
    }
}

/// Tiles of a width and height, or scanlines (`None`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tiles(pub Option<(u32, u32)>);

/// `--tiles WxH`, `N` (square) or `none` (scanlines).
pub fn tiles(value: &str) -> Result<Tiles, Expected> {
    if matches!(value, "none" | "scanline" | "scanlines") {
        return Ok(Tiles(None));
    }
    let (w, h) = value.split_once('x').unwrap_or((value, value));
    let size = |t: &str| t.parse::<u32>().ok().filter(|&n| (1..=65536).contains(&n));
    match (size(w), size(h)) {
        (Some(w), Some(h)) => Ok(Tiles(Some((w, h)))),
        _ => Err(Expected("WxH (1 to 65536 pixels each), N, or none")),
    }
}

/// The ranges of ids of one `--id`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IdList(pub Vec<std::ops::RangeInclusive<u32>>);

/// `--id 7`, `3-9`, `1,4,10-12`: ranges of ids.
pub fn ids(value: &str) -> Result<IdList, Expected> {
    let mut out = Vec::new();
    for piece in value.split(',') {
        let id = |t: &str| t.trim().parse::<u32>().ok();
        let range = match piece.split_once('-') {
            Some((a, b)) => id(a).zip(id(b)).filter(|(a, b)| a <= b),
            None => id(piece).map(|a| (a, a)),
        };
        let (a, b) = range.ok_or(Expected("ids (7, 3-9, 1,4,10-12)"))?;
        out.push(a..=b);
    }
    Ok(IdList(out))
}

/// A tolerance above 0.
pub fn positive(value: &str) -> Result<f64, Expected> {
    value
        .parse::<f64>()
        .ok()
        .filter(|t| t.is_finite() && *t > 0.0)
        .ok_or(Expected("a finite number above 0"))
}

/// A tolerance of 0 or more (0: exact).
pub fn non_negative(value: &str) -> Result<f64, Expected> {
    value
        .parse::<f64>()
        .ok()
        .filter(|t| t.is_finite() && *t >= 0.0)
        .ok_or(Expected("a finite number of 0 or more (0: exact)"))
}

/// A pixel position `X,Y`.
pub fn pixel(value: &str) -> Result<(i32, i32), Expected> {
    let bad = Expected("a pixel X,Y");
    let (x, y) = value.split_once(',').ok_or(Expected(bad.0))?;
    let n = |t: &str| t.trim().parse::<i32>().map_err(|_| Expected(bad.0));
    Ok((n(x)?, n(y)?))
}

/// A size in pixels, 1 to 2^20.
pub fn size(value: &str) -> Result<usize, Expected> {
    value
        .parse()
        .ok()
        .filter(|&n| (1..=1 << 20).contains(&n))
        .ok_or(Expected("a size in pixels (1 to 1048576)"))
}

/// A factor above 0.
pub fn factor(value: &str) -> Result<f64, Expected> {
    value
        .parse::<f64>()
        .ok()
        .filter(|s| s.is_finite() && *s > 0.0)
        .ok_or(Expected("a factor above 0"))
}

/// A finite number.
pub fn finite(value: &str) -> Result<f64, Expected> {
    value
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or(Expected("a finite number"))
}

/// A finite depth (a number, not inf or NaN), as f32.
pub fn finite_depth(value: &str) -> Result<f32, Expected> {
    value
        .parse::<f32>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or(Expected("a finite depth"))
}

/// A length: a finite number of 0 or more, as f32.
pub fn length(value: &str) -> Result<f32, Expected> {
    value
        .parse::<f32>()
        .ok()
        .filter(|v| v.is_finite() && *v >= 0.0)
        .ok_or(Expected("a finite length of 0 or more"))
}

/// A mix: a number from 0 to 1 (NaN is not).
pub fn mix(value: &str) -> Result<f32, Expected> {
    value
        .parse::<f32>()
        .ok()
        .filter(|v| (0.0..=1.0).contains(v))
        .ok_or(Expected("a mix from 0 to 1"))
}

/// `DX,DY`: two finite numbers of pixels.
pub fn offset_pair(value: &str) -> Result<(f64, f64), Expected> {
    let bad = Expected("DX,DY, two finite numbers of pixels");
    let (x, y) = value.split_once(',').ok_or(Expected(bad.0))?;
    let n = |t: &str| finite(t.trim()).map_err(|_| Expected(bad.0));
    Ok((n(x)?, n(y)?))
}

/// `R,G,B` or one value for all three: finite numbers.
pub fn rgb(value: &str) -> Result<[f32; 3], Expected> {
    let bad = Expected("R,G,B or one value for all three, finite numbers");
    let v: Vec<f32> = value
        .split(',')
        .map(|t| t.trim().parse::<f32>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()
        .ok_or(Expected(bad.0))?;
    match v[..] {
        [g] => Ok([g; 3]),
        [r, g, b] => Ok([r, g, b]),
        _ => Err(bad),
    }
}

/// A gamma: `R,G,B` or one value, each above 0.
pub fn gamma(value: &str) -> Result<[f32; 3], Expected> {
    let bad = Expected("R,G,B or one value for all three, each above 0");
    let v = rgb(value).map_err(|_| Expected(bad.0))?;
    v.iter().all(|&g| g > 0.0).then_some(v).ok_or(bad)
}

/// A depth scale: a finite number above 0 (0 would make every sample coincide, a negative
/// scale reverse their order).
pub fn depth_scale(value: &str) -> Result<f64, Refused> {
    match value.parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 => Ok(s),
        _ => Err(Refused(format!(
            "--depth-scale {value}: the scale must be a finite number above 0 (0 makes every \
             sample coincide, a negative scale reverses their order)"
        ))),
    }
}

/// A 4 x 4 matrix: 16 finite numbers row by row, separated by commas or spaces.
pub fn matrix(value: &str) -> Result<[[f64; 4]; 4], Expected> {
    let bad = Expected("16 finite numbers, row by row (commas or spaces between)");
    let v: Vec<f64> = value
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| t.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()
        .ok_or(Expected(bad.0))?;
    if v.len() != 16 {
        return Err(bad);
    }
    let mut m = [[0.0; 4]; 4];
    for (k, x) in v.into_iter().enumerate() {
        m[k / 4][k % 4] = x;
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transform_grade_and_camera_settings() {
        assert_eq!(offset_pair("2,-3.5").ok(), Some((2.0, -3.5)));
        assert_eq!(rgb("0.5").ok(), Some([0.5; 3]));
        assert_eq!(rgb("1,2,3").ok(), Some([1.0, 2.0, 3.0]));
        assert_eq!(gamma("2.2").ok(), Some([2.2; 3]));
        assert_eq!(mix("0.25").ok(), Some(0.25));
        assert_eq!(depth_scale("2").ok(), Some(2.0));
        let m = matrix("1,0,0,0 0,1,0,0 0,0,1,0 1,2,3,1").unwrap();
        assert_eq!(m[3], [1.0, 2.0, 3.0, 1.0]);
        for bad in ["", "1", "1,2,3", "nan,1", "inf,0"] {
            assert!(offset_pair(bad).is_err(), "{bad:?}");
        }
        for bad in ["1,2", "1,2,3,4", "nan", "1,inf,1", ""] {
            assert!(rgb(bad).is_err(), "{bad:?}");
        }
        for bad in ["0", "-1", "1,0,1", "nan"] {
            assert!(gamma(bad).is_err(), "{bad:?}");
        }
        for bad in ["-0.1", "1.5", "nan"] {
            assert!(mix(bad).is_err(), "{bad:?}");
        }
        for bad in ["0", "-2", "nan", "inf", "x"] {
            assert!(depth_scale(bad).is_err(), "{bad:?}");
        }
        for bad in ["1,2,3", "1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 nan"] {
            assert!(matrix(bad).is_err(), "{bad:?}");
        }
        assert!(length("-1").is_err() && length("inf").is_err() && length("0").is_ok());
        assert!(finite_depth("inf").is_err() && finite_depth("-3").is_ok());
    }

    #[test]
    fn reduction_settings() {
        assert_eq!(fraction("0").ok(), Some(0.0));
        assert_eq!(fraction("1e-3").ok(), Some(1e-3));
        for bad in ["nan", "-0.5", "1.0001", "inf", "", "x"] {
            assert!(fraction(bad).is_err(), "{bad:?}");
        }
        let c = |depth, alpha| Some(Consolidation { depth, alpha });
        assert_eq!(consolidation("0.5").ok(), c(0.5, 1.0));
        assert_eq!(consolidation("0:0.25").ok(), c(0.0, 0.25));
        assert_eq!(consolidation("inf:1").ok(), c(f64::INFINITY, 1.0));
        for bad in [
            "nan",
            "-1",
            "0.1:",
            ":0.5",
            "0.1:2",
            "0.1:nan",
            "0.1:0.2:0.3",
            "a:b",
        ] {
            assert!(consolidation(bad).is_err(), "{bad:?}");
        }
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
    }

    #[test]
    fn windows_as_bounds_or_geometry() {
        use deepcut::Window;
        let w = |s: &str| window(s).ok();
        assert_eq!(w("-3,2,10,4"), Some(Window::new(-3, 2, 10, 4)));
        assert_eq!(w("4x3+10+20"), Some(Window::new(10, 20, 13, 22)));
        assert_eq!(w("4x3-10+20"), Some(Window::new(-10, 20, -7, 22)));
        assert_eq!(w("4x3"), Some(Window::new(0, 0, 3, 2)));
        for bad in [
            "",
            "1,2,3",
            "5,0,4,0",
            "0x3+1+1",
            "4x3+1",
            "axb",
            "4x3+1+2+3",
        ] {
            assert_eq!(w(bad), None, "{bad:?}");
        }
    }
}
