//! The cores a process may run on and its worker threads: `--threads`' check, and the warning
//! `ldem run` and `ldem bench` print (process 0, of its machine) when the threads would take
//! turns on fewer cores than they are, or when a run under `mpirun` asked for every core but
//! leaves some of those it may use idle. A core here is a logical CPU (a hardware thread).
//! Open MPI binds each process to one core when it starts two or fewer, to a socket otherwise,
//! so `mpirun -n 1 ldem run --threads 2` runs both threads on one core unless started with
//! `--bind-to none` or `--map-by ppr:1:node:pe=2` (docs/user-guide.md, "Several processes").

/// Most worker threads per core `--threads` accepts.
pub const THREADS_PER_CORE: usize = 4;

/// The cores this process may run on: its CPU affinity (and CPU quota) where the system has one.
pub fn allowed_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |c| c.get())
}

/// The cores the run may use on this machine: those the process's parent may run on — `mpirun`
/// or its daemon, a scheduler's step, or the shell, whose affinity a launcher's binding leaves
/// whole and a batch job's cpuset limits to the job's share — else the machine's online cores.
pub fn run_cores() -> usize {
    crate::sys::parent_cores()
        .or_else(crate::sys::online_cores)
        .unwrap_or_else(allowed_cores)
}

/// Checks `--threads N`: 0 (all the cores the process may run on) or at most
/// [`THREADS_PER_CORE`] per such core, so that a typo cannot spawn a hundred thousand threads.
pub fn check_threads(n: usize) -> anyhow::Result<usize> {
    let cores = allowed_cores();
    let most = THREADS_PER_CORE * cores;
    if n > most {
        anyhow::bail!(
            "--threads {n}: at most {most} for this process ({THREADS_PER_CORE} per core, \
             {cores} cores it may run on); 0 uses every one"
        );
    }
    Ok(n)
}

/// The cores of a process and of its run on its machine: what [`binding_warning`] weighs.
#[derive(Clone, Copy, Debug)]
pub struct Cores {
    /// The cores the process may run on.
    pub allowed: usize,
    /// The cores the run may use on its machine ([`run_cores`]).
    pub machine: usize,
    /// The processes of the run on that machine (1 on one process).
    pub sharing: usize,
}

impl Cores {
    /// This process's, `sharing` processes of the run sharing its machine.
    pub fn of_this_process(sharing: usize) -> Cores {
        Cores {
            allowed: allowed_cores(),
            machine: run_cores(),
            sharing,
        }
    }

    /// The threads of each process that share the machine's cores evenly (0: fewer cores than
    /// processes).
    fn share(&self) -> usize {
        self.machine / self.sharing.max(1)
    }
}

/// How to give each of the `c.sharing` processes of a machine its share of the cores under
/// Open MPI.
fn launch_advice(c: Cores) -> String {
    let (p, t) = (c.sharing, c.share().max(1));
    format!(
        "Open MPI binds each process to a core when it starts two or fewer, to a socket \
         otherwise: start mpirun with --map-by ppr:{p}:node:pe={t} and --threads {t}, or with \
         --bind-to none and --threads {t}"
    )
}

/// The warning for `threads` worker threads (0: one per allowed core) of a process with the
/// cores `c`, started by an MPI launcher when `launched`; `None` when nothing is amiss. Three
/// cases: more threads than the process may run on (they take turns, a step as slow as on
/// the allowed cores alone); under a launcher, more threads in all on the machine, as many a
/// process as this one's, than the run may use there (Open MPI binds to a socket from three
/// processes on, so that `--threads 0` gives each process every core of its socket); and,
/// under a launcher, every core asked for while the processes on the machine may run on
/// fewer than the run may use (the launcher bound them; the rest stay idle).
pub fn binding_warning(threads: usize, c: Cores, launched: bool) -> Option<String> {
    let bound = c.allowed < c.machine;
    let each = if threads == 0 { c.allowed } else { threads };
    if threads > c.allowed {
        let why = match (bound, launched) {
            (false, _) => String::new(),
            (true, true) => format!(
                " of the {} the run may use here (its CPU affinity, set by mpirun's binding; \
                 {})",
                c.machine,
                launch_advice(c)
            ),
            (true, false) => format!(
                " of the {} the run may use here (its CPU affinity or quota: taskset, a \
                 container or a batch scheduler)",
                c.machine
            ),
        };
        return Some(format!(
            "--threads {threads}: this process may run on {} core(s){why}, so its threads \
             take turns and a step takes as long as on {} thread(s)",
            c.allowed, c.allowed
        ));
    }
    if launched && c.sharing * each > c.machine {
        let advice = match c.share() {
            0 => format!(
                "more processes than cores: start at most {} a machine",
                c.machine
            ),
            share => format!("give each process --threads {share}, its share"),
        };
        return Some(format!(
            "{} processes of the run on this machine with {each} thread(s) each: {} threads \
             on the {} cores the run may use here take turns ({advice})",
            c.sharing,
            c.sharing * each,
            c.machine
        ));
    }
    if launched && threads == 0 && bound && c.sharing * c.allowed < c.machine {
        return Some(format!(
            "--threads 0 gives this process {} thread(s): it may run on {} of the {} cores the \
             run may use here, and the run has {} process(es) on the machine, so {} core(s) \
             stay idle ({})",
            c.allowed,
            c.allowed,
            c.machine,
            c.sharing,
            c.machine - c.sharing * c.allowed,
            launch_advice(c)
        ));
    }
    None
}

