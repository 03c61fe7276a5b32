//! File watching: the scene file's modification time, looked at now and then, says when
//! to reload it.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

/// How often the scene file's modification time is checked.
pub const POLL: Duration = Duration::from_millis(400);

/// A file whose changes are noticed by polling its modification time.
#[derive(Clone, Debug)]
pub struct FileWatch {
    path: PathBuf,
    /// The modification time of the version last read (`None`: unreadable then).
    mtime: Option<SystemTime>,
    last_poll: Instant,
    interval: Duration,
}

impl FileWatch {
    /// Watches `path` as it is now, checking at most every `interval`.
    pub fn new(path: &Path, interval: Duration) -> FileWatch {
        FileWatch {
            path: path.to_path_buf(),
            mtime: modified(path),
            last_poll: Instant::now(),
            interval,
        }
    }

    /// The file watched.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the file changed since the last time this said so (or since it was
    /// watched). Looks at the file only once per interval; a file that cannot be read
    /// (in the middle of an editor's save) is not a change: its next good version is.
    pub fn changed(&mut self) -> bool {
        if self.last_poll.elapsed() < self.interval {
            return false;
        }
        self.last_poll = Instant::now();
        let mtime = modified(&self.path);
        if mtime.is_none() || mtime == self.mtime {
            return false;
        }
        self.mtime = mtime;
        true
    }
}

fn modified(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set_mtime(path: &Path, secs: u64) {
        let t = SystemTime::UNIX_EPOCH + Duration::from_secs(secs);
        std::fs::File::options().write(true).open(path).unwrap().set_modified(t).unwrap();
    }

    #[test]
    fn a_new_modification_time_is_one_change_and_a_missing_file_none() {
        let dir = std::env::temp_dir().join(format!("glint-view-watch-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("s.toml");
        std::fs::write(&file, "a").unwrap();
        set_mtime(&file, 1_000_000);
        let mut w = FileWatch::new(&file, Duration::ZERO);
        assert!(!w.changed(), "nothing happened yet");
        set_mtime(&file, 1_000_100);
        assert!(w.changed());
        assert!(!w.changed(), "reported once");
        std::fs::remove_file(&file).unwrap();
        assert!(!w.changed(), "a file gone while saving is not a change");
        std::fs::write(&file, "b").unwrap();
        set_mtime(&file, 1_000_100);
        assert!(!w.changed(), "back with the time already seen");
        set_mtime(&file, 1_000_200);
        assert!(w.changed());

        // A long interval: the change waits for the next look.
        let mut slow = FileWatch::new(&file, Duration::from_secs(3600));
        set_mtime(&file, 1_000_300);
        assert!(!slow.changed());
        assert_eq!(slow.path(), file);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
