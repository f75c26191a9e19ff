//! A deep image rebuilt from another pixel by pixel, with the same channels: the frame of the
//! approximating operations (cull, drop, consolidate). One pass over the rows in parallel: a
//! rule sends each pixel's output to its row, which records copies of input samples as ranges
//! (or marks) and keeps only the new samples; the rows are then put together a channel at a
//! time, every output value written once. Empty pixels cost nothing, and an image the rule
//! leaves as it is is copied whole.

use crate::channel::{Channel, ChannelData};
use crate::error::{Error, Result};
use crate::image::DeepImage;
use crate::parallel;
use crate::reduction::Reduction;
use std::ops::Range;

/// Where a rule sends a pixel's output samples.
pub(crate) trait Sink {
    /// Keeps input sample `sample` as it is.
    fn copy(&mut self, sample: usize) {
        self.copy_range(sample..sample + 1);
    }
    /// Keeps input samples `samples` as they are, in order.
    fn copy_range(&mut self, samples: Range<usize>);
    /// Keeps input sample `first + k` as it is wherever `keep[k]`, in order.
    fn copy_where(&mut self, first: usize, keep: &[bool]);
    /// Adds a new sample: `floats[c]` for float channel `c`, `uints[c]` for UINT channel `c`
    /// (both indexed by the image's channel order; the other entry is ignored).
    fn push(&mut self, floats: &[f32], uints: &[u32]);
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
    /// Fresh per-thread working memory.
    fn scratch(&self) -> Self::Scratch;
    /// Sends the output samples of pixel `at`, whose input samples are `samples` (never
    /// empty), to `sink`; returns the error it introduces (absolute, in the flattened pixel).
    fn pixel<S: Sink>(
        &self,
        s: &mut Self::Scratch,
        at: Pixel,
        samples: Range<usize>,
        sink: &mut S,
    ) -> f64;
}

/// Where a row's output samples come from, in order.
enum Piece {
    /// Input samples as they are.
    Copy(Range<usize>),
    /// Input sample `first + k` wherever mark `marks.start + k` is set.
    Marked { first: usize, marks: Range<usize> },
    /// The row's next `n` new samples.
    New(usize),
}

/// One row of output: each pixel's sample count, where the samples come from, the new ones.
struct Row<'a> {
    counts: Vec<usize>,
    pieces: Vec<Piece>,
    marks: Vec<bool>,
    /// New samples, one value per channel each: a float's bits or a UINT.
    new: Vec<u32>,
    /// Per channel, true for a float channel.
    floats: &'a [bool],
    /// Samples sent for the current pixel, and the input sample a copy must start at for
    /// the row to stay its input.
    sent: usize,
    next: usize,
    /// True while every pixel of the row is its input, sample for sample.
    same: bool,
    error: f64,
    /// The input samples of the row from the current pixel on: no more can be new.
    left: usize,
}

impl Sink for Row<'_> {
    #[inline]
    fn copy_range(&mut self, samples: Range<usize>) {
        if samples.is_empty() {
            return;
        }
        self.same &= samples.start == self.next;
        self.next = samples.end;
        self.sent += samples.len();
        match self.pieces.last_mut() {
            Some(Piece::Copy(last)) if last.end == samples.start => last.end = samples.end,
            _ => self.pieces.push(Piece::Copy(samples)),
        }
    }

    fn copy_where(&mut self, first: usize, keep: &[bool]) {
        let kept = keep.iter().filter(|&&k| k).count();
        if kept == keep.len() {
            self.copy_range(first..first + kept);
            return;
        }
        self.same = false;
        self.sent += kept;
        let at = self.marks.len();
        self.marks.extend_from_slice(keep);
        self.pieces.push(Piece::Marked {
            first,
            marks: at..self.marks.len(),
        });
    }

    fn push(&mut self, floats: &[f32], uints: &[u32]) {
        self.same = false;
        self.sent += 1;
        if self.new.is_empty() {
            // Room for as many new samples as input samples are left, once: a row that grows
            // its buffer by doubling copies it again and again.
            self.new.reserve(self.left * self.floats.len());
        }
        let kinds = self.floats.iter().enumerate();
        let bits = kinds.map(|(c, &float)| if float { floats[c].to_bits() } else { uints[c] });
        self.new.extend(bits);
        match self.pieces.last_mut() {
            Some(Piece::New(n)) => *n += 1,
            _ => self.pieces.push(Piece::New(1)),
        }
    }
}

