//! The channel plan of an operation: which channels the output has, and where each input's
//! alpha lanes, colours and ids come from. Inputs with different channel sets combine: a missing
//! colour is 0, a missing coloured alpha falls back to `A`, a missing `A` to the mean of
//! `AR, AG, AB`.

use crate::channel::{colour_lane, ChannelData, SampleType, LANES};
use crate::error::{Error, Result};
use crate::image::DeepImage;
use crate::window::Window;

/// Whether an input's samples are seen, or only hide what is behind them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// Contributes colour and alpha, and occludes.
    Element,
    /// Occludes only: its alpha cuts the elements out (seed eq. 1).
    Holdout,
}

/// Refuses a composite without an element: holdouts alone have nothing to show.
pub(crate) fn check_inputs(inputs: &[(&DeepImage, Part)]) -> Result<()> {
    if !inputs.iter().any(|(_, p)| *p == Part::Element) {
        return Err(Error::invalid_argument(
            "a composite needs at least one element image",
        ));
    }
    Ok(())
}

/// Where an input finds the alpha of one lane.
#[derive(Clone, Copy, Debug)]
pub(crate) enum LaneSource {
    Channel(usize),
    Mean([usize; 3]),
}

/// One input's view of the plan.
#[derive(Clone, Debug)]
pub(crate) struct InputPlan {
    pub lanes: [LaneSource; LANES],
    /// Per output colour channel, the input's channel index.
    pub colours: Vec<Option<usize>>,
    /// Per output id channel, the input's channel index.
    pub ids: Vec<Option<usize>>,
}

/// The output channels and every input's mapping onto them.
#[derive(Clone, Debug)]
pub(crate) struct Plan {
    /// 1 (mono alpha) or 4 (A plus coloured alpha).
    pub lanes: usize,
    /// Spelling of the coloured alpha channels in the output.
    pub coloured_names: [String; 3],
    pub alpha_type: SampleType,
    pub colour_names: Vec<String>,
    pub colour_types: Vec<SampleType>,
    /// Alpha lane of each output colour channel.
    pub colour_lanes: Vec<usize>,
    pub id_names: Vec<String>,
    pub has_zback: bool,
    /// True when some input holds volume samples.
    pub has_volumes: bool,
    pub window: Window,
    pub holdouts: bool,
    pub inputs: Vec<InputPlan>,
}

impl Plan {
    /// The plan for `inputs`; colours and ids come from the elements only.
    pub fn new(inputs: &[(&DeepImage, Part)]) -> Result<Plan> {
        let lanes = if inputs
            .iter()
            .any(|(i, _)| i.layout().coloured_alpha.is_some())
        {
            LANES
        } else {
            1
        };
        let mut coloured_names = ["AR".to_string(), "AG".to_string(), "AB".to_string()];
        if let Some((img, _)) = inputs
            .iter()
            .find(|(i, _)| i.layout().coloured_alpha.is_some())
        {
            let idx = img.layout().coloured_alpha.expect("found above");
            for (name, i) in coloured_names.iter_mut().zip(idx) {
                *name = img.channels()[i].name.clone();
            }
        }
        let mut alpha_type = SampleType::Half;
        let mut colour_names: Vec<String> = Vec::new();
        let mut colour_types: Vec<SampleType> = Vec::new();
        let mut id_names: Vec<String> = Vec::new();
        let mut window = Window::EMPTY;
        for (img, part) in inputs {
            window = window.union(&img.window());
            let l = img.layout();
            for i in l.alpha.iter().chain(l.coloured_alpha.iter().flatten()) {
                alpha_type = alpha_type.max(img.channels()[*i].sample_type);
            }
            if *part == Part::Holdout {
                continue;
            }
            for &i in &l.colours {
                let c = &img.channels()[i];
                match colour_names.iter().position(|n| *n == c.name) {
                    Some(k) => colour_types[k] = colour_types[k].max(c.sample_type),
                    None => {
                        colour_names.push(c.name.clone());
                        colour_types.push(c.sample_type);
                    }
                }
            }
            for &i in &l.ids {
                let name = &img.channels()[i].name;
                if !id_names.contains(name) {
                    id_names.push(name.clone());
                }
            }
        }
        if let Some(clash) = colour_names.iter().find(|n| id_names.contains(n)) {
            return Err(Error::invalid_argument(format!(
                "channel {clash} is a float channel in one input and UINT in another"
            )));
        }
        let colour_lanes = colour_names
            .iter()
            .map(|n| if lanes == 1 { 0 } else { colour_lane(n) })
            .collect();
        let plans = inputs
            .iter()
            .map(|(img, _)| input_plan(img, &colour_names, &id_names))
            .collect();
        Ok(Plan {
            lanes,
            coloured_names,
            alpha_type,
            colour_names,
            colour_types,
            colour_lanes,
            id_names,
            has_zback: inputs.iter().any(|(i, _)| i.layout().zback.is_some()),
            has_volumes: inputs.iter().any(|(i, _)| i.has_volumes()),
            window,
            holdouts: inputs.iter().any(|(_, p)| *p == Part::Holdout),
            inputs: plans,
        })
    }
}

