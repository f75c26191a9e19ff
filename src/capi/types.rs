//! The plain C structs and enumerations of the ABI, and their checked conversion to the
//! library's types. Enumerated values travel as `uint32_t` so that an unknown value from C is
//! an error, never undefined behaviour.

use super::status::CResult;
use crate::engine::Part;
use crate::error::Error;
use crate::options::{Coincidence, DepthMode, Model, Options, Subpixel};
use crate::validate::{Report, ValuePolicy};
use crate::window::Window;
use std::ffi::{c_char, c_void};

/// Volume model (`DeepcutOptions::model`).
#[repr(u32)]
#[derive(Clone, Copy, Debug)]
pub enum DeepcutModel {
    /// Beer–Lambert volumes, as OpenEXR (default).
    DEEPCUT_MODEL_EXPONENTIAL = 0,
    /// Piecewise-linear volumes, as the seed paper.
    DEEPCUT_MODEL_LINEAR = 1,
    /// No recorded model (`deepcut_image_volume_model`): the options' model applies.
    DEEPCUT_MODEL_NONE = 2,
}

/// Coincident-sample policy (`DeepcutOptions::coincidence`).
#[repr(u32)]
#[derive(Clone, Copy, Debug)]
pub enum DeepcutCoincidence {
    /// The model's symmetric policy (default).
    DEEPCUT_COINCIDENCE_SYMMETRIC = 0,
    /// Coincident thin linear volumes.
    DEEPCUT_COINCIDENCE_MIDPOINT = 1,
    /// Coincident thin exponential volumes (OpenEXR's merge formula).
    DEEPCUT_COINCIDENCE_LOG = 2,
    /// Over in input order, then stored order (OpenEXR's CompositeDeepScanLine, Nuke).
    DEEPCUT_COINCIDENCE_ORDERED = 3,
}

/// Flattened depth (`DeepcutOptions::depth`).
#[repr(u32)]
#[derive(Clone, Copy, Debug)]
pub enum DeepcutDepth {
    /// Front-most visible depth (default).
    DEEPCUT_DEPTH_FRONT = 0,
    /// First depth where the visible alpha reaches 1.
    DEEPCUT_DEPTH_OPAQUE = 1,
    /// Visible-alpha-weighted mean depth.
    DEEPCUT_DEPTH_WEIGHTED = 2,
}

/// A resize filter (`deepcut_resize`), and how subpixels weigh into their pixel
/// (`DeepcutOptions::subpixel_filter`).
#[repr(u32)]
#[derive(Clone, Copy, Debug)]
pub enum DeepcutFilter {
    /// The input pixels whose centres fall in the output pixel.
    DEEPCUT_FILTER_BOX = 0,
    /// Tent of radius 1 (widened when shrinking).
    DEEPCUT_FILTER_TRIANGLE = 1,
    /// Gaussian of standard deviation 1/2, cut at 3/2 (widened when shrinking).
    DEEPCUT_FILTER_GAUSSIAN = 2,
    /// Catmull-Rom cubic, radius 2: negative lobes, clamped (`deepcut_resize_with_error`).
    DEEPCUT_FILTER_CATMULL_ROM = 3,
    /// Mitchell-Netravali cubic, B = C = 1/3, radius 2: negative lobes, clamped.
    DEEPCUT_FILTER_MITCHELL = 4,
    /// Lanczos, radius 3: negative lobes, clamped.
    DEEPCUT_FILTER_LANCZOS3 = 5,
}

/// Whether OpenDCX subpixel masks and flags are composited per subpixel
/// (`DeepcutOptions::subpixel`).
#[repr(u32)]
#[derive(Clone, Copy, Debug)]
pub enum DeepcutSubpixel {
    /// Per subpixel where a pixel's samples have partial masks or flags, filtered to the
    /// pixel by `DeepcutOptions::subpixel_filter`; other pixels as without masks (default).
    DEEPCUT_SUBPIXEL_ON = 0,
    /// Masks and flags are ids like any UINT channel: every sample covers its pixel.
    DEEPCUT_SUBPIXEL_OFF = 1,
}

