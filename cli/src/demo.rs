//! `deepcut demo`: renders the built-in scene as deep passes, merges them, cuts each element
//! out by the others and the scene by the holdout, checks the ADD identity, and writes the
//! passes, results and PNG previews to a folder with a short report.

use crate::args::Failure;
use crate::output::outln;
use crate::preview::write_png;
use crate::scene;
use clap::{Args, ValueHint};
use deepcut::exr::{write_deep, write_flat, FlatType, WriteOptions};
use deepcut::{cutout, merge, merge_flat, DeepImage, FlatImage, Options, Part};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Largest absolute difference over colour and alpha channels (Z excluded).
fn gap(sum: &[f32], reference: &FlatImage) -> f32 {
    let n = reference.channel_names().len();
    let z = reference.channel_index("Z");
    sum.iter()
        .zip(reference.data())
        .enumerate()
        .filter(|(i, _)| Some(i % n) != z)
        .map(|(_, (a, b))| (a - b).abs())
        .fold(0.0, f32::max)
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Mean of channel `A` over the image.
fn mean_alpha(img: &FlatImage) -> f64 {
    let n = img.channel_names().len();
    let Some(a) = img.channel_index("A") else {
        return 0.0;
    };
    let px = img.data().len() / n.max(1);
    let sum: f64 = img.data().chunks(n).map(|p| f64::from(p[a])).sum();
    sum / px.max(1) as f64
}

/// Files written, for the report.
struct Written {
    dir: PathBuf,
    files: Vec<String>,
}

impl Written {
    fn path(&mut self, name: &str) -> PathBuf {
        self.files.push(name.to_string());
        self.dir.join(name)
    }

    /// Writes `img` without a `deepImageState`, as every file call does by default.
    fn deep(&mut self, name: &str, img: &DeepImage, threads: usize) -> Result<(), Failure> {
        let path = self.path(name);
        let options = WriteOptions {
            threads,
            ..WriteOptions::default()
        };
        write_deep(&path, img, &options).map_err(|e| at(&path, e))
    }

    fn flat(&mut self, name: &str, img: &FlatImage) -> Result<(), Failure> {
        let path = self.path(&format!("{name}.exr"));
        write_flat(&path, img, FlatType::Half).map_err(|e| at(&path, e))?;
        let png = self.path(&format!("{name}.png"));
        write_png(&png, img)
    }
}

fn at(path: &Path, e: deepcut::Error) -> Failure {
    Failure::Run(format!("{}: {e}", path.display()))
}

/// Renders the built-in scene (spheres, particles, a fog volume, a holdout) as deep passes,
/// merges them, cuts each out by the others and the scene by the holdout, checks the ADD
/// identity, and writes the passes, results and PNG previews.
#[derive(Args, Clone, Debug)]
pub struct Demo {
    /// Where to write
    #[arg(long, value_name = "DIR", default_value = "deepcut-demo", value_hint = ValueHint::DirPath)]
    pub out: PathBuf,
    /// Image size in pixels
    #[arg(long, value_name = "N", default_value_t = 512, value_parser = size)]
    pub size: u32,
    /// Worker threads, 0 = every core
    #[arg(long, value_name = "N", default_value_t = 0, value_parser = crate::groups::threads)]
    pub threads: usize,
}

fn size(value: &str) -> Result<u32, Box<dyn std::error::Error + Send + Sync>> {
    match value.parse::<u32>() {
        Ok(n) if (1..=8192).contains(&n) => Ok(n),
        Ok(_) => Err(Box::new(crate::args::Refused(
            "--size must be between 1 and 8192".into(),
        ))),
        Err(_) => Err(Box::new(crate::args::Expected("a size in pixels"))),
    }
}

pub fn demo(a: &Demo) -> Result<(), Failure> {
    let size = a.size;
    let dir = a.out.clone();
    std::fs::create_dir_all(&dir).map_err(|e| Failure::Run(format!("{}: {e}", dir.display())))?;
    let options = Options {
        threads: a.threads,
        ..Options::default()
    };
    let threads = options.threads;
    let mut out = Written {
        dir: dir.clone(),
        files: Vec::new(),
    };

    let t = Instant::now();
    let passes = scene::render(size)?;
    outln!(
        "rendered {} passes at {size}x{size} in {:.1} ms",
        passes.len(),
        ms(t)
    )?;
    for (name, img, holdout) in &passes {
        let volumes = if img.has_volumes() { "  (volumes)" } else { "" };
        let role = if *holdout { "  (holdout)" } else { "" };
        outln!(
            "  {name:<10} {:>9} samples{volumes}{role}",
            img.total_samples()
        )?;
    }
    let elements: Vec<_> = passes.iter().filter(|p| !p.2).collect();
    let holdouts: Vec<_> = passes.iter().filter(|p| p.2).map(|p| &p.1).collect();
    let element_images: Vec<&DeepImage> = elements.iter().map(|p| &p.1).collect();

    let t = Instant::now();
    let deep = merge(&element_images, &options)?;
    outln!(
        "merge (deep)                {:>9.2} ms  {} samples",
        ms(t),
        deep.total_samples()
    )?;
    let t = Instant::now();
    let flat = merge_flat(&element_images, &options)?;
    outln!("merge (flat)                {:>9.2} ms", ms(t))?;

    // Cut every element by the other elements: the cutouts ADD up to the merge.
    let t = Instant::now();
    let mut sum = vec![0.0f32; flat.data().len()];
    let mut cutouts = Vec::new();
    for (i, e) in element_images.iter().enumerate() {
        let others: Vec<&DeepImage> = element_images
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, o)| *o)
            .collect();
        let c = cutout(e, &others, &options)?;
        sum.iter_mut().zip(c.data()).for_each(|(s, v)| *s += v);
        cutouts.push((elements[i].0, c));
    }
    outln!("cutouts of each by the rest {:>9.2} ms", ms(t))?;
    let add_error = gap(&sum, &flat);

    // The whole scene with the holdout object cut out of it.
    let t = Instant::now();
    let mut inputs: Vec<_> = element_images.iter().map(|e| (*e, Part::Element)).collect();
    inputs.extend(holdouts.iter().map(|h| (*h, Part::Holdout)));
    let held = deepcut::ops::composite_flat(&inputs, &options)?;
    outln!(
        "scene cut by the holdout    {:>9.2} ms  mean alpha {:.4} (uncut {:.4})",
        ms(t),
        mean_alpha(&held),
        mean_alpha(&flat)
    )?;
    outln!("ADD identity: max |sum of cutouts - merge| = {add_error:.3e}")?;

    let t = Instant::now();
    for (name, img, _) in &passes {
        out.deep(&format!("{name}.exr"), img, threads)?;
    }
    out.deep("merge.exr", &deep, threads)?;
    out.flat("merge-flat", &flat)?;
    for (name, c) in &cutouts {
        out.flat(&format!("cutout-{name}"), c)?;
    }
    out.flat("scene-cut-by-holdout", &held)?;
    outln!(
        "wrote {} files to {} in {:.1} ms:",
        out.files.len(),
        dir.display(),
        ms(t)
    )?;
    for f in &out.files {
        outln!("  {f}")?;
    }
    Ok(())
}
