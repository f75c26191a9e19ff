//! What every file call takes besides its paths: the compositing options, how inputs are read
//! and how outputs are laid out, and the volume model each input is read under.

use super::monitor::Reporter;
use crate::exr::{Compression, FlatCompression, FlatType, PartHeader, PartSelector};
use crate::image::DeepImage;
use crate::options::{Model, Options};
use crate::png_out::PngDepth;
use crate::validate::ValuePolicy;

/// How deep outputs are stored: as the first input is (scanlines or its tile size), in
/// scanlines, or in tiles of a given size.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Layout {
    /// As the first input is stored.
    #[default]
    AsInput,
    /// Scanlines.
    Scanlines,
    /// Tiles of this width and height.
    Tiles(u32, u32),
}

/// The settings of a file call. `FileOptions::default()` reads each input under the model it
/// records, the first deep part of each file, refuses bad values, reads blocks of about
/// [`DEFAULT_BLOCK_BYTES`](crate::exr::DEFAULT_BLOCK_BYTES), writes deep outputs as ZIPS in the
/// first input's layout and flat channels in their inputs' types, ZIP-compressed (a flat
/// output named `.png` is written as an 8-bit PNG: see [`FileOptions::png_depth`]), and deep
/// outputs without a `deepImageState`.
#[derive(Clone, Debug, PartialEq)]
pub struct FileOptions {
    /// The compositing options; `options.model` is replaced by the model the inputs call for
    /// (see [`FileOptions::model`]).
    pub options: Options,
    /// Reads every input under this model (a warning for each input recording another);
    /// `None` reads each under the model it records (exponential when it records none) and
    /// stores results in the inputs' shared model, else exponential.
    pub model: Option<Model>,
    /// Which part of each input (of a multipart input without one named: every deep part).
    pub part: PartSelector,
    /// What to do with bad sample values.
    pub values: ValuePolicy,
    /// Rows read, composited and written at a time; `None` as many as hold about
    /// [`DEFAULT_BLOCK_BYTES`](crate::exr::DEFAULT_BLOCK_BYTES) of input samples, `Some(0)` the
    /// whole image at once. Results do not depend on it.
    pub block_rows: Option<usize>,
    /// Compression of deep outputs.
    pub compression: Compression,
    /// Layout of deep outputs.
    pub layout: Layout,
    /// One storage type for every flat output channel; `None` keeps each channel's input type.
    pub flat_type: Option<FlatType>,
    /// The flattened depth where nothing is seen (`None`: +inf).
    pub empty_depth: Option<f32>,
    /// Compression of flat EXR outputs.
    pub flat_compression: FlatCompression,
    /// Bits per channel of a flat output whose name ends in `.png` (any case), which is
    /// written as a PNG of the display window: colour un-premultiplied and sRGB-encoded,
    /// alpha kept linear, pixels outside the data window transparent.
    pub png_depth: PngDepth,
    /// Records in every deep output the `deepImageState` its data have (`tidy`, `sorted` or
    /// `messy`, measured over every block). Off by default: OpenEXR's own readers ignore the
    /// attribute, it is optional (absent means messy), and some readers refuse a file that
    /// has it (OpenEXR 3.5's Python module: "unsupported attribute type: deepImageState"),
    /// as they would not a file OpenImageIO wrote, which never has it. Reading honours it
    /// either way.
    pub record_state: bool,
}

impl Default for FileOptions {
    fn default() -> Self {
        FileOptions {
            options: Options::default(),
            model: None,
            part: PartSelector::FirstDeep,
            values: ValuePolicy::Reject,
            block_rows: None,
            compression: Compression::Zips,
            layout: Layout::AsInput,
            flat_type: None,
            empty_depth: None,
            flat_compression: FlatCompression::Zip,
            png_depth: PngDepth::Eight,
            record_state: false,
        }
    }
}

impl FileOptions {
    /// The options to composite with, from each input's header and name: with
    /// [`FileOptions::model`] every input is read under it (a warning for each input recording
    /// another); without it `model` is the inputs' shared one, else exponential (mixed spans
    /// are then bounded and subdivided to the tolerance like any re-expressed span).
    pub(crate) fn resolve<'a>(
        &self,
        inputs: impl IntoIterator<Item = (&'a PartHeader, &'a str)>,
        report: &mut Reporter,
    ) -> Options {
        let mut options = self.options;
        let mut models: Vec<(Model, &str)> = Vec::new();
        for (header, path) in inputs {
            let m = header.volume_model;
            if let (Some(given), Some(m)) = (self.model, m) {
                if given != m {
                    report.warning(&format!(
                        "{path} records the {} volume model; using --model {}",
                        m.name(),
                        given.name()
                    ));
                }
            }
            models.push((m.unwrap_or_default(), path));
        }
        if let Some(given) = self.model {
            options.model = given;
            return options;
        }
        let shared = models.windows(2).all(|w| w[0].0 == w[1].0);
        options.model = match models.first() {
            Some(&(m, _)) if shared => m,
            _ => Model::Exponential,
        };
        if !shared {
            let list: Vec<String> = models
                .iter()
                .map(|(m, path)| format!("{path} {}", m.name()))
                .collect();
            report.note(&format!(
                "inputs record different volume models ({}): each is read under its own; \
                 deep results are stored exponential, each span within the tolerance {:e} \
                 of the composite",
                list.join(", "),
                options.tolerance
            ));
        }
        options
    }

    /// The compositing options for inputs with these headers and names (see
    /// [`FileOptions::model`]), reporting to `monitor` the warnings and notes that gives.
    pub fn options_for<'a>(
        &self,
        inputs: impl IntoIterator<Item = (&'a PartHeader, &'a str)>,
        monitor: &mut super::Monitor,
    ) -> Options {
        self.resolve(inputs, &mut Reporter::new(monitor))
    }

    /// `image` as read: under [`FileOptions::model`] when given, else under its own model.
    pub(crate) fn under_model(&self, mut image: DeepImage) -> DeepImage {
        if let Some(m) = self.model {
            image.set_volume_model(Some(m));
        }
        image
    }
}
