"""oaca.Oaca and oaca.StatefulOaca against the Rust law, bit for bit.

`oaca axis` runs the stateful axis in exact error space and prints every period's state
and command with shortest round-trip floats. Feeding the same states to the Python axis
must give the same commands and laws exactly (tolerance 0). The starts are stratified
where the law is hardest: on and around the overshoot region's boundary `de = -alpha e/2`,
at the arrival box's edge, at rest, with tight acceleration bounds, at alpha*h = 1 (the
edge of the guarantee's range) and at the largest margin, over 18 orders of magnitude.
"""

import csv
import io
import itertools

import numpy as np
import pytest

import oaca

PERIODS = 40

# (alpha, period, accel_bound, position_tolerance, margin)
PARAMETERS = [
    (40.0, 1e-3, None, 0.0, 0.0),
    (1000.0, 1e-3, None, 0.0, 0.0),  # alpha h = 1
    (1000.0, 1e-3, 50.0, 1e-6, 0.5),  # and the largest margin
    (10.0, 1e-3, 2.0, 1e-6, 0.0),  # a tight bound
    (4.0, 1e-2, 1e3, 0.0, 0.2),
    (0.5, 2e-3, None, 1e-3, 0.0),
]


def starts(alpha, tolerance, seed):
    """Stratified starts, then random ones with log-uniform magnitudes."""
    out = []
    for e in (1e-9, 1e-6, tolerance or 1e-4, 1e-3, 0.3, 1.0, 1e3, 1e6):
        for sign in (1.0, -1.0):
            # Around the boundary de = -alpha e/2, inside and outside it, and moving away.
            for c in (0.0, 0.25, 0.4999999, 0.5, 0.5000001, 0.7, 1.0, 5.0, 100.0, -1.0):
                out.append((sign * e, -sign * c * alpha * e))
    out += [(0.0, 1.0), (0.0, -1e-6), (0.0, 0.0), (tolerance, -alpha * tolerance),
            (tolerance, -alpha * tolerance * 1.0000001)]
    rng = np.random.default_rng(seed)
    for _ in range(30):
        e = rng.choice([-1, 1]) * 10 ** rng.uniform(-8, 3)
        de = rng.choice([-1, 1]) * 10 ** rng.uniform(-8, 4)
        out.append((e, de))
    return out


def rust_axis(oaca_cli, params, e0, de0):
    alpha, period, bound, tolerance, margin = params
    args = ["axis", "--alpha", alpha, "--period", period, "--position-tolerance", tolerance,
            "--margin", margin, "--e0", repr(float(e0)), "--de0", repr(float(de0)), "--periods", PERIODS]
    if bound is not None:
        args += ["--accel-bound", bound]
    rows = list(csv.DictReader(io.StringIO(oaca_cli(*args).stdout)))
    return (np.array([float(r["e"]) for r in rows]), np.array([float(r["de"]) for r in rows]),
            np.array([float(r["dde"]) for r in rows]), [r["law"] for r in rows])


@pytest.mark.parametrize("params", PARAMETERS, ids=lambda p: "alpha={} h={} A={} T={} m={}".format(*p))
def test_the_python_law_is_the_rust_law(oaca_cli, params):
    alpha, period, bound, tolerance, margin = params
    law = oaca.Oaca(alpha, period, bound, tolerance, margin)
    first = []
    for e0, de0 in starts(alpha, tolerance, seed=PARAMETERS.index(params)):
        e, de, dde, laws = rust_axis(oaca_cli, params, e0, de0)
        axis = oaca.StatefulOaca(alpha, period, bound, tolerance, margin)
        ours = [axis.update(x, dx) for x, dx in zip(e, de)]
        assert [c for c, _ in ours] == list(dde), f"start ({e0!r}, {de0!r})"
        assert [name for _, name in ours] == laws, f"start ({e0!r}, {de0!r})"
        # The array form runs the same periods.
        many, codes = oaca.StatefulOaca(alpha, period, bound, tolerance, margin).update_many(e, de)
        np.testing.assert_array_equal(many, dde)
        assert list(oaca.law_names(codes)) == laws
        first.append((e[0], de[0], dde[0], laws[0]))
    # A fresh axis's first command is the stateless law's.
    e, de, dde, laws = map(np.array, zip(*first))
    many, codes = law.update_many(e, de)
    np.testing.assert_array_equal(many, dde.astype(float))
    assert list(oaca.law_names(codes)) == list(laws)
    assert [law.update(x, dx) for x, dx in zip(e, de)] == list(zip(many, laws))


