//! Generated deep images for the unit tests that hold a fast path to the engine: every kind of
//! pixel the paths tell apart (empty, layered points, layered volumes, unsorted, coincident,
//! overlapping, signed zeros, infinite depths, opaque and clear samples), with a choice of
//! channel sets, so that both sides of every per-pixel decision are exercised.

use crate::channel::{Channel, ChannelData};
use crate::image::DeepImage;
use crate::options::{Coincidence, Model, Options};
use crate::test_rng::uniform;
use crate::window::Window;

/// Which channels a generated image carries.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Channels {
    /// `ZBack` (needed for volumes).
    pub zback: bool,
    /// `A`.
    pub alpha: bool,
    /// `AR`, `AG`, `AB`.
    pub coloured: bool,
    /// An extra float channel `N` and a UINT id channel `id`.
    pub extra: bool,
}

impl Channels {
    pub const RGBA: Channels = Channels {
        zback: false,
        alpha: true,
        coloured: false,
        extra: false,
    };
    pub const VOLUMES: Channels = Channels {
        zback: true,
        alpha: true,
        coloured: false,
        extra: true,
    };
    pub const COLOURED: Channels = Channels {
        zback: true,
        alpha: false,
        coloured: true,
        extra: false,
    };
}

/// One sample: depth, back depth, alpha lanes (mono, then R, G, B) and colours (R, G, B, N).
#[derive(Clone, Copy)]
struct S {
    z: f32,
    zb: f32,
    a: [f32; 4],
    c: [f32; 4],
    id: u32,
}

/// An image over `window` whose pixels are drawn from every kind, from `seed`. Depths lie on a
/// coarse grid (multiples of 0.25 in [0, 8)) so that images made from different seeds share
/// depths too; `volumes` allows volume samples (it needs `channels.zback`).
pub(crate) fn varied(seed: u64, window: Window, channels: Channels, volumes: bool) -> DeepImage {
    sparse(seed, window, channels, volumes, 0.0)
}

/// [`varied`] with runs of empty pixels besides: from a pixel to the next, the run of empty
/// or drawn pixels changes with probability `1 - stay` (0: [`varied`]'s image itself), so a
/// row holds runs of every length, as sparse renders do, and inputs meet and part at random
/// columns.
pub(crate) fn sparse(
    seed: u64,
    window: Window,
    channels: Channels,
    volumes: bool,
    stay: f32,
) -> DeepImage {
    let mut next = uniform(seed);
    let mut runs = uniform(seed ^ 0x0e3b_7c55_a1d2);
    let mut in_empty_run = false;
    let grid = |n: &mut dyn FnMut() -> f32| (n() * 32.0).floor() * 0.25;
    let mut pixels: Vec<Vec<S>> = Vec::new();
    for _ in 0..window.width() * window.height() {
        let kind = (next() * 12.0) as u32;
        let n = 1 + (next() * 5.0) as usize;
        let sample = |z: f32, zb: f32, next: &mut dyn FnMut() -> f32| {
            let pick = next();
            let a = if pick < 0.1 {
                1.0
            } else if pick < 0.2 {
                0.0
            } else {
                next()
            };
            let lanes = [a, a * next(), a * next(), (a + next()).min(1.0)];
            let c = [
                lanes[1] * next(),
                lanes[2] * next(),
                lanes[3] * next(),
                next() - 0.5,
            ];
            S {
                z,
                zb,
                a: lanes,
                c,
                id: (next() * 7.0) as u32,
            }
        };
        let mut px: Vec<S> = Vec::new();
        if stay > 0.0 && runs() >= stay {
            in_empty_run = !in_empty_run;
        }
        match kind {
            // Empty.
            0..=2 => {}
            _ if in_empty_run => {}
            // Layered points.
            3..=5 => {
                let mut z = grid(&mut next);
                for _ in 0..n {
                    px.push(sample(z, z, &mut next));
                    z += 0.25 + grid(&mut next) / 8.0;
                }
            }
            // Layered volumes (points between them) when allowed.
            6 | 7 if volumes => {
                let mut z = grid(&mut next);
                for _ in 0..n {
                    let len = if next() < 0.3 { 0.0 } else { 0.25 + next() };
                    px.push(sample(z, z + len, &mut next));
                    z += len + grid(&mut next) / 8.0;
                    if len == 0.0 || next() < 0.5 {
                        z += 0.25;
                    }
                }
            }
            // Unsorted points.
            6..=8 => {
                for _ in 0..n.max(2) {
                    let z = grid(&mut next);
                    px.push(sample(z, z, &mut next));
                }
            }
            // Coincident points.
            9 => {
                let z = grid(&mut next);
                for _ in 0..n.max(2) {
                    px.push(sample(z, z, &mut next));
                }
            }
            // Overlapping volumes, or signed zeros and infinite depths.
            10 if volumes => {
                for _ in 0..n.max(2) {
                    let z = grid(&mut next);
                    px.push(sample(z, z + 0.25 + next() * 2.0, &mut next));
                }
            }
            _ => {
                for z in [-0.0, 0.0, f32::INFINITY][..1 + (next() * 3.0) as usize].iter() {
                    px.push(sample(*z, *z, &mut next));
                }
                if next() < 0.5 {
                    px.insert(0, sample(f32::NEG_INFINITY, f32::NEG_INFINITY, &mut next));
                }
            }
        }
        pixels.push(px);
    }
    build(window, channels, &pixels)
}

