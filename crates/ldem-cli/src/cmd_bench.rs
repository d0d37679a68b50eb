//! `ldem bench`: times the solver's step on a box lattice with the full damage law and prints
//! bar updates per second, the bytes a step moves per bar and the peak memory; with
//! `--reference`, also builds and runs the plain C reference step
//! (`../shared/bench/run-reference` beside the workspace) on the same lattice and prints both
//! side by side with their ratio.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Arguments of `ldem bench`.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Modules NXxNYxNZ of the box (the notched beam's lattice by default).
    #[arg(long, default_value = "168x20x20")]
    pub modules: String,
    /// Steps timed.
    #[arg(long, default_value_t = 200)]
    pub steps: u64,
    /// Worker threads (0 = all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Also build and run the plain C reference step (`../shared/bench/run-reference` next to
    /// the workspace) with the same lattice, steps and threads, and print the ratio.
    #[arg(long)]
    pub reference: bool,
}

/// Parses `NXxNYxNZ`.
pub fn parse_modules(s: &str) -> Result<[usize; 3]> {
    let parts: Vec<&str> = s.split(['x', 'X']).collect();
    let nums: Vec<usize> = parts.iter().filter_map(|p| p.trim().parse().ok()).collect();
    if parts.len() != 3 || nums.len() != 3 || nums.contains(&0) {
        bail!("--modules {s}: expected three positive counts like 168x20x20");
    }
    Ok([nums[0], nums[1], nums[2]])
}

/// Where `../shared/bench/run-reference` is: next to the workspace that holds this binary
/// (`target/<profile>/ldem`), else next to the workspace this crate was built from.
fn reference_script() -> Result<PathBuf> {
    let rel = Path::new("../shared/bench/run-reference");
    let mut roots = Vec::new();
    if let Ok(exe) = std::env::current_exe() {
        // target/<profile>/ldem → workspace root
        if let Some(root) = exe.parent().and_then(Path::parent).and_then(Path::parent) {
            roots.push(root.to_path_buf());
        }
    }
    roots.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."));
    for root in &roots {
        let p = root.join(rel);
        if p.is_file() {
            return Ok(p);
        }
    }
    bail!(
        "--reference: the reference runner ../shared/bench/run-reference was not found next to the workspace (looked in {})",
        roots
            .iter()
            .map(|r| r.join(rel).display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// What the reference printed.
#[derive(Debug, serde::Serialize)]
struct Reference {
    bar_updates_per_second: f64,
    output: String,
}

/// Runs the reference step and reads its bar updates per second.
fn run_reference(modules: [usize; 3], steps: u64, threads: usize) -> Result<Reference> {
    let script = reference_script()?;
    let out = Command::new("bash")
        .arg(&script)
        .args([
            modules[0].to_string(),
            modules[1].to_string(),
            modules[2].to_string(),
            steps.to_string(),
            threads.to_string(),
        ])
        .output()
        .with_context(|| format!("--reference: could not run {}", script.display()))?;
    let text = String::from_utf8_lossy(&out.stdout).trim().to_string();
    if !out.status.success() {
        bail!(
            "--reference: {} failed ({}): {}",
            script.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    // "... time 1.4 s: 6.8e+07 bar-updates/s, ..."
    let rate = text
        .split_whitespace()
        .collect::<Vec<_>>()
        .windows(2)
        .find(|w| w[1].starts_with("bar-updates/s"))
        .and_then(|w| w[0].parse::<f64>().ok())
        .with_context(|| format!("--reference: no \"bar-updates/s\" in its output: {text}"))?;
    Ok(Reference {
        bar_updates_per_second: rate,
        output: text,
    })
}

/// Runs `ldem bench`.
pub fn run(args: BenchArgs) -> Result<()> {
    let modules = parse_modules(&args.modules)?;
    if args.steps == 0 {
        bail!("--steps must be at least 1");
    }
    // find the reference before the (long) benchmark, so that a missing one fails at once
    if args.reference {
        reference_script()?;
    }
    let r = ldem::bench::run_bench(modules, args.steps, args.threads)?;
    let reference = if args.reference {
        Some(run_reference(modules, args.steps, r.threads)?)
    } else {
        None
    };
    if args.json {
        let mut j = serde_json::to_value(&r)?;
        if let Some(rf) = &reference {
            j["reference"] = serde_json::to_value(rf)?;
            j["ratio_to_reference"] = (r.bar_updates_per_second / rf.bar_updates_per_second).into();
        }
        println!("{}", serde_json::to_string_pretty(&j)?);
    } else {
        println!(
            "ldem      nodes {} bars {} steps {} threads {}: {:.3} s, {:.3e} bar updates/s, {:.0} bytes/bar/step ({:.1} GB/s), peak memory {:.1} MB ({:.0} bytes/bar), {} events",
            r.nodes,
            r.bars,
            r.steps,
            r.threads,
            r.wall_seconds,
            r.bar_updates_per_second,
            r.bytes_per_bar,
            r.traffic_gb_per_s,
            r.peak_memory_bytes as f64 / 1e6,
            r.peak_memory_per_bar,
            r.events
        );
        if let Some(rf) = &reference {
            println!("reference {}", rf.output);
            println!(
                "ratio ldem / reference: {:.2} ({:.3e} vs {:.3e} bar updates/s, {} threads)",
                r.bar_updates_per_second / rf.bar_updates_per_second,
                r.bar_updates_per_second,
                rf.bar_updates_per_second,
                r.threads
            );
        }
    }
    Ok(())
}
