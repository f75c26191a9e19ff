//! A deep image rebuilt from another pixel by pixel, with the same channels: the frame of the
//! approximating operations (cull, drop, consolidate). Two passes: a rule counts every pixel's
//! output samples (and may report the error it introduces), the counts are summed into
//! offsets, then the rule fills each row's disjoint slice of the output channels in parallel.
//! Empty pixels cost nothing; a pixel the rule leaves as it is is copied in runs of whole
//! pixels, and an image it leaves as it is is copied whole.

use crate::channel::{Channel, ChannelData};
use crate::error::{Error, Result};
use crate::image::DeepImage;
use crate::parallel;
use crate::reduction::Reduction;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Where a rule sends a pixel's output samples.
pub(crate) trait Sink {
    /// Keeps input sample `sample` as it is.
    fn copy(&mut self, sample: usize);
    /// Keeps input samples `samples` as they are, in order.
    fn copy_range(&mut self, samples: Range<usize>);
    /// Keeps input sample `first + k` as it is wherever `keep[k]`, in order.
    fn copy_where(&mut self, first: usize, keep: &[bool]);
    /// Adds a new sample: `floats[c]` for float channel `c`, `uints[c]` for UINT channel `c`
    /// (both indexed by the image's channel order; the other entry is ignored).
    fn push(&mut self, floats: &[f32], uints: &[u32]);
}

/// What a pixel's first pass found: its output count, the error it introduces (absolute, in
/// the flattened pixel) if known by then, and what the rule wants to remember for the second
/// pass.
pub(crate) struct Counted<M> {
    pub samples: usize,
    pub error: f64,
    pub memo: M,
}

/// A pixel of the image: its coordinates and its row-major index in the window.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pixel {
    pub x: i32,
    pub y: i32,
    pub index: usize,
}

/// One approximating operation, pixel by pixel.
pub(crate) trait Rule: Sync {
    type Scratch: Send;
    type Memo: Copy + Default + Send + Sync;
    /// Fresh per-thread working memory.
    fn scratch(&self) -> Self::Scratch;
    /// True when a pixel of `samples_in` input samples, counted to `samples_out` with `memo`,
    /// is its input sample for sample: by default, when it keeps them all (a rule that only
    /// drops samples keeps the others in order).
    fn same(&self, samples_in: usize, samples_out: usize, memo: &Self::Memo) -> bool {
        let _ = memo;
        samples_in == samples_out
    }
    /// Counts pixel `at`, whose input samples are `samples` (never empty).
    fn count(&self, s: &mut Self::Scratch, at: Pixel, samples: Range<usize>)
        -> Counted<Self::Memo>;
    /// Emits the output samples of a pixel that `count` found to have some and not to be its
    /// input, exactly `count`'s number of them; returns the error found on the way (0 when
    /// `count` reported it).
    fn fill<S: Sink>(
        &self,
        s: &mut Self::Scratch,
        at: Pixel,
        samples: Range<usize>,
        memo: Self::Memo,
        sink: &mut S,
    ) -> f64;
}

/// Counts without writing, and sees whether the output is the input from `next` on.
pub(crate) struct Counter {
    pub samples: usize,
    next: usize,
    in_order: bool,
}

impl Counter {
    /// A counter for a pixel whose input samples start at `first`.
    pub fn new(first: usize) -> Self {
        Counter {
            samples: 0,
            next: first,
            in_order: true,
        }
    }

    /// True when what was counted is the input `samples`, sample for sample.
    pub fn same(&self, samples: &Range<usize>) -> bool {
        self.in_order && self.next == samples.end && self.samples == samples.len()
    }
}

impl Sink for Counter {
    fn copy(&mut self, sample: usize) {
        self.copy_range(sample..sample + 1);
    }
    fn copy_range(&mut self, samples: Range<usize>) {
        self.in_order &= samples.start == self.next;
        self.next = samples.end;
        self.samples += samples.len();
    }
    fn copy_where(&mut self, first: usize, keep: &[bool]) {
        let kept = keep.iter().filter(|&&k| k).count();
        if kept == keep.len() {
            self.copy_range(first..first + kept);
        } else {
            self.in_order = false;
            self.samples += kept;
        }
    }
    fn push(&mut self, _: &[f32], _: &[u32]) {
        self.in_order = false;
        self.samples += 1;
    }
}

