//! Sample statistics of a deep part computed from its data: counts, volume share, and whether
//! each pixel is sorted and non-overlapping (tidy), whatever the file's header claims.

use crate::exr::DeepImageState;
use crate::image::DeepImage;

/// Per-part sample statistics.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SampleStats {
    /// Pixels of the part.
    pub pixels: usize,
    /// Samples in all.
    pub total: usize,
    /// The most samples of one pixel.
    pub max: usize,
    /// Samples with `ZBack > Z`.
    pub volumes: usize,
    /// Pixels whose samples are not in (Z, ZBack) order.
    pub unsorted: usize,
    /// Pixels where, once sorted, two samples overlap (a volume overlaps the next sample,
    /// or two points share a depth).
    pub overlapping: usize,
    /// Pixels where two samples share a front depth Z.
    pub coincident: usize,
    /// False when the part has no Z channel: nothing about order is known.
    pub has_depth: bool,
    /// The nearest front depth (Z) and the farthest back depth (ZBack, else Z) of any
    /// sample; `None` without samples or without Z.
    pub depth_range: Option<(f32, f32)>,
}

impl SampleStats {
    /// Sorted and non-overlapping in every pixel.
    pub fn tidy(&self) -> bool {
        self.has_depth && self.unsorted == 0 && self.overlapping == 0
    }

    /// Sorted in every pixel.
    pub fn sorted(&self) -> bool {
        self.has_depth && self.unsorted == 0
    }

    /// Adds the statistics of more pixels (another block of rows of the same part).
    pub fn add(&mut self, o: &SampleStats) {
        let first = self.pixels == 0;
        self.pixels += o.pixels;
        self.total += o.total;
        self.max = self.max.max(o.max);
        self.volumes += o.volumes;
        self.unsorted += o.unsorted;
        self.overlapping += o.overlapping;
        self.coincident += o.coincident;
        self.has_depth = if first {
            o.has_depth
        } else {
            self.has_depth && o.has_depth
        };
        self.depth_range = match (self.depth_range, o.depth_range) {
            (Some((a, b)), Some((c, d))) => Some((a.min(c), b.max(d))),
            (x, None) | (None, x) => x,
        };
    }

    /// Mean samples per pixel.
    pub fn mean(&self) -> f64 {
        if self.pixels == 0 {
            0.0
        } else {
            self.total as f64 / self.pixels as f64
        }
    }
}

/// Statistics from cumulative `offsets` (one per pixel plus the total) and the depth channels.
pub(crate) fn compute(offsets: &[usize], z: Option<&[f32]>, zback: Option<&[f32]>) -> SampleStats {
    let mut st = SampleStats {
        pixels: offsets.len().saturating_sub(1),
        total: offsets.last().copied().unwrap_or(0),
        has_depth: z.is_some(),
        ..SampleStats::default()
    };
    let mut scratch: Vec<(f32, f32)> = Vec::new();
    for w in offsets.windows(2) {
        let (a, b) = (w[0], w[1]);
        st.max = st.max.max(b - a);
        let Some(z) = z else { continue };
        scratch.clear();
        scratch.extend((a..b).map(|i| {
            let front = z[i];
            (front, zback.map_or(front, |zb| zb[i]))
        }));
        for &(front, back) in &scratch {
            let (near, far) = st.depth_range.unwrap_or((front, back));
            st.depth_range = Some((near.min(front), far.max(back).max(front)));
        }
        st.volumes += scratch.iter().filter(|(f, b)| b > f).count();
        let key = |p: &(f32, f32), q: &(f32, f32)| p.0.total_cmp(&q.0).then(p.1.total_cmp(&q.1));
        if scratch.windows(2).any(|p| key(&p[0], &p[1]).is_gt()) {
            st.unsorted += 1;
            scratch.sort_by(key);
        }
        if scratch.windows(2).any(|p| p[0].0 == p[1].0) {
            st.coincident += 1;
        }
        let overlaps = scratch.windows(2).any(|p| {
            let ((z0, b0), (z1, b1)) = (p[0], p[1]);
            z1 < b0 || (z0 == b0 && z1 == b1 && z0 == z1)
        });
        if overlaps {
            st.overlapping += 1;
        }
    }
    st
}

/// The statistics of an image's samples, from its data (whatever a file claimed).
pub fn sample_stats(image: &DeepImage) -> SampleStats {
    compute(image.offsets(), image.float("Z"), image.float("ZBack"))
}

/// The `deepImageState` an image may claim: tidy at once when every pixel is layered (depths
/// strictly increasing, no sample reaching past the next: sorted and non-overlapping), else
/// from its statistics.
pub(crate) fn image_state(image: &DeepImage) -> DeepImageState {
    let pixels = image.offsets().len().saturating_sub(1);
    if image.layered().all(pixels) {
        return DeepImageState::Tidy;
    }
    state(&sample_stats(image))
}

/// The state of an image made of parts in states `a` and `b` (each claim holds per pixel).
pub(crate) fn both(a: DeepImageState, b: DeepImageState) -> DeepImageState {
    use DeepImageState::*;
    let sorted = |s| matches!(s, Tidy | Sorted);
    let separate = |s| matches!(s, Tidy | NonOverlapping);
    match (sorted(a) && sorted(b), separate(a) && separate(b)) {
        (true, true) => Tidy,
        (true, false) => Sorted,
        (false, true) => NonOverlapping,
        (false, false) => Messy,
    }
}

/// The `deepImageState` an image of these statistics may claim.
pub(crate) fn state(st: &SampleStats) -> DeepImageState {
    if st.tidy() {
        DeepImageState::Tidy
    } else if st.sorted() {
        DeepImageState::Sorted
    } else {
        DeepImageState::Messy
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_overlap_and_coincidence() {
        // Pixels: [1, 2] tidy; [2, 1] unsorted; [1, 1] coincident points; volume [1, 3) then 2.
        let offsets = [0, 2, 4, 6, 8];
        let z = [1.0, 2.0, 2.0, 1.0, 1.0, 1.0, 1.0, 2.0];
        let zb = [1.0, 2.0, 2.0, 1.0, 1.0, 1.0, 3.0, 2.0];
        let s = compute(&offsets, Some(&z), Some(&zb));
        assert_eq!((s.unsorted, s.overlapping, s.coincident), (1, 2, 1));
        assert_eq!((s.total, s.max, s.volumes), (8, 2, 1));
        assert_eq!(s.depth_range, Some((1.0, 3.0)));
        assert!(!s.tidy());
        let touching = compute(&[0, 2], Some(&[1.0, 3.0]), Some(&[3.0, 4.0]));
        assert!(touching.tidy());
    }
}
