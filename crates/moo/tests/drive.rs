//! A run driven by ask/tell, or stopped, checkpointed and resumed, gives the bit-identical
//! result of `run` with the same seed, for NSGA-II and BB-CMOPSO on BNH and OSY; bad values and
//! bad checkpoints are refused with typed errors and leave the state unchanged.
#![cfg(feature = "serde")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::ops::ControlFlow;

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::bbcmopso::{BbCmopso, BbCmopsoParams};
use skyfront_moo::problems::{Bnh, BnhBox, Osy};
use skyfront_moo::{
    AskTell, CheckpointEvery, CheckpointHeader, Checkpointable, MooError, Nsga2, Nsga2Params,
    Observer, Optimizer, Problem, Result, Run, RunResult, RunView, StopReason, Termination,
    evaluate_checked, run,
};

type Rng = Xoshiro256PlusPlus;

fn nsga2() -> Nsga2 {
    Nsga2::new(Nsga2Params {
        population_size: 40,
        ..Nsga2Params::default()
    })
    .unwrap()
}

fn bbcmopso() -> BbCmopso {
    BbCmopso::new(BbCmopsoParams {
        swarm_size: 40,
        feasible_capacity: 40,
        infeasible_capacity: 40,
        ..BbCmopsoParams::default()
    })
    .unwrap()
}

/// Evaluates a batch the way a user outside the crate would.
fn evaluate_batch<P: Problem>(problem: &P, batch: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    let (m, nc) = (problem.num_objectives(), problem.num_constraints());
    let mut f = vec![0.0; batch.len() * m];
    let mut g = vec![0.0; batch.len() * nc];
    for (i, x) in batch.iter().enumerate() {
        evaluate_checked(
            problem,
            x,
            &mut f[i * m..(i + 1) * m],
            &mut g[i * nc..(i + 1) * nc],
        )
        .unwrap();
    }
    (f, g)
}

fn by_ask_tell<O, P>(optimizer: O, problem: &P, seed: u64, termination: &Termination) -> RunResult
where
    O: AskTell<P, Rng>,
    P: Problem,
{
    let rng = Rng::seed_from_u64(seed);
    let mut run = Run::new(optimizer, rng, termination.clone()).unwrap();
    while let Some(batch) = run.ask(problem).unwrap() {
        let batch: Vec<Vec<f64>> = batch.iter().map(<[f64]>::to_vec).collect();
        let (f, g) = evaluate_batch(problem, &batch);
        run.tell(problem, &f, &g).unwrap();
    }
    run.result(problem).unwrap()
}

fn by_run<O, P>(mut optimizer: O, problem: &P, seed: u64, termination: &Termination) -> RunResult
where
    O: Optimizer<P, Rng>,
    P: Problem,
{
    let mut rng = Rng::seed_from_u64(seed);
    run(&mut optimizer, problem, &mut rng, termination).unwrap()
}

/// Everything but the wall time.
fn assert_same(a: &RunResult, b: &RunResult) {
    assert_eq!(a.front, b.front);
    assert_eq!(a.population, b.population);
    assert_eq!(a.evaluations, b.evaluations);
    assert_eq!(a.generations, b.generations);
    assert_eq!(a.status, b.status);
    assert_eq!(a.stop_reason, b.stop_reason);
    assert!(!a.front.is_empty());
}

fn terminations() -> [Termination; 2] {
    // Whole generations, and a budget whose last generation is partial (1,010 = 25 x 40 + 10).
    [Termination::Iterations(30), Termination::Evaluations(1_010)]
}

#[test]
fn ask_tell_equals_run_for_both_algorithms_on_bnh_and_osy() {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let osy = Osy::new().unwrap();
    for termination in terminations() {
        for seed in [1, 2] {
            let a = by_ask_tell(nsga2(), &bnh, seed, &termination);
            assert_same(&a, &by_run(nsga2(), &bnh, seed, &termination));
            let a = by_ask_tell(nsga2(), &osy, seed, &termination);
            assert_same(&a, &by_run(nsga2(), &osy, seed, &termination));
            let a = by_ask_tell(bbcmopso(), &bnh, seed, &termination);
            assert_same(&a, &by_run(bbcmopso(), &bnh, seed, &termination));
            let a = by_ask_tell(bbcmopso(), &osy, seed, &termination);
            assert_same(&a, &by_run(bbcmopso(), &osy, seed, &termination));
        }
    }
}

