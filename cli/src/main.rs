//! The `deepcut` command, thin over the library: inspect, flatten, merge, cut out, tidy,
//! compress and reduce deep OpenEXR files, make and look up deep shadow maps, and
//! `deepcut demo` on a built-in scene. Each command's options are defined beside it (clap's
//! derive); the help, the shell completions and the manual pages are generated from them.

mod args;
mod calls;
mod commands;
mod crop;
mod deepen;
mod demo;
mod grade;
mod groups;
mod info;
mod json;
mod manifests;
mod manual;
mod output;
mod paths;
mod points;
mod preview;
mod progress;
mod reduce;
mod scene;
mod select;
mod shadow;
mod shot;
mod signals;
mod transform;

use args::Failure;
use clap::error::{ContextKind, ContextValue, ErrorKind};
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use output::out;
use std::ffi::OsString;
use std::process::ExitCode;

/// deepcut: exact compositing of deep OpenEXR images
#[derive(Parser, Debug)]
#[command(name = "deepcut", version, subcommand_required = true)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

/// The commands, in the order the help lists them; each one's options are made when it is
/// built (see [`definition_for`]).
#[derive(Subcommand, Debug)]
#[command(defer = true)]
enum Cmd {
    Info(info::Info),
    Flatten(commands::Flatten),
    Merge(commands::Merge),
    Cutout(commands::Cutout),
    Tidy(commands::Tidy),
    Shadow(shadow::Shadow),
    Lookup(shadow::Lookup),
    Compress(commands::Compress),
    Reduce(reduce::Reduce),
    Slice(select::Slice),
    Resize(select::Resize),
    Crop(crop::Crop),
    Recolour(select::Recolour),
    Select(select::Select),
    Deepen(deepen::Deepen),
    Transform(transform::Transform),
    Grade(grade::Grade),
    Keymix(grade::Keymix),
    Points(points::Points),
    Demo(demo::Demo),
    Completions(manual::Completions),
    Man(manual::Man),
}

impl Cmd {
    fn run(&self) -> Result<(), Failure> {
        match self {
            Cmd::Info(a) => info::info(a),
            Cmd::Flatten(a) => commands::flatten(a),
            Cmd::Merge(a) => commands::merge(a),
            Cmd::Cutout(a) => commands::cutout(a),
            Cmd::Tidy(a) => commands::tidy(a),
            Cmd::Shadow(a) => shadow::shadow(a),
            Cmd::Lookup(a) => shadow::lookup(a),
            Cmd::Compress(a) => commands::compress(a),
            Cmd::Reduce(a) => reduce::reduce(a),
            Cmd::Slice(a) => select::slice(a),
            Cmd::Resize(a) => select::resize(a),
            Cmd::Crop(a) => crop::crop(a),
            Cmd::Recolour(a) => select::recolour(a),
            Cmd::Select(a) => select::select(a),
            Cmd::Deepen(a) => deepen::deepen(a),
            Cmd::Transform(a) => transform::transform(a),
            Cmd::Grade(a) => grade::grade(a),
            Cmd::Keymix(a) => grade::keymix(a),
            Cmd::Points(a) => points::points(a),
            Cmd::Demo(a) => demo::demo(a),
            Cmd::Completions(a) => manual::completions(a),
            Cmd::Man(a) => manual::man(a),
        }
    }