/// One output channel's slice for one row.
enum Slot<'a> {
    Float(&'a mut [f32]),
    Uint(&'a mut [u32]),
}

/// Writes one row's samples into its slices of the output channels. Copied samples are
/// gathered into runs of consecutive input samples, written a channel at a time.
struct Writer<'a, 'i> {
    input: &'i [Channel],
    out: Vec<Slot<'a>>,
    /// Where the pending run goes.
    at: usize,
    /// Input samples to copy, not written yet.
    run: Range<usize>,
}

impl Writer<'_, '_> {
    /// Samples written or pending.
    fn len(&self) -> usize {
        self.at + self.run.len()
    }

    fn flush(&mut self) {
        let n = self.run.len();
        if n == 0 {
            return;
        }
        let to = self.at..self.at + n;
        for (o, c) in self.out.iter_mut().zip(self.input) {
            match (o, &c.data) {
                (Slot::Float(o), ChannelData::Float(v)) => {
                    o[to.clone()].copy_from_slice(&v[self.run.clone()])
                }
                (Slot::Uint(o), ChannelData::Uint(v)) => {
                    o[to.clone()].copy_from_slice(&v[self.run.clone()])
                }
                _ => unreachable!("output channels mirror the input's"),
            }
        }
        self.at += n;
        self.run = 0..0;
    }
}

impl Sink for Writer<'_, '_> {
    #[inline]
    fn copy(&mut self, sample: usize) {
        self.copy_range(sample..sample + 1);
    }

    #[inline]
    fn copy_range(&mut self, samples: Range<usize>) {
        if self.run.end == samples.start && !self.run.is_empty() {
            self.run.end = samples.end;
        } else {
            self.flush();
            self.run = samples;
        }
    }

    fn copy_where(&mut self, first: usize, keep: &[bool]) {
        self.flush();
        // A channel at a time: one pass over the marks per channel, no call per sample.
        let mut at = self.at;
        for (o, c) in self.out.iter_mut().zip(self.input) {
            at = self.at;
            match (o, &c.data) {
                (Slot::Float(o), ChannelData::Float(v)) => {
                    for (&k, &v) in keep.iter().zip(&v[first..]) {
                        if k {
                            o[at] = v;
                            at += 1;
                        }
                    }
                }
                (Slot::Uint(o), ChannelData::Uint(v)) => {
                    for (&k, &v) in keep.iter().zip(&v[first..]) {
                        if k {
                            o[at] = v;
                            at += 1;
                        }
                    }
                }
                _ => unreachable!("output channels mirror the input's"),
            }
        }
        self.at = at;
    }

    fn push(&mut self, floats: &[f32], uints: &[u32]) {
        self.flush();
        for (c, o) in self.out.iter_mut().enumerate() {
            match o {
                Slot::Float(o) => o[self.at] = floats[c],
                Slot::Uint(o) => o[self.at] = uints[c],
            }
        }
        self.at += 1;
    }
}

/// Rebuilds `image` through `rule`, reporting samples in and out and the largest per-pixel
/// error the rule reported.
pub(crate) fn rebuild<R: Rule>(
    image: &DeepImage,
    rule: &R,
    threads: usize,
) -> Result<(DeepImage, Reduction)> {
    let window = image.window();
    let width = window.width();
    let pixels = window.pixel_count()?;
    let offsets_in = image.offsets();
    let error = AtomicU64::new(0);
    // Errors are non-negative, so their bit patterns order like the values.
    let report = |worst: f64| error.fetch_max(worst.to_bits(), Ordering::Relaxed);
    let changed = AtomicBool::new(false);

    let mut counts: Vec<(usize, R::Memo)> = crate::alloc::filled(pixels, Default::default())?;
    parallel::for_each_row(
        threads,
        &mut counts,
        width,
        || rule.scratch(),
        |s, row, out| {
            let y = window.y_min + row as i32;
            let mut worst = 0.0f64;
            let mut same = true;
            let first = row * width;
            if offsets_in[first] == offsets_in[first + width] {
                return;
            }
            for (px, slot) in out.iter_mut().enumerate() {
                let range = offsets_in[first + px]..offsets_in[first + px + 1];
                if range.is_empty() {
                    continue;
                }
                let at = Pixel {
                    x: window.x_min + px as i32,
                    y,
                    index: first + px,
                };
                let n = range.len();
                let c = rule.count(s, at, range);
                worst = worst.max(c.error);
                same &= rule.same(n, c.samples, &c.memo);
                *slot = (c.samples, c.memo);
            }
            report(worst);
            if !same {
                changed.store(true, Ordering::Relaxed);
            }
        },
    );
    if !changed.into_inner() {
        let reduction = Reduction {
            samples_in: image.total_samples() as u64,
            samples_out: image.total_samples() as u64,
            max_error: f64::from_bits(error.into_inner()),
        };
        return Ok((image.try_clone()?, reduction));
    }
    let mut offsets = crate::alloc::with_capacity(pixels + 1)?;
    offsets.push(0usize);
    let mut total = 0usize;
    for (n, _) in &counts {
        total += n;
        offsets.push(total);
    }

    let mut data: Vec<ChannelData> = image
        .channels()
        .iter()
        .map(|c| {
            Ok(match c.data {
                ChannelData::Float(_) => ChannelData::Float(crate::alloc::filled(total, 0.0)?),
                ChannelData::Uint(_) => ChannelData::Uint(crate::alloc::filled(total, 0)?),
            })
        })
        .collect::<Result<_>>()?;

    // Cut every channel at the row boundaries of the output.
    let height = window.height();
    let mut rows: Vec<Vec<Slot>> = (0..height)
        .map(|_| Vec::with_capacity(data.len()))
        .collect();
    for d in data.iter_mut() {
        let mut start = 0;
        match d {
            ChannelData::Float(v) => {
                let mut rest = v.as_mut_slice();
                for (r, row) in rows.iter_mut().enumerate() {
                    let end = offsets[(r + 1) * width];
                    let (head, tail) = std::mem::take(&mut rest).split_at_mut(end - start);
                    row.push(Slot::Float(head));
                    rest = tail;
                    start = end;
                }
            }
            ChannelData::Uint(v) => {
                let mut rest = v.as_mut_slice();
                for (r, row) in rows.iter_mut().enumerate() {
                    let end = offsets[(r + 1) * width];
                    let (head, tail) = std::mem::take(&mut rest).split_at_mut(end - start);
                    row.push(Slot::Uint(head));
                    rest = tail;
                    start = end;
                }
            }
        }
    }
    let work: Vec<(usize, Vec<Slot>)> = rows.into_iter().enumerate().collect();
    let counts = &counts;
    parallel::for_each(
        threads,
        work,
        || rule.scratch(),
        |s, (row, out)| {
            let y = window.y_min + row as i32;
            let mut w = Writer {
                input: image.channels(),
                out,
                at: 0,
                run: 0..0,
            };
            let mut worst = 0.0f64;
            for px in 0..width {
                let p = row * width + px;
                let (n, memo) = counts[p];
                let range = offsets_in[p]..offsets_in[p + 1];
                if n == 0 {
                    continue;
                }
                if rule.same(range.len(), n, &memo) {
                    w.copy_range(range);
                    continue;
                }
                let before = w.len();
                let at = Pixel {
                    x: window.x_min + px as i32,
                    y,
                    index: p,
                };
                worst = worst.max(rule.fill(s, at, range, memo, &mut w));
                debug_assert_eq!(w.len() - before, n);
            }
            w.flush();
            report(worst);
        },
    );

    let channels: Vec<Channel> = image
        .channels()
        .iter()
        .zip(data)
        .map(|(c, data)| Channel {
            name: c.name.clone(),
            sample_type: c.sample_type,
            data,
        })
        .collect();
    let has_volumes = match image.layout().zback {
        Some(zb) => {
            let z = channels[image.layout().z].data.as_float().unwrap_or(&[]);
            let zb = channels[zb].data.as_float().unwrap_or(&[]);
            z.iter().zip(zb).any(|(a, b)| b > a)
        }
        None => false,
    };
    let out = DeepImage::from_parts(window, offsets, channels, has_volumes)?;
    let reduction = Reduction {
        samples_in: image.total_samples() as u64,
        samples_out: total as u64,
        max_error: f64::from_bits(error.into_inner()),
    };
    Ok((out, reduction))
}

/// Refuses a setting outside [0, 1] (NaN included), naming it.
pub(crate) fn check_unit(what: &str, value: f64) -> Result<()> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(Error::invalid_argument(format!(
            "{what} {value} is outside [0, 1]"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_images::{varied, Channels};
    use crate::window::Window;

    /// A rule for the frame alone: pixels of one sample stay; in the others every third sample
    /// goes (by marks in even pixels, one by one in odd ones) and pixels of an odd count gain
    /// a sample of constant values at the end; `all` keeps everything.
    struct Toy {
        channels: usize,
        all: bool,
    }

    impl Toy {
        fn keeps(&self, k: usize) -> bool {
            self.all || k % 3 != 0
        }
        fn grows(&self, n: usize) -> bool {
            !self.all && n % 2 == 1 && n > 1
        }
    }

    impl Rule for Toy {
        type Scratch = Vec<bool>;
        /// True for a pixel left as it is: it may gain as many samples as it loses.
        type Memo = bool;

        fn scratch(&self) -> Vec<bool> {
            Vec::new()
        }

        fn same(&self, _: usize, _: usize, same: &bool) -> bool {
            *same
        }

        fn count(&self, _: &mut Vec<bool>, _: Pixel, samples: Range<usize>) -> Counted<bool> {
            let n = samples.len();
            let kept = if n == 1 {
                1
            } else {
                (0..n).filter(|&k| self.keeps(k)).count() + usize::from(self.grows(n))
            };
            Counted {
                samples: kept,
                error: n as f64,
                memo: n == 1 || self.all,
            }
        }

        fn fill<S: Sink>(
            &self,
            marks: &mut Vec<bool>,
            at: Pixel,
            samples: Range<usize>,
            _: bool,
            sink: &mut S,
        ) -> f64 {
            let n = samples.len();
            if at.index % 2 == 0 {
                marks.clear();
                marks.extend((0..n).map(|k| self.keeps(k)));
                sink.copy_where(samples.start, marks);
            } else {
                for (k, i) in samples.enumerate() {
                    if self.keeps(k) {
                        sink.copy(i);
                    }
                }
            }
            if self.grows(n) {
                sink.push(&vec![0.5; self.channels], &vec![7; self.channels]);
            }
            0.5
        }
    }

    /// What the toy rule makes of `img`, sample by sample.
    fn expected(img: &DeepImage, toy: &Toy) -> (Vec<usize>, Vec<Vec<u64>>) {
        let mut offsets = vec![0];
        let mut values = vec![Vec::new(); img.channels().len()];
        for w in img.offsets().windows(2) {
            let n = w[1] - w[0];
            let keep: Vec<usize> = (w[0]..w[1])
                .filter(|&i| n == 1 || toy.keeps(i - w[0]))
                .collect();
            for (c, out) in img.channels().iter().zip(values.iter_mut()) {
                for &i in &keep {
                    out.push(match &c.data {
                        ChannelData::Float(v) => u64::from(v[i].to_bits()),
                        ChannelData::Uint(v) => u64::from(v[i]),
                    });
                }
                if n != 1 && toy.grows(n) {
                    out.push(match c.data {
                        ChannelData::Float(_) => u64::from(0.5f32.to_bits()),
                        ChannelData::Uint(_) => 7,
                    });
                }
            }
            offsets.push(values[0].len());
        }
        (offsets, values)
    }

    #[test]
    fn the_frame_copies_marks_runs_and_new_samples_into_place() {
        let img = varied(51, Window::new(0, 0, 17, 12), Channels::VOLUMES, true);
        for threads in [1, 3] {
            for all in [false, true] {
                let toy = Toy {
                    channels: img.channels().len(),
                    all,
                };
                let (out, r) = rebuild(&img, &toy, threads).unwrap();
                let (offsets, values) = expected(&img, &toy);
                assert_eq!(out.offsets(), &offsets[..], "all: {all}");
                for (c, want) in out.channels().iter().zip(&values) {
                    let got: Vec<u64> = match &c.data {
                        ChannelData::Float(v) => v.iter().map(|x| u64::from(x.to_bits())).collect(),
                        ChannelData::Uint(v) => v.iter().map(|&x| u64::from(x)).collect(),
                    };
                    assert_eq!(&got, want, "all: {all}, channel {}", c.name);
                }
                let most = img.counts().max().unwrap() as f64;
                assert_eq!(r.samples_out, *offsets.last().unwrap() as u64);
                // Every pixel counted, and filled unless it is left as it is.
                assert_eq!(r.max_error, most);
                if all {
                    assert_eq!(out, img);
                }
            }
        }
    }
}
