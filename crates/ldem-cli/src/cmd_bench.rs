//! `ldem bench`: times the solver's step on a box lattice with the full damage law and prints
//! bar updates per second, the bytes a step moves per bar and the peak memory; with
//! `--reference`, also times the plain reference step (`ldem::run_reference`: a bar loop into
//! a force buffer, then a node loop that gathers it) on the same lattice and prints both side by
//! side with their ratio.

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
    /// Also time the plain reference step (a bar loop into a force buffer, then a node loop
    /// that gathers it) on the same lattice, steps and threads, and print the ratio.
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

/// Runs `ldem bench`.
pub fn run(args: BenchArgs) -> Result<()> {
    let modules = parse_modules(&args.modules)?;
    if args.steps == 0 {
        bail!("--steps must be at least 1");
    }
    // `mpirun -n N ldem bench` (the `mpi` feature): every rank steps its part; rank 0 prints
    let processes = crate::processes::Processes::start()?;
    let threads = crate::cores::check_threads(args.threads)?;
    if processes.is_root() {
        crate::cores::warn_of_binding(threads, &processes);
    }
    let r = ldem::run_bench(modules, args.steps, threads, processes.ranks.clone())?;
    if !processes.is_root() {
        return Ok(());
    }
    let reference = if args.reference {
        Some(ldem::run_reference(modules, args.steps, r.threads)?)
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
            "ldem      nodes {} bars {} steps {} processes {} threads {}: {:.3} s, {:.3e} bar updates/s, {:.0} bytes/bar/step ({:.1} GB/s), peak memory {:.1} MB ({:.0} bytes/bar), resident after the steps {:.1} MB, {} events, {} + {} bytes sent per step (across the cut + all-gather)",
            r.nodes,
            r.bars,
            r.steps,
            r.processes,
            r.threads,
            r.wall_seconds,
            r.bar_updates_per_second,
            r.bytes_per_bar,
            r.traffic_gb_per_s,
            r.peak_memory_bytes as f64 / 1e6,
            r.peak_memory_per_bar,
            r.resident_memory_bytes as f64 / 1e6,
            r.events,
            r.bytes_across_cut_per_step,
            r.bytes_gathered_per_step
        );
        if r.processes > 1 {
            let each: Vec<String> = (r.memory_per_process.iter())
                .map(|m| format!("{:.1}/{:.1}", m[0] as f64 / 1e6, m[1] as f64 / 1e6))
                .collect();
            println!(
                "memory of each process, peak/resident after the steps, MB: {}",
                each.join(", ")
            );
        }
        if let Some(rf) = &reference {
            println!(
                "reference nodes {} bars {} steps {} threads {}: {:.3} s, {:.3e} bar updates/s",
                r.nodes, r.bars, rf.steps, rf.threads, rf.wall_seconds, rf.bar_updates_per_second
            );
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