    /// The shot options and what the command reports, of a command that runs on shots.
    fn shot(&self) -> Option<(&groups::Shot, &groups::Report)> {
        match self {
            Cmd::Flatten(a) => Some((&a.shot, &a.report)),
            Cmd::Merge(a) => Some((&a.shot, &a.report)),
            Cmd::Cutout(a) => Some((&a.shot, &a.report)),
            Cmd::Tidy(a) => Some((&a.shot, &a.report)),
            Cmd::Shadow(a) => Some((&a.shot, &a.report)),
            Cmd::Compress(a) => Some((&a.shot, &a.report)),
            Cmd::Reduce(a) => Some((&a.shot, &a.report)),
            Cmd::Slice(a) => Some((&a.shot, &a.report)),
            Cmd::Resize(a) => Some((&a.shot, &a.report)),
            Cmd::Crop(a) => Some((&a.shot, &a.report)),
            Cmd::Recolour(a) => Some((&a.shot, &a.report)),
            Cmd::Select(a) => Some((&a.shot, &a.report)),
            Cmd::Deepen(a) => Some((&a.shot, &a.report)),
            Cmd::Transform(a) => Some((&a.shot, &a.report)),
            Cmd::Grade(a) => Some((&a.shot, &a.report)),
            Cmd::Keymix(a) => Some((&a.shot, &a.report)),
            Cmd::Points(a) => Some((&a.shot, &a.report)),
            _ => None,
        }
    }

    /// `--sync`: flush outputs to the disk.
    fn sync(&self) -> bool {
        self.shot().is_some_and(|(_, r)| r.sync)
    }

    /// `--force`: replace read-only outputs.
    fn force(&self) -> bool {
        match (self, self.shot()) {
            (Cmd::Info(a), _) => a.force,
            (_, Some((_, r))) => r.force,
            _ => false,
        }
    }

    /// Whether the command reads and writes by blocks of default size (a frame of a shot
    /// then holds a bounded memory, whatever its files' size).
    fn streamed(&self) -> bool {
        let blocks = match self {
            Cmd::Flatten(a) => &a.blocks,
            Cmd::Merge(a) => &a.blocks,
            Cmd::Cutout(a) => &a.blocks,
            Cmd::Tidy(a) => &a.blocks,
            Cmd::Compress(a) => &a.blocks,
            Cmd::Reduce(a) => &a.blocks,
            Cmd::Slice(a) => &a.blocks,
            Cmd::Crop(a) => &a.blocks,
            Cmd::Recolour(a) => &a.blocks,
            Cmd::Select(a) => &a.blocks,
            Cmd::Deepen(a) => &a.blocks,
            Cmd::Grade(a) => &a.blocks,
            Cmd::Keymix(a) => &a.blocks,
            Cmd::Points(a) => &a.blocks,
            // A sub-pixel move holds the whole image.
            Cmd::Transform(a) => match a.translate {
                Some((dx, dy)) if dx.fract() != 0.0 || dy.fract() != 0.0 => return false,
                _ => &a.blocks,
            },
            _ => return !matches!(self, Cmd::Shadow(_)),
        };
        blocks.block_rows.is_none()
    }
}

/// How every command's help begins: its usage, then what it does.
const COMMAND_HELP: &str = "usage: {usage}\n\n{about-with-newline}\n{all-args}{after-help}";

/// The command line's definition: the derived commands, with the settings they share. Option
/// values may start with '-' (`--cull -0.1` is a bad alpha, not an unknown option, and
/// `--frames -5--1` a list); a later value of an option replaces an earlier one. Every command
/// is built (help, manual pages, completions, errors).
pub(crate) fn definition() -> clap::Command {
    let mut def = outline();
    def.build();
    def.mut_subcommands(hyphen_values)
}

/// [`definition`] for parsing `argv`: when its first word names a command, only that command's
/// options are made (making every other command's cost 0.4 ms at each start); for `--version`
/// none; else every command.
fn definition_for(argv: &[OsString]) -> clap::Command {
    let def = outline();
    let named = argv
        .first()
        .and_then(|a| a.to_str())
        .and_then(|word| def.find_subcommand(word))
        .map(|c| c.get_name().to_string());
    match named {
        Some(name) => def.mut_subcommand(name, |mut c| {
            c.build();
            hyphen_values(c)
        }),
        // The version takes no command's options.
        None if matches!(argv, [v] if v == "--version" || v == "-V") => def,
        None => definition(),
    }
}

