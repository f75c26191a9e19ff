//! The `deepcut` command, thin over the library: inspect, flatten, merge, cut out, tidy,
//! compress and reduce deep OpenEXR files, make and look up deep shadow maps, and
//! `deepcut demo` on a built-in scene.

mod args;
mod calls;
mod commands;
mod crop;
mod demo;
mod manifests;
mod output;
mod paths;
mod preview;
mod progress;
mod reduce;
mod scene;
mod select;
mod shadow;
mod shot;

use args::{parse, Failure};
use output::out;
use std::process::ExitCode;

/// Option lines shared by the file commands; `help` lists those a command allows.
const COMMON: &str =
    "  --model linear|exponential       how volume samples rise (default: the model the input
                                   records in deepcutVolumeModel, else exponential)
  --coincident midpoint|log|ordered|symmetric
                                   samples at equal depth (default symmetric: the model's own)
  --depth front|opaque|weighted    depth of a flattened pixel (default front)
  --part INDEX|NAME                which part of each input (default the first deep part)
  --sanitise                       repair bad sample values instead of refusing the file
  --threads N                      worker threads, 0 = every core (results do not depend on it)
  --block-rows N                   rows read, composited and written at a time (default: as
                                   many as hold about 128 MiB of input samples; 0: the whole
                                   image at once); results do not depend on it
  --quiet, -q                      no summary, no progress";

/// Option lines of the commands that run on shots.
const SHOT: &str =
    "  --frames LIST                    run on every frame of LIST (1-240, 1-240x2, 1,5,9-12,
                                   -5--1): file names carry # (4 digits), @ (1 digit each),
                                   %04d or %d, as oiiotool's
  --frame-jobs N                   frames at once (default: one per core, fewer when the
                                   inputs are large; see README \"Shots\")
  --skip-missing                   skip a frame whose input is missing (default: it fails)
  --skip-existing                  skip a frame whose outputs all exist";

const DEEP_OUT: &str =
    "  --compression none|rle|zips      compression of deep outputs (default zips)
  --tiles WxH|N|none               deep outputs in tiles of WxH (or NxN) pixels, or in
                                   scanlines (none); default: as the first input is stored";

const FLAT_OUT: &str =
    "  --half, --float                  write every flat channel as HALF / FLOAT (default: each
                                   channel in its input's type, e.g. HALF colour, FLOAT Z)
  --empty-depth Z                  flattened Z where nothing is seen (default inf; oiiotool
                                   writes 1e30)";

struct Command {
    name: &'static str,
    synopsis: &'static str,
    about: &'static str,
    allowed: &'static [&'static str],
    run: fn(&args::Parsed) -> Result<(), Failure>,
}