/// The image of `pixels` (row-major over `window`) with `channels`.
fn build(window: Window, channels: Channels, pixels: &[Vec<S>]) -> DeepImage {
    let counts: Vec<u32> = pixels.iter().map(|p| p.len() as u32).collect();
    let all: Vec<&S> = pixels.iter().flatten().collect();
    let column = |f: &dyn Fn(&S) -> f32| all.iter().map(|s| f(s)).collect::<Vec<f32>>();
    let mut chans = vec![Channel::float("Z", column(&|s| s.z))];
    if channels.zback {
        chans.push(Channel::float("ZBack", column(&|s| s.zb)));
    }
    if channels.alpha {
        chans.push(Channel::half("A", column(&|s| s.a[0])));
    }
    if channels.coloured {
        for (l, name) in ["AR", "AG", "AB"].iter().enumerate() {
            chans.push(Channel::float(*name, column(&|s| s.a[l + 1])));
        }
    }
    for (ch, name) in ["R", "G", "B"].iter().enumerate() {
        chans.push(Channel::float(*name, column(&|s| s.c[ch])));
    }
    if channels.extra {
        chans.push(Channel::float("N", column(&|s| s.c[3])));
        chans.push(Channel::uint("id", all.iter().map(|s| s.id).collect()));
    }
    DeepImage::new(window, &counts, chans).expect("generated values are valid")
}

/// An image over `window` of long pixels (up to `most` samples) for the reductions, from
/// `seed`: empty, sorted points, sorted points with runs at equal depths, unsorted points,
/// and, when `volumes`, layered volumes among points and overlapping volumes. Gaps between
/// depths are multiples of 1/64 below 1, so near-coincident runs of every length occur;
/// alphas are mostly below 0.1 with some opaque and some 0, so long pixels stay
/// translucent deep in.
pub(crate) fn dense(
    seed: u64,
    window: Window,
    channels: Channels,
    volumes: bool,
    most: usize,
) -> DeepImage {
    let mut next = uniform(seed);
    let mut value = uniform(seed ^ 0x5eed_0fda_7a00);
    let mut pixels: Vec<Vec<S>> = Vec::new();
    for _ in 0..window.width() * window.height() {
        let kind = (next() * 6.0) as u32;
        let n = 2 + (next() * (most - 1) as f32) as usize;
        let mut sample = |z: f32, zb: f32| {
            let pick = value();
            let a = if pick < 0.03 {
                1.0
            } else if pick < 0.1 {
                0.0
            } else {
                value() * 0.1
            };
            let lanes = [a, a * value(), a * value(), (a + value() * 0.1).min(1.0)];
            S {
                z,
                zb,
                a: lanes,
                c: [
                    lanes[1] * value(),
                    lanes[2] * value(),
                    lanes[3],
                    value() - 0.5,
                ],
                id: (value() * 7.0) as u32,
            }
        };
        let mut px: Vec<S> = Vec::new();
        let mut z = 1.0f32;
        match kind {
            0 => {}
            1 | 2 => {
                for _ in 0..n {
                    px.push(sample(z, z));
                    z += (1.0 + (next() * 63.0).floor()) / 64.0;
                }
            }
            3 => {
                for _ in 0..n {
                    px.push(sample(z, z));
                    if next() < 0.7 {
                        z += (next() * 64.0).floor() / 64.0;
                    }
                }
            }
            4 if volumes => {
                for _ in 0..n {
                    let len = if next() < 0.5 { 0.0 } else { 0.25 + next() };
                    px.push(sample(z, z + len));
                    z += len + (1.0 + (next() * 63.0).floor()) / 64.0;
                }
                if next() < 0.3 {
                    let at = (next() * n as f32) as usize;
                    let (f, b) = (px[at].z, px[at].zb);
                    px.push(sample(f, b + 2.0));
                }
            }
            _ => {
                for _ in 0..n {
                    let z = 1.0 + (next() * 256.0).floor() / 64.0;
                    px.push(sample(z, z));
                }
            }
        }
        pixels.push(px);
    }
    build(window, channels, &pixels)
}

