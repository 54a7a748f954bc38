"""The uncertainty distributions against closed forms computed here."""

import math

import pytest

from skyfront import Distribution


def test_normal_closed_forms():
    d = Distribution.normal(4.39, 1.23)
    assert d.family == "normal"
    x = 5.0
    assert d.cdf(x) == pytest.approx(1 / (1 + math.exp(math.pi * (4.39 - x) / (math.sqrt(3) * 1.23))), rel=1e-14)
    alpha = 0.9
    assert d.inverse(alpha) == pytest.approx(4.39 + 1.23 * math.sqrt(3) / math.pi * math.log(alpha / (1 - alpha)), rel=1e-14)
    assert d.expected_value() == pytest.approx(4.39, rel=1e-14)
    assert d.variance() == pytest.approx(1.23**2, rel=1e-12)
    assert d.std_dev() == pytest.approx(1.23, rel=1e-12)
    assert d.chance_at_least(x) == pytest.approx(1 - d.cdf(x), rel=1e-14)


def test_linear_closed_forms():
    d = Distribution.linear(4.36, 7.59)
    assert d.cdf(5.0) == pytest.approx((5.0 - 4.36) / (7.59 - 4.36))
    assert d.inverse(0.25) == pytest.approx(4.36 + 0.25 * (7.59 - 4.36))
    assert d.expected_value() == pytest.approx((4.36 + 7.59) / 2)
    assert d.variance() == pytest.approx((7.59 - 4.36) ** 2 / 12, rel=1e-12)


def test_zigzag_expected_value():
    d = Distribution.zigzag(1.0, 2.0, 4.0)
    assert d.expected_value() == pytest.approx((1.0 + 2 * 2.0 + 4.0) / 4)
    assert d.cdf(2.0) == pytest.approx(0.5)


@pytest.mark.parametrize(
    "d",
    [
        Distribution.linear(0.0, 2.0),
        Distribution.zigzag(1.0, 2.0, 4.0),
        Distribution.normal(1.0, 0.5),
        Distribution.lognormal(1.0, 0.5),
        Distribution.exponential(0.27),
        Distribution.empirical([(1.0, 0.1), (2.0, 0.5), (3.0, 0.9)]),
    ],
)
def test_inverse_inverts_the_distribution(d):
    # Inside the empirical points' levels (0.1 to 0.9): outside them Phi jumps (atoms).
    for alpha in [0.15, 0.3, 0.5, 0.8, 0.85]:
        assert d.cdf(d.inverse(alpha)) == pytest.approx(alpha, abs=1e-9)


def test_constant_chances():
    d = Distribution.constant(2.0)
    assert d.chance_at_most(2.0) == 1.0 and d.chance_less_than(2.0) == 0.0
    assert d.expected_value() == 2.0 and d.variance() == 0.0


def test_bad_parameters_are_value_errors():
    with pytest.raises(ValueError, match="sigma"):
        Distribution.normal(1.0, -1.0)
    with pytest.raises(ValueError):
        Distribution.linear(2.0, 1.0)
    with pytest.raises(ValueError):
        Distribution.normal(0.0, 1.0).inverse(1.5)
