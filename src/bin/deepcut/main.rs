//! The `deepcut` command: thin over the library. `deepcut demo` renders the built-in scene
//! as deep passes, merges them, cuts them out by each other and by a holdout, checks the ADD
//! identity and reports timings and errors.

mod scene;

use deepcut::{cutout, merge, merge_flat, FlatImage, Options, Part};
use std::process::ExitCode;
use std::time::Instant;

const USAGE: &str = "usage: deepcut demo [--size N] [--threads N]";

struct Args {
    size: u32,
    threads: usize,
}

fn parse(mut it: impl Iterator<Item = String>) -> Result<Args, String> {
    let mut args = Args {
        size: 512,
        threads: 0,
    };
    match it.next().as_deref() {
        Some("demo") => {}
        Some("--help" | "-h") | None => return Err(USAGE.into()),
        Some(other) => return Err(format!("unknown command {other}\n{USAGE}")),
    }
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or_else(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--size" => args.size = value()?.parse().map_err(|e| format!("--size: {e}"))?,
            "--threads" => {
                args.threads = value()?.parse().map_err(|e| format!("--threads: {e}"))?
            }
            _ => return Err(format!("unknown option {flag}\n{USAGE}")),
        }
    }
    if args.size == 0 || args.size > 8192 {
        return Err("--size must be between 1 and 8192".into());
    }
    Ok(args)
}

/// Largest absolute difference over colour and alpha channels (Z excluded).
fn gap(sum: &[f32], reference: &FlatImage) -> f32 {
    let n = reference.channel_names().len();
    sum.iter()
        .zip(reference.data())
        .enumerate()
        .filter(|(i, _)| i % n != n - 1)
        .map(|(_, (a, b))| (a - b).abs())
        .fold(0.0, f32::max)
}

fn demo(args: &Args) -> deepcut::Result<()> {
    let options = Options {
        threads: args.threads,
        ..Options::default()
    };
    let t = Instant::now();
    let passes = scene::render(args.size)?;
    println!(
        "rendered {} passes at {}x{} in {:.1} ms",
        passes.len(),
        args.size,
        args.size,
        ms(t)
    );
    for (name, img, holdout) in &passes {
        println!(
            "  {name:<10} {:>9} samples{}",
            img.total_samples(),
            if *holdout { "  (holdout)" } else { "" }
        );
    }
    let elements: Vec<_> = passes.iter().filter(|p| !p.2).map(|p| &p.1).collect();
    let holdouts: Vec<_> = passes.iter().filter(|p| p.2).map(|p| &p.1).collect();

    let t = Instant::now();
    let deep = merge(&elements, &options)?;
    println!(
        "merge (deep)          {:>8.2} ms  {} samples",
        ms(t),
        deep.total_samples()
    );
    let t = Instant::now();
    let flat = merge_flat(&elements, &options)?;
    println!("merge (flat)          {:>8.2} ms", ms(t));

    // Cut every element by the other elements: the cutouts ADD up to the merge.
    let t = Instant::now();
    let mut sum = vec![0.0f32; flat.data().len()];
    for (i, e) in elements.iter().enumerate() {
        let others: Vec<_> = elements
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, o)| *o)
            .collect();
        let c = cutout(e, &others, &options)?;
        sum.iter_mut().zip(c.data()).for_each(|(s, v)| *s += v);
    }
    println!("cutouts of each by the rest {:>8.2} ms", ms(t));
    println!(
        "ADD identity: max |sum of cutouts - merge| = {:.3e}",
        gap(&sum, &flat)
    );

    // The whole scene with the holdout object cut out of it.
    let t = Instant::now();
    let mut inputs: Vec<_> = elements.iter().map(|e| (*e, Part::Element)).collect();
    inputs.extend(holdouts.iter().map(|h| (*h, Part::Holdout)));
    let held = deepcut::ops::composite_flat(&inputs, &options)?;
    let a = held.channel_index("A").expect("alpha");
    let coverage: f64 = held
        .data()
        .chunks(held.channel_names().len())
        .map(|p| f64::from(p[a]))
        .sum();
    println!(
        "scene cut by the holdout {:>8.2} ms  mean alpha {:.4} (uncut {:.4})",
        ms(t),
        coverage / (args.size as f64).powi(2),
        flat.data()
            .chunks(flat.channel_names().len())
            .map(|p| f64::from(p[a]))
            .sum::<f64>()
            / (args.size as f64).powi(2)
    );
    Ok(())
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn main() -> ExitCode {
    let args = match parse(std::env::args().skip(1)) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("deepcut: {e}");
            return ExitCode::from(2);
        }
    };
    match demo(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("deepcut: {e}");
            ExitCode::FAILURE
        }
    }
}