/// Prints [`binding_warning`] of this process's `threads` on standard error, if any.
pub fn warn_of_binding(threads: usize, processes: &crate::processes::Processes) {
    let cores = Cores::of_this_process(processes.on_this_machine);
    let launched = crate::processes::launched_processes().is_some();
    if let Some(w) = binding_warning(threads, cores, launched) {
        eprintln!("warning: {w}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const fn cores(allowed: usize, machine: usize, sharing: usize) -> Cores {
        Cores {
            allowed,
            machine,
            sharing,
        }
    }

    /// The warning of `threads` on `c` (`launched` as [`binding_warning`]), which must be given
    /// and hold every one of `says`.
    fn warning(threads: usize, c: Cores, launched: bool, says: &[&str]) -> String {
        let w = binding_warning(threads, c, launched).expect("a warning");
        for s in says {
            assert!(w.contains(s), "lacks `{s}`: {w}");
        }
        w
    }

    #[test]
    fn threads_that_would_take_turns_on_a_bound_core_are_named_with_the_way_out() {
        // `mpirun -n 1 ldem run --threads 2` on this 2-core machine: Open MPI binds to core 0
        let says = [
            "--threads 2: this process may run on 1 core(s)",
            "of the 2 the run may use",
            "pe=2 and --threads 2",
        ];
        warning(2, cores(1, 2, 1), true, &says);
        // the same under taskset: the affinity named, not Open MPI
        let w = warning(2, cores(1, 2, 1), false, &["taskset"]);
        assert!(!w.contains("Open MPI"), "{w}");
        // on a machine whose cores are all allowed the threads still take turns, no binding
        let w = warning(8, cores(4, 4, 1), false, &["take turns"]);
        assert!(!w.contains("--bind-to none"), "{w}");
    }

    #[test]
    fn every_core_asked_for_and_cores_left_idle_by_a_binding_are_named() {
        // `mpirun -n 1 ldem run` (threads 0) bound to 1 of 2 cores: one stays idle
        warning(
            0,
            cores(1, 2, 1),
            true,
            &["1 core(s) stay idle", "ppr:1:node:pe=2"],
        );
        // two processes bound to a core each use the machine: nothing to say
        assert_eq!(binding_warning(0, cores(1, 2, 2), true), None);
        // as many threads as allowed cores, or fewer, asked for by number: the user's choice
        assert_eq!(binding_warning(1, cores(1, 2, 1), true), None);
        assert_eq!(binding_warning(1, cores(2, 2, 1), false), None);
        // one process restricted by taskset or a scheduler's cpuset: its share, not a binding
        assert_eq!(binding_warning(0, cores(4, 64, 1), false), None);
    }

    #[test]
    fn processes_whose_threads_outnumber_the_machines_cores_are_told_their_share() {
        // 4 processes on a 2-socket machine of 32 cores, bound to a socket each (Open MPI
        // from 3 processes on), --threads 0: 16 threads each, 64 on 32 cores
        let says = ["64 threads on the 32 cores", "--threads 8, its share"];
        warning(0, cores(16, 32, 4), true, &says);
        // the same asked for by number, and its right share: nothing to say
        assert!(binding_warning(16, cores(16, 32, 4), true).is_some());
        assert_eq!(binding_warning(8, cores(16, 32, 4), true), None);
        // `mpirun --oversubscribe -n 3 … --threads 1` on 2 cores (no binding when
        // oversubscribed): they take turns
        warning(
            1,
            cores(2, 2, 3),
            true,
            &["3 threads on the 2 cores", "at most 2"],
        );
    }
}