const COMMANDS: &[Command] = &[
    Command {
        name: "info",
        synopsis: "deepcut info FILE... [--part INDEX|NAME] [--threads N] [--counts COUNTS.exr]",
        about: "Per file and part: type, compression, channels, data window, sample statistics \
                (total, max and mean per pixel, volume share) and whether the samples are tidy \
                (sorted, non-overlapping), computed from the data, beside the file's \
                deepImageState; the objects its manifests (objectID, OpenEXR's idManifest) name, \
                with their ids. \
                --counts writes a flat map of samples and volume samples per pixel (UINT \
                channels samples, volumes) of one file.",
        allowed: &["--part", "--threads", "--quiet", "--counts"],
        run: commands::info,
    },
    Command {
        name: "flatten",
        synopsis: "deepcut flatten IN.exr -o OUT.exr [--half|--float] [options]",
        about: "Composites a deep image to a flat EXR (colour, A, Z).",
        allowed: &[
            "-o", "--float", "--half", "--empty-depth", "--model", "--coincident", "--depth", "--part", "--sanitise",
            "--threads", "--block-rows", "--quiet", "--frames", "--frame-jobs", "--skip-missing", "--skip-existing",
        ],
        run: commands::flatten,
    },
    Command {
        name: "merge",
        synopsis: "deepcut merge IN1.exr IN2.exr [...] -o OUT.exr [--flat FLAT.exr] [options]",
        about: "Merges deep images into one tidy deep image over the union of their windows; \
                --flat also writes the flattened merge.",
        allowed: &[
            "-o", "--flat", "--float", "--half", "--empty-depth", "--compression", "--tiles", "--model", "--coincident", "--depth",
            "--part", "--sanitise", "--threads", "--block-rows", "--quiet", "--frames", "--frame-jobs", "--skip-missing", "--skip-existing",
        ],
        run: commands::merge,
    },
    Command {
        name: "cutout",
        synopsis: "deepcut cutout IN.exr --by HOLDOUT.exr [--by ...] -o OUT.exr [--deep DEEP.exr] [options]",
        about: "What of IN is seen when the holdouts stand in the scene unseen, as a flat EXR; \
                --deep also writes the deep cutout (it flattens to the flat one, and the cutouts \
                of a scene's images by each other add up to the merge).",
        allowed: &[
            "-o", "--by", "--deep", "--float", "--half", "--empty-depth", "--compression", "--tiles", "--model", "--coincident",
            "--depth", "--part", "--sanitise", "--threads", "--block-rows", "--quiet", "--frames", "--frame-jobs", "--skip-missing", "--skip-existing",
        ],
        run: commands::cutout,
    },
    Command {
        name: "tidy",
        synopsis: "deepcut tidy IN.exr -o OUT.exr [options]",
        about: "Sorts every pixel and combines coincident and overlapping samples into a tidy \
                deep image.",
        allowed: &[
            "-o", "--compression", "--tiles", "--model", "--coincident", "--part", "--sanitise",
            "--threads", "--block-rows", "--quiet", "--frames", "--frame-jobs", "--skip-missing", "--skip-existing",
        ],
        run: commands::tidy,
    },
    Command {
        name: "shadow",
        synopsis: "deepcut shadow IN.exr [IN2.exr ...] -o SHADOW.exr [--tolerance T] [options]",
        about: "Makes a deep shadow map: the visibility of the inputs (seen from a light), \
                merged into one tidy deep image of Z, ZBack and A (or AR, AG, AB). \
                --tolerance T compresses it to within T of its transmittance at every depth \
                (the result is read with --model linear). A linear map records its model in \
                the file (deepcutVolumeModel), so lookup needs no --model for it.",
        allowed: &[
            "-o", "--tolerance", "--compression", "--model", "--coincident", "--part", "--sanitise",
            "--threads", "--quiet", "--frames", "--frame-jobs", "--skip-missing", "--skip-existing",
        ],
        run: shadow::shadow,
    },
    Command {
        name: "lookup",
        synopsis: "deepcut lookup SHADOW.exr X Y Z [--model linear|exponential]",
        about: "Prints the transmittance R G B of a deep shadow map at pixel (X, Y) and depth Z \
                (points at Z count; 1 outside the map). Put -- before negative numbers.",
        allowed: &["--model", "--part", "--sanitise", "--threads", "--quiet"],
        run: shadow::lookup,
    },
    Command {
        name: "compress",
        synopsis: "deepcut compress IN.exr -o OUT.exr --tolerance T [options]",
        about: "Compresses every pixel to within T of its accumulated alpha (absolutely) and \
                colour (relative to max(1, the pixel's largest |colour|)) at every float depth, \
                with a one-pass piecewise-linear fit. OUT is sorted and non-overlapping and is \
                to be read with --model linear, which it records (deepcutVolumeModel).",
        allowed: &[
            "-o", "--tolerance", "--compression", "--tiles", "--model", "--coincident", "--part",
            "--sanitise", "--threads", "--block-rows", "--quiet", "--frames", "--frame-jobs", "--skip-missing", "--skip-existing",
        ],
        run: commands::compress,
    },
    Command {
        name: "reduce",
        synopsis: "deepcut reduce IN.exr -o OUT.exr [--cull T] [--drop T] [--consolidate DZ[:DA]] [options]",
        about: "Removes samples in up to three steps, always in this order: --cull T drops what \
                lies behind the depth where alpha reaches T (at 1, only what is fully hidden: the \
                flattened image does not change), --drop T drops samples whose alpha is below T, \
                --consolidate DZ[:DA] turns runs of points less than DZ behind their front into \
                one point, their exact composite, raising alpha along the run by at most DA \
                (default 1, no limit). Each step prints the samples kept and its max error: the \
                largest change of a flattened pixel. Errors are measured with --model and \
                --coincident (read OUT with the same), on OUT alone: merged with other images, \
                consolidated points are composited behind the others in their depth range.",
        allowed: &[
            "-o", "--cull", "--drop", "--consolidate", "--compression", "--tiles", "--model", "--coincident",
            "--part", "--sanitise", "--threads", "--block-rows", "--quiet", "--frames", "--frame-jobs", "--skip-missing", "--skip-existing",
        ],
        run: reduce::reduce,
    },
    Command {
        name: "slice",
        synopsis: "deepcut slice IN.exr --near Z --far Z -o OUT.exr [--flat FLAT.exr] [options]",
        about: "What lies in [near, far): point samples with near <= Z < far, volumes cut at \
                near and far under the volume model (the piece inside keeps its share of \
                alpha and colour); a deep EXR, and with --flat its flatten. Slices of a \
                partition of depth merge back to the input. --near defaults to -inf, --far \
                to inf.",
        allowed: &[
            "-o", "--near", "--far", "--flat", "--float", "--half", "--empty-depth", "--compression", "--tiles",
            "--model", "--coincident", "--depth", "--part", "--sanitise", "--threads", "--block-rows", "--quiet",
            "--frames", "--frame-jobs", "--skip-missing", "--skip-existing",
        ],
        run: select::slice,
    },
    Command {
        name: "resize",
        synopsis: "deepcut resize IN.exr -o OUT.exr (--width W --height H | --scale S) [--filter NAME] [--tolerance T] [options]",
        about: "Resamples a deep image with a filter of non-negative weights (default \
                triangle): each output pixel's accumulated functions are the weighted sum of \
                its footprint's, so its flatten is the resized flatten (to float rounding). \
                Filters with negative lobes (catmull-rom, mitchell, lanczos3) have their weights \
                clamped at 0; the command prints the error that introduces, the largest \
                difference of the flattened result from the true filter on the flattened input. \
                Samples at equal depths combine, so counts stay bounded; with --tolerance the \
                result is also compressed to within T of its accumulated functions (as deepcut \
                compress: recorded as the linear model). Volume samples are resized when read \
                linear (each span one linear volume, exact); exponential volumes are refused \
                (compress them first). The data window keeps its origin; the display window \
                becomes the data window. The whole image is held in memory.",
        allowed: &[
            "-o", "--width", "--height", "--scale", "--filter", "--tolerance", "--compression", "--tiles",
            "--model", "--coincident", "--part", "--sanitise", "--threads", "--quiet", "--frames",
            "--frame-jobs", "--skip-missing", "--skip-existing",
        ],
        run: select::resize,
    },
    Command {
        name: "crop",
        synopsis: "deepcut crop IN.exr --window XMIN,YMIN,XMAX,YMAX -o OUT.exr [options]",
        about: "The image over another data window (inclusive bounds, as EXR's dataWindow, or \
                oiiotool's geometry WxH+X+Y), smaller, larger or elsewhere: pixels outside \
                the input are empty, samples of pixels outside the window are dropped, the \
                others are copied bit for bit (ids too). The display window and the header's \
                other attributes are kept.",
        allowed: &[
            "-o", "--window", "--compression", "--tiles", "--part", "--sanitise", "--threads",
            "--block-rows", "--quiet", "--frames", "--frame-jobs", "--skip-missing", "--skip-existing",
        ],
        run: crop::crop,
    },
    Command {
        name: "recolour",
        synopsis: "deepcut recolour DEEP.exr --from FLAT.exr -o OUT.exr [--match-alpha] [options]",
        about: "Gives the deep samples the colour of a flat image, so that the result flattens \
                to it (to float rounding): each sample's colour is its alpha times the flat \
                pixel's colour over the deep pixel's flattened alpha. --match-alpha first \
                raises every alpha of a pixel to one power so that its flattened alpha is the \
                flat image's (each sample keeps its share of the optical depth); pixels that \
                cannot be matched are counted. Colour channels of the flat image the deep one \
                lacks are added.",
        allowed: &[
            "-o", "--from", "--match-alpha", "--compression", "--tiles", "--model", "--coincident", "--part",
            "--sanitise", "--threads", "--block-rows", "--quiet", "--frames", "--frame-jobs", "--skip-missing",
            "--skip-existing",
        ],
        run: select::recolour,
    },
    Command {
        name: "select",
        synopsis: "deepcut select IN.exr (--id IDS | --name PATTERN)... -o OUT.exr [--deep DEEP.exr] [--by HOLDOUT.exr] [options]",
        about: "The matte of objects by id: the samples whose id (--id-channel, default id, \
                else the input's first UINT channel) is one of --id (7, 3-9, 1,4,10-12) or \
                names an object of the input's idManifest (of that channel; without \
                --id-channel, the first UINT channel it names) or objectID manifest matching \
                --name (* matches \
                any run of characters), cut out by every other sample and by the holdouts, \
                as a flat EXR; --deep also writes it deep. The mattes of a partition of the \
                ids add up to the flattened input.",
        allowed: &[
            "-o", "--id", "--name", "--id-channel", "--by", "--deep", "--float", "--half", "--empty-depth",
            "--compression", "--tiles", "--model", "--coincident", "--depth", "--part", "--sanitise",
            "--threads", "--block-rows", "--quiet", "--frames", "--frame-jobs", "--skip-missing", "--skip-existing",
        ],
        run: select::select,
    },
    Command {
        name: "demo",
        synopsis: "deepcut demo [--out DIR] [--size N] [--threads N]",
        about: "Renders the built-in scene (spheres, particles, a fog volume, a holdout) as deep \
                passes, merges them, cuts each out by the others and the scene by the holdout, \
                checks the ADD identity, and writes the passes, results and PNG previews to DIR \
                (default ./deepcut-demo).",
        allowed: &["--out", "--size", "--threads"],
        run: demo::demo,
    },
];

