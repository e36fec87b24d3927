//! The output folder of a `plan` run as one transaction: the run holds a lock
//! file while it writes (a second run into the same folder exits 2 at once),
//! and before it writes it removes what dead runs left (temporary files) and
//! what the previous run wrote (its outputs, so that after the run the folder
//! holds exactly this run's outputs, or, interrupted, none of an older one's).

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The lock file's name; it holds the holder's process id.
pub const LOCK_FILE: &str = ".kumitate.lock";

/// What a run writes into its folder: these names, `grasps_*.svg`, and
/// `frames/step*.png`.
const OUTPUTS: [&str; 7] = ["plan.json", "trajectory.csv", "joint_trajectory.yaml", "scene.xml", "sequence.svg", "schedule.svg", "execution.gif"];

/// An output folder held by this process; the lock goes when it is dropped.
pub struct OutputFolder {
    lock: PathBuf,
}

/// Whether process `pid` is running (Linux: /proc/<pid> exists).
fn alive(pid: u32) -> bool {
    Path::new("/proc").join(pid.to_string()).exists()
}

impl OutputFolder {
    /// Creates `dir` if needed, takes its lock and removes dead runs'
    /// temporary files. A lock whose holder is no longer running is taken
    /// over; one whose holder runs is an error (exit 2).
    pub fn claim(dir: &Path) -> Result<OutputFolder> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let lock = dir.join(LOCK_FILE);
        let me = std::process::id();
        for _ in 0..2 {
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&lock) {
                Ok(mut file) => {
                    use std::io::Write;
                    file.write_all(me.to_string().as_bytes()).map_err(|e| Error::io(&lock, e))?;
                    let folder = OutputFolder { lock };
                    folder.clean(dir, false)?;
                    return Ok(folder);
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&lock).ok().and_then(|t| t.trim().parse::<u32>().ok());
                    if let Some(pid) = holder.filter(|&pid| pid != me && alive(pid)) {
                        return Err(Error::Usage(format!("{}: another kumitate run (process {pid}) is writing into this folder; wait for it to finish or choose another output folder (-o); if that process is not kumitate, delete {}", dir.display(), lock.display())));
                    }
                    // A dead (or unreadable) holder: its lock is stale.
                    std::fs::remove_file(&lock).map_err(|e| Error::io(&lock, e))?;
                }
                Err(e) => return Err(Error::io(&lock, e)),
            }
        }
        Err(Error::Usage(format!("{}: the output folder's lock file cannot be taken", dir.display())))
    }

    /// Removes the previous run's outputs (a new plan replaces them all).
    pub fn clear_previous_outputs(&self, dir: &Path) -> Result<()> {
        self.clean(dir, true)
    }

    /// Removes dead runs' temporary files and, when `outputs`, the previous
    /// run's outputs.
    fn clean(&self, dir: &Path, outputs: bool) -> Result<()> {
        for folder in [dir.to_path_buf(), dir.join("frames")] {
            let Ok(entries) = std::fs::read_dir(&folder) else { continue };
            for entry in entries.flatten() {
                let name = entry.file_name().to_string_lossy().into_owned();
                let stale_temporary = crate::output::temporary_owner(&name).is_some_and(|pid| !alive(pid));
                let previous_output = outputs && if folder == dir {
                    OUTPUTS.contains(&name.as_str()) || (name.starts_with("grasps_") && name.ends_with(".svg"))
                } else {
                    name.starts_with("step") && name.ends_with(".png")
                };
                if (stale_temporary || previous_output) && entry.file_type().is_ok_and(|t| t.is_file()) {
                    std::fs::remove_file(entry.path()).map_err(|e| Error::io(entry.path(), e))?;
                }
            }
        }
        Ok(())
    }
}

impl Drop for OutputFolder {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.lock);
    }
}