/// The bits of OpenDCX's per-sample flags (the `deepmeta.flags` channel, an image's UINT
/// channel of that name); bits 0xff00 hold a partial-coverage count out of 256.
#[repr(u32)]
#[derive(Clone, Copy, Debug)]
pub enum DeepcutSampleFlag {
    /// A hard surface: the sample's volume rises linearly; without it, exponentially.
    DEEPCUT_SAMPLE_LINEAR = 0x1,
    /// A matte: the sample hides what is behind it and shows nothing.
    DEEPCUT_SAMPLE_MATTE = 0x2,
    /// Additive: the sample adds to the additive samples beside it.
    DEEPCUT_SAMPLE_ADDITIVE = 0x4,
    /// The partial-coverage count's bits.
    DEEPCUT_SAMPLE_PARTIAL_COVERAGE = 0xff00,
}

/// What to do with bad sample values when an image is created.
#[repr(u32)]
#[derive(Clone, Copy, Debug)]
pub enum DeepcutValuePolicy {
    /// Refuse the image with DEEPCUT_STATUS_INVALID_VALUE (default).
    DEEPCUT_VALUES_REJECT = 0,
    /// Repair and count the repairs in a DeepcutReport.
    DEEPCUT_VALUES_SANITISE = 1,
}

/// The type of the values in a caller's buffer.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeepcutSampleType {
    /// uint32_t.
    DEEPCUT_TYPE_UINT = 0,
    /// IEEE half, as uint16_t bits.
    DEEPCUT_TYPE_HALF = 1,
    /// float.
    DEEPCUT_TYPE_FLOAT = 2,
}

/// How a caller's buffer is laid out.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeepcutLayout {
    /// `data` points at sample 0 of the image; sample i (in pixel order) is at
    /// `data + i * sample_stride` (OpenImageIO `DeepData`, or one flat array per channel).
    DEEPCUT_LAYOUT_CONTIGUOUS = 0,
    /// `pixel_pointers` is a table of one pointer per pixel to that pixel's first sample; the
    /// pointer of pixel (x, y) is at byte offset `(x - x_min) * pointer_x_stride +
    /// (y - y_min) * pointer_y_stride` (OpenEXR `DeepFrameBuffer`).
    DEEPCUT_LAYOUT_PER_PIXEL = 1,
}

/// How an input takes part in a composite.
#[repr(u32)]
#[derive(Clone, Copy, Debug)]
pub enum DeepcutPart {
    /// Seen: contributes colour and alpha.
    DEEPCUT_PART_ELEMENT = 0,
    /// Unseen: only cuts out what is behind it.
    DEEPCUT_PART_HOLDOUT = 1,
}

/// A data window with inclusive bounds (OpenEXR's `dataWindow`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct DeepcutWindow {
    /// The leftmost pixel column, included.
    pub x_min: i32,
    /// The top pixel row, included (OpenEXR's y grows downwards).
    pub y_min: i32,
    /// The rightmost pixel column, included.
    pub x_max: i32,
    /// The bottom pixel row, included.
    pub y_max: i32,
}

impl From<Window> for DeepcutWindow {
    fn from(w: Window) -> Self {
        DeepcutWindow {
            x_min: w.x_min,
            y_min: w.y_min,
            x_max: w.x_max,
            y_max: w.y_max,
        }
    }
}

impl From<DeepcutWindow> for Window {
    fn from(w: DeepcutWindow) -> Self {
        Window::new(w.x_min, w.y_min, w.x_max, w.y_max)
    }
}

