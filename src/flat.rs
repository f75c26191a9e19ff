//! Flat (ordinary) images: the result of flattening, stored interleaved, one f32 per channel,
//! and beside the floats the UINT (id) channels, one u32 per channel, also interleaved.

use crate::window::Window;

/// A flat image: `channels.len()` interleaved f32 values per pixel, row-major over `window`,
/// and `id_names.len()` interleaved u32 values per pixel for its id (UINT) channels.
///
/// The ids of a composite are those of the front-most visible sample: at each pixel, the
/// element sample nearest the front whose visible contribution, the transmittance in front of
/// it times its share of its coincident group's alpha (lane 0, as `DepthMode::Front` sees
/// it), is positive. Among coincident samples the largest share wins, then the first input,
/// then the first stored sample. A pixel in which nothing is seen (and a sample without the
/// channel) has id [`NO_ID`].
#[derive(Clone, Debug, PartialEq)]
pub struct FlatImage {
    window: Window,
    channels: Vec<String>,
    data: Vec<f32>,
    id_names: Vec<String>,
    ids: Vec<u32>,
}

/// The id of a flat pixel in which no sample is seen: 0, the background of OpenEXR's
/// `objectid` convention and of Cryptomatte, and what a deep sample without the channel
/// carries. A sample whose own id is 0 reads the same; its alpha tells the two apart.
pub const NO_ID: u32 = 0;

impl FlatImage {
    /// A flat image of `channels` interleaved values per pixel over `window` (a target for
    /// [`crate::ops::recolour`], say); refuses data of the wrong length and repeated names.
    pub fn new(window: Window, channels: Vec<String>, data: Vec<f32>) -> crate::Result<Self> {
        let want = window
            .pixel_count()?
            .checked_mul(channels.len())
            .ok_or_else(|| crate::Error::overflow("flat image size"))?;
        if data.len() != want {
            return Err(crate::Error::invalid_argument(format!(
                "{} values for {} channels over {} pixels",
                data.len(),
                channels.len(),
                window.pixel_count()?
            )));
        }
        if let Some(n) = channels
            .iter()
            .enumerate()
            .find(|(i, n)| channels[..*i].contains(n))
        {
            return Err(crate::Error::invalid_argument(format!(
                "channel {} appears twice",
                n.1
            )));
        }
        Ok(Self::from_parts(window, channels, data))
    }

    pub(crate) fn from_parts(window: Window, channels: Vec<String>, data: Vec<f32>) -> Self {
        debug_assert_eq!(
            data.len(),
            window.width() * window.height() * channels.len()
        );
        FlatImage {
            window,
            channels,
            data,
            id_names: Vec::new(),
            ids: Vec::new(),
        }
    }

    /// The values and the ids of pixel index `p` (row-major), to write.
    pub(crate) fn pixel_mut(&mut self, p: usize) -> (&mut [f32], &mut [u32]) {
        let (nc, ni) = (self.channels.len(), self.id_names.len());
        (
            &mut self.data[p * nc..(p + 1) * nc],
            &mut self.ids[p * ni..(p + 1) * ni],
        )
    }

    /// A flat image of no pixels with `channels`: what a composite's channels are, without it.
    pub(crate) fn no_pixels(channels: Vec<String>) -> Self {
        Self::from_parts(Window::EMPTY, channels, Vec::new())
    }

    /// Adds the id channels `names`, `ids` holding `names.len()` values per pixel.
    pub(crate) fn with_ids(mut self, names: Vec<String>, ids: Vec<u32>) -> Self {
        debug_assert_eq!(
            ids.len(),
            self.window.width() * self.window.height() * names.len()
        );
        self.id_names = names;
        self.ids = ids;
        self
    }

    /// Names of the id (UINT) channels, in storage order; none are float channels.
    pub fn id_names(&self) -> &[String] {
        &self.id_names
    }

    /// The position of id channel `name`.
    pub fn id_index(&self, name: &str) -> Option<usize> {
        self.id_names.iter().position(|c| c == name)
    }

    /// All ids, interleaved: `id_names().len()` per pixel, row-major.
    pub fn ids(&self) -> &[u32] {
        &self.ids
    }

    /// The id of channel `name` at (`x`, `y`), if both exist.
    pub fn id(&self, x: i32, y: i32, name: &str) -> Option<u32> {
        let c = self.id_index(name)?;
        let p = self.window.index(x, y)?;
        Some(self.ids[p * self.id_names.len() + c])
    }

    /// The data window.
    pub fn window(&self) -> Window {
        self.window
    }

    /// Channel names, in storage order.
    pub fn channel_names(&self) -> &[String] {
        &self.channels
    }

    /// The position of channel `name`.
    pub fn channel_index(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c == name)
    }

    /// All values, interleaved.
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// The value of channel `c` at (`x`, `y`), if both exist.
    pub fn get(&self, x: i32, y: i32, c: usize) -> Option<f32> {
        let p = self.window.index(x, y)?;
        (c < self.channels.len()).then(|| self.data[p * self.channels.len() + c])
    }

    /// The value of channel `name` at (`x`, `y`), 0 for pixels outside the window.
    pub fn value(&self, x: i32, y: i32, name: &str) -> Option<f32> {
        let c = self.channel_index(name)?;
        Some(self.get(x, y, c).unwrap_or(0.0))
    }

    /// Sets channel `Z` to `depth` wherever it is +inf, the flattened depth of a pixel nothing
    /// is seen in (oiiotool writes 1e30 there); nothing changes without a `Z` channel.
    pub fn set_empty_depth(&mut self, depth: f32) {
        set_empty_depth(&mut self.data, &self.channels, depth);
    }

    /// The values of one pixel (empty outside the window).
    pub fn pixel(&self, x: i32, y: i32) -> &[f32] {
        let n = self.channels.len();
        match self.window.index(x, y) {
            Some(p) => &self.data[p * n..(p + 1) * n],
            None => &[],
        }
    }
}

/// [`FlatImage::set_empty_depth`] on pixels `data` of channels `names`, interleaved.
pub(crate) fn set_empty_depth(data: &mut [f32], names: &[impl AsRef<str>], depth: f32) {
    let Some(c) = names.iter().position(|n| n.as_ref() == "Z") else {
        return;
    };
    for z in data.iter_mut().skip(c).step_by(names.len()) {
        if *z == f32::INFINITY {
            *z = depth;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_depth_replaces_only_infinite_z() {
        let w = Window::new(0, 0, 2, 0);
        let inf = f32::INFINITY;
        let data = vec![0.5, inf, 0.0, 1.0, 0.25, 3.0, inf, inf, -inf];
        let mut img = FlatImage::from_parts(w, vec!["A".into(), "Z".into(), "R".into()], data);
        img.set_empty_depth(1e30);
        // Z of pixel 0 and 2 were +inf; A and R keep their infinities, -inf is not empty.
        assert_eq!(
            img.data(),
            &[0.5, 1e30, 0.0, 1.0, 0.25, 3.0, inf, 1e30, -inf]
        );
        let mut no_z = FlatImage::from_parts(w, vec!["A".into()], vec![inf; 3]);
        no_z.set_empty_depth(0.0);
        assert_eq!(no_z.data(), &[inf; 3]);
    }
}