fn help(cmd: &Command) -> String {
    let mut s = format!("usage: {}\n\n{}\n", cmd.synopsis, wrap(cmd.about));
    let has = |o: &str| cmd.allowed.contains(&o);
    if cmd.name == "demo" {
        s += "\n  --out DIR                        where to write (default ./deepcut-demo)\n";
        s += "  --size N                         image size in pixels (default 512)\n";
        s += "  --threads N                      worker threads, 0 = every core\n";
        return s;
    }
    if cmd.name == "info" {
        s += "\n  --part INDEX|NAME                describe only this part\n";
        s += "  --threads N                      decoding threads, 0 = every core\n";
        s += "  --counts COUNTS.exr              write the sample-count map of the one input\n";
        s += "  --quiet, -q                      no progress\n";
        return s;
    }
    s += "\noptions:\n";
    // A continuation line (no flag of its own) goes with the option line above it.
    let mut shown = false;
    for line in COMMON.lines() {
        let flag = line.split_whitespace().next().unwrap_or("");
        let flag = flag.trim_end_matches(',');
        if flag.starts_with('-') {
            shown = has(flag);
        }
        if shown {
            s += line;
            s.push('\n');
        }
    }
    if has("--tolerance") {
        s += "  --tolerance T                    the error allowed (required)\n";
    }
    if has("--scale") {
        s += "  --width W, --height H            the output size in pixels\n";
        s += "  --scale S                        or a factor on both (0.5: half size)\n";
        s += "  --filter NAME                    box, triangle, gaussian (exact), catmull-rom,\n";
        s += "                                   mitchell, lanczos3 (clamped; default triangle)\n";
    }
    if has("--window") {
        s += "  --window X0,Y0,X1,Y1 | WxH+X+Y   the new data window (required)\n";
    }
    if has("--from") {
        s += "  --from FLAT.exr                  the flat image whose colour to take (required)\n";
        s += "  --match-alpha                    match its alpha too\n";
    }
    if has("--near") {
        s += "  --near Z, --far Z                the depth range kept, [near, far) (default all)\n";
        s += "  --flat FLAT.exr                  also write the slice flattened\n";
    }
    if has("--id") {
        s += "  --id IDS                         ids to select: 7, 3-9 or 1,4,10-12 (repeatable)\n";
        s += "  --name PATTERN                   objects of the idManifest or objectID manifest\n";
        s += "  --id-channel NAME                the UINT channel holding ids (default id)\n";
        s += "  --by HOLDOUT.exr                 a further holdout (repeatable)\n";
        s += "  --deep DEEP.exr                  also write the deep matte\n";
    }
    if has("--cull") {
        s += "  --cull T                         drop what lies behind alpha T (0 to 1)\n";
        s += "  --drop T                         drop samples of alpha below T (0 to 1)\n";
        s +=
            "  --consolidate DZ[:DA]            merge runs of points DZ deep, alpha rising by DA\n";
    }
    if has("--frames") {
        s += SHOT;
        s.push('\n');
    }
    if has("--compression") {
        s += DEEP_OUT;
        s.push('\n');
    }
    if has("--float") {
        s += FLAT_OUT;
        s.push('\n');
    }
    s
}

