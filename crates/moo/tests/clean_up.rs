//! `remove_temporary_files` (a signal handler's clean-up) in a process of its own: it removes
//! the temporary files of every write under way, so it must not run beside other tests.

use std::fs;
use std::io::Write as _;

use skyfront_moo::{remove_temporary_files, write_atomically, write_bytes_atomically};

#[test]
fn the_clean_up_removes_the_temporary_of_a_write_under_way() {
    let dir = std::env::temp_dir().join(format!("skyfront-moo-clean-up-{}", std::process::id()));
    fs::create_dir_all(&dir).unwrap();
    let path = dir.join("state.json");
    write_bytes_atomically(&path, b"previous").unwrap();
    assert_eq!(remove_temporary_files(), 0);
    let result = write_atomically(&path, |w| {
        w.write_all(b"half")?;
        w.flush()?;
        // A signal arrives now: the handler removes the temporary file.
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 2);
        assert_eq!(remove_temporary_files(), 1);
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        Ok(())
    });
    // The write cannot complete any more, and the previous file is intact.
    assert!(result.is_err());
    assert_eq!(fs::read(&path).unwrap(), b"previous");
    assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
    // Later writes work and register nothing left over.
    write_bytes_atomically(&path, b"next").unwrap();
    assert_eq!(fs::read(&path).unwrap(), b"next");
    assert_eq!(remove_temporary_files(), 0);
    fs::remove_dir_all(&dir).unwrap();
}
