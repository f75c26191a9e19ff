//! The deep image: a data window, per-pixel sample offsets and named channels stored as
//! structure of arrays (one vector per channel, samples of all pixels in row-major order),
//! with the per-pixel flags found once when it is made (`layered`).

mod layered;

use crate::channel::{role_of, Channel, ChannelData, Role, SampleType};
use crate::error::{Error, Result};
use crate::options::Model;
use crate::validate::{check_values, Report, ValuePolicy};
use crate::window::Window;

pub(crate) use layered::Layered;

/// Where the channels with a compositing role sit in an image's channel list.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// `Z`.
    pub z: usize,
    /// `ZBack`, when present.
    pub zback: Option<usize>,
    /// `A`, when present.
    pub alpha: Option<usize>,
    /// `AR`, `AG`, `AB` (or `RA`, `GA`, `BA`), when present.
    pub coloured_alpha: Option<[usize; 3]>,
    /// Every other float channel, in channel order.
    pub colours: Vec<usize>,
    /// UINT channels, in channel order.
    pub ids: Vec<usize>,
}

impl Layout {
    fn of(channels: &[Channel]) -> Result<(Layout, Vec<Role>)> {
        let mut z = None;
        let mut zback = None;
        let mut alpha = None;
        let mut coloured = [None; 3];
        let mut colours = Vec::new();
        let mut ids = Vec::new();
        let mut roles = Vec::with_capacity(channels.len());
        for (i, c) in channels.iter().enumerate() {
            if channels[..i].iter().any(|o| o.name == c.name) {
                return Err(Error::invalid_argument(format!(
                    "channel {} appears twice",
                    c.name
                )));
            }
            let role = role_of(&c.name, c.sample_type);
            let slot = match role {
                Role::Z => &mut z,
                Role::ZBack => &mut zback,
                Role::Alpha => &mut alpha,
                Role::ColouredAlpha(l) => &mut coloured[l - 1],
                Role::Colour => {
                    colours.push(i);
                    roles.push(role);
                    continue;
                }
                Role::Id => {
                    ids.push(i);
                    roles.push(role);
                    continue;
                }
            };
            if slot.is_some() {
                return Err(Error::invalid_argument(format!(
                    "channel {} duplicates another spelling of the same alpha",
                    c.name
                )));
            }
            *slot = Some(i);
            roles.push(role);
        }
        let z = z.ok_or_else(|| Error::invalid_argument("a deep image needs a Z channel"))?;
        let coloured_alpha = match coloured {
            [Some(r), Some(g), Some(b)] => Some([r, g, b]),
            [None, None, None] => None,
            _ => {
                return Err(Error::invalid_argument(
                    "coloured alpha needs all three of AR, AG, AB (or RA, GA, BA)",
                ))
            }
        };
        if alpha.is_none() && coloured_alpha.is_none() {
            return Err(Error::invalid_argument(
                "a deep image needs an alpha channel: A, or AR, AG, AB",
            ));
        }
        Ok((
            Layout {
                z,
                zback,
                alpha,
                coloured_alpha,
                colours,
                ids,
            },
            roles,
        ))
    }
}

/// A deep image: every pixel holds a list of samples; every channel holds one value per sample.
#[derive(Clone, Debug, PartialEq)]
pub struct DeepImage {
    window: Window,
    offsets: Vec<usize>,
    channels: Vec<Channel>,
    layout: Layout,
    has_volumes: bool,
    /// Which pixels are separate layers in order (see [`Layered`]), found once here.
    layered: Layered,
    /// The volume model the samples are meant to be read with, when known (a file's
    /// `deepcutVolumeModel`); operations read the image under it, else under their options'.
    volume_model: Option<Model>,
}

impl DeepImage {
    /// An image from per-pixel sample counts (row-major over `window`) and channels, refusing
    /// bad values (see [`crate::validate`]).
    pub fn new(window: Window, counts: &[u32], channels: Vec<Channel>) -> Result<Self> {
        Self::with_policy(window, counts, channels, ValuePolicy::Reject).map(|(img, _)| img)
    }

    /// As [`DeepImage::new`], with a choice of value policy and a report of the repairs.
    pub fn with_policy(
        window: Window,
        counts: &[u32],
        channels: Vec<Channel>,
        policy: ValuePolicy,
    ) -> Result<(Self, Report)> {
        let pixels = window.pixel_count()?;
        if counts.len() != pixels {
            return Err(Error::invalid_argument(format!(
                "{} sample counts given for a window of {pixels} pixels",
                counts.len()
            )));
        }
        let mut offsets = crate::alloc::with_capacity(pixels + 1)?;
        let mut total = 0usize;
        offsets.push(0);
        for &c in counts {
            total = total
                .checked_add(c as usize)
                .ok_or_else(|| Error::overflow("total sample count"))?;
            offsets.push(total);
        }
        Self::from_offsets(window, offsets, channels, policy)
    }