/// The derived commands with their shared settings, each command's options not made yet.
fn outline() -> clap::Command {
    Cli::command()
        .help_template("{about-with-newline}\nusage: {usage}\n\n{all-args}{after-help}")
        .after_help(
            "The commands that write files run on shots: frame patterns (shot.#.exr, \
             shot.%04d.exr) with --frames 1-240.\n`deepcut COMMAND --help` describes a \
             command and every option it takes.",
        )
        .mut_subcommands(|c| c.help_template(COMMAND_HELP).args_override_self(true))
}

/// Options of a built command whose values may start with '-'.
fn hyphen_values(c: clap::Command) -> clap::Command {
    c.mut_args(|a| {
        if a.get_action().takes_values() && !a.is_positional() {
            a.allow_hyphen_values(true)
        } else {
            a
        }
    })
}

/// Whether `spelling` (`--flat`, `-o`) is an option of any command.
fn known(def: &clap::Command, spelling: &str) -> bool {
    def.get_subcommands().any(|c| {
        c.get_arguments()
            .any(|a| match spelling.strip_prefix("--") {
                Some(long) => {
                    a.get_long() == Some(long)
                        || a.get_all_aliases().is_some_and(|v| v.contains(&long))
                }
                None => {
                    let short = spelling.strip_prefix('-').and_then(|s| s.chars().next());
                    short.is_some() && a.get_short() == short
                }
            })
    })
}

/// A parse error in this command's words: exit 0 with the text for help and the version,
/// else one usage line.
fn parse_error(def: &clap::Command, argv: &[OsString], e: clap::Error) -> Result<u8, Failure> {
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            return out!("{}", e.render()).map(|()| 0);
        }
        ErrorKind::MissingSubcommand | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            return Err(Failure::Usage(
                "no command given (see deepcut --help)".into(),
            ))
        }
        ErrorKind::InvalidSubcommand => {
            let first = match e.get(ContextKind::InvalidSubcommand) {
                Some(ContextValue::String(s)) => s.clone(),
                _ => String::new(),
            };
            let near = def
                .get_subcommands()
                .map(|c| c.get_name())
                .map(|n| (args::edit_distance(&first, n), n))
                .filter(|&(d, _)| d <= 2)
                .min()
                .map(|(_, n)| format!(", did you mean {n}?"))
                .unwrap_or_default();
            return Err(Failure::Usage(format!(
                "unknown command {first:?}{near} (see deepcut --help)"
            )));
        }
        _ => {}
    }
    let mut message = args::clap_message(&e, &|s| known(def, s));
    let cmd = argv
        .iter()
        .filter_map(|a| a.to_str())
        .find(|a| def.find_subcommand(a).is_some());
    // A second file where the command takes one.
    let one_file = cmd.and_then(|c| def.find_subcommand(c)).is_some_and(|c| {
        c.get_positionals().any(|p| {
            p.get_value_hint() == clap::ValueHint::FilePath
                && matches!(p.get_action(), clap::ArgAction::Set)
        })
    });
    if e.kind() == ErrorKind::UnknownArgument && one_file && message.starts_with("unexpected") {
        message += ": expected one input file";
    }
    Err(match cmd {
        Some(cmd) => args::usage(cmd, message),
        None => Failure::Usage(format!("{message} (see deepcut --help)")),
    })
}

/// The command of one frame of a shot, from its arguments.
pub(crate) fn parse_frame(argv: &[OsString]) -> Result<Cmd, Failure> {
    let mut def = definition();
    let all = std::iter::once(OsString::from("deepcut")).chain(argv.iter().cloned());
    let m = def
        .try_get_matches_from_mut(all)
        .map_err(|e| match parse_error(&def, argv, e) {
            Err(f) => f,
            Ok(_) => Failure::Usage("a frame's command line asked for help".into()),
        })?;
    let cli = Cli::from_arg_matches(&m).map_err(|e| Failure::Usage(e.to_string()))?;
    Ok(cli.command)
}