#[test]
fn the_evaluation_budget_is_counted_the_same_way() {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let termination = Termination::Evaluations(1_010);
    let a = by_ask_tell(nsga2(), &bnh, 3, &termination);
    assert_eq!((a.evaluations, a.generations), (1_010, 26));
    assert_eq!(a.stop_reason, StopReason::Evaluations);
    let b = by_ask_tell(bbcmopso(), &bnh, 3, &termination);
    assert_eq!((b.evaluations, b.generations), (1_010, 26));
}

/// Runs `k` generations, checkpoints, optionally asks (and checkpoints with the batch out),
/// resumes from the bytes and finishes.
fn resumed<O, P>(optimizer: O, problem: &P, k: usize, mid_ask: bool) -> RunResult
where
    O: AskTell<P, Rng> + Checkpointable,
    P: Problem,
{
    let termination = Termination::Iterations(30);
    let mut first = Run::new(optimizer, Rng::seed_from_u64(9), termination).unwrap();
    for _ in 0..k {
        first.step(problem).unwrap();
    }
    if mid_ask {
        first.ask(problem).unwrap();
    }
    let bytes = first.checkpoint().unwrap();
    let mut second = Run::<O, Rng>::resume(&bytes, problem).unwrap();
    // The resumed state serialises to the same optimiser and generator state.
    let json = |run: &Run<O, Rng>| {
        (
            serde_json::to_string(run.optimizer()).unwrap(),
            serde_json::to_string(run.rng()).unwrap(),
            run.generation(),
        )
    };
    assert_eq!(json(&first), json(&second));
    drop(first);
    second.solve(problem, &mut ()).unwrap()
}

#[test]
fn a_resumed_run_equals_an_uninterrupted_one() {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let osy = Osy::new().unwrap();
    let termination = Termination::Iterations(30);
    let whole_nsga2_bnh = by_run(nsga2(), &bnh, 9, &termination);
    let whole_nsga2_osy = by_run(nsga2(), &osy, 9, &termination);
    let whole_pso_bnh = by_run(bbcmopso(), &bnh, 9, &termination);
    let whole_pso_osy = by_run(bbcmopso(), &osy, 9, &termination);
    for k in [1, 2, 17] {
        for mid_ask in [false, true] {
            assert_same(&resumed(nsga2(), &bnh, k, mid_ask), &whole_nsga2_bnh);
            assert_same(&resumed(nsga2(), &osy, k, mid_ask), &whole_nsga2_osy);
            assert_same(&resumed(bbcmopso(), &bnh, k, mid_ask), &whole_pso_bnh);
            assert_same(&resumed(bbcmopso(), &osy, k, mid_ask), &whole_pso_osy);
        }
    }
    // Checkpointed with the initial population asked and not told.
    for optimizer_is_nsga2 in [true, false] {
        let result = if optimizer_is_nsga2 {
            let mut first = Run::new(nsga2(), Rng::seed_from_u64(9), termination.clone()).unwrap();
            first.ask(&bnh).unwrap();
            // Pre-empted with the initial population out: resumed from the checkpoint.
            let bytes = first.checkpoint().unwrap();
            let mut first = Run::<Nsga2, Rng>::resume(&bytes, &bnh).unwrap();
            let batch: Vec<Vec<f64>> = first
                .ask(&bnh)
                .unwrap()
                .unwrap()
                .iter()
                .map(<[f64]>::to_vec)
                .collect();
            let (f, g) = evaluate_batch(&bnh, &batch);
            first.tell(&bnh, &f, &g).unwrap();
            first.solve(&bnh, &mut ()).unwrap()
        } else {
            by_ask_tell(bbcmopso(), &bnh, 9, &termination)
        };
        let whole = if optimizer_is_nsga2 {
            &whole_nsga2_bnh
        } else {
            &whole_pso_bnh
        };
        assert_same(&result, whole);
    }
}

