//! Pixel windows (OpenEXR's data window: inclusive bounds) and their union.

use crate::error::{Error, Result};

/// A rectangle of pixels with inclusive bounds, as OpenEXR's `dataWindow`.
/// A window with `x_max < x_min` or `y_max < y_min` is empty.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Window {
    /// The leftmost pixel column, included.
    pub x_min: i32,
    /// The top pixel row, included (OpenEXR's y grows downwards).
    pub y_min: i32,
    /// The rightmost pixel column, included.
    pub x_max: i32,
    /// The bottom pixel row, included.
    pub y_max: i32,
}

impl Window {
    /// The empty window (no pixels), the identity of [`Window::union`].
    pub const EMPTY: Window = Window {
        x_min: 0,
        y_min: 0,
        x_max: -1,
        y_max: -1,
    };

    /// A window from its inclusive bounds.
    pub fn new(x_min: i32, y_min: i32, x_max: i32, y_max: i32) -> Self {
        Window {
            x_min,
            y_min,
            x_max,
            y_max,
        }
    }

    /// A `width` × `height` window with its top-left pixel at (`x`, `y`).
    pub fn from_origin(x: i32, y: i32, width: u32, height: u32) -> Result<Self> {
        if width == 0 || height == 0 {
            return Ok(Window::EMPTY);
        }
        let x_max = i64::from(x) + i64::from(width) - 1;
        let y_max = i64::from(y) + i64::from(height) - 1;
        match (i32::try_from(x_max), i32::try_from(y_max)) {
            (Ok(x_max), Ok(y_max)) => Ok(Window::new(x, y, x_max, y_max)),
            _ => Err(Error::invalid_argument(
                "window extends past the 32-bit pixel range",
            )),
        }
    }

    /// True when the window holds no pixel.
    pub fn is_empty(&self) -> bool {
        self.x_max < self.x_min || self.y_max < self.y_min
    }

    /// Pixels per row (0 when empty).
    pub fn width(&self) -> usize {
        if self.is_empty() {
            0
        } else {
            (i64::from(self.x_max) - i64::from(self.x_min) + 1) as usize
        }
    }

    /// Rows (0 when empty).
    pub fn height(&self) -> usize {
        if self.is_empty() {
            0
        } else {
            (i64::from(self.y_max) - i64::from(self.y_min) + 1) as usize
        }
    }

    /// Number of pixels, or an error when it does not fit in `usize`.
    pub fn pixel_count(&self) -> Result<usize> {
        self.width()
            .checked_mul(self.height())
            .ok_or_else(|| Error::overflow("window pixel count"))
    }

    /// True when (`x`, `y`) lies inside.
    pub fn contains(&self, x: i32, y: i32) -> bool {
        x >= self.x_min && x <= self.x_max && y >= self.y_min && y <= self.y_max
    }

    /// Row-major index of (`x`, `y`), if inside.
    pub fn index(&self, x: i32, y: i32) -> Option<usize> {
        if !self.contains(x, y) {
            return None;
        }
        let dx = (i64::from(x) - i64::from(self.x_min)) as usize;
        let dy = (i64::from(y) - i64::from(self.y_min)) as usize;
        Some(dy * self.width() + dx)
    }

    /// The smallest window holding both (empty windows add nothing).
    pub fn union(&self, other: &Window) -> Window {
        if self.is_empty() {
            return *other;
        }
        if other.is_empty() {
            return *self;
        }
        Window::new(
            self.x_min.min(other.x_min),
            self.y_min.min(other.y_min),
            self.x_max.max(other.x_max),
            self.y_max.max(other.y_max),
        )
    }

    /// The pixels in both (empty when they do not meet).
    pub fn intersection(&self, other: &Window) -> Window {
        Window::new(
            self.x_min.max(other.x_min),
            self.y_min.max(other.y_min),
            self.x_max.min(other.x_max),
            self.y_max.min(other.y_max),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn union_covers_both_and_ignores_empty() {
        let a = Window::new(0, 0, 9, 4);
        let b = Window::new(-3, 2, 5, 7);
        assert_eq!(a.union(&b), Window::new(-3, 0, 9, 7));
        assert_eq!(a.union(&Window::EMPTY), a);
        assert_eq!(Window::EMPTY.union(&b), b);
    }

    #[test]
    fn intersection_keeps_the_common_pixels() {
        let a = Window::new(0, 0, 9, 4);
        let b = Window::new(-3, 2, 5, 7);
        assert_eq!(a.intersection(&b), Window::new(0, 2, 5, 4));
        assert!(a.intersection(&Window::new(10, 0, 12, 4)).is_empty());
    }

    #[test]
    fn index_is_row_major_from_the_origin() {
        let w = Window::new(10, 20, 13, 22);
        assert_eq!(w.width(), 4);
        assert_eq!(w.height(), 3);
        assert_eq!(w.index(10, 20), Some(0));
        assert_eq!(w.index(13, 22), Some(11));
        assert_eq!(w.index(14, 22), None);
    }

    #[test]
    fn origin_overflow_is_an_error() {
        assert!(Window::from_origin(i32::MAX, 0, 2, 1).is_err());
        assert!(Window::from_origin(0, 0, 0, 5).unwrap().is_empty());
    }
}
