//! Flat (ordinary) images: the result of flattening, stored interleaved, one f32 per channel.

use crate::window::Window;

/// A flat image: `channels.len()` interleaved f32 values per pixel, row-major over `window`.
#[derive(Clone, Debug, PartialEq)]
pub struct FlatImage {
    window: Window,
    channels: Vec<String>,
    data: Vec<f32>,
}

impl FlatImage {
    pub(crate) fn from_parts(window: Window, channels: Vec<String>, data: Vec<f32>) -> Self {
        debug_assert_eq!(
            data.len(),
            window.width() * window.height() * channels.len()
        );
        FlatImage {
            window,
            channels,
            data,
        }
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

    /// The values of one pixel (empty outside the window).
    pub fn pixel(&self, x: i32, y: i32) -> &[f32] {
        let n = self.channels.len();
        match self.window.index(x, y) {
            Some(p) => &self.data[p * n..(p + 1) * n],
            None => &[],
        }
    }
}
