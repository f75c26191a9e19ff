//! What the `deepcut_file_*` calls take besides their paths: the file options, the progress
//! callback (which can stop the call), and the summary they fill in.

use super::files::compression;
use super::status::CResult;
use super::text;
use super::types::{value_policy, DeepcutOptions, DeepcutReduction, DeepcutReport};
use crate::error::Error;
use crate::exr::{FlatType, PartSelector};
use crate::files::{Event, FileOptions, Flow, Layout, Summary};
use crate::options::Model;
use std::ffi::{c_char, c_void, CString};

/// How deep outputs of a file call are stored (`DeepcutFileOptions::layout`).
#[repr(u32)]
#[derive(Clone, Copy, Debug)]
pub enum DeepcutFileLayout {
    /// As the first input is stored (default).
    DEEPCUT_FILE_LAYOUT_AS_INPUT = 0,
    /// Scanlines.
    DEEPCUT_FILE_LAYOUT_SCANLINES = 1,
    /// Tiles of `tile_width` × `tile_height` pixels.
    DEEPCUT_FILE_LAYOUT_TILES = 2,
}

/// The storage type of flat output channels (`DeepcutFileOptions::flat_type`).
#[repr(u32)]
#[derive(Clone, Copy, Debug)]
pub enum DeepcutFlatType {
    /// Each channel in its inputs' type (HALF colour, FLOAT Z, ...; default).
    DEEPCUT_FLAT_TYPE_AS_INPUT = 0,
    /// Every channel HALF.
    DEEPCUT_FLAT_TYPE_HALF = 1,
    /// Every channel FLOAT.
    DEEPCUT_FLAT_TYPE_FLOAT = 2,
}

/// The settings of every `deepcut_file_*` call. Fill with `deepcut_file_options_default` and
/// change fields; a NULL pointer means the defaults.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct DeepcutFileOptions {
    /// The compositing options (`options.model` is replaced by the model the inputs call
    /// for, see `model`).
    pub options: DeepcutOptions,
    /// A `DeepcutModel`: read every input under this model; `DEEPCUT_MODEL_NONE` (default)
    /// reads each under the model its file records (exponential when none).
    pub model: u32,
    /// The part of every input by name (NUL-terminated), or NULL to use `part_index`.
    pub part_name: *const c_char,
    /// The part by index when ≥ 0; < 0 (default): the first deep part, and every deep part
    /// of a multipart first input, each written to a part of the same name.
    pub part_index: i64,
    /// A `DeepcutValuePolicy`.
    pub value_policy: u32,
    /// Rows read, composited and written at a time: < 0 (default) as many as hold about
    /// `DEEPCUT_DEFAULT_BLOCK_BYTES` of input samples, 0 the whole image. Results do not
    /// depend on it.
    pub block_rows: i64,
    /// A `DeepcutCompression` of deep outputs (default ZIPS).
    pub compression: u32,
    /// A `DeepcutFileLayout` of deep outputs.
    pub layout: u32,
    /// Tile width for `DEEPCUT_FILE_LAYOUT_TILES`.
    pub tile_width: u32,
    /// Tile height for `DEEPCUT_FILE_LAYOUT_TILES`.
    pub tile_height: u32,
    /// A `DeepcutFlatType` of flat outputs.
    pub flat_type: u32,
    /// The flattened depth where nothing is seen (default +infinity).
    pub empty_depth: f32,
    /// Nonzero: record in every deep output the `deepImageState` its data have; 0 (default):
    /// write none, as OpenImageIO does (some readers refuse the attribute).
    pub record_state: u32,
}

impl Default for DeepcutFileOptions {
    fn default() -> Self {
        DeepcutFileOptions {
            options: DeepcutOptions::default(),
            model: 2,
            part_name: std::ptr::null(),
            part_index: -1,
            value_policy: 0,
            block_rows: -1,
            compression: 2,
            layout: 0,
            tile_width: 0,
            tile_height: 0,
            flat_type: 0,
            empty_depth: f32::INFINITY,
            record_state: 0,
        }
    }
}

fn bad(field: &str, v: impl std::fmt::Display) -> Error {
    Error::invalid_argument(format!("file options: {field} = {v} is not a known value"))
}

impl DeepcutFileOptions {
    /// The library's file options these stand for, checked.
    ///
    /// # Safety
    /// `part_name` is NULL or NUL-terminated.
    pub(crate) unsafe fn to_file_options(self) -> CResult<FileOptions> {
        let part = if !self.part_name.is_null() {
            PartSelector::Name(unsafe { text(self.part_name, "part_name") }?.to_string())
        } else if self.part_index >= 0 {
            PartSelector::Index(self.part_index as usize)
        } else {
            PartSelector::FirstDeep
        };
        let layout = match self.layout {
            0 => Layout::AsInput,
            1 => Layout::Scanlines,
            2 if self.tile_width > 0 && self.tile_height > 0 => {
                Layout::Tiles(self.tile_width, self.tile_height)
            }
            2 => {
                return Err(Error::invalid_argument(format!(
                    "file options: tiles of {} x {} pixels",
                    self.tile_width, self.tile_height
                ))
                .into())
            }
            v => return Err(bad("layout", v).into()),
        };
        let flat_type = match self.flat_type {
            0 => None,
            1 => Some(FlatType::Half),
            2 => Some(FlatType::Float),
            v => return Err(bad("flat_type", v).into()),
        };
        if self.empty_depth.is_nan() {
            return Err(bad("empty_depth", "NaN").into());
        }
        Ok(FileOptions {
            options: self.options.to_options()?,
            model: match self.model {
                0 => Some(Model::Exponential),
                1 => Some(Model::Linear),
                2 => None,
                v => return Err(bad("model", v).into()),
            },
            part,
            values: value_policy(self.value_policy)?,
            block_rows: usize::try_from(self.block_rows).ok(),
            compression: compression(self.compression)?,
            layout,
            flat_type,
            empty_depth: (self.empty_depth != f32::INFINITY).then_some(self.empty_depth),
            record_state: self.record_state != 0,
            ..FileOptions::default()
        })
    }
}

