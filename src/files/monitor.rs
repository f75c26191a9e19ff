//! What a file call tells its caller while it runs, and how the caller stops it.

use crate::error::{Error, ErrorKind, Result};

/// How far a file call has come: the stage it is in (such as "merging 3 images: rows 0..412
/// of 576 (block 1 of 2)") and the rows of every part done and in all.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress<'a> {
    /// What is being done, for a person.
    pub stage: &'a str,
    /// Rows written so far, over every part.
    pub done: u64,
    /// Rows to write, over every part (0 while not known yet).
    pub total: u64,
}

/// One report of a running file call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event<'a> {
    /// A new stage began, or a block of rows is about to be read.
    Progress(Progress<'a>),
    /// Something the caller asked for is not what the files say (an input recording another
    /// volume model than the one given): a command line prints it always.
    Warning(&'a str),
    /// Something worth knowing that changes nothing asked for (values repaired under
    /// [`ValuePolicy::Sanitise`](crate::ValuePolicy), inputs of different models): a command
    /// line prints it unless told to be quiet.
    Note(&'a str),
}

/// The caller's answer to an event: go on, or stop (the call fails with
/// [`ErrorKind::Cancelled`], writing nothing).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    /// Go on.
    Continue,
    /// Stop as soon as possible.
    Stop,
}

/// The callback a file call reports to.
pub type Monitor<'m> = dyn FnMut(&Event<'_>) -> Flow + 'm;

/// A monitor that ignores every event and never stops.
pub fn quiet() -> impl FnMut(&Event<'_>) -> Flow {
    |_| Flow::Continue
}

/// Sends events to a monitor and turns its [`Flow::Stop`] into an error.
pub(crate) struct Reporter<'a, 'm> {
    monitor: &'a mut Monitor<'m>,
    /// Set once the monitor answered [`Flow::Stop`] to any event.
    stopped: bool,
    pub done: u64,
    pub total: u64,
}

impl<'a, 'm> Reporter<'a, 'm> {
    pub fn new(monitor: &'a mut Monitor<'m>) -> Self {
        Reporter {
            monitor,
            stopped: false,
            done: 0,
            total: 0,
        }
    }

    /// Reports a stage; fails when the monitor says stop.
    pub fn stage(&mut self, stage: &str) -> Result<()> {
        let event = Event::Progress(Progress {
            stage,
            done: self.done,
            total: self.total,
        });
        self.send(&event);
        self.check()
    }

    /// Fails when the monitor has said stop.
    pub fn check(&self) -> Result<()> {
        match self.stopped {
            false => Ok(()),
            true => Err(Error::new(ErrorKind::Cancelled, "stopped by the caller")),
        }
    }

    /// Reports a warning (a stop is taken at the next stage).
    pub fn warning(&mut self, text: &str) {
        self.send(&Event::Warning(text));
    }

    /// Reports a note (a stop is taken at the next stage).
    pub fn note(&mut self, text: &str) {
        self.send(&Event::Note(text));
    }

    fn send(&mut self, event: &Event) {
        if (self.monitor)(event) == Flow::Stop {
            self.stopped = true;
        }
    }
}