/// An image over `window` of pixels crowded with overlapping volumes, from `seed`: up to 40
/// samples a pixel, mostly volumes, with opaque (in every lane or one), nearly opaque, tiny,
/// clear and emitting alpha-0 samples, thin volumes, points inside and at the ends of
/// volumes, ends that coincide, signed zeros, far back depths, stored unsorted or sorted by
/// value. Depths mix a coarse grid (so breakpoints and inputs coincide) with arbitrary
/// floats. With `coloured`, `AR, AG, AB` replace `A`; a fourth colour `N` is carried either
/// way.
pub(crate) fn crowded(seed: u64, window: Window, coloured: bool) -> DeepImage {
    let mut next = uniform(seed);
    let mut samples: Vec<S> = Vec::new();
    let mut counts = Vec::new();
    for _ in 0..window.width() * window.height() {
        let n = match (next() * 8.0) as u32 {
            0 => 0,
            1 => 1,
            2 => 2 + (next() * 4.0) as usize,
            _ => 2 + (next() * 38.0) as usize,
        };
        let grid = next() < 0.5;
        let start = samples.len();
        for _ in 0..n {
            let depth = |n: &mut dyn FnMut() -> f32| {
                if grid {
                    (n() * 40.0).floor() * 0.25 - 2.0
                } else {
                    n() * 12.0 - 2.0
                }
            };
            let z = match (next() * 50.0) as u32 {
                0 => -0.0,
                1 => 0.0,
                _ => depth(&mut next),
            };
            let zb = match (next() * 40.0) as u32 {
                0..=3 => z,
                4 => z + 1e7,
                _ if grid => z + 0.25 * (1.0 + (next() * 16.0).floor()),
                5 | 6 => z + next() * 1e-3 + 1e-4,
                _ => z + next() * 6.0 + 1e-3,
            };
            let pick = next();
            let a = if pick < 0.05 {
                1.0
            } else if pick < 0.1 {
                0.0
            } else if pick < 0.13 {
                1.0 - f32::EPSILON / 2.0
            } else if pick < 0.16 {
                1e-30
            } else {
                next() * 0.6
            };
            let mut lanes = [a, a * next(), a * next(), (a + next() * 0.3).min(1.0)];
            if next() < 0.05 {
                lanes[1 + (next() * 3.0) as usize] = 1.0;
            }
            samples.push(S {
                z,
                zb,
                a: lanes,
                c: [
                    lanes[1] * next(),
                    lanes[2] * next(),
                    lanes[3] * next(),
                    next() - 0.5,
                ],
                id: 0,
            });
        }
        if next() < 0.5 {
            // By value, stably: -0 may stay behind +0.
            samples[start..].sort_by(|p, q| p.z.partial_cmp(&q.z).expect("no NaN"));
        }
        counts.push(n as u32);
    }
    let column = |f: &dyn Fn(&S) -> f32| samples.iter().map(f).collect::<Vec<f32>>();
    let mut chans = vec![
        Channel::float("Z", column(&|s| s.z)),
        Channel::float("ZBack", column(&|s| s.zb)),
    ];
    if coloured {
        for (l, name) in ["AR", "AG", "AB"].iter().enumerate() {
            chans.push(Channel::float(*name, column(&|s| s.a[l + 1])));
        }
    } else {
        chans.push(Channel::float("A", column(&|s| s.a[0])));
    }
    for (ch, name) in ["R", "G", "B", "N"].iter().enumerate() {
        chans.push(Channel::float(*name, column(&|s| s.c[ch])));
    }
    DeepImage::new(window, &counts, chans).expect("generated values are valid")
}