/// The rows' values of one channel, from the input's `values` and the rows' new samples
/// (`new(row, k)`: channel value of the row's new sample `k`).
fn assemble<T: Copy>(
    rows: &[Row<'_>],
    values: &[T],
    total: usize,
    new: impl Fn(&Row, usize) -> T,
) -> Result<Vec<T>> {
    let mut out = crate::alloc::with_capacity(total)?;
    for row in rows {
        let mut k = 0;
        for piece in &row.pieces {
            match piece {
                Piece::Copy(r) if r.len() <= SHORT => out.extend(values[r.clone()].iter()),
                Piece::Copy(r) => out.extend_from_slice(&values[r.clone()]),
                Piece::Marked { first, marks } => out.extend(
                    row.marks[marks.clone()]
                        .iter()
                        .zip(&values[*first..])
                        .filter(|(keep, _)| **keep)
                        .map(|(_, v)| *v),
                ),
                Piece::New(n) => {
                    out.extend((k..k + n).map(|j| new(row, j)));
                    k += n;
                }
            }
        }
    }
    Ok(out)
}

/// Copies at most this long go value by value: a call to copy memory costs more.
const SHORT: usize = 4;

/// Rebuilds `image` through `rule`, reporting samples in and out and the largest per-pixel
/// error the rule reported.
pub(crate) fn rebuild<R: Rule>(
    image: &DeepImage,
    rule: &R,
    threads: usize,
) -> Result<(DeepImage, Reduction)> {
    let window = image.window();
    let width = window.width();
    let offsets_in = image.offsets();
    let channels = image.channels().len();
    let floats: Vec<bool> = image
        .channels()
        .iter()
        .map(|c| matches!(c.data, ChannelData::Float(_)))
        .collect();
    let rows: Vec<usize> = (0..window.height()).collect();
    let rows = parallel::try_map(
        threads,
        rows,
        || rule.scratch(),
        |s, row| {
            let y = window.y_min + row as i32;
            let first = row * width;
            let mut out = Row {
                counts: vec![0; width],
                pieces: Vec::new(),
                marks: Vec::new(),
                new: Vec::new(),
                floats: &floats,
                sent: 0,
                next: offsets_in[first],
                same: true,
                error: 0.0,
                left: 0,
            };
            if offsets_in[first] == offsets_in[first + width] {
                return Ok::<_, Error>(out);
            }
            for px in 0..width {
                let range = offsets_in[first + px]..offsets_in[first + px + 1];
                if range.is_empty() {
                    continue;
                }
                let at = Pixel {
                    x: window.x_min + px as i32,
                    y,
                    index: first + px,
                };
                out.sent = 0;
                out.same &= out.next == range.start;
                out.next = range.start;
                let end = range.end;
                let e = rule.pixel(s, at, range, &mut out);
                out.same &= out.next == end;
                out.next = end;
                out.counts[px] = out.sent;
                out.error = out.error.max(e);
            }
            Ok(out)
        },
    )?;
    let error = rows.iter().fold(0.0f64, |m, r| m.max(r.error));
    let samples_in = image.total_samples() as u64;
    if rows.iter().all(|r| r.same) {
        let reduction = Reduction {
            samples_in,
            samples_out: samples_in,
            max_error: error,
        };
        return Ok((image.try_clone()?, reduction));
    }
    let mut offsets = crate::alloc::with_capacity(window.pixel_count()? + 1)?;
    offsets.push(0usize);
    let mut total = 0usize;
    for n in rows.iter().flat_map(|r| &r.counts) {
        total += n;
        offsets.push(total);
    }
    let rows = &rows;
    let data = parallel::try_map(
        threads,
        (0..channels).collect(),
        || (),
        |_, c| {
            Ok::<_, Error>(match &image.channels()[c].data {
                ChannelData::Float(v) => {
                    let new = |r: &Row, k: usize| f32::from_bits(r.new[k * channels + c]);
                    ChannelData::Float(assemble(rows, v, total, new)?)
                }
                ChannelData::Uint(v) => {
                    let new = |r: &Row, k: usize| r.new[k * channels + c];
                    ChannelData::Uint(assemble(rows, v, total, new)?)
                }
            })
        },
    )?;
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
    let out = DeepImage::from_parts(window, offsets, channels, has_volumes)?
        .with_volume_model(image.volume_model());
    let reduction = Reduction {
        samples_in,
        samples_out: total as u64,
        max_error: error,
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

        fn scratch(&self) -> Vec<bool> {
            Vec::new()
        }

        fn pixel<S: Sink>(
            &self,
            marks: &mut Vec<bool>,
            at: Pixel,
            samples: Range<usize>,
            sink: &mut S,
        ) -> f64 {
            let n = samples.len();
            if n == 1 || self.all {
                sink.copy_range(samples);
                return n as f64;
            }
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
            n as f64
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
                assert_eq!(r.max_error, most);
                if all {
                    assert_eq!(out, img);
                }
            }
        }
    }
}
