"""fk and jacobian called as the Python peers' users call them (bench/python_peers.py times these calls)."""
import os

import numpy as np
import pytest

import handarm


@pytest.fixture(scope="module")
def puma():
    return handarm.Model.from_urdf(os.path.join(os.environ["HANDARM_CONFIGS"], "robots", "puma560.urdf"))


def test_jacobian_point_defaults_to_none_and_equals_the_origin(puma):
    q = np.linspace(-0.5, 0.5, puma.nq)
    np.testing.assert_array_equal(puma.jacobian(q, "link6", None), puma.jacobian(q, "link6"))
    np.testing.assert_array_equal(puma.jacobian(q, "link6", [0.0, 0.0, 0.0]), puma.jacobian(q, "link6"))


def test_q_as_a_row_of_a_matrix_a_list_or_integers_gives_the_same_pose(puma):
    qs = np.tile(np.arange(puma.nq, dtype=float) * 0.1, (3, 1))
    expected = puma.fk(qs[1].copy(), "link6")
    np.testing.assert_array_equal(puma.fk(qs[1], "link6"), expected)
    np.testing.assert_array_equal(puma.fk(qs[:, 0:puma.nq][2], "link6"), expected)
    np.testing.assert_array_equal(puma.fk(list(qs[0]), "link6"), expected)
    assert puma.fk([0] * puma.nq, "link6").dtype == np.float64
    jac = puma.jacobian(qs[1], "link6")
    assert jac.shape == (6, puma.nq) and jac.dtype == np.float64


def test_q_of_two_dimensions_is_refused_with_a_clear_message(puma):
    with pytest.raises(ValueError, match="q: expected a vector of joint values, got an array of 2 dimensions"):
        puma.fk(np.zeros((1, puma.nq)), "link6")
    with pytest.raises(ValueError, match="q: expected a vector of joint values"):
        puma.jacobian(np.zeros((puma.nq, 1)), "link6")
