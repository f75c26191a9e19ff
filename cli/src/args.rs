//! Argument parsing on clap: each command names the options it accepts, anything else is a
//! usage error (exit 2) with a one-line message (with clap's suggestion for a misspelling);
//! values are checked here, into library types. Help text is the command's own (main.rs).

use deepcut::exr::{Compression, FlatType, PartSelector};
use deepcut::{Coincidence, DepthMode, Model, Options};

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

/// Options every command may accept, resolved to library types.
#[derive(Clone, Debug)]
pub struct Common {
    pub options: Options,
    /// The model `--model` named, if given; otherwise the inputs' recorded model is used.
    pub model: Option<Model>,
    pub quiet: bool,
    pub part: PartSelector,
    pub compression: Compression,
    pub sanitise: bool,
}

/// Everything a command line can say; each command reads the fields it allows.
#[derive(Clone, Debug)]
pub struct Parsed {
    pub common: Common,
    pub inputs: Vec<String>,
    pub output: Option<String>,
    pub flat: Option<String>,
    pub deep: Option<String>,
    pub by: Vec<String>,
    /// `--half` / `--float`: one type for every flat channel; `None` keeps the inputs' types.
    pub flat_type: Option<FlatType>,
    /// `--empty-depth Z`: the flattened depth of a pixel nothing is seen in (default +inf).
    pub empty_depth: Option<f32>,
    pub out_dir: Option<String>,
    pub size: Option<u32>,
    pub tolerance: Option<f64>,
    pub cull: Option<f64>,
    pub drop: Option<f64>,
    pub consolidate: Option<Consolidation>,
    /// The shot options: `--frames` as given, `--frame-jobs`, `--skip-missing`,
    /// `--skip-existing` (read by `shot.rs`).
    pub frames: Option<String>,
    pub frame_jobs: Option<usize>,
    /// `--block-rows N`: rows per block of a streamed command (`Some(0)`: the whole image).
    pub block_rows: Option<usize>,
    /// `--tiles WxH` (`Some(Some(..))`) or `--tiles none` (`Some(None)`: scanlines) for deep
    /// outputs; `None` keeps the first input's layout.
    pub tiles: Option<Option<(u32, u32)>>,
    /// `select`: the ids (`--id 7`, `--id 3-9,12`), the manifest names (`--name 'blob/*'`)
    /// and the id channel.
    pub ids: Vec<std::ops::RangeInclusive<u32>>,
    pub names: Vec<String>,
    pub id_channel: Option<String>,
    /// `info --counts OUT.exr`: the sample-count map to write.
    pub counts: Option<String>,
    /// `slice --near Z --far Z`: the depth range kept, `[near, far)`.
    pub near: Option<f32>,
    pub far: Option<f32>,
    /// `resize --width W --height H | --scale S [--filter NAME]`.
    pub width: Option<usize>,
    pub height: Option<usize>,
    pub scale: Option<f64>,
    pub filter: Option<deepcut::ops::Filter>,
    /// `crop --window XMIN,YMIN,XMAX,YMAX | WxH+X+Y`: the new data window.
    pub window: Option<deepcut::Window>,
    /// `recolour --from FLAT.exr [--match-alpha]`.
    pub from: Option<String>,
    pub match_alpha: bool,
    pub skip_missing: bool,
    pub skip_existing: bool,
    pub help: bool,
}

/// The settings of `--consolidate DZ[:DA]`: how far behind a run's front a point may lie, and
/// how much the run may raise the accumulated alpha (1: no limit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Consolidation {
    pub depth: f64,
    pub alpha: f64,
}