/// The generated inputs every reduction's fast path is held to its general rule on, from
/// `seed`: [`varied`] pixels of every kind (points; volumes; coloured alpha) over a 24×18
/// window, then [`dense`] long pixels (up to 300 samples, so cuts land deep inside and runs
/// are long) over 16×12, each with what it is.
pub(crate) fn reduction_inputs(seed: u64) -> Vec<(DeepImage, &'static str)> {
    let kinds = [
        (Channels::RGBA, false),
        (Channels::VOLUMES, true),
        (Channels::COLOURED, true),
    ];
    let (w, long) = (Window::new(0, 0, 23, 17), Window::new(0, 0, 15, 11));
    let mut all = Vec::new();
    for (k, &(ch, volumes)) in kinds.iter().enumerate() {
        all.push((varied(seed + k as u64, w, ch, volumes), "generated"));
    }
    for (k, &(ch, volumes)) in kinds.iter().enumerate() {
        all.push((dense(seed + 3 + k as u64, long, ch, volumes, 300), "dense"));
    }
    all
}

/// Options for every model and both kinds of coincidence policy, one thread: the settings
/// each fast path is held to the engine under.
pub(crate) fn every_policy() -> Vec<Options> {
    let mut all = Vec::new();
    for model in [Model::Exponential, Model::Linear] {
        for coincidence in [Coincidence::Symmetric, Coincidence::Ordered] {
            all.push(Options {
                model,
                coincidence,
                threads: 1,
                ..Options::default()
            });
        }
    }
    all
}

/// The shared real files the fast paths are also held to the engine on: the LowRes set
/// (Balls, Leaves, Trunks) and OpenEXR's deep-ID images, read from `$DEEPCUT_DATA` or
/// `../shared/data`. `None`, after saying so, when the data is absent.
pub(crate) fn real_files() -> Option<(Vec<DeepImage>, Vec<DeepImage>)> {
    let dir = std::env::var_os("DEEPCUT_DATA")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data")
        });
    if !dir.is_dir() {
        println!(
            "test data not found at {} (set DEEPCUT_DATA): skipped",
            dir.display()
        );
        return None;
    }
    let read = |path: &str| {
        crate::exr::read_deep(dir.join(path), crate::exr::PartSelector::FirstDeep)
            .unwrap_or_else(|e| panic!("{path}: {e}"))
    };
    let lowres = ["Balls", "Leaves", "Trunks"]
        .iter()
        .map(|n| read(&format!("openexr-images/v2/LowResLeftView/{n}.exr")))
        .collect();
    let ids = ["11", "42", "64", "multivariate", "objectid"]
        .iter()
        .map(|n| read(&format!("openexr-test-images/{n}.deep.exr")))
        .collect();
    Some((lowres, ids))
}

/// Panics, naming `what`, unless two results of an approximating operation are the same bit
/// for bit: offsets, every channel's name, type and values, and the report.
pub(crate) fn assert_same_reduction(
    got: &(DeepImage, crate::Reduction),
    want: &(DeepImage, crate::Reduction),
    what: &str,
) {
    let ((a, ra), (b, rb)) = (got, want);
    assert_eq!(
        (ra.samples_in, ra.samples_out, ra.max_error.to_bits()),
        (rb.samples_in, rb.samples_out, rb.max_error.to_bits()),
        "{what}: reports {ra:?} and {rb:?}"
    );
    assert_eq!(a.window(), b.window(), "{what}: window");
    assert_eq!(a.offsets(), b.offsets(), "{what}: offsets");
    assert_eq!(a.channels().len(), b.channels().len(), "{what}: channels");
    for (f, e) in a.channels().iter().zip(b.channels()) {
        assert_eq!((&f.name, f.sample_type), (&e.name, e.sample_type), "{what}");
        let differ = match (&f.data, &e.data) {
            (ChannelData::Float(f), ChannelData::Float(e)) => f
                .iter()
                .zip(e)
                .position(|(x, y)| x.to_bits() != y.to_bits()),
            (ChannelData::Uint(f), ChannelData::Uint(e)) => {
                f.iter().zip(e).position(|(x, y)| x != y)
            }
            _ => Some(0),
        };
        assert_eq!(
            differ, None,
            "{what}: channel {}, first sample that differs",
            f.name
        );
    }
}

/// How many non-empty pixels of `img` are layered, and how many are not.
pub(crate) fn layered_shares(img: &DeepImage) -> (usize, usize) {
    let busy = img.counts().enumerate().filter(|(_, n)| *n > 0);
    let (mut layered, mut not) = (0, 0);
    for (p, _) in busy {
        if img.layered().at(p) {
            layered += 1;
        } else {
            not += 1;
        }
    }
    (layered, not)
}