/// Runs the command line; the exit status when the command ran (0, or a shot's count of
/// failed frames).
fn run(argv: &[OsString]) -> Result<u8, Failure> {
    let mut def = definition_for(argv);
    let all = std::iter::once(OsString::from("deepcut")).chain(argv.iter().cloned());
    // Parsed in place: the definition of every command is not copied first.
    let m = match def.try_get_matches_from_mut(all) {
        Ok(m) => m,
        // Help and the version are printed as they are.
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            return parse_error(&def, argv, e)
        }
        // Other words are checked against every command's options.
        Err(e) => return parse_error(&definition(), argv, e),
    };
    let cli = Cli::from_arg_matches(&m).map_err(|e| Failure::Usage(e.to_string()))?;
    let Some((name, sub)) = m.subcommand() else {
        return Err(Failure::Usage(
            "no command given (see deepcut --help)".into(),
        ));
    };
    let Some(sub_def) = def.find_subcommand(name) else {
        return Err(Failure::Usage(format!("unknown command {name:?}")));
    };
    let files = paths::files(sub_def, sub);
    deepcut::output_file::set_durable(cli.command.sync());
    // Outputs never replace inputs (`paths::check_distinct`): a replaced output is swapped
    // with its new file rather than flushed by the file system inside a rename.
    deepcut::output_file::set_swap(true);
    if let Some((shot, report)) = cli.command.shot() {
        if shot::applies(shot, &files) {
            let line = shot::ShotLine {
                name,
                def: sub_def,
                matches: sub,
                files: &files,
                shot,
                streamed: cli.command.streamed(),
                quiet: report.quiet,
                force: report.force,
            };
            return shot::run_shot(&line);
        }
    }
    paths::check_formats(name, &files)?;
    paths::check_distinct(&files)?;
    paths::check_writable(&files, cli.command.force())?;
    cli.command.run().map(|()| 0)
}

