//! The basics of `skyfront-uncertain`: Liu's uncertain variables, their moments, the
//! operational law, the fast path for weighted sums, chance measures and fitting.
//!
//! Run with `cargo run --example uncertain_basics`.
#![allow(clippy::print_stdout)]

use skyfront_uncertain::fit::{Family, least_squares};
use skyfront_uncertain::{
    Argument, Distribution, Exponential, Linear, Lognormal, MonotoneFunction, MonotoneSum, Normal,
    Transformed, UncertaintyDistribution,
};

fn main() -> anyhow::Result<()> {
    // The paper's variables (Section 6, Tables 2-3).
    let fuel = Linear::new(4.36, 7.59)?; // xi_fl, per km
    let fuel_offset = Normal::new(12.31, 2.17)?; // xi'_fl
    let height_cost = Normal::new(5.32, 2.13)?; // xi_hg
    let height_offset = Exponential::new(0.27)?; // xi'_hg
    let radar = Normal::new(4.39, 1.23)?; // radar I radius

    println!("== closed forms against quadrature (Theorem 2) ==");
    let variables: [(&str, Distribution); 4] = [
        ("L(4.36, 7.59)", fuel.into()),
        ("N(12.31, 2.17)", fuel_offset.into()),
        ("E(0.27)", height_offset.into()),
        ("LOGN(1, 0.5)", Lognormal::new(1.0, 0.5)?.into()),
    ];
    for (name, d) in &variables {
        println!(
            "{name:>15}: E = {:.12} (numeric {:.12}), V = {:.12} (numeric {:.12})",
            d.expected_value()?,
            d.numeric_expected_value()?,
            d.variance()?,
            d.numeric_variance()?,
        );
    }
    // Liu's normal is a logistic curve, not a Gaussian: Phi(e + sigma) = 0.860, not 0.841.
    println!(
        "N(0, 1): Phi(1) = {:.6} (a Gaussian would give 0.841345)",
        Normal::new(0.0, 1.0)?.cdf(1.0)
    );
    // The lognormal of the paper's Section 6 has no expected value:
    match Lognormal::new(12.31, 2.17)?.expected_value() {
        Ok(e) => println!("unexpected: {e}"),
        Err(error) => println!("LOGN(12.31, 2.17): {error}"),
    }

    println!("\n== operational law (Theorem 1) ==");
    // f = xi_fl * L + xi'_fl for a 150 km path: increasing in both.
    let f1 = MonotoneFunction::new(
        vec![
            Argument::increasing(fuel),
            Argument::increasing(fuel_offset),
        ],
        |x: &[f64]| 150.0 * x[0] + x[1],
    )?;
    println!(
        "f1 = 150 xi_fl + xi'_fl: E = {:.6}, sigma = {:.6}, Psi^-1(0.9) = {:.6}, M{{f1 <= 1000}} = {:.6}",
        f1.expected_value()?,
        f1.std_dev()?,
        f1.inverse(0.9)?,
        f1.chance_at_most(1000.0)?,
    );

    println!("\n== fast path for sum_j A_j g_j(xi_j) + c ==");
    let sum = MonotoneSum::new([
        Transformed::identity(height_cost),
        Transformed::identity(height_offset),
        Transformed::clamped_power(radar, 4.0)?,
    ])?;
    let coefficients = [12.5, 0.9, 1e-4];
    let moments = sum.moments(&coefficients, 0.0)?;
    let direct = sum.weighted(&coefficients, 0.0)?.numeric_moments()?;
    println!(
        "E = {:.12} (direct quadrature {:.12}), sigma = {:.12} (direct {:.12})",
        moments.expected_value,
        direct.expected_value,
        moments.std_dev(),
        direct.std_dev(),
    );
    let weighted = sum.weighted(&coefficients, 0.0)?;
    let bound = weighted.belief_level_inverse(0.95)?;
    println!(
        "chance constraint: the smallest x with M{{f <= x}} >= 0.95 is {bound:.6} (check {:.6})",
        weighted.chance_at_most(bound)
    );

    println!("\n== uncertain statistics (least squares) ==");
    let expert = [
        (3.0, 0.1),
        (4.0, 0.35),
        (4.5, 0.55),
        (5.5, 0.8),
        (7.0, 0.97),
    ];
    let fit = least_squares(Family::Normal, &expert)?;
    println!(
        "normal fit to {expert:?}: {:?}, sum of squares {:.3e}",
        fit.distribution, fit.sum_of_squares
    );
    Ok(())
}