impl Plan {
    /// Leaves the id channels `drop` names out of the output.
    pub fn drop_ids(&mut self, drop: impl Fn(&str) -> bool) {
        let keep: Vec<bool> = self.id_names.iter().map(|n| !drop(n)).collect();
        if keep.iter().all(|&k| k) {
            return;
        }
        let mut k = keep.iter();
        self.id_names
            .retain(|_| *k.next().expect("one flag per id"));
        for ip in &mut self.inputs {
            let mut k = keep.iter();
            ip.ids.retain(|_| *k.next().expect("one flag per id"));
        }
    }

    /// Puts the colours `names` holds first, in its order (the rest after them as they
    /// were): a flat target naming them in its order is then written in place. Each colour
    /// is composited alone, so the order changes no value.
    pub fn colours_first(&mut self, names: &[&str]) {
        let mut order: Vec<usize> = names
            .iter()
            .filter_map(|n| self.colour_names.iter().position(|c| c == n))
            .collect();
        let mut taken = vec![false; self.colour_names.len()];
        order.retain(|&k| !std::mem::replace(&mut taken[k], true));
        order.extend((0..taken.len()).filter(|&k| !taken[k]));
        if order.iter().enumerate().all(|(i, &k)| i == k) {
            return;
        }
        fn pick<T: Clone>(v: &[T], order: &[usize]) -> Vec<T> {
            order.iter().map(|&k| v[k].clone()).collect()
        }
        self.colour_names = pick(&self.colour_names, &order);
        self.colour_types = pick(&self.colour_types, &order);
        self.colour_lanes = pick(&self.colour_lanes, &order);
        for ip in &mut self.inputs {
            ip.colours = pick(&ip.colours, &order);
        }
    }
}

fn input_plan(img: &DeepImage, colours: &[String], ids: &[String]) -> InputPlan {
    let l = img.layout();
    let mono = match (l.alpha, l.coloured_alpha) {
        (Some(a), _) => LaneSource::Channel(a),
        (None, Some(rgb)) => LaneSource::Mean(rgb),
        (None, None) => unreachable!("images always have alpha"),
    };
    let mut lanes = [mono; LANES];
    if let Some(rgb) = l.coloured_alpha {
        for k in 0..3 {
            lanes[k + 1] = LaneSource::Channel(rgb[k]);
        }
    }
    let find = |name: &String, want_uint: bool| {
        img.channels()
            .iter()
            .position(|c| c.name == *name && matches!(c.data, ChannelData::Uint(_)) == want_uint)
    };
    InputPlan {
        lanes,
        colours: colours.iter().map(|n| find(n, false)).collect(),
        ids: ids.iter().map(|n| find(n, true)).collect(),
    }
}