fn main() -> ExitCode {
    signals::remove_temporary_files_on_signals();
    let argv: Vec<OsString> = std::env::args_os().skip(1).collect();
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
    fn the_definitions_are_consistent() {
        definition().debug_assert();
    }

    /// A command made alone for its command line is the command every help and error sees:
    /// the same options, each with the same settings (values starting with '-' included).
    #[test]
    fn a_command_made_alone_is_the_whole_definitions() {
        let all = definition();
        let describe = |c: &clap::Command| -> Vec<String> {
            c.get_arguments()
                .map(|a| {
                    format!(
                        "{} {:?} {:?} {:?} hyphens {} positional {} {:?} {:?}",
                        a.get_id(),
                        a.get_long(),
                        a.get_short(),
                        a.get_action(),
                        a.is_allow_hyphen_values_set(),
                        a.is_positional(),
                        a.get_num_args(),
                        a.get_help().map(|h| h.to_string()),
                    )
                })
                .collect()
        };
        let mut count = 0;
        for sub in all.get_subcommands().filter(|s| s.get_name() != "help") {
            let name = sub.get_name();
            let alone = definition_for(&[OsString::from(name)]);
            let made = alone.find_subcommand(name).expect("the command is defined");
            assert!(
                made.get_arguments().next().is_some(),
                "{name} has no options"
            );
            assert_eq!(describe(made), describe(sub), "{name}");
            assert_eq!(
                made.get_about().map(|a| a.to_string()),
                sub.get_about().map(|a| a.to_string())
            );
            // The others are left unmade.
            let other = all
                .get_subcommands()
                .find(|c| c.get_name() != name)
                .unwrap();
            let unmade = alone.find_subcommand(other.get_name()).unwrap();
            assert!(
                unmade.get_arguments().next().is_none(),
                "{} was made",
                other.get_name()
            );
            count += 1;
        }
        assert!(count > 20, "{count} commands");
    }

    /// Every option that names a file is typed as one (an input or an output), so shots give
    /// it its frame and the checks of outputs see it: found from the definitions, not from a
    /// list to keep in step.
    #[test]
    fn every_path_option_is_a_file_of_the_command_line() {
        let def = definition();
        for sub in def.get_subcommands() {
            for arg in sub.get_arguments() {
                let hint = arg.get_value_hint();
                let names_a_file = matches!(hint, clap::ValueHint::FilePath);
                let name = arg
                    .get_value_names()
                    .map(|v| v.join(" "))
                    .unwrap_or_default();
                let looks_like_a_file =
                    name.ends_with(".exr") || name.ends_with(".ply") || name.contains(".exr[");
                assert!(
                    names_a_file || !looks_like_a_file,
                    "{} {:?}: a file without the file hint",
                    sub.get_name(),
                    arg.get_id()
                );
                if !names_a_file || sub.get_name() == "lookup" {
                    continue;
                }
                // Given a pattern, the argument is one of the command line's files.
                let mut argv = vec![OsString::from("deepcut"), sub.get_name().into()];
                if sub.get_name() == "select" {
                    argv.extend(["--id".into(), "1".into()]);
                }
                // Positional values in their order, the pattern in its place.
                let order = |a: &clap::Arg| {
                    sub.get_positionals()
                        .position(|p| p.get_id() == a.get_id())
                        .unwrap_or(0)
                };
                let mut positional: Vec<(usize, OsString)> = Vec::new();
                for required in sub.get_arguments().filter(|a| a.is_required_set()) {
                    if required.get_id() == arg.get_id() {
                        continue;
                    }
                    let value = match required.get_value_names().map(|v| v[0].as_str()) {
                        Some(v) if v.ends_with(".exr") => "r.exr".to_string(),
                        Some("T") => "0.1".into(),
                        Some("X0,Y0,X1,Y1|WxH+X+Y") => "0,0,1,1".into(),
                        _ => "x".into(),
                    };
                    if required.is_positional() {
                        positional.push((order(required), value.into()));
                        continue;
                    }
                    argv.push(format!("--{}", required.get_long().unwrap_or("o")).into());
                    argv.push(value.into());
                }
                if arg.is_positional() {
                    positional.push((order(arg), "p.#.exr".into()));
                }
                positional.sort();
                argv.extend(positional.into_iter().map(|(_, v)| v));
                if !arg.is_positional() {
                    let flag = match arg.get_long() {
                        Some(l) => format!("--{l}"),
                        None => format!("-{}", arg.get_short().unwrap_or('o')),
                    };
                    argv.push(flag.into());
                    argv.push("p.#.exr".into());
                }
                let argv: Vec<OsString> = argv
                    .into_iter()
                    .map(|a| if a == "--o" { "-o".into() } else { a })
                    .collect();
                let m = def.clone().try_get_matches_from(&argv).unwrap_or_else(|e| {
                    panic!("{argv:?}: {e}");
                });
                let (_, sm) = m.subcommand().unwrap();
                let files = paths::files(sub, sm);
                assert!(
                    files
                        .iter()
                        .any(|f| f.name == "p.#.exr" && f.id == arg.get_id().as_str()),
                    "{} {:?} is not seen as a file",
                    sub.get_name(),
                    arg.get_id()
                );
            }
        }
    }

    #[test]
    fn every_command_has_help_listing_its_options() {
        let mut def = definition();
        def.build();
        for sub in def.get_subcommands().filter(|s| s.get_name() != "help") {
            let h = sub.clone().render_long_help().to_string();
            assert!(h.starts_with("usage: deepcut"), "{h}");
            for a in sub.get_arguments().filter(|a| !a.is_positional()) {
                if let Some(l) = a.get_long() {
                    assert!(
                        h.contains(&format!("--{l}")),
                        "{} help lacks --{l}",
                        sub.get_name()
                    );
                }
                if let Some(s) = a.get_short() {
                    assert!(
                        h.contains(&format!("-{s}")),
                        "{} help lacks -{s}",
                        sub.get_name()
                    );
                }
            }
        }
    }
}
