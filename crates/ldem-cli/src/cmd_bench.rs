//! `ldem bench`: times the solver's step on a box lattice with the full damage law and prints
//! bar updates per second, the bytes a step moves per bar and the peak memory.

use anyhow::{bail, Result};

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

/// Runs `ldem bench`.
pub fn run(args: BenchArgs) -> Result<()> {
    let modules = parse_modules(&args.modules)?;
    if args.steps == 0 {
        bail!("--steps must be at least 1");
    }
    let r = ldem::bench::run_bench(modules, args.steps, args.threads)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        println!(
            "nodes {} bars {} steps {} threads {}: {:.3} s, {:.3e} bar updates/s, {:.0} bytes/bar/step ({:.1} GB/s), peak memory {:.1} MB ({:.0} bytes/bar), {} events",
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
    }
    Ok(())
}