    /// An image from cumulative offsets (`pixels + 1` entries, starting at 0).
    pub(crate) fn from_offsets(
        window: Window,
        offsets: Vec<usize>,
        mut channels: Vec<Channel>,
        policy: ValuePolicy,
    ) -> Result<(Self, Report)> {
        let total = *offsets.last().unwrap_or(&0);
        for c in &channels {
            if c.data.len() != total {
                return Err(Error::invalid_argument(format!(
                    "channel {} holds {} samples, the counts say {total}",
                    c.name,
                    c.data.len()
                )));
            }
            let is_uint = matches!(c.data, ChannelData::Uint(_));
            if is_uint != (c.sample_type == SampleType::Uint) {
                return Err(Error::invalid_argument(format!(
                    "channel {}: data and declared type disagree",
                    c.name
                )));
            }
        }
        let (layout, roles) = Layout::of(&channels)?;
        let (report, has_volumes) = check_values(
            &window,
            &offsets,
            &mut channels,
            &roles,
            layout.z,
            layout.zback,
            policy,
        )?;
        let layered = layered_of(&offsets, &channels, &layout);
        Ok((
            DeepImage {
                window,
                offsets,
                channels,
                layout,
                has_volumes,
                layered,
                volume_model: None,
            },
            report,
        ))
    }

    /// An image built by deepcut's own operations, whose values are valid by construction.
    pub(crate) fn from_parts(
        window: Window,
        offsets: Vec<usize>,
        channels: Vec<Channel>,
        has_volumes: bool,
    ) -> Result<Self> {
        let (layout, _) = Layout::of(&channels)?;
        let layered = layered_of(&offsets, &channels, &layout);
        Ok(DeepImage {
            window,
            offsets,
            channels,
            layout,
            has_volumes,
            layered,
            volume_model: None,
        })
    }

    /// A copy whose buffers go through the memory limit, like every buffer deepcut sizes from
    /// an image's numbers: an operation that changes nothing returns this.
    pub(crate) fn try_clone(&self) -> Result<DeepImage> {
        fn copy<T: Copy>(v: &[T]) -> Result<Vec<T>> {
            let mut c = crate::alloc::with_capacity(v.len())?;
            c.extend_from_slice(v);
            Ok(c)
        }
        let channels = self
            .channels
            .iter()
            .map(|c| {
                Ok(Channel {
                    name: c.name.clone(),
                    sample_type: c.sample_type,
                    data: match &c.data {
                        ChannelData::Float(v) => ChannelData::Float(copy(v)?),
                        ChannelData::Uint(v) => ChannelData::Uint(copy(v)?),
                    },
                })
            })
            .collect::<Result<_>>()?;
        Ok(DeepImage {
            window: self.window,
            offsets: copy(&self.offsets)?,
            channels,
            layout: self.layout.clone(),
            has_volumes: self.has_volumes,
            layered: self.layered.clone(),
            volume_model: self.volume_model,
        })
    }

    /// The data window.
    pub fn window(&self) -> Window {
        self.window
    }

    /// The channels, in the order given at construction.
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// The channel called `name`.
    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }

    /// The float samples of channel `name`.
    pub fn float(&self, name: &str) -> Option<&[f32]> {
        self.channel(name).and_then(|c| c.data.as_float())
    }

    /// Where the compositing channels are.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Total number of samples.
    pub fn total_samples(&self) -> usize {
        *self.offsets.last().unwrap_or(&0)
    }

    /// Cumulative sample offsets, one per pixel plus a final total.
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// The range of flat sample indices of pixel (`x`, `y`) (empty outside the window).
    pub fn samples_at(&self, x: i32, y: i32) -> std::ops::Range<usize> {
        match self.window.index(x, y) {
            Some(p) => self.offsets[p]..self.offsets[p + 1],
            None => 0..0,
        }
    }

    /// The number of samples of pixel (`x`, `y`).
    pub fn sample_count(&self, x: i32, y: i32) -> usize {
        self.samples_at(x, y).len()
    }

    /// Per-pixel sample counts, row-major.
    pub fn counts(&self) -> impl Iterator<Item = usize> + '_ {
        self.offsets.windows(2).map(|w| w[1] - w[0])
    }

    /// True when some sample is a volume (`ZBack > Z`).
    pub fn has_volumes(&self) -> bool {
        self.has_volumes
    }

    /// The volume model the image records (see [`DeepImage::set_volume_model`]), if any.
    pub fn volume_model(&self) -> Option<Model> {
        self.volume_model
    }

    /// Records the model the samples are meant to be read with: every operation then reads
    /// this image's volumes under it, whatever its options say (`None`: under the options').
    /// Readers set it from a file's `deepcutVolumeModel`.
    pub fn set_volume_model(&mut self, model: Option<Model>) {
        self.volume_model = model;
    }

    /// The image recording `model` (see [`DeepImage::set_volume_model`]).
    pub fn with_volume_model(mut self, model: Option<Model>) -> Self {
        self.volume_model = model;
        self
    }

    /// The model this image is read with under `options`: its own, else the options'.
    pub fn model_under(&self, options: &crate::options::Options) -> Model {
        self.volume_model.unwrap_or(options.model)
    }

    /// Which pixels are separate layers already in front-to-back order.
    pub(crate) fn layered(&self) -> &Layered {
        &self.layered
    }

    /// The float samples of the channel at `index` (panics on a UINT channel: internal use).
    pub(crate) fn float_at(&self, index: usize) -> &[f32] {
        self.channels[index]
            .data
            .as_float()
            .expect("layout points at a float channel")
    }
}

