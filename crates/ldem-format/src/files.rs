//! The names in a run folder that more than one program relies on (docs/files.md): the columns
//! of `events.csv` and the files of a checkpoint. No equation.

use std::path::{Path, PathBuf};

/// Columns of `events.csv`, in order.
pub const EVENTS_HEADER: [&str; 10] = [
    "time_s",
    "t_norm",
    "bar",
    "kind",
    "type",
    "x_m",
    "y_m",
    "z_m",
    "critical_strain",
    "energy_j",
];

/// The checkpoint's file in the run folder (rank 0's piece of the state and everything else).
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";

/// The file of process `rank`'s piece of the checkpointed state (`rank > 0`) in slot `slot`
/// (0 or 1: the pieces alternate, so that a checkpoint cut short leaves the previous one whole).
pub fn checkpoint_piece_path(run_dir: &Path, rank: usize, slot: u64) -> PathBuf {
    run_dir.join(format!("checkpoint.rank-{rank}.{slot}.bin"))
}

/// Whether `name` is the file of a piece [`checkpoint_piece_path`] writes (or its temporary
/// `.tmp`).
pub fn is_checkpoint_piece(name: &str) -> bool {
    let stem = name
        .strip_suffix(".bin")
        .or_else(|| name.strip_suffix(".bin.tmp"));
    let Some((rank, slot)) = stem
        .and_then(|s| s.strip_prefix("checkpoint.rank-"))
        .and_then(|s| s.split_once('.'))
    else {
        return false;
    };
    !rank.is_empty() && rank.chars().all(|c| c.is_ascii_digit()) && (slot == "0" || slot == "1")
}

/// The run folder's lock (`ldem::FolderLock`), held by the one process that writes the folder.
pub const LOCK_FILE: &str = ".ldem.lock";

/// Whether `dir` holds a run of ldem: its `summary.json` or its `model.json`, which a run
/// writes before its first step. The commands that write into a run folder (a new run, a
/// report, an AE analysis) refuse a folder of other files.
pub fn is_run_folder(dir: &Path) -> bool {
    dir.join("summary.json").is_file() || dir.join("model.json").is_file()
}

/// Whether `dir` holds files but no run of ldem (its lock aside): a folder of the user's, into
/// which a new run writes only when told to. An absent or unreadable folder holds none.
pub fn holds_other_files(dir: &Path) -> bool {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return false;
    };
    let others = (entries.flatten()).any(|e| e.file_name() != LOCK_FILE);
    others && !is_run_folder(dir)
}
