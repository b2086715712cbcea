"""oaca.Robot against Pinocchio on the UR5 and the Panda, and against its own identities.

Tolerance: |ours - pinocchio| <= 1e-9 * max(1, |pinocchio|) for every element, the bound
the Rust validation uses (scripts/validate_pinocchio.py). Batches must equal the
one-state calls bit for bit.
"""

import numpy as np
import pytest

import oaca
from conftest import PANDA, UR5

TOL = 1e-9
STATES = 200


def close(ours, ref, what):
    ours, ref = np.asarray(ours), np.asarray(ref)
    assert ours.shape == ref.shape, f"{what}: shape {ours.shape} != {ref.shape}"
    err = np.max(np.abs(ours - ref) / np.maximum(1.0, np.abs(ref)))
    assert err <= TOL, f"{what}: error {err:.3g} > {TOL}"


def states(model, n, seed):
    """q within the position limits (±π where there are none), v, a and tau uniform."""
    rng = np.random.default_rng(seed)
    lo, hi = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    bad = ~np.isfinite(lo) | ~np.isfinite(hi) | (hi <= lo)
    lo[bad], hi[bad] = -np.pi, np.pi
    lo, hi = np.maximum(lo, -np.pi), np.minimum(hi, np.pi)
    q = rng.uniform(lo, hi, (n, model.nv))
    v = rng.uniform(-2, 2, (n, model.nv))
    a = rng.uniform(-5, 5, (n, model.nv))
    tau = rng.uniform(-10, 10, (n, model.nv))
    return q, v, a, tau