/// Options of every operation. Fill with `deepcut_options_default` and change fields; a NULL
/// options pointer means the defaults.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct DeepcutOptions {
    /// A `DeepcutModel` value.
    pub model: u32,
    /// A `DeepcutCoincidence` value.
    pub coincidence: u32,
    /// A `DeepcutDepth` value.
    pub depth: u32,
    /// Worker threads; 0 uses every core. Results do not depend on it.
    pub threads: u32,
    /// Deep outputs: the largest error allowed inside a stored volume sample; spans are
    /// subdivided until a proven bound is below it, a pixel's spans into at most 65,536
    /// pieces in all (0: no subdivision). Default 1e-4.
    pub tolerance: f64,
    /// A `DeepcutSubpixel` value: subpixel masks composited per subpixel (default) or not.
    pub subpixel: u32,
    /// A `DeepcutFilter` value: how subpixels are weighted into their pixel (default
    /// `DEEPCUT_FILTER_BOX`, their mean; others: the filter's weights at the subpixels'
    /// centres, normalised).
    pub subpixel_filter: u32,
}

impl Default for DeepcutOptions {
    fn default() -> Self {
        DeepcutOptions {
            model: 0,
            coincidence: 0,
            depth: 0,
            threads: 0,
            tolerance: crate::Options::default().tolerance,
            subpixel: 0,
            subpixel_filter: 0,
        }
    }
}

fn bad_tolerance(v: f64) -> Error {
    Error::invalid_argument(format!(
        "options.tolerance = {v} must be finite and non-negative"
    ))
}

fn bad(field: &str, v: u32) -> Error {
    Error::invalid_argument(format!("{field} = {v} is not a known value"))
}

impl DeepcutOptions {
    pub(crate) fn to_options(self) -> CResult<Options> {
        Ok(Options {
            model: match self.model {
                0 => Model::Exponential,
                1 => Model::Linear,
                v => return Err(bad("options.model", v).into()),
            },
            coincidence: match self.coincidence {
                0 => Coincidence::Symmetric,
                1 => Coincidence::Midpoint,
                2 => Coincidence::Log,
                3 => Coincidence::Ordered,
                v => return Err(bad("options.coincidence", v).into()),
            },
            depth: match self.depth {
                0 => DepthMode::Front,
                1 => DepthMode::Opaque,
                2 => DepthMode::Weighted,
                v => return Err(bad("options.depth", v).into()),
            },
            threads: self.threads as usize,
            tolerance: if self.tolerance.is_finite() && self.tolerance >= 0.0 {
                self.tolerance
            } else {
                return Err(bad_tolerance(self.tolerance).into());
            },
            subpixel: match self.subpixel {
                0 => Subpixel::On(filter_of(self.subpixel_filter)?),
                1 => Subpixel::Off,
                v => return Err(bad("options.subpixel", v).into()),
            },
        })
    }
}

pub(crate) fn value_policy(v: u32) -> CResult<ValuePolicy> {
    match v {
        0 => Ok(ValuePolicy::Reject),
        1 => Ok(ValuePolicy::Sanitise),
        v => Err(bad("value_policy", v).into()),
    }
}

pub(crate) fn part(v: u32) -> CResult<Part> {
    match v {
        0 => Ok(Part::Element),
        1 => Ok(Part::Holdout),
        v => Err(bad("part", v).into()),
    }
}

pub(crate) fn sample_type(v: u32) -> CResult<DeepcutSampleType> {
    match v {
        0 => Ok(DeepcutSampleType::DEEPCUT_TYPE_UINT),
        1 => Ok(DeepcutSampleType::DEEPCUT_TYPE_HALF),
        2 => Ok(DeepcutSampleType::DEEPCUT_TYPE_FLOAT),
        v => Err(bad("sample_type", v).into()),
    }
}

pub(crate) fn layout(v: u32) -> CResult<DeepcutLayout> {
    match v {
        0 => Ok(DeepcutLayout::DEEPCUT_LAYOUT_CONTIGUOUS),
        1 => Ok(DeepcutLayout::DEEPCUT_LAYOUT_PER_PIXEL),
        v => Err(bad("layout", v).into()),
    }
}

