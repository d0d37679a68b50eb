//! Ctrl-C, SIGTERM (kill, batch schedulers) and SIGHUP in `ldem run`. While the model is built
//! and run, they set a flag that stops the run cleanly at its next step (the folder kept and
//! resumable, exit 130). Once the run's files are whole and its AE analysis and report are
//! being made, they end the process at once with exit 130: `summary.json` lists in
//! `unfinished` what was not made, and `ldem ae analyze` / `ldem report` make it.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// The signals' handler of one `ldem run`.
pub struct Interrupt {
    /// Set by a signal while the run steps.
    pub flag: Arc<AtomicBool>,
    /// The run folder, once the run is over and its analysis and report are being made.
    finishing: Arc<Mutex<Option<PathBuf>>>,
}

impl Interrupt {
    /// Installs the handler (before the model is built, so that a signal then exits with 130
    /// too). A second signal while the folder is being closed is taken by the same handler.
    pub fn install() -> Interrupt {
        let flag = Arc::new(AtomicBool::new(false));
        let finishing: Arc<Mutex<Option<PathBuf>>> = Arc::new(Mutex::new(None));
        let (f, dir) = (flag.clone(), finishing.clone());
        let _ = ctrlc::set_handler(move || {
            let dir = dir.lock().unwrap_or_else(|e| e.into_inner()).clone();
            match dir {
                Some(d) => end_while_finishing(&d),
                None => f.store(true, Ordering::Relaxed),
            }
        });
        Interrupt { flag, finishing }
    }

    /// From now on a signal ends the process at once: the run's files in `out` are whole, and
    /// its `summary.json` lists what is still to be made.
    pub fn finishing(&self, out: &Path) {
        *self.finishing.lock().unwrap_or_else(|e| e.into_inner()) = Some(out.to_path_buf());
    }

    /// Whether a signal came while the run stepped.
    pub fn came(&self) -> bool {
        self.flag.load(Ordering::Relaxed)
    }
}

/// Ends the process with 130 after a signal during the AE analysis or the report of `dir`,
/// letting go of the folder's lock (its file removed: the process did not die unknown).
fn end_while_finishing(dir: &Path) -> ! {
    let _ = std::fs::remove_file(dir.join(ldem::LOCK_FILE));
    eprintln!(
        "\ninterrupted while the AE analysis and the report were made: the run's files are \
         whole; summary.json lists in `unfinished` what was not made (`ldem ae analyze {0}`, \
         `ldem report {0}` make it)",
        dir.display()
    );
    std::process::exit(130)
}