/// Wraps a paragraph at 90 columns.
fn wrap(text: &str) -> String {
    let mut out = String::new();
    let mut line = 0;
    for word in text.split_whitespace() {
        if line > 0 && line + word.len() + 1 > 90 {
            out.push('\n');
            line = 0;
        } else if line > 0 {
            out.push(' ');
            line += 1;
        }
        out += word;
        line += word.len();
    }
    out
}

fn overview() -> String {
    let mut s = String::from(
        "deepcut: exact compositing of deep OpenEXR images\n\nusage: deepcut COMMAND [ARGS]\n       deepcut --version\n\n",
    );
    for c in COMMANDS {
        s += &format!("  {}\n", c.synopsis);
    }
    s += "\nThe commands that write files run on shots: frame patterns (shot.#.exr, shot.%04d.exr)\n";
    s += "with --frames 1-240 (see a command's --help).\n";
    s += "\n`deepcut COMMAND --help` describes a command and its options.\n";
    s
}

/// Runs the command line; the exit status when the command ran (0, or a shot's count of
/// failed frames).
fn run(argv: &[String]) -> Result<u8, Failure> {
    let Some(first) = argv.first() else {
        return Err(Failure::Usage(
            "no command given (see deepcut --help)".into(),
        ));
    };
    if matches!(first.as_str(), "--help" | "-h" | "help") {
        return out!("{}", overview()).map(|()| 0);
    }
    if matches!(first.as_str(), "--version" | "-V") {
        return out!("deepcut {}\n", env!("CARGO_PKG_VERSION")).map(|()| 0);
    }
    let Some(cmd) = COMMANDS.iter().find(|c| c.name == first) else {
        let near = COMMANDS
            .iter()
            .map(|c| (args::edit_distance(first, c.name), c.name))
            .filter(|&(d, _)| d <= 2)
            .min()
            .map(|(_, n)| format!(", did you mean {n}?"))
            .unwrap_or_default();
        return Err(Failure::Usage(format!(
            "unknown command {first:?}{near} (see deepcut --help)"
        )));
    };
    let parsed = parse(cmd.name, cmd.allowed, &argv[1..])?;
    if parsed.help {
        return out!("{}", help(cmd)).map(|()| 0);
    }
    if cmd.allowed.contains(&"--frames") && shot::applies(&parsed) {
        return shot::run_shot(cmd.name, cmd.run, &parsed);
    }
    paths::check_distinct(&parsed)?;
    (cmd.run)(&parsed).map(|()| 0)
}

fn main() -> ExitCode {
    let argv: Vec<String> = std::env::args().skip(1).collect();
    match run(&argv) {
        Ok(status) => ExitCode::from(status),
        Err(Failure::Usage(m)) => {
            eprintln!("deepcut: {}", m.replace('\n', "; "));
            ExitCode::from(2)
        }
        Err(Failure::Run(m)) => {
            if !m.is_empty() {
                eprintln!("deepcut: {}", m.replace('\n', "; "));
            }
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_command_has_help_listing_its_options() {
        for c in COMMANDS {
            let h = help(c);
            assert!(h.starts_with("usage: deepcut"), "{h}");
            for o in c.allowed {
                if *o != "-o" && *o != "--by" && *o != "--flat" && *o != "--deep" {
                    assert!(h.contains(o), "{} help lacks {o}", c.name);
                }
            }
            // No continuation line without the option line it continues.
            if !c.allowed.contains(&"--model") {
                assert!(!h.contains("deepcutVolumeModel, else"), "{}", c.name);
            }
        }
    }
}
