//! Scratch folders for the workspace's tests: a fresh, empty folder under the system's
//! temporary folder, with a name no other test (of this or another process) uses, removed with
//! everything in it when the [`Scratch`] is dropped — at the end of the test, and also when the
//! test fails, since a panic drops it as it unwinds. The tests leave nothing behind. And
//! [`assert_same_run_folders`], for the runs over several processes, and [`Edit`], for edits of a
//! test's deck text that fail when the text has changed.

#![forbid(unsafe_code)]

mod compare;
mod edit;
pub use compare::assert_same_run_folders;
pub use edit::Edit;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// A folder removed when dropped.
#[derive(Debug)]
pub struct Scratch {
    path: PathBuf,
}

impl Scratch {
    /// A new empty folder `ldem-NAME-PID-N` in the system's temporary folder.
    ///
    /// # Panics
    /// When the folder cannot be created (a test helper: the test cannot go on without it).
    pub fn new(name: &str) -> Scratch {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path = std::env::temp_dir().join(format!("ldem-{name}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path)
            .unwrap_or_else(|e| panic!("cannot create {}: {e}", path.display()));
        Scratch { path }
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `self.path().join(p)`.
    pub fn join(&self, p: impl AsRef<Path>) -> PathBuf {
        self.path.join(p)
    }
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::Scratch;

    /// Two scratch folders of one name differ, and each is gone once dropped, with its files.
    #[test]
    fn a_scratch_folder_goes_when_dropped() {
        let (a, b) = (Scratch::new("t"), Scratch::new("t"));
        assert_ne!(a.path(), b.path());
        std::fs::create_dir_all(a.join("sub")).unwrap();
        std::fs::write(a.join("sub/f.txt"), "x").unwrap();
        let p = a.path().to_path_buf();
        drop(a);
        assert!(!p.exists());
        assert!(b.path().is_dir());
    }
}