#[test]
fn a_bad_tell_is_refused_and_changes_nothing() {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let termination = Termination::Iterations(5);
    let whole = by_run(bbcmopso(), &bnh, 4, &termination);
    let mut run = Run::new(bbcmopso(), Rng::seed_from_u64(4), termination).unwrap();
    assert_eq!(
        run.tell(&bnh, &[], &[]).unwrap_err(),
        MooError::NothingAsked { algorithm: "run" }
    );
    let mut optimizer = bbcmopso();
    assert_eq!(
        AskTell::<Bnh, Rng>::tell(&mut optimizer, &bnh, &[], &[]).unwrap_err(),
        MooError::NothingAsked {
            algorithm: "bb-cmopso"
        }
    );
    while let Some(batch) = run.ask(&bnh).unwrap() {
        let batch: Vec<Vec<f64>> = batch.iter().map(<[f64]>::to_vec).collect();
        let (f, g) = evaluate_batch(&bnh, &batch);
        let before = serde_json::to_string(run.optimizer()).unwrap();
        assert!(matches!(
            run.tell(&bnh, &f[1..], &g),
            Err(MooError::DimensionMismatch {
                what: "told objectives",
                ..
            })
        ));
        assert!(matches!(
            run.tell(&bnh, &f, &g[..g.len() - 1]),
            Err(MooError::DimensionMismatch {
                what: "told constraints",
                ..
            })
        ));
        let mut nan = f.clone();
        nan[5] = f64::NAN;
        assert!(matches!(
            run.tell(&bnh, &nan, &g),
            Err(MooError::NonFiniteTold {
                what: "objective",
                row: 2,
                index: 1,
                value
            }) if value.is_nan()
        ));
        let mut infinite = g.clone();
        infinite[3] = f64::INFINITY;
        assert!(matches!(
            run.tell(&bnh, &f, &infinite),
            Err(MooError::NonFiniteTold {
                what: "constraint",
                row: 1,
                index: 1,
                ..
            })
        ));
        // The refused tells left the run as it was: same checkpoint, same batch pending.
        assert_eq!(serde_json::to_string(run.optimizer()).unwrap(), before);
        let again: Vec<Vec<f64>> = run
            .ask(&bnh)
            .unwrap()
            .unwrap()
            .iter()
            .map(<[f64]>::to_vec)
            .collect();
        assert_eq!(again, batch);
        run.tell(&bnh, &f, &g).unwrap();
    }
    assert_same(&run.result(&bnh).unwrap(), &whole);
}

#[test]
fn bad_checkpoints_are_refused_with_one_clear_error() {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let osy = Osy::new().unwrap();
    let mut run = Run::new(nsga2(), Rng::seed_from_u64(1), Termination::Iterations(5)).unwrap();
    run.step(&bnh).unwrap();
    run.step(&bnh).unwrap();
    let bytes = run.checkpoint().unwrap();
    let reason =
        |bytes: &[u8], problem: &dyn Problem| match Run::<Nsga2, Rng>::resume(bytes, problem) {
            Err(MooError::InvalidCheckpoint { reason }) => reason,
            other => panic!("expected an invalid checkpoint, got {other:?}"),
        };
    assert!(Run::<Nsga2, Rng>::resume(&bytes, &bnh).is_ok());

    let truncated = &bytes[..bytes.len() - 100];
    assert!(
        reason(truncated, &bnh).starts_with("truncated"),
        "{}",
        reason(truncated, &bnh)
    );
    let mut longer = bytes.clone();
    longer.extend_from_slice(b"  ");
    assert!(reason(&longer, &bnh).contains("after the end"));

    // One digit of one number changed: still valid JSON, refused by the checksum.
    let mut corrupted = bytes.clone();
    let at = corrupted.len() / 2
        + corrupted[corrupted.len() / 2..]
            .iter()
            .position(|b| (b'1'..=b'8').contains(b))
            .unwrap();
    corrupted[at] += 1;
    assert!(reason(&corrupted, &bnh).starts_with("corrupted"));

    let text = String::from_utf8(bytes.clone()).unwrap();
    let other_version = text.replacen(
        "skyfront-moo-checkpoint 1 ",
        "skyfront-moo-checkpoint 2 ",
        1,
    );
    assert_eq!(
        reason(other_version.as_bytes(), &bnh),
        "format version 2, this build reads version 1"
    );
    assert!(reason(b"{\"front\": []}\n", &bnh).starts_with("not a skyfront-moo checkpoint"));
    assert!(reason(b"", &bnh).starts_with("not a skyfront-moo checkpoint"));

    // Another problem: OSY has 6 variables; BNH on the paper's box has other bounds.
    assert!(
        reason(&bytes, &osy)
            .starts_with("another problem: the run is on a problem with 2 variables")
    );
    let paper = Bnh::new(BnhBox::Paper).unwrap();
    assert_eq!(
        reason(&bytes, &paper),
        "another problem: the run is on problem \"bnh\", this problem is \"bnh-paper\""
    );
    let mut shape = skyfront_moo::ProblemShape::of(&bnh);
    shape.upper[1] = 4.0;
    assert_eq!(
        skyfront_moo::ProblemShape::of(&bnh)
            .difference(&shape)
            .unwrap(),
        "variable 1 of the run has bounds [0, 3], of this problem [0, 4]"
    );

    // Another algorithm.
    let mut pso = Run::new(
        bbcmopso(),
        Rng::seed_from_u64(1),
        Termination::Iterations(5),
    )
    .unwrap();
    pso.step(&bnh).unwrap();
    let pso_bytes = pso.checkpoint().unwrap();
    assert_eq!(
        reason(&pso_bytes, &bnh),
        "written by bb-cmopso, cannot resume nsga2"
    );
    assert_eq!(
        CheckpointHeader::parse(&pso_bytes).unwrap().0.algorithm,
        "bb-cmopso"
    );
    assert!(Run::<BbCmopso, Rng>::resume(&pso_bytes, &bnh).is_ok());
}