@pytest.mark.parametrize("urdf", [UR5, PANDA], ids=["ur5", "panda"])
def test_dynamics_and_kinematics_match_pinocchio(urdf):
    pin = pytest.importorskip("pinocchio")
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    robot = oaca.Robot.from_urdf(urdf)
    assert robot.joint_names == list(model.names[1:])
    assert (robot.nq, robot.nv) == (model.nq, model.nv)
    q, v, a, tau = states(model, STATES, seed=len(robot.joint_names))
    links = [robot.links[len(robot.links) // 2], robot.links[-1]]
    ref = {k: [] for k in ["rnea", "crba", "aba", "gravity"] + [f"fk {l}" for l in links]
           + [f"jacobian {l}" for l in links]}
    for s in range(STATES):
        ref["rnea"].append(pin.rnea(model, data, q[s], v[s], a[s]))
        m = pin.crba(model, data, q[s])
        ref["crba"].append(np.triu(m) + np.triu(m, 1).T)
        ref["aba"].append(pin.aba(model, data, q[s], v[s], tau[s]))
        ref["gravity"].append(pin.computeGeneralizedGravity(model, data, q[s]))
        pin.framesForwardKinematics(model, data, q[s])
        for link in links:
            f = model.getFrameId(link)
            ref[f"fk {link}"].append(data.oMf[f].homogeneous.copy())
            ref[f"jacobian {link}"].append(
                pin.computeFrameJacobian(model, data, q[s], f, pin.LOCAL_WORLD_ALIGNED))
    ours = {
        "rnea": robot.rnea(q, v, a),
        "crba": robot.crba(q),
        "aba": robot.aba(q, v, tau),
        "gravity": robot.gravity(q),
    }
    for link in links:
        ours[f"fk {link}"] = robot.fk(q, link)
        ours[f"jacobian {link}"] = robot.jacobian(q, link)
    for what, values in ours.items():
        close(values, np.array(ref[what]), what)
    # The tool point without an offset is the last link's frame.
    np.testing.assert_array_equal(robot.fk(q), robot.fk(q, robot.links[-1]))
    # A batch is the one-state calls, bit for bit.
    for s in (0, STATES - 1):
        np.testing.assert_array_equal(robot.rnea(q[s], v[s], a[s]), ours["rnea"][s])
        np.testing.assert_array_equal(robot.crba(q[s]), ours["crba"][s])
        np.testing.assert_array_equal(robot.aba(q[s], v[s], tau[s]), ours["aba"][s])
        np.testing.assert_array_equal(robot.jacobian(q[s], links[0]), ours[f"jacobian {links[0]}"][s])


def test_the_tool_offset_moves_the_point_along_the_link():
    plain = oaca.Robot.from_urdf(UR5)
    tool = oaca.Robot.from_urdf(UR5, tool="wrist_3_link", tool_offset=(0.0, 0.0, 0.1))
    q = np.array([0.3, -1.0, 1.2, -0.4, 0.8, 0.1])
    x = plain.fk(q, "wrist_3_link")
    expected = x[:3, 3] + 0.1 * x[:3, 2]
    np.testing.assert_allclose(tool.fk(q)[:3, 3], expected, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(tool.fk(q)[:3, :3], x[:3, :3])


def numeric_jacobian(robot, q, step=1e-6):
    """Central differences of the tool point's position."""
    cols = []
    for i in range(len(q)):
        dq = np.zeros_like(q)
        dq[i] = step
        cols.append((robot.fk(q + dq)[:3, 3] - robot.fk(q - dq)[:3, 3]) / (2 * step))
    return np.array(cols).T


@pytest.mark.parametrize("make", [oaca.Robot.two_link, lambda: oaca.Robot.from_urdf(UR5)],
                         ids=["two-link", "ur5"])
def test_identities_hold_for_every_model(make):
    robot = make()
    rng = np.random.default_rng(7)
    n = robot.nv
    q, v, a = rng.uniform(-1, 1, (3, 20, n))
    tau = robot.rnea(q, v, a)
    m = robot.crba(q)
    bias = robot.rnea(q, v, np.zeros_like(a))
    # Inverse dynamics is M a + bias, and forward dynamics inverts it.
    np.testing.assert_allclose(tau, np.einsum("nij,nj->ni", m, a) + bias, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(robot.aba(q, v, tau), a, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(robot.gravity(q), robot.rnea(q, 0 * v, 0 * a), rtol=1e-12,
                               atol=1e-12)
    np.testing.assert_allclose(m, np.transpose(m, (0, 2, 1)), rtol=0, atol=0)
    assert np.all(np.linalg.eigvalsh(m) > 0)
    # The Jacobian's linear rows are the derivative of the tool point.
    for s in range(3):
        np.testing.assert_allclose(robot.jacobian(q[s])[:3], numeric_jacobian(robot, q[s]),
                                   rtol=0, atol=1e-7)
    # fk is a rigid transform.
    x = robot.fk(q)
    np.testing.assert_allclose(np.einsum("nji,njk->nik", x[:, :3, :3], x[:, :3, :3]),
                               np.broadcast_to(np.eye(3), (20, 3, 3)), atol=1e-12)
    np.testing.assert_array_equal(x[:, 3], np.broadcast_to([0, 0, 0, 1.0], (20, 4)))


def test_the_two_link_arm_is_the_article_s():
    robot = oaca.Robot.two_link()
    assert (robot.nq, robot.nv, robot.links) == (2, 2, ["tool"])
    # Stretched out along x, the tip is at l1 + l2 = 2 m and gravity pulls along -y.
    np.testing.assert_allclose(robot.fk([0.0, 0.0])[:3, 3], [2.0, 0.0, 0.0], atol=1e-15)
    g = robot.gravity([0.0, 0.0])
    assert g[0] > g[1] > 0
    np.testing.assert_array_equal(oaca.Robot.two_link(gravity=0.0).gravity([0.3, 0.4]), [0, 0])


def test_a_batch_releases_the_gil():
    """The GIL is held only to copy the arrays in and out, a fraction of the call."""
    from conftest import longest_pause

    robot = oaca.Robot.from_urdf(UR5)
    q = np.random.default_rng(1).uniform(-1, 1, (200_000, 6))
    pause, elapsed = longest_pause(lambda: robot.aba(q, q, q))
    assert pause < elapsed / 2, (pause, elapsed)


def test_any_memory_order_gives_the_c_order_answer():
    """Transposed, Fortran-ordered and strided batches are read in their logical order."""
    robot = oaca.Robot.from_urdf(UR5)
    rng = np.random.default_rng(4)
    q = rng.uniform(-1, 1, (300, 6))
    expected = robot.rnea(q, q, q)
    for view in (np.asfortranarray(q), q.T.copy().T, np.repeat(q, 2, axis=0)[::2]):
        assert not view.flags.c_contiguous
        np.testing.assert_array_equal(robot.rnea(view, view, view), expected)
        np.testing.assert_array_equal(robot.gravity(view[:5]), robot.gravity(q[:5]))
    law = oaca.Oaca(40.0, 1e-3)
    e = np.array([[0.1, 0.2], [0.3, 0.4]]).T
    np.testing.assert_array_equal(law.update_many(e, 0 * e)[0],
                                  [[law.update(x, 0.0)[0] for x in row] for row in e])


def test_a_forked_child_computes_batches_after_its_parent_did():
    """No thread pool outlives a call, so a child forked after a batch has none to wait on."""
    import multiprocessing as mp

    robot = oaca.Robot.from_urdf(UR5)
    q = np.zeros((1000, 6))
    parent = robot.rnea(q, q, q)
    with mp.get_context("fork").Pool(1) as pool:
        child = pool.apply_async(_rnea_in_child, (q,)).get(timeout=60)
    np.testing.assert_array_equal(child, parent)


def _rnea_in_child(q):
    return oaca.Robot.from_urdf(UR5).rnea(q, q, q)


def test_an_empty_batch_gives_empty_results():
    robot = oaca.Robot.from_urdf(UR5)
    none = np.zeros((0, 6))
    assert robot.rnea(none, none, none).shape == (0, 6)
    assert robot.crba(none).shape == (0, 6, 6)
    assert robot.fk(none).shape == (0, 4, 4)
    assert robot.jacobian(none).shape == (0, 6, 6)