/// The file options behind `p` (defaults when NULL), checked.
///
/// # Safety
/// `p` is NULL or points to valid options whose `part_name` is NULL or NUL-terminated.
pub(crate) unsafe fn file_options(p: *const DeepcutFileOptions) -> CResult<FileOptions> {
    match unsafe { p.as_ref() } {
        Some(o) => unsafe { o.to_file_options() },
        None => Ok(FileOptions::default()),
    }
}

/// What a `DeepcutEvent` reports.
#[repr(u32)]
#[derive(Clone, Copy, Debug)]
pub enum DeepcutEventKind {
    /// A stage began or a block of rows is read: `text` says which, `done` of `total` rows.
    DEEPCUT_EVENT_PROGRESS = 0,
    /// What the files say is not what was asked (an input recording another volume model).
    DEEPCUT_EVENT_WARNING = 1,
    /// Worth knowing, changes nothing asked (values repaired, inputs of different models).
    DEEPCUT_EVENT_NOTE = 2,
}

/// One report of a running file call, borrowed for the callback only.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct DeepcutEvent {
    /// A `DeepcutEventKind`.
    pub kind: u32,
    /// NUL-terminated UTF-8 text, valid during the callback.
    pub text: *const c_char,
    /// Rows written so far, over every part.
    pub done: u64,
    /// Rows to write, over every part (0 while not known).
    pub total: u64,
}

/// The progress callback of a file call: return 0 to go on, anything else to stop (the call
/// then fails with `DEEPCUT_STATUS_CANCELLED` and writes nothing). Called on the calling
/// thread; it must not unwind (throw) into deepcut.
pub type DeepcutProgressCallback =
    Option<unsafe extern "C" fn(event: *const DeepcutEvent, user_data: *mut c_void) -> i32>;

/// The Rust monitor that forwards events to a C callback.
pub(crate) fn monitor(
    callback: DeepcutProgressCallback,
    user_data: *mut c_void,
) -> impl FnMut(&Event<'_>) -> Flow {
    move |event| {
        let Some(f) = callback else {
            return Flow::Continue;
        };
        let (kind, text, done, total) = match event {
            Event::Progress(p) => (0, p.stage, p.done, p.total),
            Event::Warning(t) => (1, *t, 0, 0),
            Event::Note(t) => (2, *t, 0, 0),
        };
        let text = CString::new(text.replace('\0', " ")).unwrap_or_default();
        let e = DeepcutEvent {
            kind,
            text: text.as_ptr(),
            done,
            total,
        };
        // SAFETY: the callback is the caller's, given for this call; `e` lives across it.
        match unsafe { f(&e, user_data) } {
            0 => Flow::Continue,
            _ => Flow::Stop,
        }
    }
}

/// What a finished file call did; each call fills the fields that apply to it (the others
/// are 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct DeepcutFileSummary {
    /// Samples read, over every input and part.
    pub input_samples: u64,
    /// Samples written to the deep output.
    pub output_samples: u64,
    /// Parts processed.
    pub parts: u32,
    /// Values repaired under `DEEPCUT_VALUES_SANITISE`, over every input.
    pub repaired: DeepcutReport,
    /// compress, shadow and resize with a tolerance: what the compression saved and cost;
    /// reduce: the whole reduction (its error the sum of the steps').
    pub reduction: DeepcutReduction,
    /// reduce: each step run (cull, drop, consolidate, in that order) and `step_count`.
    pub steps: [DeepcutReduction; 3],
    /// reduce: how many of `steps` ran.
    pub step_count: u32,
    /// recolour: pixels whose alpha could not be matched; select: the distinct ids the names
    /// gave.
    pub count: u64,
    /// resize: the error of clamping the filter's negative lobes.
    pub clamp_error: f64,
}

impl DeepcutFileSummary {
    /// The common fields of a summary.
    pub(crate) fn of(s: &Summary) -> DeepcutFileSummary {
        let mut repaired = DeepcutReport::default();
        for r in &s.repaired {
            repaired.alpha_clamped += r.alpha_clamped;
            repaired.colour_nan_zeroed += r.colour_nan_zeroed;
            repaired.colour_inf_clamped += r.colour_inf_clamped;
            repaired.zback_raised += r.zback_raised;
        }
        DeepcutFileSummary {
            input_samples: s.input_samples.iter().map(|&n| n as u64).sum(),
            output_samples: s.output_samples as u64,
            parts: s.parts as u32,
            repaired,
            ..DeepcutFileSummary::default()
        }
    }
}

/// Writes the default file options to `out`.
///
/// # Safety
/// `out` is NULL or points to writable memory for one `DeepcutFileOptions`.
#[no_mangle]
pub unsafe extern "C" fn deepcut_file_options_default(
    out: *mut DeepcutFileOptions,
) -> super::DeepcutStatus {
    super::status::guard(|| unsafe { super::write(out, DeepcutFileOptions::default(), "out") })
}
