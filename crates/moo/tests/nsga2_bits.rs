//! Whole NSGA-II runs pinned bit for bit: a digest of every variable, objective, violation,
//! rank and crowding distance of the final population, for problems with two objectives
//! (the sweep and the sort-free crowding path), constraints (infeasible levels) and three
//! objectives (ENS-SS and the general crowding). The digests were first taken before the
//! survival was rewritten for speed (issue 16) and held through every speed-up since; issue
//! 24's eighth round changed them once, on purpose: survival writes the survivors in the sort's
//! lexicographic order instead of front by front (the next sort merges the parents' sorted
//! keys), and crowding ties and the cut's ties go by position in that order instead of by
//! index (`docs/moo.md`). A change of any bit anywhere in 250 generations changes them.
//! Update them only for a deliberate, documented change of the algorithm.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use skyfront_moo::problems;
use skyfront_moo::{Nsga2, Nsga2Params, Optimizer, Problem, Termination, run};

/// FNV-1a over the 64-bit words.
fn digest(words: impl IntoIterator<Item = u64>) -> u64 {
    let mut hash = 0xcbf2_9ce4_8422_2325_u64;
    for word in words {
        for byte in word.to_le_bytes() {
            hash ^= u64::from(byte);
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    hash
}

fn run_digest(name: &str, seed: u64, generations: usize) -> u64 {
    let problem = problems::by_name(name).unwrap();
    let problem: &dyn Problem = &*problem;
    let mut optimizer = Nsga2::new(Nsga2Params::default()).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    run(
        &mut optimizer,
        problem,
        &mut rng,
        &Termination::Generations(generations),
    )
    .unwrap();
    let population = Optimizer::<dyn Problem, Xoshiro256PlusPlus>::population(&optimizer);
    let words = population
        .all_variables()
        .iter()
        .chain(population.all_objectives())
        .chain(population.violations())
        .chain(optimizer.crowding_distances())
        .map(|x| x.to_bits())
        .chain(optimizer.ranks().iter().map(|&r| r as u64));
    let value = digest(words);
    println!("{name} seed {seed} generations {generations}: {value:#018x}");
    value
}

#[test]
fn bnh_run_is_pinned() {
    assert_eq!(run_digest("bnh", 7, 250), 0x9b1e_84c7_e2b3_d420);
}

#[test]
fn osy_run_is_pinned() {
    assert_eq!(run_digest("osy", 7, 250), 0x662f_53b5_ac34_a500);
}

#[test]
fn zdt1_run_is_pinned() {
    assert_eq!(run_digest("zdt1", 7, 250), 0xdadc_4708_678f_0aaa);
}

#[test]
fn dtlz2_run_is_pinned() {
    assert_eq!(run_digest("dtlz2", 7, 100), 0x5351_2a62_e69b_feff);
}
