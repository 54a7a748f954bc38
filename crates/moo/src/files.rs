//! Files replaced atomically: a reader (or a crash) sees the old file or the new one, never a
//! half-written one.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// The temporary files of the writes under way, so that [`remove_temporary_files`] (called by
/// a program's signal handler) can remove them. The lock is also held over each final rename,
/// so that the clean-up sees a write either before its rename (and removes its temporary) or
/// after it (the file is whole).
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn temporaries() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // A panic while the lock was held leaves the list itself valid.
    TEMPORARIES
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Removes the temporary files of the [`write_atomically`] calls under way (their targets keep
/// their previous contents) and returns how many it removed: for a program's SIGINT/SIGTERM
/// handler, just before it ends (a library installs no handler). A write that had already
/// renamed its file is complete; a write that is still going on afterwards fails or leaves its
/// temporary behind, so call this only when the process is about to end.
pub fn remove_temporary_files() -> usize {
    let mut list = temporaries();
    let removed = list.iter().filter(|p| fs::remove_file(p).is_ok()).count();
    list.clear();
    removed
}

/// Writes `path` atomically: `write` fills a temporary file beside it (same directory, so the
/// same file system), which is flushed and synced to disk, then renamed over `path`, and the
/// directory is synced. A `kill -9` or a power cut at any moment leaves either the previous
/// file intact or the new one complete; on error the temporary file is removed and `path` is
/// unchanged.
///
/// # Errors
/// The file system's errors, or `write`'s.
pub fn write_atomically<F>(path: &Path, write: F) -> io::Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    let temporary = temporary_path(path)?;
    temporaries().push(temporary.clone());
    let result = write_and_sync(&temporary, write).and_then(|()| {
        let list = temporaries();
        let renamed = fs::rename(&temporary, path);
        drop(list);
        renamed
    });
    {
        let mut list = temporaries();
        if let Some(k) = list.iter().rposition(|p| *p == temporary) {
            list.swap_remove(k);
        }
    }
    if result.is_err() {
        // Best effort: the temporary file may not exist.
        let _ = fs::remove_file(&temporary);
        return result;
    }
    sync_directory(path);
    Ok(())
}

/// [`write_atomically`] of a byte buffer.
///
/// # Errors
/// As [`write_atomically`].
pub fn write_bytes_atomically(path: &Path, contents: &[u8]) -> io::Result<()> {
    write_atomically(path, |w| w.write_all(contents))
}

fn temporary_path(path: &Path) -> io::Result<PathBuf> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} is not a file path", path.display()),
        )
    })?;
    let unique = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut temporary = std::ffi::OsString::from(".");
    temporary.push(name);
    temporary.push(format!(".{}.{unique}.tmp", std::process::id()));
    Ok(path.with_file_name(temporary))
}

fn write_and_sync<F>(temporary: &Path, write: F) -> io::Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(temporary)?;
    let mut writer = BufWriter::with_capacity(1 << 16, file);
    write(&mut writer)?;
    let file = writer
        .into_inner()
        .map_err(io::IntoInnerError::into_error)?;
    file.sync_all()
}

/// Syncs the directory holding `path`, so that the rename itself is durable (POSIX). Not
/// possible on every platform; a failure there costs durability only, not atomicity.
fn sync_directory(path: &Path) {
    let directory = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    if let Ok(dir) = File::open(directory) {
        let _ = dir.sync_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_the_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("skyfront-moo-files-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("state.json");
        write_bytes_atomically(&path, b"first").unwrap();
        write_bytes_atomically(&path, b"second").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"second");
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("state.json")]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failed_write_keeps_the_previous_file() {
        let dir = std::env::temp_dir().join(format!("skyfront-moo-fail-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("state.json");
        write_bytes_atomically(&path, b"previous").unwrap();
        let error = write_atomically(&path, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("disk full"))
        })
        .unwrap_err();
        assert_eq!(error.to_string(), "disk full");
        assert_eq!(fs::read(&path).unwrap(), b"previous");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        fs::remove_dir_all(&dir).unwrap();
    }
}