def test_update_many_keeps_the_shape_and_matches_update():
    law = oaca.Oaca(40.0, 1e-3, accel_bound=100.0)
    rng = np.random.default_rng(3)
    e, de = rng.normal(size=(2, 4, 5)) * [[1.0], [10.0], [1e-3], [1e3]]
    dde, codes = law.update_many(e, de)
    assert dde.shape == codes.shape == (4, 5) and codes.dtype == np.uint8
    for i, j in itertools.product(range(4), range(5)):
        assert law.update(e[i, j], de[i, j]) == (dde[i, j], oaca.LAWS[codes[i, j]])
    # Large arrays run with the GIL released, and give the same.
    big_e, big_de = np.tile(e.ravel(), 300), np.tile(de.ravel(), 300)
    np.testing.assert_array_equal(law.update_many(big_e, big_de)[0], np.tile(dde.ravel(), 300))


def test_a_stateful_axis_finishes_a_stop_and_reset_forgets_it():
    axis = oaca.StatefulOaca(40.0, 1e-3)
    e, de, seen = 1.0, -30.0, set()
    for _ in range(2000):
        dde, name = axis.update(e, de)
        seen.add(name)
        e, de = e + de * 1e-3 + 0.5 * dde * 1e-6, de + dde * 1e-3
        assert e >= 0.0, "the axis crossed zero"
    assert {"cea", "stop"} <= seen and abs(e) < 1e-9
    axis.reset()
    assert axis.update(0.0, 0.0) == (0.0, "pd")
    assert repr(axis.law) == ("oaca.Oaca(alpha=40, period=0.001, accel_bound=None, "
                              "position_tolerance=0, margin=0, disturbance=0)")


@pytest.mark.parametrize("args, message", [
    ((1000.0, 1e-2), "alpha times the period must be at most 1"),
    ((0.0, 1e-3), "alpha"),
    ((float("nan"), 1e-3), "alpha"),
    ((10.0, -1.0), "period"),
    ((10.0, 1e-3, -1.0), "accel_bound must be positive"),
    ((10.0, 1e-3, None, -1.0), "position_tolerance"),
    ((10.0, 1e-3, None, 0.0, 0.6), "margin"),
    ((10.0, 1e-3, 10.0, 0.0, 0.5, 5.0), "disturbance must be below"),
    ((10.0, 1e-3, None, 0.0, 0.0, -1.0), "disturbance"),
])
def test_bad_parameters_are_named(args, message):
    with pytest.raises(ValueError, match=message):
        oaca.Oaca(*args)
    with pytest.raises(ValueError, match=message):
        oaca.StatefulOaca(*args)


def test_a_disturbance_ends_the_stop_in_its_band():
    # delta <= (1 - m) A / 3: the band is delta h^2, and the pure push-on w = -delta reaches it.
    h, delta = 1e-3, 5.0
    axis = oaca.StatefulOaca(40.0, h, accel_bound=100.0, disturbance=delta)
    assert axis.law.band == delta * h * h and axis.law.disturbance == delta
    e, de, lowest, name = 0.2, -3.0, 0.0, None
    for _ in range(3000):
        dde, name = axis.update(e, de)
        a = dde - delta
        e, de = e + de * h + 0.5 * a * h * h, de + a * h
        lowest = min(lowest, e)
    assert name == "band" and -delta * h * h * (1 + 1e-9) <= lowest < 0.0
    assert "band" in oaca.LAWS


def test_bad_states_are_refused():
    law = oaca.Oaca(10.0, 1e-3)
    with pytest.raises(ValueError, match="^e is NaN"):
        law.update(float("nan"), 0.0)
    with pytest.raises(ValueError, match=r"de\[1\] is inf"):
        law.update_many([0.0, 1.0], [0.0, float("inf")])
    with pytest.raises(ValueError, match=r"same shape, got \(2,\) and \(3,\)"):
        law.update_many([0.0, 1.0], [0.0, 1.0, 2.0])
    with pytest.raises((TypeError, ValueError)):
        law.update_many(["a"], [0.0])