/// Options that take a value, with their canonical spelling.
const VALUED: &[(&str, &str)] = &[
    ("-o", "-o"),
    ("--output", "-o"),
    ("--flat", "--flat"),
    ("--deep", "--deep"),
    ("--by", "--by"),
    ("--model", "--model"),
    ("--coincident", "--coincident"),
    ("--depth", "--depth"),
    ("--threads", "--threads"),
    ("--part", "--part"),
    ("--compression", "--compression"),
    ("--out", "--out"),
    ("--size", "--size"),
    ("--tolerance", "--tolerance"),
    ("--cull", "--cull"),
    ("--drop", "--drop"),
    ("--consolidate", "--consolidate"),
    ("--empty-depth", "--empty-depth"),
    ("--frames", "--frames"),
    ("--frame-jobs", "--frame-jobs"),
    ("--block-rows", "--block-rows"),
    ("--tiles", "--tiles"),
    ("--id", "--id"),
    ("--name", "--name"),
    ("--id-channel", "--id-channel"),
    ("--counts", "--counts"),
    ("--near", "--near"),
    ("--far", "--far"),
    ("--from", "--from"),
    ("--width", "--width"),
    ("--height", "--height"),
    ("--scale", "--scale"),
    ("--filter", "--filter"),
    ("--window", "--window"),
];

/// Switches, with their canonical spelling.
const SWITCHES: &[(&str, &str)] = &[
    ("--float", "--float"),
    ("--half", "--half"),
    ("--quiet", "--quiet"),
    ("-q", "--quiet"),
    ("--sanitise", "--sanitise"),
    ("--sanitize", "--sanitise"),
    ("--skip-missing", "--skip-missing"),
    ("--skip-existing", "--skip-existing"),
    ("--match-alpha", "--match-alpha"),
    ("--help", "--help"),
    ("-h", "--help"),
];

