//! The composites the engine's fast paths are held to the engine on, bit for bit: one list,
//! so that the flat and the deep fast paths are tested on the same scenes.

use super::Part;
use crate::image::DeepImage;
use crate::options::Model;
use crate::test_images::{varied, Channels};
use crate::window::Window;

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
