//! Files in, files out: every file command of the `deepcut` tool as one library call over
//! paths. Inputs are opened (headers and offset tables only) and read a block of rows at a
//! time, each block is composited and appended to the outputs, so memory follows a block, not
//! the image; the outputs' bytes are those of the whole image processed at once. An input
//! with several deep parts (a stereo render) gives outputs with the same parts. The first
//! input's header attributes are carried to the outputs. Outputs appear whole or not at all,
//! and all together: a call that fails or is stopped leaves every existing output untouched.
//!
//! Each call takes [`FileOptions`] and a [`Monitor`]: a callback that sees every stage and
//! block ([`Event::Progress`]), the warnings and notes a command line would print, and can
//! stop the work by returning [`Flow::Stop`] (the call then fails with
//! [`ErrorKind::Cancelled`](crate::ErrorKind::Cancelled)).
//!
//! ```no_run
//! use deepcut::files::{self, FileOptions, Flow, Outputs};
//! let inputs = ["Balls.exr", "Leaves.exr", "Trunks.exr"];
//! let outputs = Outputs::deep("merged.exr").with_flat("flat.exr");
//! let done = files::merge(&inputs, &outputs, &FileOptions::default(), &mut |e| {
//!     if let files::Event::Progress(p) = e {
//!         eprintln!("{} ({} of {} rows)", p.stage, p.done, p.total);
//!     }
//!     Flow::Continue
//! })?;
//! println!("{} samples written", done.output_samples);
//! # Ok::<(), deepcut::Error>(())
//! ```

mod compress;
mod counts;
mod crop;
mod cutout;
mod deepen;
mod describe;
mod flat_result;
mod flatten;
mod grade;
mod keymix;
mod mask;
mod merge;
mod monitor;
mod options;
mod parts;
mod pipeline;
mod pixel;
mod points;
mod recolour;
mod reduce;
mod resize;
mod select;
mod shadow;
mod slice;
mod stats;
mod tidy;
mod transform;
mod whole;

pub use crate::png_out::PngDepth;
pub use compress::compress;
pub use counts::counts;
pub use crop::crop;
pub use cutout::cutout;
pub use deepen::deepen;
pub use describe::{describe, FileDescription, PartDescription};
pub use flatten::flatten;
pub use grade::grade;
pub use keymix::keymix;
pub use merge::merge;
pub use monitor::{quiet, Event, Flow, Monitor, Progress};
pub use options::{FileOptions, Layout};
pub use pipeline::{Outputs, Summary, Timings};
pub use pixel::{pixel, PixelReport};
pub use points::{points, PointsSummary};
pub use recolour::{recolour, RecolourSummary};
pub use reduce::{reduce, ReduceSummary, Steps};
pub use resize::{resize, ResizeSummary, ResizeTo};
pub use select::{select, SelectSummary, Selection};
pub use shadow::{shadow, ShadowSummary};
pub use slice::slice;
pub use stats::{sample_stats, SampleStats};
pub use tidy::tidy;
pub use transform::{depth_transform, transform, translate, Transform};
pub use whole::read_image;