/// The canonical names of `table`, each once, in table order.
fn canons(table: &'static [(&'static str, &'static str)]) -> Vec<&'static str> {
    let mut out: Vec<&'static str> = Vec::new();
    for &(_, c) in table {
        if !out.contains(&c) {
            out.push(c);
        }
    }
    out
}

/// The clap command of `cmd`: the positional inputs, `--help`, and the options of `allowed`
/// under every spelling of VALUED / SWITCHES (long names, aliases, short letters). Values may
/// start with '-' (`--cull -0.1` is a bad alpha, not an unknown option).
fn clap_command(cmd: &'static str, allowed: &[&str]) -> clap::Command {
    use clap::{Arg, ArgAction};
    let mut command = clap::Command::new(cmd)
        .no_binary_name(true)
        .disable_help_flag(true)
        .disable_version_flag(true)
        .args_override_self(true)
        .arg(Arg::new("inputs").action(ArgAction::Append));
    for (table, takes_value) in [(VALUED, true), (SWITCHES, false)] {
        for canon in canons(table) {
            if canon != "--help" && !allowed.contains(&canon) {
                continue;
            }
            let mut arg = Arg::new(canon);
            let mut longs = Vec::new();
            for &(spelling, c) in table.iter().filter(|(_, c)| *c == canon) {
                debug_assert_eq!(c, canon);
                match spelling.strip_prefix("--") {
                    Some(long) => longs.push(long),
                    None => arg = arg.short(spelling.chars().nth(1).expect("-X")),
                }
            }
            if let Some((first, rest)) = longs.split_first() {
                arg = arg.long(*first).aliases(rest.to_vec());
            }
            arg = if takes_value {
                arg.action(ArgAction::Append)
                    .num_args(1)
                    .allow_hyphen_values(true)
            } else {
                arg.action(ArgAction::SetTrue)
            };
            command = command.arg(arg);
        }
    }
    command
}

/// clap's error as one line in this command's words.
fn clap_message(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    let context = |kind| match e.get(kind) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        Some(ContextValue::Strings(v)) => v.first().cloned(),
        _ => None,
    };
    let arg = context(ContextKind::InvalidArg).unwrap_or_default();
    let flag = arg.split(['=', ' ']).next().unwrap_or_default().to_string();
    let known = VALUED.iter().chain(SWITCHES).any(|(s, _)| *s == flag);
    match e.kind() {
        ErrorKind::UnknownArgument if known => format!("option {flag} does not apply here"),
        ErrorKind::UnknownArgument => {
            let tip = context(ContextKind::SuggestedArg)
                .map(|s| format!(", did you mean {s}?"))
                .unwrap_or_default();
            format!("unknown option {flag}{tip}")
        }
        ErrorKind::InvalidValue
            if context(ContextKind::InvalidValue).is_none_or(|v| v.is_empty()) =>
        {
            format!("{flag} needs a value")
        }
        ErrorKind::TooManyValues if SWITCHES.iter().any(|(s, _)| *s == flag) => {
            format!("{flag} takes no value")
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

/// Parses `args` for command `cmd`, accepting only the canonical options in `allowed`
/// (`--help` is always accepted).
pub fn parse(cmd: &'static str, allowed: &[&str], args: &[String]) -> Result<Parsed, Failure> {
    let usage = |m: String| Failure::Usage(format!("{cmd}: {m} (see deepcut {cmd} --help)"));
    let mut p = Parsed {
        common: Common {
            options: Options::default(),
            model: None,
            quiet: false,
            part: PartSelector::FirstDeep,
            compression: Compression::Zips,
            sanitise: false,
        },
        inputs: Vec::new(),
        output: None,
        flat: None,
        deep: None,
        by: Vec::new(),
        flat_type: None,
        empty_depth: None,
        out_dir: None,
        size: None,
        tolerance: None,
        cull: None,
        drop: None,
        consolidate: None,
        frames: None,
        frame_jobs: None,
        block_rows: None,
        tiles: None,
        ids: Vec::new(),
        names: Vec::new(),
        id_channel: None,
        counts: None,
        near: None,
        far: None,
        from: None,
        match_alpha: false,
        width: None,
        height: None,
        scale: None,
        filter: None,
        window: None,
        skip_missing: false,
        skip_existing: false,
        help: false,
    };
    let matches = clap_command(cmd, allowed)
        .try_get_matches_from(args)
        .map_err(|e| usage(clap_message(&e)))?;
    if let Some(inputs) = matches.get_many::<String>("inputs") {
        p.inputs = inputs.cloned().collect();
    }
    for canon in canons(SWITCHES) {
        if !matches
            .try_get_one::<bool>(canon)
            .ok()
            .flatten()
            .copied()
            .unwrap_or(false)
        {
            continue;
        }
        match canon {
            "--float" | "--half" => {
                let ty = if canon == "--float" {
                    FlatType::Float
                } else {
                    FlatType::Half
                };
                if p.flat_type.is_some_and(|t| t != ty) {
                    return Err(usage("--half and --float exclude each other".into()));
                }
                p.flat_type = Some(ty);
            }
            "--quiet" => p.common.quiet = true,
            "--sanitise" => p.common.sanitise = true,
            "--skip-missing" => p.skip_missing = true,
            "--skip-existing" => p.skip_existing = true,
            "--match-alpha" => p.match_alpha = true,
            _ => p.help = true,
        }
    }
    // Each option's values in the order given: a later one replaces an earlier (--by gathers
    // them all).
    let given: Vec<(&str, String)> = canons(VALUED)
        .into_iter()
        .flat_map(|canon| {
            let values = matches.try_get_many::<String>(canon).ok().flatten();
            values
                .into_iter()
                .flatten()
                .map(move |v| (canon, v.clone()))
        })
        .collect();
    for (canon, value) in given {
        let flag = canon;
        let bad = |what: &str| usage(format!("{flag} {value:?}: expected {what}"));
        let o = &mut p.common.options;
        match canon {
            "-o" => p.output = Some(value),
            "--flat" => p.flat = Some(value),
            "--deep" => p.deep = Some(value),
            "--by" => p.by.push(value),
            "--out" => p.out_dir = Some(value),
            "--model" => {
                o.model = Model::from_name(&value).ok_or_else(|| bad("linear or exponential"))?;
                p.common.model = Some(o.model);
            }
            "--coincident" => {
                o.coincidence = match value.as_str() {
                    "midpoint" => Coincidence::Midpoint,
                    "log" => Coincidence::Log,
                    "ordered" => Coincidence::Ordered,
                    "symmetric" => Coincidence::Symmetric,
                    _ => return Err(bad("midpoint, log, ordered or symmetric")),
                }
            }
            "--depth" => {
                o.depth = match value.as_str() {
                    "front" => DepthMode::Front,
                    "opaque" => DepthMode::Opaque,
                    "weighted" => DepthMode::Weighted,
                    _ => return Err(bad("front, opaque or weighted")),
                }
            }
            "--threads" => {
                o.threads = value
                    .parse()
                    .map_err(|_| bad("a number of threads (0: every core)"))?
            }
            "--part" => {
                p.common.part = match value.parse::<usize>() {
                    Ok(i) => PartSelector::Index(i),
                    Err(_) if !value.is_empty() => PartSelector::Name(value),
                    Err(_) => return Err(bad("a part index or name")),
                }
            }
            "--compression" => {
                p.common.compression = match value.as_str() {
                    "none" => Compression::None,
                    "rle" => Compression::Rle,
                    "zips" => Compression::Zips,
                    _ => return Err(bad("none, rle or zips")),
                }
            }
            "--size" => {
                let n: u32 = value.parse().map_err(|_| bad("a size in pixels"))?;
                if n == 0 || n > 8192 {
                    return Err(usage("--size must be between 1 and 8192".into()));
                }
                p.size = Some(n);
            }
            "--tolerance" => {
                let t: f64 = value.parse().map_err(|_| bad("a positive number"))?;
                if !(t.is_finite() && t > 0.0) {
                    return Err(bad("a finite number above 0"));
                }
                p.tolerance = Some(t);
            }
            "--empty-depth" => {
                let z = match value.as_str() {
                    "inf" | "+inf" => f32::INFINITY,
                    v => v
                        .parse::<f32>()
                        .ok()
                        .filter(|z| !z.is_nan())
                        .ok_or_else(|| bad("a depth (a number, or inf)"))?,
                };
                p.empty_depth = Some(z);
            }
            "--frames" => p.frames = Some(value),
            "--frame-jobs" => {
                let n: usize = value.parse().map_err(|_| bad("a number of frames"))?;
                if n == 0 {
                    return Err(bad("at least 1 frame at a time"));
                }
                p.frame_jobs = Some(n);
            }
            "--block-rows" => {
                p.block_rows = Some(
                    value
                        .parse()
                        .map_err(|_| bad("a number of rows (0: the whole image)"))?,
                )
            }
            "--id" => {
                for piece in value.split(',') {
                    let id = |t: &str| t.trim().parse::<u32>().ok();
                    let range = match piece.split_once('-') {
                        Some((a, b)) => id(a).zip(id(b)).filter(|(a, b)| a <= b),
                        None => id(piece).map(|a| (a, a)),
                    };
                    let (a, b) = range.ok_or_else(|| bad("ids (7, 3-9, 1,4,10-12)"))?;
                    p.ids.push(a..=b);
                }
            }
            "--name" => p.names.push(value),
            "--id-channel" => p.id_channel = Some(value),
            "--counts" => p.counts = Some(value),
            "--from" => p.from = Some(value),
            "--width" | "--height" => {
                let n: usize = value
                    .parse()
                    .ok()
                    .filter(|&n| (1..=1 << 20).contains(&n))
                    .ok_or_else(|| bad("a size in pixels (1 to 1048576)"))?;
                if canon == "--width" {
                    p.width = Some(n);
                } else {
                    p.height = Some(n);
                }
            }
            "--scale" => {
                p.scale = Some(
                    value
                        .parse::<f64>()
                        .ok()
                        .filter(|s| s.is_finite() && *s > 0.0)
                        .ok_or_else(|| bad("a factor above 0"))?,
                )
            }
            "--filter" => {
                p.filter = Some(deepcut::ops::Filter::from_name(&value).ok_or_else(|| {
                    bad("box, triangle, gaussian, catmull-rom, mitchell or lanczos3")
                })?)
            }
            "--window" => {
                p.window = Some(window(&value).ok_or_else(|| {
                    bad("XMIN,YMIN,XMAX,YMAX (inclusive) or WxH+X+Y, within 32-bit pixels")
                })?)
            }
            "--near" | "--far" => {
                let z = match value.as_str() {
                    "inf" | "+inf" => f32::INFINITY,
                    "-inf" => f32::NEG_INFINITY,
                    v => v
                        .parse::<f32>()
                        .ok()
                        .filter(|z| !z.is_nan())
                        .ok_or_else(|| bad("a depth (a number, inf or -inf)"))?,
                };
                if canon == "--near" {
                    p.near = Some(z);
                } else {
                    p.far = Some(z);
                }
            }
            "--tiles" => {
                p.tiles = Some(match value.as_str() {
                    "none" | "scanline" | "scanlines" => None,
                    v => {
                        let (w, h) = v.split_once('x').unwrap_or((v, v));
                        let size =
                            |t: &str| t.parse::<u32>().ok().filter(|&n| (1..=65536).contains(&n));
                        match (size(w), size(h)) {
                            (Some(w), Some(h)) => Some((w, h)),
                            _ => return Err(bad("WxH (1 to 65536 pixels each), N, or none")),
                        }
                    }
                })
            }
            "--cull" => p.cull = Some(fraction(&value).ok_or_else(|| bad(FRACTION))?),
            "--drop" => p.drop = Some(fraction(&value).ok_or_else(|| bad(FRACTION))?),
            "--consolidate" => {
                p.consolidate =
                    Some(consolidation(&value).ok_or_else(|| {
                        bad("DZ[:DA], a depth of 0 or more and an alpha in [0, 1]")
                    })?)
            }
            _ => unreachable!("every valued option is matched"),
        }
    }
    Ok(p)
}

/// A data window: inclusive bounds `XMIN,YMIN,XMAX,YMAX` (as EXR's dataWindow), or
/// oiiotool's geometry `WxH+X+Y` (offsets signed: `WxH-X-Y` too; `WxH` at the origin).
fn window(value: &str) -> Option<deepcut::Window> {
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

const FRACTION: &str = "an alpha between 0 and 1";

/// A number in `[0, 1]` (NaN is not).
fn fraction(text: &str) -> Option<f64> {
    let x: f64 = text.parse().ok()?;
    (0.0..=1.0).contains(&x).then_some(x)
}

/// `DZ` or `DZ:DA`: a depth of 0 or more (infinity gathers every run of points) and an alpha
/// in `[0, 1]`, 1 when absent.
fn consolidation(text: &str) -> Option<Consolidation> {
    let (dz, da) = match text.split_once(':') {
        Some((dz, da)) => (dz, Some(da)),
        None => (text, None),
    };
    let depth: f64 = dz.parse().ok()?;
    if depth.is_nan() || depth < 0.0 {
        return None;
    }
    let alpha = match da {
        Some(da) => fraction(da)?,
        None => 1.0,
    };
    Some(Consolidation { depth, alpha })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strings(a: &[&str]) -> Vec<String> {
        a.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn options_and_positionals() {
        let p = parse(
            "merge",
            &["-o", "--flat", "--model", "--part", "--threads"],
            &strings(&[
                "a.exr",
                "--model=linear",
                "b.exr",
                "-o",
                "x.exr",
                "--part",
                "2",
            ]),
        )
        .unwrap();
        assert_eq!(p.inputs, ["a.exr", "b.exr"]);
        assert_eq!(p.output.as_deref(), Some("x.exr"));
        assert_eq!(p.common.options.model, Model::Linear);
        assert_eq!(p.common.model, Some(Model::Linear));
        assert_eq!(p.common.part, PartSelector::Index(2));
    }

    #[test]
    fn flat_types_and_empty_depth() {
        let allowed = ["-o", "--half", "--float", "--empty-depth"];
        let p = parse("flatten", &allowed, &strings(&["a.exr", "--half"])).unwrap();
        assert_eq!(p.flat_type, Some(FlatType::Half));
        let p = parse("flatten", &allowed, &strings(&["--empty-depth=1e30"])).unwrap();
        assert_eq!(p.empty_depth, Some(1e30));
        assert_eq!(p.flat_type, None, "the inputs' types by default");
        let p = parse("flatten", &allowed, &strings(&["--empty-depth", "inf"])).unwrap();
        assert_eq!(p.empty_depth, Some(f32::INFINITY));
        for bad in [
            &["--half", "--float"][..],
            &["--empty-depth", "nan"],
            &["--empty-depth", "deep"],
        ] {
            assert!(
                matches!(
                    parse("flatten", &allowed, &strings(bad)),
                    Err(Failure::Usage(_))
                ),
                "{bad:?}"
            );
        }
    }

    #[test]
    fn misspelt_options_get_a_suggestion() {
        let allowed = ["-o", "--float", "--threads", "--empty-depth"];
        for (typo, want) in [
            ("--flot", "--float"),
            ("--thread", "--threads"),
            ("--empty-dpth", "--empty-depth"),
        ] {
            let Err(Failure::Usage(m)) = parse("flatten", &allowed, &strings(&[typo])) else {
                panic!("{typo} accepted");
            };
            assert!(m.contains(&format!("did you mean {want}?")), "{typo}: {m}");
        }
        // Nothing close, or close only to an option the command does not take: no suggestion.
        let Err(Failure::Usage(m)) = parse("flatten", &allowed, &strings(&["--zzzzzz"])) else {
            panic!()
        };
        assert!(!m.contains("did you mean"), "{m}");
        // Close to --tolerance, which flatten does not take.
        let Err(Failure::Usage(m)) = parse("flatten", &allowed, &strings(&["--tolerence", "1"]))
        else {
            panic!()
        };
        assert!(!m.contains("did you mean"), "{m}");
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
    }

    #[test]
    fn unknown_and_misplaced_options_are_usage_errors() {
        for a in [
            &["--bogus"][..],
            &["--flat", "x"],
            &["--model", "cubic"],
            &["-o"],
        ] {
            match parse("tidy", &["-o", "--model"], &strings(a)) {
                Err(Failure::Usage(m)) => assert!(!m.contains('\n'), "{m}"),
                other => panic!("{a:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn reduction_settings() {
        assert_eq!(fraction("0"), Some(0.0));
        assert_eq!(fraction("1e-3"), Some(1e-3));
        for bad in ["nan", "-0.5", "1.0001", "inf", "", "x"] {
            assert_eq!(fraction(bad), None, "{bad:?}");
        }
        let c = |depth, alpha| Some(Consolidation { depth, alpha });
        assert_eq!(consolidation("0.5"), c(0.5, 1.0));
        assert_eq!(consolidation("0:0.25"), c(0.0, 0.25));
        assert_eq!(consolidation("inf:1"), c(f64::INFINITY, 1.0));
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
            assert_eq!(consolidation(bad), None, "{bad:?}");
        }
    }

    #[test]
    fn windows_as_bounds_or_geometry() {
        use deepcut::Window;
        assert_eq!(window("-3,2,10,4"), Some(Window::new(-3, 2, 10, 4)));
        assert_eq!(window("4x3+10+20"), Some(Window::new(10, 20, 13, 22)));
        assert_eq!(window("4x3-10+20"), Some(Window::new(-10, 20, -7, 22)));
        assert_eq!(window("4x3"), Some(Window::new(0, 0, 3, 2)));
        for bad in [
            "",
            "1,2,3",
            "5,0,4,0",
            "0x3+1+1",
            "4x3+1",
            "axb",
            "4x3+1+2+3",
        ] {
            assert_eq!(window(bad), None, "{bad:?}");
        }
        let p = parse(
            "crop",
            &["-o", "--window"],
            &strings(&["--window=-1,-1,2,2"]),
        )
        .unwrap();
        assert_eq!(p.window, Some(Window::new(-1, -1, 2, 2)));
    }
}