/// One channel's samples in a caller's memory: read by `deepcut_image_new`, written by
/// `deepcut_image_read`. Strides are in bytes; 0 means tightly packed.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct DeepcutChannel {
    /// NUL-terminated UTF-8 name (`R`, `A`, `Z`, `ZBack`, `AR`, `id`, ...).
    pub name: *const c_char,
    /// A `DeepcutSampleType`: the type of the values in the buffer (and, on creation, the
    /// type the channel is written as).
    pub sample_type: u32,
    /// A `DeepcutLayout`.
    pub layout: u32,
    /// `DEEPCUT_LAYOUT_CONTIGUOUS`: address of sample 0.
    pub data: *const c_void,
    /// Bytes from one sample to the next within a pixel (and, contiguous, across pixels).
    pub sample_stride: isize,
    /// `DEEPCUT_LAYOUT_PER_PIXEL`: the table of per-pixel pointers.
    pub pixel_pointers: *const *const c_void,
    /// Bytes between the pointers of horizontally adjacent pixels.
    pub pointer_x_stride: isize,
    /// Bytes between the pointers of vertically adjacent pixels.
    pub pointer_y_stride: isize,
}

/// Everything `deepcut_image_new` reads: window, sample counts, channels, value policy.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct DeepcutImageDesc {
    /// The data window.
    pub window: DeepcutWindow,
    /// Sample count of the window's first pixel; pixel (x, y) at byte offset
    /// `(x - x_min) * count_x_stride + (y - y_min) * count_y_stride`.
    pub counts: *const u32,
    /// Bytes between horizontally adjacent counts (0: 4).
    pub count_x_stride: isize,
    /// Bytes between vertically adjacent counts (0: width × count_x_stride).
    pub count_y_stride: isize,
    /// The channels (at least Z and A, or AR/AG/AB).
    pub channels: *const DeepcutChannel,
    /// Number of channels.
    pub channel_count: usize,
    /// A `DeepcutValuePolicy` value.
    pub value_policy: u32,
}

/// What sanitising changed when an image was created.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct DeepcutReport {
    /// Alpha values clamped into [0, 1] (NaN alpha counted here, set to 0).
    pub alpha_clamped: u64,
    /// NaN colour values set to 0.
    pub colour_nan_zeroed: u64,
    /// Infinite colour values set to ±FLT_MAX.
    pub colour_inf_clamped: u64,
    /// Samples with ZBack < Z made points at Z.
    pub zback_raised: u64,
}

impl From<Report> for DeepcutReport {
    fn from(r: Report) -> Self {
        DeepcutReport {
            alpha_clamped: r.alpha_clamped,
            colour_nan_zeroed: r.colour_nan_zeroed,
            colour_inf_clamped: r.colour_inf_clamped,
            zback_raised: r.zback_raised,
        }
    }
}

/// What an approximating operation (compress, cull, drop, consolidate) saved and cost.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct DeepcutReduction {
    /// Samples in the input.
    pub samples_in: u64,
    /// Samples in the output.
    pub samples_out: u64,
    /// Largest absolute error introduced (see each operation for the function it is
    /// measured on).
    pub max_error: f64,
}

impl From<crate::reduction::Reduction> for DeepcutReduction {
    fn from(r: crate::reduction::Reduction) -> Self {
        DeepcutReduction {
            samples_in: r.samples_in,
            samples_out: r.samples_out,
            max_error: r.max_error,
        }
    }
}

/// The filter a `DeepcutFilter` value names.
pub(crate) fn filter_of(value: u32) -> CResult<crate::ops::Filter> {
    Ok(match value {
        0 => crate::ops::Filter::Box,
        1 => crate::ops::Filter::Triangle,
        2 => crate::ops::Filter::Gaussian,
        3 => crate::ops::Filter::CatmullRom,
        4 => crate::ops::Filter::Mitchell,
        5 => crate::ops::Filter::Lanczos3,
        v => {
            return Err(crate::Error::invalid_argument(format!(
                "filter = {v} is not a known value"
            ))
            .into())
        }
    })
}
