//! Options every operation takes: volume model, coincidence policy, flattened depth, threads,
//! the tolerance of deep outputs, and whether subpixel masks are composited per subpixel.

use crate::filter::Filter;

/// How the accumulated functions rise inside a volume sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Model {
    /// Beer–Lambert, constant density: OpenEXR's interpretation; what files assume.
    #[default]
    Exponential,
    /// Linear rise across the span: the seed's piecewise-linear representation.
    Linear,
}

impl Model {
    /// The model's name on command lines and in the `deepcutVolumeModel` file attribute.
    pub fn name(self) -> &'static str {
        match self {
            Model::Exponential => "exponential",
            Model::Linear => "linear",
        }
    }

    /// The model called `name` (see [`Model::name`]), if any.
    pub fn from_name(name: &str) -> Option<Model> {
        [Model::Exponential, Model::Linear]
            .into_iter()
            .find(|m| m.name() == name)
    }
}

/// How a group of samples at exactly the same depth is composited.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Coincidence {
    /// The symmetric policy of the chosen model: `Midpoint` for linear, `Log` for exponential.
    #[default]
    Symmetric,
    /// Coincident thin linear volumes: weight of step i is `∫₀¹ Π_{j≠i} (1 - α_j t) dt`.
    Midpoint,
    /// Coincident thin exponential volumes: OpenEXR's log-weighted merge.
    Log,
    /// Over in input order, then stored sample order (OpenEXR `CompositeDeepScanLine`, Nuke).
    Ordered,
}

impl Coincidence {
    /// The concrete policy once `Symmetric` is resolved against `model`.
    pub fn resolve(self, model: Model) -> Coincidence {
        match (self, model) {
            (Coincidence::Symmetric, Model::Exponential) => Coincidence::Log,
            (Coincidence::Symmetric, Model::Linear) => Coincidence::Midpoint,
            (other, _) => other,
        }
    }
}

/// Which depth a flattened pixel reports in its `Z` channel. Empty pixels get `+inf`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DepthMode {
    /// The front-most depth with visible alpha (the default).
    #[default]
    Front,
    /// The first depth by which the visible alpha reaches 1 (in f32): a point's depth, or the
    /// back of the volume piece where it happens; `+inf` if it never does.
    Opaque,
    /// The visible-alpha-weighted mean depth (volume pieces count at their middle).
    Weighted,
}

/// Whether samples carrying OpenDCX subpixel masks and flags (see [`crate::subpixel`]) are
/// composited per subpixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Subpixel {
    /// Where a pixel's samples have a partial mask or flags, flatten, merge and cutouts
    /// composite each of its 64 subpixels from the samples that cover it, then filter the
    /// subpixels to the pixel with this filter (weights at the subpixels' centres,
    /// normalised; [`Filter::Box`] averages them); deep merges keep each sample's mask. A
    /// pixel without such samples composites as it would without masks, bit for bit. The
    /// default, with the box filter, as OpenDCX's flattener does whenever masks are present.
    On(Filter),
    /// Masks and flags are ids like any UINT channel: every sample covers its pixel.
    Off,
}

impl Default for Subpixel {
    fn default() -> Self {
        Subpixel::On(Filter::Box)
    }
}

/// Options of every operation; `Options::default()` is what the documentation calls default.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Volume model.
    pub model: Model,
    /// Coincident-sample policy.
    pub coincidence: Coincidence,
    /// Flattened depth.
    pub depth: DepthMode,
    /// Worker threads; 0 uses every core; more than four per core (at least 16) are taken
    /// as that many. Results do not depend on it.
    pub threads: usize,
    /// Deep outputs only: the largest error allowed inside a stored volume sample (absolute,
    /// in alpha and premultiplied-colour units). Where the composite inside a span is not of
    /// the model's own shape (linear merges are quadratic; cutouts are re-expressed), the span
    /// is subdivided until a proven bound is below this, a pixel's spans into at most 65,536
    /// pieces in all. 0 disables subdivision (the bound is still reported). Values at stored
    /// breakpoints and flat results are exact regardless.
    pub tolerance: f64,
    /// Subpixel masks and flags: composited per subpixel (the default) or ignored.
    pub subpixel: Subpixel,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            model: Model::default(),
            coincidence: Coincidence::default(),
            depth: DepthMode::default(),
            threads: 0,
            tolerance: 1e-4,
            subpixel: Subpixel::default(),
        }
    }
}
