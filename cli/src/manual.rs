//! Shell completions and manual pages, generated from the same definitions as the parsing
//! and the help (`clap_complete`, `clap_mangen`), printed for the user to install.

use crate::args::Failure;
use crate::output::out;
use clap::{Args, ValueEnum};

/// A shell to complete in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ShellName {
    Bash,
    Zsh,
    Fish,
    Elvish,
    #[value(name = "powershell")]
    PowerShell,
}

/// Prints the completion script of a shell.
///
/// Install it where the shell looks: bash, `deepcut completions bash >
/// ~/.local/share/bash-completion/completions/deepcut`; zsh, into a folder of $fpath as
/// `_deepcut`; fish, `~/.config/fish/completions/deepcut.fish`.
#[derive(Args, Clone, Debug)]
pub struct Completions {
    /// The shell
    #[arg(value_enum)]
    pub shell: ShellName,
}

pub fn completions(a: &Completions) -> Result<(), Failure> {
    use clap_complete::Shell;
    let shell = match a.shell {
        ShellName::Bash => Shell::Bash,
        ShellName::Zsh => Shell::Zsh,
        ShellName::Fish => Shell::Fish,
        ShellName::Elvish => Shell::Elvish,
        ShellName::PowerShell => Shell::PowerShell,
    };
    let mut cmd = crate::definition();
    let mut bytes = Vec::new();
    clap_complete::generate(shell, &mut cmd, "deepcut", &mut bytes);
    out!("{}", String::from_utf8_lossy(&bytes))
}

/// Prints a manual page (roff): deepcut(1), or deepcut-COMMAND(1) of one command.
///
/// `deepcut man | man -l -` shows it; `deepcut man merge > deepcut-merge.1` writes one to
/// install in a man1 folder.
#[derive(Args, Clone, Debug)]
pub struct Man {
    /// The command whose page to print [default: the page of deepcut itself]
    #[arg(value_name = "COMMAND")]
    pub command: Option<String>,
}

pub fn man(a: &Man) -> Result<(), Failure> {
    let top = crate::definition();
    let page = match &a.command {
        None => top,
        Some(name) => {
            let Some(sub) = top.find_subcommand(name) else {
                return Err(crate::args::usage(
                    "man",
                    format!("no command {name:?} to describe"),
                ));
            };
            // The page's name lives as long as the command: a one-shot program.
            let page: &'static str = Box::leak(format!("deepcut-{name}").into_boxed_str());
            sub.clone()
                .name(page)
                .bin_name(format!("deepcut {name}"))
                .version(env!("CARGO_PKG_VERSION"))
        }
    };
    let mut bytes = Vec::new();
    clap_mangen::Man::new(page)
        .render(&mut bytes)
        .map_err(|e| Failure::Run(format!("writing the manual page: {e}")))?;
    out!("{}", String::from_utf8_lossy(&bytes))
}
