"""`eval_nodes` feeds the Geometry node's Incoming/Parametric/Backfacing/Pointiness/Random
Per Island and Texture Coordinate's Camera/Window outputs from its keyword inputs (what a
test compares against Cycles' own evaluation), and refuses inputs of the wrong length."""
import numpy as np
import pytest

import penumbra

N = 64
RNG = np.random.default_rng(5)


def _material(vec_node, vec_out, float_out):
    # base_color <- a vector output, roughness <- a float output of the same node list
    return {
        "type": "principled",
        "nodes": [{"type": "geometry"}, {"type": "tex_coord"}],
        "inputs": {"base_color": [vec_node, vec_out], "roughness": [0, float_out]},
    }


def _pts():
    return RNG.uniform(-3, 3, (N, 3)).astype(np.float32)


@pytest.mark.parametrize("vec_node,vec_out", [(0, "incoming"), (0, "parametric"), (1, "camera"), (1, "window")])
def test_vector_inputs_reach_their_outputs(vec_node, vec_out):
    uv = RNG.uniform(0, 1, (N, 2)).astype(np.float32)
    v = _pts()
    got = penumbra.eval_nodes(_material(vec_node, vec_out, "pointiness"), uv, **{vec_out: v})
    np.testing.assert_array_equal(got["base_color"], v)
    # what was not given reads 0
    np.testing.assert_array_equal(got["roughness"], 0.0)


@pytest.mark.parametrize("out", ["pointiness", "random_per_island", "backfacing"])
def test_float_inputs_reach_their_outputs(out):
    uv = RNG.uniform(0, 1, (N, 2)).astype(np.float32)
    x = RNG.uniform(0, 1, N).astype(np.float32)
    if out == "backfacing":
        x = (x > 0.5).astype(np.float32)
    got = penumbra.eval_nodes(_material(0, "incoming", out), uv, **{out: x})
    np.testing.assert_array_equal(got["roughness"], np.repeat(x[:, None], 3, axis=1))


def test_wrong_lengths_are_refused_naming_the_input():
    uv = np.zeros((N, 2), np.float32)
    with pytest.raises(ValueError, match="pointiness"):
        penumbra.eval_nodes(_material(0, "incoming", "pointiness"), uv, pointiness=np.zeros(N - 1, np.float32))
    with pytest.raises(ValueError, match="incoming"):
        penumbra.eval_nodes(_material(0, "incoming", "pointiness"), uv, incoming=np.zeros((N, 2), np.float32))


def test_incoming_defaults_to_the_normal():
    uv = np.zeros((N, 2), np.float32)
    n = _pts()
    got = penumbra.eval_nodes(_material(0, "incoming", "pointiness"), uv, normal=n)
    np.testing.assert_array_equal(got["base_color"], n)
