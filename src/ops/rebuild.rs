//! A deep image rebuilt from another pixel by pixel, with the same channels: the frame of the
//! approximating operations (cull, drop, consolidate). Two passes: a rule counts every pixel's
//! output samples and the error it introduces, the counts are summed into offsets, then the
//! rule fills each row's disjoint slice of the output channels in parallel.

use crate::channel::{Channel, ChannelData};
use crate::error::{Error, Result};
use crate::image::DeepImage;
use crate::parallel;
use crate::reduction::Reduction;
use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};

/// Where a rule sends a pixel's output samples.
pub(crate) trait Sink {
    /// Keeps input sample `sample` as it is.
    fn copy(&mut self, sample: usize);
    /// Adds a new sample: `floats[c]` for float channel `c`, `uints[c]` for UINT channel `c`
    /// (both indexed by the image's channel order; the other entry is ignored).
    fn push(&mut self, floats: &[f32], uints: &[u32]);
}

/// What a pixel's first pass found: its output count, the error it introduces (absolute, in
/// the flattened pixel), and what the rule wants to remember for the second pass.
pub(crate) struct Counted<M> {
    pub samples: usize,
    pub error: f64,
    pub memo: M,
}

/// One approximating operation, pixel by pixel.
pub(crate) trait Rule: Sync {
    type Scratch: Send;
    type Memo: Copy + Default + Send + Sync;
    /// Fresh per-thread working memory.
    fn scratch(&self) -> Self::Scratch;
    /// Counts pixel (`x`, `y`), whose input samples are `samples`.
    fn count(
        &self,
        s: &mut Self::Scratch,
        x: i32,
        y: i32,
        samples: Range<usize>,
    ) -> Counted<Self::Memo>;
    /// Emits the pixel's output samples, exactly `count`'s number of them.
    fn fill<S: Sink>(
        &self,
        s: &mut Self::Scratch,
        x: i32,
        y: i32,
        samples: Range<usize>,
        memo: Self::Memo,
        sink: &mut S,
    );
}

/// Counts without writing.
pub(crate) struct Counter(pub usize);

impl Sink for Counter {
    fn copy(&mut self, _: usize) {
        self.0 += 1;
    }
    fn push(&mut self, _: &[f32], _: &[u32]) {
        self.0 += 1;
    }
}

/// One output channel's slice for one row.
enum Slot<'a> {
    Float(&'a mut [f32]),
    Uint(&'a mut [u32]),
}

/// Writes one row's samples into its slices of the output channels.
struct Writer<'a, 'i> {
    input: &'i [Channel],
    out: Vec<Slot<'a>>,
    at: usize,
}

impl Sink for Writer<'_, '_> {
    fn copy(&mut self, sample: usize) {
        for (o, c) in self.out.iter_mut().zip(self.input) {
            match (o, &c.data) {
                (Slot::Float(o), ChannelData::Float(v)) => o[self.at] = v[sample],
                (Slot::Uint(o), ChannelData::Uint(v)) => o[self.at] = v[sample],
                _ => unreachable!("output channels mirror the input's"),
            }
        }
        self.at += 1;
    }

    fn push(&mut self, floats: &[f32], uints: &[u32]) {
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

    let mut counts: Vec<(usize, R::Memo)> = crate::alloc::filled(pixels, (0, R::Memo::default()))?;
    parallel::for_each_row(
        threads,
        &mut counts,
        width,
        || rule.scratch(),
        |s, row, out| {
            let y = window.y_min + row as i32;
            let mut worst = 0.0f64;
            for (px, slot) in out.iter_mut().enumerate() {
                let p = row * width + px;
                let c = rule.count(
                    s,
                    window.x_min + px as i32,
                    y,
                    offsets_in[p]..offsets_in[p + 1],
                );
                worst = worst.max(c.error);
                *slot = (c.samples, c.memo);
            }
            // Errors are non-negative, so their bit patterns order like the values.
            error.fetch_max(worst.to_bits(), Ordering::Relaxed);
        },
    );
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
            };
            for px in 0..width {
                let p = row * width + px;
                let before = w.at;
                let range = offsets_in[p]..offsets_in[p + 1];
                rule.fill(s, window.x_min + px as i32, y, range, counts[p].1, &mut w);
                debug_assert_eq!(w.at - before, counts[p].0);
            }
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
