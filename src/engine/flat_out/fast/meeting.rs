//! The fast path's pixels where several inputs meet: their layered samples merged by depth
//! as they are composited, each input's channels looked up once a row ([`Table`]) rather
//! than once a sample. The samples go in the same order with the same products and sums, and
//! a pixel is refused where merging first (`merge::merge_layered`, whose order and check,
//! `merge::nearest` and `merge::Layering`, are the ones used here) and compositing after
//! (`FlatFast::over_merged`) would refuse it, so each pixel is theirs bit for bit.

use super::{single_lanes, Colours, FlatFast, Over};
use crate::engine::merge::{nearest, Active, Layering};
use crate::engine::source::Source;
use crate::engine::sweep::Sweep;

/// The most inputs a [`Table`] holds.
const MAX_INPUTS: usize = 8;

/// The most inputs meeting at a pixel that [`FlatFast::over_meeting`] takes.
const MAX_MEETING: usize = 4;

/// One input's channels as the over reads them.
pub(super) struct Resolved<'s, 'a, const L: usize, const N: usize> {
    pub src: &'s Source<'a>,
    pub lanes: [&'a [f32]; L],
    pub colours: Colours<'a, N>,
}

/// Every input's [`Resolved`] channels by input index (none for an input whose alpha is a
/// mean of its coloured alphas: its pixels go the general way).
pub(super) struct Table<'s, 'a, const L: usize, const N: usize> {
    inputs: [Option<Resolved<'s, 'a, L, N>>; MAX_INPUTS],
}

impl<'s, 'a, const L: usize, const N: usize> Table<'s, 'a, L, N> {
    /// The table of `sweep`'s inputs; none when they are more than [`MAX_INPUTS`].
    pub fn of(sweep: &'s Sweep<'a>) -> Option<Self> {
        let sources = sweep.sources();
        if sources.len() > MAX_INPUTS {
            return None;
        }
        let inputs = std::array::from_fn(|k| {
            let src = sources.get(k)?;
            Some(Resolved {
                src,
                lanes: single_lanes::<L>(src)?,
                colours: Colours::of(src, &sweep.plan),
            })
        });
        Some(Table { inputs })
    }
}

impl<'s, 'a, const L: usize, const N: usize> Table<'s, 'a, L, N> {
    /// The channels of `M` inputs, in the order given; none when the table lacks one.
    #[inline]
    pub fn resolve<const M: usize>(
        &self,
        inputs: impl Iterator<Item = u32>,
    ) -> Option<[&Resolved<'s, 'a, L, N>; M]> {
        let mut found: [Option<&Resolved<'s, 'a, L, N>>; M] = [None; M];
        for (slot, input) in found.iter_mut().zip(inputs) {
            *slot = Some(self.get(input)?);
        }
        if found.iter().any(Option::is_none) {
            return None;
        }
        Some(found.map(|r| r.expect("every input is found")))
    }

    /// Input `input`'s channels, when the table has them.
    #[inline]
    pub fn get(&self, input: u32) -> Option<&Resolved<'s, 'a, L, N>> {
        self.inputs.get(input as usize)?.as_ref()
    }

    /// The pixel of samples `range` of input `input` alone (layered there), through the
    /// table: false when the table lacks the input.
    #[inline]
    pub fn over_one(
        &self,
        fast: &FlatFast<'s, 'a>,
        (input, range): &Active,
        pixel: &mut [f32],
        ids: &mut [u32],
    ) -> bool {
        let Some(r) = self.get(*input) else {
            return false;
        };
        fast.over_input::<L, N>(r.src, r.lanes, &r.colours, range.clone(), pixel, ids);
        true
    }
}

impl<'s, 'a> FlatFast<'s, 'a> {
    /// The pixel of the several inputs gathered in `active` (each layered there) through
    /// `table`, with `L` lanes and `N` colours: `Some(false)` when it is the engine's, `None`
    /// when the table cannot take it (an input it lacks, or more than [`MAX_MEETING`]
    /// inputs).
    pub(super) fn over_meeting<const L: usize, const N: usize>(
        &self,
        table: &Table<'s, 'a, L, N>,
        active: &[Active],
        pixel: &mut [f32],
        ids: &mut [u32],
    ) -> Option<bool> {
        // The count of inputs known when compiling, so that the search for the nearest is
        // unrolled.
        match active.len() {
            2 => self.meet::<L, N, 2>(table, active, pixel, ids),
            3 => self.meet::<L, N, 3>(table, active, pixel, ids),
            4 => self.meet::<L, N, MAX_MEETING>(table, active, pixel, ids),
            _ => None,
        }
    }

    /// [`FlatFast::over_meeting`] of `M` inputs.
    #[inline(always)]
    fn meet<const L: usize, const N: usize, const M: usize>(
        &self,
        table: &Table<'s, 'a, L, N>,
        active: &[Active],
        pixel: &mut [f32],
        ids: &mut [u32],
    ) -> Option<bool> {
        let ins = table.resolve::<M>(active.iter().map(|a| a.0))?;
        Some(self.meet_resolved(&ins, active, pixel, ids))
    }

    /// [`FlatFast::meet`] of inputs already found in the table (`ins`, in the order of
    /// `active`): false when the pixel is the engine's.
    #[inline(always)]
    pub(super) fn meet_resolved<const L: usize, const N: usize, const M: usize>(
        &self,
        ins: &[&Resolved<'s, 'a, L, N>; M],
        active: &[Active],
        pixel: &mut [f32],
        ids: &mut [u32],
    ) -> bool {
        let mut at: [usize; M] = std::array::from_fn(|k| active[k].1.start);
        let end: [usize; M] = std::array::from_fn(|k| active[k].1.end);
        let holdouts = ins.iter().any(|r| r.src.holdout);
        let colour_lanes = ins[0].colours.lanes;
        let mut over = Over::<L, N>::new(self.mode, ids);
        let mut layering = Layering::default();
        // Behind the first sample whose transmittance is 0 in every lane nothing is added,
        // but every sample is still checked to be layered.
        let mut adding = true;
        loop {
            let heads = ins
                .iter()
                .enumerate()
                .map(|(k, r)| (at[k] < end[k]).then(|| r.src.z[at[k]]));
            let Some((k, z)) = nearest(heads) else {
                break;
            };
            let r = ins[k];
            let i = at[k];
            at[k] += 1;
            let zb = r.src.zback[i];
            if !layering.next(z, zb) {
                return false;
            }
            if !adding {
                continue;
            }
            if holdouts && zb > z {
                return false;
            }
            let a: [f64; L] = std::array::from_fn(|l| f64::from(r.lanes[l][i]));
            if !r.src.holdout {
                let colour = |ch: usize| r.colours.colours[ch].map(|c| c[i]);
                over.add(&a, colour, &colour_lanes, (z, zb), (r.src, i), ids);
            }
            adding = over.dim(&a);
        }
        over.write(pixel, self.colours::<N>());
        true
    }
}
