//! The composites the engine's fast paths are held to the engine on, bit for bit: one list,
//! so that the flat and the deep fast paths are tested on the same scenes.

use super::Part;
use crate::image::DeepImage;
use crate::options::Model;
use crate::test_images::{sparse, varied, Channels};
use crate::window::Window;
use proptest::prelude::*;

/// The inputs of [`mixed_composites`], from seeds `seed..seed + 4`: points over `window`,
/// volumes and coloured alphas over windows of their own, points again over `window`, and the
/// volumes recording the linear model.
pub(crate) fn mixed_inputs(seed: u64, window: Window) -> [DeepImage; 5] {
    let b = varied(
        seed + 1,
        Window::new(-3, 2, 14, 20),
        Channels::VOLUMES,
        true,
    );
    [
        varied(seed, window, Channels::RGBA, false),
        b.clone(),
        varied(
            seed + 2,
            Window::new(4, -2, 25, 9),
            Channels::COLOURED,
            true,
        ),
        varied(seed + 3, window, Channels::RGBA, false),
        b.with_volume_model(Some(Model::Linear)),
    ]
}

/// The merges and cutouts of 2–4 of `inputs` ([`mixed_inputs`]) every fast path of a composite
/// is held to the engine on: different windows, channel sets and shared depths across inputs,
/// holdouts among the elements, one input recording the linear model (mixed under the
/// exponential options), and rows of nine inputs, each with its name.
pub(crate) fn mixed_composites(inputs: &[DeepImage; 5]) -> Vec<(Vec<(&DeepImage, Part)>, &str)> {
    let [a, b, c, d, bl] = inputs;
    let (e, h) = (Part::Element, Part::Holdout);
    vec![
        (vec![(a, e), (d, e)], "merge of points"),
        (vec![(a, e), (b, e), (c, e)], "merge"),
        (vec![(a, e), (d, h)], "cutout by points"),
        (vec![(b, e), (a, h), (c, h)], "cutout"),
        (vec![(a, h), (c, e), (d, h), (b, e)], "composite"),
        (vec![(a, e), (bl, e), (c, e)], "merge of mixed models"),
        (vec![(c, e), (bl, h)], "cutout of mixed models"),
        (
            [a, b, c, d, bl, a, b, d, bl].map(|i| (i, e)).to_vec(),
            "merge of nine",
        ),
    ]
}

/// The composites of the LowRes set (Balls, Leaves, Trunks, as [`crate::test_images::real_files`] gives them) the
/// fast paths are held to the engine on: the merge, and the cutouts of Trunks and of Balls by
/// the other two.
pub(crate) fn lowres_composites(lowres: &[DeepImage]) -> Vec<(Vec<(&DeepImage, Part)>, &str)> {
    let [b, l, t] = [&lowres[0], &lowres[1], &lowres[2]];
    let (e, h) = (Part::Element, Part::Holdout);
    vec![
        (vec![(b, e), (l, e), (t, e)], "LowRes merge"),
        (vec![(t, e), (b, h), (l, h)], "LowRes cutout of Trunks"),
        (vec![(b, e), (l, h), (t, h)], "LowRes cutout of Balls"),
    ]
}

/// One input of a random composite: its window's origin and size, its kind (0 points, 1
/// volumes with ids, 2 volumes with coloured alphas, 3 points with ids) and how long its runs
/// of empty pixels stay (0: none beyond [`varied`]'s, to 3: the longest).
type Spec = (i32, i32, usize, usize, u8, u8);

/// A random composite the fast paths are held to the engine on: one to six inputs over
/// windows of up to 200 columns and 4 rows at any offset (rows of several 64-column flag
/// words, unaligned, inputs meeting and parting anywhere), from seeds `seed..`, each one but
/// the first a holdout where its bit of `holdouts` is set.
#[derive(Clone, Debug)]
pub(crate) struct Scene {
    seed: u64,
    specs: Vec<Spec>,
    holdouts: u8,
}

/// Random [`Scene`]s.
pub(crate) fn scenes() -> impl Strategy<Value = Scene> {
    let spec = (
        -90i32..90,
        -3i32..3,
        1usize..=200,
        1usize..=4,
        0u8..4,
        0u8..4,
    );
    (
        any::<u64>(),
        prop::collection::vec(spec, 1..=6),
        any::<u8>(),
    )
        .prop_map(|(seed, specs, holdouts)| Scene {
            seed,
            specs,
            holdouts,
        })
}

impl Scene {
    /// The scene's inputs.
    pub(crate) fn images(&self) -> Vec<DeepImage> {
        self.specs
            .iter()
            .enumerate()
            .map(|(i, &(x, y, w, h, kind, runs))| {
                let window = Window::new(x, y, x + w as i32 - 1, y + h as i32 - 1);
                let (channels, volumes) = match kind {
                    0 => (Channels::RGBA, false),
                    1 => (Channels::VOLUMES, true),
                    2 => (Channels::COLOURED, true),
                    _ => (
                        Channels {
                            extra: true,
                            ..Channels::RGBA
                        },
                        false,
                    ),
                };
                let stay = [0.0, 0.7, 0.9, 0.98][usize::from(runs % 4)];
                let seed = self.seed.wrapping_add(i as u64);
                sparse(seed, window, channels, volumes, stay)
            })
            .collect()
    }

    /// `images` (the scene's) as its composite.
    pub(crate) fn parts<'a>(&self, images: &'a [DeepImage]) -> Vec<(&'a DeepImage, Part)> {
        images
            .iter()
            .enumerate()
            .map(|(i, img)| match i > 0 && self.holdouts >> i & 1 == 1 {
                true => (img, Part::Holdout),
                false => (img, Part::Element),
            })
            .collect()
    }
}