/// The layered flags of checked channels (`Z` and `ZBack` are float by then).
fn layered_of(offsets: &[usize], channels: &[Channel], layout: &Layout) -> Layered {
    let float = |c: usize| channels[c].data.as_float().unwrap_or(&[]);
    Layered::of(offsets, float(layout.z), layout.zback.map(float))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rgba(window: Window, counts: &[u32], z: Vec<f32>, a: Vec<f32>) -> Result<DeepImage> {
        let n = z.len();
        DeepImage::new(
            window,
            counts,
            vec![
                Channel::float("Z", z),
                Channel::float("A", a),
                Channel::half("R", vec![0.5; n]),
            ],
        )
    }

    #[test]
    fn offsets_follow_counts() {
        let img = rgba(
            Window::new(0, 0, 2, 0),
            &[2, 0, 1],
            vec![1.0, 2.0, 3.0],
            vec![0.5; 3],
        )
        .unwrap();
        assert_eq!(img.offsets(), &[0, 2, 2, 3]);
        assert_eq!(img.samples_at(2, 0), 2..3);
        assert_eq!(img.sample_count(5, 0), 0);
        assert_eq!(img.layout().colours, vec![2]);
    }

    #[test]
    fn wrong_lengths_and_missing_channels_are_refused() {
        let w = Window::new(0, 0, 0, 0);
        assert!(rgba(w, &[2], vec![1.0], vec![0.5]).is_err());
        assert!(rgba(w, &[1, 1], vec![1.0], vec![0.5]).is_err());
        let no_alpha = DeepImage::new(w, &[1], vec![Channel::float("Z", vec![1.0])]);
        assert!(no_alpha.unwrap_err().message().contains("alpha"));
        let partial = DeepImage::new(
            w,
            &[1],
            vec![
                Channel::float("Z", vec![1.0]),
                Channel::float("AR", vec![1.0]),
            ],
        );
        assert!(partial.is_err());
    }

    #[test]
    fn bad_values_are_refused_or_repaired() {
        let w = Window::new(0, 0, 1, 0);
        let e = rgba(w, &[0, 1], vec![1.0], vec![f32::NAN]).unwrap_err();
        assert_eq!(e.kind(), crate::ErrorKind::InvalidValue);
        assert!(e.message().contains("pixel (1, 0) sample 0"), "{e}");
        let (img, report) = DeepImage::with_policy(
            w,
            &[0, 2],
            vec![
                Channel::float("Z", vec![1.0, 2.0]),
                Channel::float("ZBack", vec![0.5, 2.0]),
                Channel::float("A", vec![1.5, -0.0]),
                Channel::float("R", vec![f32::NAN, f32::NEG_INFINITY]),
            ],
            ValuePolicy::Sanitise,
        )
        .unwrap();
        assert_eq!(report.alpha_clamped, 1);
        assert_eq!(report.colour_nan_zeroed, 1);
        assert_eq!(report.colour_inf_clamped, 1);
        assert_eq!(report.zback_raised, 1);
        assert_eq!(img.float("A").unwrap(), &[1.0, -0.0]);
        assert_eq!(img.float("R").unwrap(), &[0.0, -f32::MAX]);
        assert_eq!(img.float("ZBack").unwrap(), &[1.0, 2.0]);
        assert!(!img.has_volumes());
    }

    #[test]
    fn nan_depth_is_refused_even_when_sanitising() {
        let w = Window::new(0, 0, 0, 0);
        let r = DeepImage::with_policy(
            w,
            &[1],
            vec![
                Channel::float("Z", vec![f32::NAN]),
                Channel::float("A", vec![0.5]),
            ],
            ValuePolicy::Sanitise,
        );
        assert!(r.is_err());
    }
}
