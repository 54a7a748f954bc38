//! `check_checkpoint_target`: what a run may replace with its checkpoints (docs/limits.md,
//! "Files written").

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::problems::{Bnh, BnhBox};
use skyfront_moo::{MooError, Nsga2, Nsga2Params, Run, Termination, check_checkpoint_target};

/// A fresh folder under the system's temporary one.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "skyfront-moo-checkpoint-target-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn refused(path: &Path, algorithm: &str, overwrite: bool, protected: &[&Path]) -> String {
    match check_checkpoint_target(path, algorithm, "bnh", overwrite, protected) {
        Err(e @ MooError::CheckpointTarget { .. }) => e.to_string(),
        other => panic!("{}: {other:?}", path.display()),
    }
}

#[test]
fn only_a_checkpoint_of_the_same_run_is_replaced() {
    let dir = folder("kinds");
    let problem = Bnh::new(BnhBox::Standard).unwrap();
    let params = Nsga2Params {
        population_size: 10,
        ..Nsga2Params::default()
    };
    let rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let mut run = Run::new(
        Nsga2::new(params).unwrap(),
        rng,
        Termination::Generations(3),
    )
    .unwrap();
    run.step(&problem).unwrap();
    let ours = dir.join("run.ck");
    run.save(&ours).unwrap();

    // A missing file in an existing folder, and a checkpoint of this run.
    check_checkpoint_target(&dir.join("new.ck"), "nsga2", "bnh", false, &[]).unwrap();
    check_checkpoint_target(&ours, "nsga2", "bnh", false, &[]).unwrap();
    // Of another algorithm or problem: refused unless overwriting.
    assert!(refused(&ours, "bb-cmopso", false, &[]).contains("not bb-cmopso"));
    let other = check_checkpoint_target(&ours, "nsga2", "osy", false, &[]).unwrap_err();
    assert!(other.to_string().contains("\"bnh\""), "{other}");

    // A user's file: kept unless overwriting.
    let data = dir.join("data.txt");
    std::fs::write(&data, "precious").unwrap();
    assert!(refused(&data, "nsga2", false, &[]).contains("not a skyfront-moo checkpoint"));
    check_checkpoint_target(&data, "nsga2", "bnh", true, &[]).unwrap();
    // A protected file (the scenario), a folder, a link, a missing folder: never.
    assert!(refused(&data, "nsga2", true, &[&data]).contains("give another path"));
    assert!(refused(&dir, "nsga2", true, &[]).contains("not a regular file"));
    #[cfg(unix)]
    {
        let link = dir.join("link.ck");
        std::os::unix::fs::symlink(&ours, &link).unwrap();
        assert!(refused(&link, "nsga2", true, &[]).contains("symbolic link"));
    }
    assert!(refused(&dir.join("none/x.ck"), "nsga2", false, &[]).contains("does not exist"));
    assert_eq!(std::fs::read(&data).unwrap(), b"precious");
    std::fs::remove_dir_all(&dir).unwrap();
}