/// Records the feasible reserve's size from the optimiser itself and stops after 4
/// generations.
#[derive(Default)]
struct ReserveSizes(Vec<(usize, usize)>);

impl<R: ?Sized> Observer<BbCmopso, R> for ReserveSizes {
    fn observe(&mut self, run: &RunView<'_, BbCmopso, R>) -> Result<ControlFlow<()>> {
        let reserve = run.optimizer().feasible_reserve().map_or(0, |r| r.len());
        assert_eq!(reserve, run.progress().front_len);
        self.0.push((run.progress().generation, reserve));
        Ok(if run.progress().generation == 4 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        })
    }
}

#[test]
fn an_observer_reads_the_optimizer_and_can_stop_the_run() {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let mut run = Run::new(
        bbcmopso(),
        Rng::seed_from_u64(2),
        Termination::Iterations(50),
    )
    .unwrap();
    let mut sizes = ReserveSizes::default();
    let result = run.solve(&bnh, &mut sizes).unwrap();
    assert_eq!(result.stop_reason, StopReason::Observer);
    assert_eq!(result.generations, 4);
    assert_eq!(
        sizes.0.iter().map(|s| s.0).collect::<Vec<_>>(),
        [1, 2, 3, 4]
    );
    assert!(sizes.0[3].1 > 0);
}

