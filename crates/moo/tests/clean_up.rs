//! `remove_temporary_files` (a signal handler's clean-up) in a process of its own: it removes
//! the temporary files of every write under way, so it must not run beside other tests. The
//! test binary runs this one test again in a child process of its own (`--exact`), and only
//! the child does the clean-up.

use std::fs;
use std::io::Write as _;

use skyfront_moo::{remove_temporary_files, write_atomically, write_bytes_atomically};

/// Set in the child process, which runs the test's body.
const CHILD: &str = "SKYFRONT_MOO_CLEAN_UP_CHILD";

#[test]
fn the_clean_up_removes_the_temporary_of_a_write_under_way() {
    if std::env::var_os(CHILD).is_none() {
        let name = "clean_up::the_clean_up_removes_the_temporary_of_a_write_under_way";
        let output = std::process::Command::new(std::env::current_exe().unwrap())
            .args(["--exact", name, "--test-threads", "1", "--nocapture"])
            .env(CHILD, "1")
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(
            output.status.success(),
            "{stdout}{}",
            String::from_utf8_lossy(&output.stderr)
        );
        // The child ran this test and nothing else.
        assert!(stdout.contains("running 1 test"), "{stdout}");
        return;
    }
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
