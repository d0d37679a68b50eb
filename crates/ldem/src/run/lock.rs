//! The lock of a run folder (`RUN_DIR/.ldem.lock`, docs/files.md): one process at a time owns
//! a folder — the run that writes it, the report or the AE analysis that finishes it — so that
//! two of them never interleave their rows. The lock is the operating system's (`flock`
//! through `File::try_lock`), held as long as the file is open and let go when the process
//! ends, however it ends; the file names its owner (pid, host, command), for the message of a
//! process refused and for the one that takes over a lock whose owner was killed. No equation.

use crate::error::RunError;
use crate::run::output::io_error;
use ldem_format::files::LOCK_FILE;
use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// The lock of one run folder, held until it is dropped (which removes its file).
#[derive(Debug)]
pub struct FolderLock {
    file: File,
    path: PathBuf,
    /// The folder, when this lock created it (removed again if left empty).
    created: Option<PathBuf>,
    /// The owner named by a lock file whose process had ended without removing it (killed, or
    /// its machine stopped), which this lock took over; none for a free folder.
    pub taken_over: Option<String>,
}

impl FolderLock {
    /// Takes the lock of the folder `dir` (created if absent) for `command` (`ldem run`, say),
    /// or refuses, naming the process that holds it. A lock file left by a process that ended
    /// without removing it is taken over ([`FolderLock::taken_over`]).
    pub fn take(dir: &Path, command: &str) -> Result<FolderLock, RunError> {
        if dir.exists() && !dir.is_dir() {
            let what = "it is a file, not a folder: give a folder for the run";
            return Err(io_error(dir, std::io::Error::other(what)));
        }
        let created = (!dir.exists()).then(|| dir.to_path_buf());
        std::fs::create_dir_all(dir).map_err(|e| io_error(dir, e))?;
        let path = dir.join(LOCK_FILE);
        loop {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| io_error(&path, e))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    // an owner that has just taken the lock writes its name a moment later
                    let mut owner = owner_of(&mut file);
                    for _ in 0..40 {
                        if !owner.is_empty() {
                            break;
                        }
                        std::thread::sleep(std::time::Duration::from_millis(25));
                        owner = owner_of(&mut file);
                    }
                    return Err(in_use(dir, &path, &owner));
                }
                Err(std::fs::TryLockError::Error(e)) => return Err(io_error(&path, e)),
            }
            // the owner before removes the file as it lets go: a lock on the file it removed
            // locks nothing, so try again on the one now at the path
            if !is_at(&file, &path) {
                continue;
            }
            let before = owner_of(&mut file);
            write_owner(&mut file, command).map_err(|e| io_error(&path, e))?;
            let taken_over = (!before.is_empty()).then_some(before);
            return Ok(FolderLock {
                file,
                path,
                created,
                taken_over,
            });
        }
    }

    /// The message that says which lock was taken over, if one was.
    pub fn taken_over_message(&self) -> Option<String> {
        self.taken_over.as_ref().map(|owner| {
            format!(
                "{}: took over the lock of {owner}, which ended without letting it go",
                self.path.display()
            )
        })
    }
}

impl Drop for FolderLock {
    /// Removes the file, then lets the lock go as the file closes; a folder the lock created
    /// and nothing was written into (a deck refused) is removed too.
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
        if let Some(dir) = &self.created {
            let _ = std::fs::remove_dir(dir); // only if empty
        }
    }
}

/// The refusal of a folder whose lock another process holds.
fn in_use(dir: &Path, path: &Path, owner: &str) -> RunError {
    let owner = if owner.is_empty() {
        "another process"
    } else {
        owner
    };
    let what = format!(
        "the run folder is in use by {owner} (its lock {}); wait for it to end, or give \
         another folder",
        path.display()
    );
    io_error(dir, std::io::Error::other(what))
}

/// Whether `file` is the file at `path` now (the same device and inode).
fn is_at(file: &File, path: &Path) -> bool {
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// The owner a lock file names (empty when it names none), read from its start.
fn owner_of(file: &mut File) -> String {
    let mut text = String::new();
    let read = file.rewind().and_then(|_| file.read_to_string(&mut text));
    if read.is_err() {
        return String::new();
    }
    text.trim().to_string()
}

/// Writes this process as the lock's owner: `pid N on host H (COMMAND)`.
fn write_owner(file: &mut File, command: &str) -> std::io::Result<()> {
    file.set_len(0)?;
    file.rewind()?;
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "an unnamed host".into());
    writeln!(
        file,
        "pid {} on host {} ({command})",
        std::process::id(),
        host.trim()
    )
}