#[test]
fn checkpoint_every_writes_files_a_run_resumes_from() {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let dir = std::env::temp_dir().join(format!("skyfront-moo-drive-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.checkpoint");
    let termination = Termination::Iterations(12);
    let whole = by_run(nsga2(), &bnh, 5, &termination);

    // Stops at generation 8 (iteration 7), after checkpoints at iterations 5 (and none after).
    let mut stop_at_8 = skyfront_moo::ProgressFn(|p: &skyfront_moo::Progress| {
        if p.generation == 8 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    let mut every = CheckpointEvery::new(&path, 5).unwrap();
    let mut first = Run::new(nsga2(), Rng::seed_from_u64(5), termination).unwrap();
    first
        .solve(&bnh, &mut (&mut every, &mut stop_at_8))
        .unwrap();
    assert_eq!(every.written(), 1);

    let mut resumed = Run::<Nsga2, Rng>::load(&path, &bnh).unwrap();
    assert_eq!(resumed.generation(), 6);
    let mut every = CheckpointEvery::new(&path, 5).unwrap();
    let result = resumed.solve(&bnh, &mut every).unwrap();
    // Iteration 10, and the last generation (iteration 12).
    assert_eq!(every.written(), 2);
    assert_same(&result, &whole);
    let last = Run::<Nsga2, Rng>::load(&path, &bnh).unwrap();
    assert_eq!(last.generation(), 13);
    assert!(matches!(
        CheckpointEvery::new(&path, 0),
        Err(MooError::InvalidParameter {
            name: "checkpoint_every",
            ..
        })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn iterations_count_after_the_initial_population() {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let a = by_run(nsga2(), &bnh, 1, &Termination::Iterations(9));
    let b = by_run(nsga2(), &bnh, 1, &Termination::Generations(10));
    assert_same(&a, &b);
    assert_eq!(a.evaluations, 400);
    let only_initial = by_run(bbcmopso(), &bnh, 1, &Termination::Iterations(0));
    assert_eq!(
        (only_initial.generations, only_initial.evaluations),
        (1, 40)
    );
}

/// A problem whose evaluation fails with an error of its own.
struct Failing(skyfront_moo::Bounds);

#[derive(Debug, thiserror::Error)]
#[error("simulator crashed at x = {0}")]
struct SimulatorCrash(f64);

impl Problem for Failing {
    fn bounds(&self) -> &skyfront_moo::Bounds {
        &self.0
    }
    fn num_objectives(&self) -> usize {
        2
    }
    fn evaluate(&self, x: &[f64], f: &mut [f64], _: &mut [f64]) -> Result<()> {
        if x[0] > 0.5 {
            return Err(MooError::evaluation(SimulatorCrash(x[0])));
        }
        f[0] = x[0];
        f[1] = 1.0 - x[0];
        Ok(())
    }
}

#[test]
fn an_evaluation_error_reaches_the_caller_with_its_source() {
    let problem = Failing(skyfront_moo::Bounds::uniform(1, 0.0, 1.0).unwrap());
    let mut optimizer = nsga2();
    let mut rng = Rng::seed_from_u64(1);
    let error = run(
        &mut optimizer,
        &problem,
        &mut rng,
        &Termination::Iterations(3),
    )
    .unwrap_err();
    let MooError::Evaluation { source } = &error else {
        panic!("expected an evaluation error, got {error:?}")
    };
    let crash = source.downcast_ref::<SimulatorCrash>().unwrap();
    assert!(crash.0 > 0.5);
    assert!(
        error
            .to_string()
            .starts_with("evaluation failed: simulator crashed at x = ")
    );
}

/// The child side of the next test: writes checkpoints of two different runs to the file in
/// `SKYFRONT_KILL_CHILD` in a loop until it is killed.
fn write_checkpoints_forever(path: &std::path::Path) -> ! {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let mut runs: Vec<Run<Nsga2, Rng>> = (0..2)
        .map(|seed| {
            Run::new(
                nsga2(),
                Rng::seed_from_u64(seed),
                Termination::Iterations(5),
            )
            .unwrap()
        })
        .collect();
    for run in &mut runs {
        run.step(&bnh).unwrap();
    }
    loop {
        for run in &runs {
            run.save(path).unwrap();
        }
    }
}

#[test]
fn kill_9_during_checkpoint_writes_leaves_a_valid_checkpoint() {
    if let Some(path) = std::env::var_os("SKYFRONT_KILL_CHILD") {
        write_checkpoints_forever(std::path::Path::new(&path));
    }
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let dir = std::env::temp_dir().join(format!("skyfront-moo-kill-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.checkpoint");
    for round in 0..6u64 {
        let mut child = std::process::Command::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                // Its path in the crate's one test binary (tests/main.rs).
                "drive::kill_9_during_checkpoint_writes_leaves_a_valid_checkpoint",
                "--nocapture",
            ])
            .env("SKYFRONT_KILL_CHILD", &path)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // Let it write for a while (the first write comes once the runs are set up), then
        // SIGKILL it wherever it is.
        let mut waited = 0;
        while !path.exists() && waited < 200 {
            std::thread::sleep(std::time::Duration::from_millis(10));
            waited += 1;
        }
        std::thread::sleep(std::time::Duration::from_millis(20 + 13 * round));
        child.kill().unwrap();
        child.wait().unwrap();
        let run = Run::<Nsga2, Rng>::load(&path, &bnh).unwrap();
        assert_eq!(run.generation(), 1);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]

    /// For any seed, population size and stopping point, ask/tell and a resume (with or
    /// without a batch out) give the bits of an uninterrupted run.
    #[test]
    fn any_seed_and_stopping_point_gives_the_same_run(
        seed in 0u64..1_000,
        size in 4usize..24,
        k in 1usize..12,
        mid_ask in proptest::prelude::any::<bool>(),
        pso in proptest::prelude::any::<bool>(),
    ) {
        let bnh = Bnh::new(BnhBox::Standard).unwrap();
        let termination = Termination::Iterations(12);
        let check = |whole: RunResult, asked: RunResult, resumed: RunResult| {
            assert_same(&asked, &whole);
            assert_same(&resumed, &whole);
        };
        fn resume_at<O: AskTell<Bnh, Rng> + Checkpointable>(
            optimizer: O, bnh: &Bnh, seed: u64, k: usize, mid_ask: bool,
        ) -> RunResult {
            let mut first = Run::new(optimizer, Rng::seed_from_u64(seed), Termination::Iterations(12)).unwrap();
            for _ in 0..k {
                first.step(bnh).unwrap();
            }
            if mid_ask {
                first.ask(bnh).unwrap();
            }
            let bytes = first.checkpoint().unwrap();
            Run::<O, Rng>::resume(&bytes, bnh).unwrap().solve(bnh, &mut ()).unwrap()
        }
        if pso {
            let make = || BbCmopso::new(BbCmopsoParams {
                swarm_size: size,
                feasible_capacity: size,
                infeasible_capacity: size,
                ..BbCmopsoParams::default()
            }).unwrap();
            check(
                by_run(make(), &bnh, seed, &termination),
                by_ask_tell(make(), &bnh, seed, &termination),
                resume_at(make(), &bnh, seed, k, mid_ask),
            );
        } else {
            let make = || Nsga2::new(Nsga2Params { population_size: size, ..Nsga2Params::default() }).unwrap();
            check(
                by_run(make(), &bnh, seed, &termination),
                by_ask_tell(make(), &bnh, seed, &termination),
                resume_at(make(), &bnh, seed, k, mid_ask),
            );
        }
    }
}

#[test]
fn a_new_run_restarts_an_optimizer_that_was_driven_before() {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let termination = Termination::Iterations(6);
    let whole = by_run(nsga2(), &bnh, 8, &termination);
    // An optimiser left with a batch out by an earlier run starts afresh in a new one.
    let mut earlier = Run::new(nsga2(), Rng::seed_from_u64(3), termination.clone()).unwrap();
    earlier.step(&bnh).unwrap();
    earlier.ask(&bnh).unwrap();
    let (optimizer, _) = earlier.into_parts();
    assert!(Optimizer::<Bnh, Rng>::pending_batch(&optimizer).is_some());
    let mut fresh = Run::new(
        optimizer.clone(),
        Rng::seed_from_u64(8),
        termination.clone(),
    )
    .unwrap();
    assert_eq!(
        fresh.tell(&bnh, &[], &[]).unwrap_err(),
        MooError::NothingAsked { algorithm: "run" }
    );
    assert_same(&fresh.solve(&bnh, &mut ()).unwrap(), &whole);
    assert_same(
        &by_ask_tell(optimizer.clone(), &bnh, 8, &termination),
        &whole,
    );
    assert_same(&by_run(optimizer, &bnh, 8, &termination), &whole);
}

#[test]
fn a_missing_checkpoint_file_is_an_io_error_naming_it() {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let path = std::env::temp_dir().join("skyfront-moo-no-such-dir/run.checkpoint");
    let error = Run::<Nsga2, Rng>::load(&path, &bnh).unwrap_err();
    assert!(matches!(&error, MooError::Io { action: "read", path: p, .. } if *p == path));
    assert!(error.to_string().starts_with("cannot read "));
    let mut run = Run::new(nsga2(), Rng::seed_from_u64(1), Termination::Iterations(2)).unwrap();
    run.step(&bnh).unwrap();
    assert!(matches!(
        run.save(&path),
        Err(MooError::Io {
            action: "write",
            ..
        })
    ));
}

/// BB-CMOPSO's rejection-sampled feasible start evaluates the problem itself: `run` takes it
/// (every sample counted), ask/tell refuses it with a typed error naming the parameter.
#[test]
fn the_feasible_start_runs_under_run_and_is_refused_by_ask_tell() {
    use skyfront_moo::bbcmopso::InitialSwarm;
    let osy = Osy::new().unwrap();
    let feasible = || {
        BbCmopso::new(BbCmopsoParams {
            swarm_size: 40,
            feasible_capacity: 40,
            infeasible_capacity: 40,
            initial_swarm: InitialSwarm::Feasible { max_samples: 5000 },
            ..BbCmopsoParams::default()
        })
        .unwrap()
    };
    let termination = Termination::Evaluations(20_000);
    let result = by_run(feasible(), &osy, 5, &termination);
    assert!(result.evaluations <= 20_000);
    assert!(result.evaluations > 40, "the samples are counted");
    let mut run = Run::new(feasible(), Rng::seed_from_u64(5), termination).unwrap();
    match run.ask(&osy) {
        Err(MooError::InvalidParameter { name, .. }) => assert_eq!(name, "initial_swarm"),
        other => panic!(
            "expected a typed refusal, got {:?}",
            other.map(|b| b.is_some())
        ),
    }
}

/// Issue 26, item 14: `finished()` is true as soon as the last batch of the budget is told
/// (pymoo's `while not finished(): ask ... tell` loop never sees a `None` batch), false while
/// a batch is pending, and the result then says why the run stopped.
#[test]
fn finished_is_true_after_the_last_tell_of_the_budget() {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    for termination in [Termination::Evaluations(200), Termination::Iterations(4)] {
        let optimizer = Nsga2::new(Nsga2Params {
            population_size: 40,
            ..Nsga2Params::default()
        })
        .unwrap();
        let mut run = Run::new(optimizer, Rng::seed_from_u64(3), termination.clone()).unwrap();
        let mut tells = 0;
        while !run.finished() {
            let batch: Vec<Vec<f64>> = run
                .ask(&bnh)
                .unwrap()
                .expect("a batch while not finished")
                .iter()
                .map(<[f64]>::to_vec)
                .collect();
            assert!(!run.finished(), "a batch is pending");
            let (f, g) = evaluate_batch(&bnh, &batch);
            run.tell(&bnh, &f, &g).unwrap();
            tells += 1;
        }
        // 200 evaluations of 40, or the initial population and 4 iterations: 5 tells.
        assert_eq!(tells, 5, "{termination:?}");
        let expected = match termination {
            Termination::Evaluations(_) => StopReason::Evaluations,
            _ => StopReason::Generations,
        };
        assert_eq!(run.result(&bnh).unwrap().stop_reason, expected);
        assert!(run.ask(&bnh).unwrap().is_none());
        assert!(run.finished());
        assert_eq!(run.stop_reason(), Some(expected));
    }
}

/// Issue 25: `Progress::archive_len` became `front_len`; a checkpoint written before, whose
/// last progress says `archive_len`, still resumes, to the run the new spelling resumes to.
#[test]
fn a_checkpoint_with_the_old_archive_len_field_resumes() {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let mut run = Run::new(nsga2(), Rng::seed_from_u64(3), Termination::Iterations(6)).unwrap();
    run.step(&bnh).unwrap();
    run.step(&bnh).unwrap();
    let bytes = run.checkpoint().unwrap();
    let text = String::from_utf8_lossy(&bytes).into_owned();
    assert!(text.contains("\"front_len\":"), "{text}");
    assert!(!text.contains("archive_len"), "{text}");
    let old = re_signed(&bytes, |body| {
        let last = body["run"]["last"].as_object_mut().unwrap();
        let value = last.remove("front_len").unwrap();
        last.insert("archive_len".to_owned(), value);
    });
    assert!(String::from_utf8_lossy(&old).contains("\"archive_len\":"));
    let mut resumed_old = Run::<Nsga2, Rng>::resume(&old, &bnh).unwrap();
    let mut resumed_new = Run::<Nsga2, Rng>::resume(&bytes, &bnh).unwrap();
    assert_eq!(resumed_old.progress(), resumed_new.progress());
    let old_result = resumed_old.solve(&bnh, &mut ()).unwrap();
    let new_result = resumed_new.solve(&bnh, &mut ()).unwrap();
    assert_eq!(old_result.front, new_result.front);
    assert_eq!(old_result.population, new_result.population);
}

/// FNV-1a 64, as the checkpoint header's checksum.
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &b| {
        (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// A checkpoint with its JSON body changed by `edit` and its header re-signed (length and
/// checksum of the new body).
fn re_signed(bytes: &[u8], edit: impl FnOnce(&mut serde_json::Value)) -> Vec<u8> {
    let newline = bytes.iter().position(|&b| b == b'\n').unwrap();
    let header = std::str::from_utf8(&bytes[..newline]).unwrap();
    let fields: Vec<&str> = header.split(' ').collect();
    let mut body: serde_json::Value = serde_json::from_slice(&bytes[newline + 1..]).unwrap();
    edit(&mut body);
    let json = serde_json::to_vec(&body).unwrap();
    let mut out = format!(
        "{} {} {} {} {:016x}\n",
        fields[0],
        fields[1],
        fields[2],
        json.len(),
        fnv1a64(&json)
    )
    .into_bytes();
    out.extend_from_slice(&json);
    out
}

/// A re-signed checkpoint whose counts lie past the run's own limits (a generation of
/// u64::MAX, which overflowed the next generation's count; evaluations past the budget, which
/// resumed as a finished run of 2^64 - 1 evaluations) is refused (QA of 2026-12-25).
#[test]
fn re_signed_checkpoints_with_counts_past_their_limits_are_refused() {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let mut run = Run::new(nsga2(), Rng::seed_from_u64(1), Termination::Iterations(5)).unwrap();
    run.step(&bnh).unwrap();
    let bytes = run.checkpoint().unwrap();
    let body: serde_json::Value =
        serde_json::from_slice(&bytes[bytes.iter().position(|&b| b == b'\n').unwrap() + 1..])
            .unwrap();
    // Where the counts sit in the body (the test fails loudly if the format moves them).
    assert!(body["run"]["generation"].is_u64(), "{}", body["run"]);
    assert!(
        body["optimizer"]["evaluations"].is_u64(),
        "{}",
        body["optimizer"]
    );
    let past_generations = re_signed(&bytes, |b| {
        b["run"]["generation"] = serde_json::json!(u64::MAX);
    });
    let error = Run::<Nsga2, Rng>::resume(&past_generations, &bnh).unwrap_err();
    assert!(
        error.to_string().contains("past the run's limit"),
        "{error}"
    );
    let mut evaluations = Run::new(
        nsga2(),
        Rng::seed_from_u64(1),
        Termination::Evaluations(1000),
    )
    .unwrap();
    evaluations.step(&bnh).unwrap();
    let bytes = evaluations.checkpoint().unwrap();
    let past_budget = re_signed(&bytes, |b| {
        b["optimizer"]["evaluations"] = serde_json::json!(u64::MAX);
    });
    let error = Run::<Nsga2, Rng>::resume(&past_budget, &bnh).unwrap_err();
    assert!(
        error.to_string().contains("past the run's limit of 1000"),
        "{error}"
    );
}

/// A serialised population given `width` values of `what` ("variables", "objectives") a row.
fn reshape(population: &mut serde_json::Value, what: &str, width: usize) {
    let rows = population["violations"].as_array().unwrap().len();
    population[format!("num_{what}")] = serde_json::json!(width);
    population[what] = serde_json::json!(vec![0.5; width * rows]);
}

/// Issue 26, item 10: a re-signed checkpoint whose lengths disagree with the problem's shape
/// (a shortened bounds list panicked in `ProblemShape::difference`) is refused, never a panic.
#[test]
fn re_signed_checkpoints_of_another_shape_are_refused_without_a_panic() {
    let bnh = Bnh::new(BnhBox::Standard).unwrap();
    let mut nsga = Run::new(nsga2(), Rng::seed_from_u64(1), Termination::Iterations(5)).unwrap();
    nsga.step(&bnh).unwrap();
    nsga.step(&bnh).unwrap();
    let nsga_bytes = nsga.checkpoint().unwrap();
    let mut pso = Run::new(
        bbcmopso(),
        Rng::seed_from_u64(1),
        Termination::Iterations(5),
    )
    .unwrap();
    pso.step(&bnh).unwrap();
    pso.step(&bnh).unwrap();
    let pso_bytes = pso.checkpoint().unwrap();
    // The identity edit is accepted: the re-signing itself is right.
    assert!(Run::<Nsga2, Rng>::resume(&re_signed(&nsga_bytes, |_| {}), &bnh).is_ok());
    type Edit = fn(&mut serde_json::Value);
    let edits: [(&str, Edit, &str); 6] = [
        (
            "shortened lower bounds",
            |b| b["problem"]["lower"] = serde_json::json!([0.0]),
            "bounds of 1 and 2 values",
        ),
        (
            "shortened upper bounds",
            |b| b["problem"]["upper"] = serde_json::json!([]),
            "bounds of 2 and 0 values",
        ),
        (
            "longer bounds",
            |b| b["problem"]["lower"] = serde_json::json!([0.0, 0.0, 0.0]),
            "bounds of 3 and 2 values",
        ),
        (
            "a population of three variables",
            |b| {
                for key in ["population", "batch"] {
                    reshape(&mut b["optimizer"][key], "variables", 3);
                }
            },
            "the population has (variables, objectives, constraints) = (3, 2, 2)",
        ),
        (
            "a population of one objective",
            |b| {
                for key in ["population", "batch"] {
                    reshape(&mut b["optimizer"][key], "objectives", 1);
                }
            },
            "the population has (variables, objectives, constraints) = (2, 1, 2)",
        ),
        (
            "a swarm of three variables",
            |b| {
                for key in [
                    "swarm",
                    "personal_bests",
                    "feasible",
                    "infeasible",
                    "candidates",
                ] {
                    reshape(&mut b["optimizer"]["state"][key], "variables", 3);
                }
            },
            "the population has (variables, objectives, constraints) = (3, 2, 2)",
        ),
    ];
    for (what, edit, needle) in edits {
        let swarm = what.starts_with("a swarm");
        let bytes = re_signed(if swarm { &pso_bytes } else { &nsga_bytes }, edit);
        let outcome = std::panic::catch_unwind(|| {
            if swarm {
                Run::<BbCmopso, Rng>::resume(&bytes, &bnh).map(drop)
            } else {
                Run::<Nsga2, Rng>::resume(&bytes, &bnh).map(drop)
            }
        });
        match outcome {
            Ok(Err(MooError::InvalidCheckpoint { reason })) => {
                assert!(reason.contains(needle), "{what}: {reason}");
            }
            Ok(other) => panic!("{what}: expected a refusal, got {other:?}"),
            Err(_) => panic!("{what}: panicked"),
        }
    }
}

/// `StopReason`'s `Display` is a phrase a program can print ("stopped: ..."), one for each
/// reason.
#[test]
fn every_stop_reason_reads_as_a_phrase() {
    use skyfront_moo::StopReason;
    let reasons = [
        StopReason::Generations,
        StopReason::Evaluations,
        StopReason::WallTime,
        StopReason::Tolerance,
        StopReason::Observer,
        StopReason::Optimizer,
        StopReason::Caller,
    ];
    let phrases: std::collections::BTreeSet<String> =
        reasons.iter().map(ToString::to_string).collect();
    assert_eq!(phrases.len(), reasons.len());
    assert_eq!(
        StopReason::Generations.to_string(),
        "the generation limit was reached"
    );
    assert!(phrases.iter().all(|p| p.starts_with("the ")));
}
