"""The plain-JAX networks and msgpack files are those of the flax code they replace (46baee6).

``data/network_reference.json`` holds what the flax networks computed (``make_network_reference.py``):
committed policies and checkpoints must give the same outputs, fresh learner states the same bytes.
Where flax is installed (the ``bench`` extra), the networks are also traced against the flax
modules themselves (``flax_networks.py``) and the bytes compared with ``flax.serialization``'s.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
from pathlib import Path

import jax
import numpy as np
import pytest

from sesac.agents import networks, serialization
from sesac.agents.ppo import PPOLearner
from sesac.agents.sac import SACLearner
from sesac.evaluation import load_policy
from sesac.run_folder import POLICY_FILE

from tests.agents.make_network_reference import (
    ACTION_DIM, CHECKPOINTS, INIT_CASES, OBS_SHAPE, OUT, POLICIES, ROOT, agent_config, every_leaf_kind,
    restored_learner, sha256, unit_actions, windows,
)
from tests.agents.make_checkpoint_states import state_dir

REFERENCE = json.loads(OUT.read_text())

# The reference outputs were computed op by op on this project's machine; the same parameters
# and program give the same bits there (checked when they were made), and a CPU with other
# vector units may round a dot product differently in the last place.
CLOSE = dict(rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("run", POLICIES)
def test_committed_policies_give_the_actions_of_the_flax_networks(run):
    actor, params = load_policy(ROOT / run, OBS_SHAPE, ACTION_DIM)
    mean, log_std = actor.apply(params, windows())
    np.testing.assert_allclose(np.asarray(mean), REFERENCE["policies"][run]["mean"], **CLOSE)
    np.testing.assert_allclose(np.asarray(log_std), REFERENCE["policies"][run]["log_std"], **CLOSE)


@pytest.mark.parametrize("run", CHECKPOINTS)
def test_committed_checkpoints_restore_to_the_flax_networks(run):
    learner = restored_learner(run)
    ref = REFERENCE["checkpoints"][run]
    s, nets = learner.state, learner.nets
    mean, log_std = nets.actor.apply(s.actor_params, windows())
    np.testing.assert_allclose(np.asarray(mean), ref["mean"], **CLOSE)
    np.testing.assert_allclose(np.asarray(log_std), ref["log_std"], **CLOSE)
    np.testing.assert_allclose(np.asarray(nets.critic.apply(s.critic_params, windows(), unit_actions())), ref["q"], **CLOSE)
    assert float(s.log_alpha) == ref["log_alpha"] and learner.env_steps == ref["env_steps"]


def _fresh_learner(name: str):
    algorithm, network, seed = INIT_CASES[name]
    learner_class = SACLearner if algorithm == "sac" else PPOLearner
    return learner_class(agent_config(algorithm, network), OBS_SHAPE, ACTION_DIM, seed)


@pytest.mark.parametrize("name", INIT_CASES)
def test_fresh_learner_states_are_the_flax_ones_byte_for_byte(name):
    """Parameters drawn from the same seed as flax drew them, and optimizer states, in flax's
    layout and key order: the msgpack bytes of the whole state are the same."""
    learner = _fresh_learner(name)
    assert sha256(serialization.to_bytes(learner.state)) == REFERENCE["init"][name]["state_sha256"]
    assert sha256(serialization.to_bytes(learner.actor_params)) == REFERENCE["init"][name]["actor_sha256"]


def test_msgpack_bytes_of_every_leaf_kind_are_flaxs():
    assert sha256(serialization.to_bytes(every_leaf_kind())) == REFERENCE["msgpack"]["every_leaf_kind_sha256"]


def test_every_committed_policy_file_reads_and_writes_back_byte_for_byte():
    files = sorted(ROOT.glob(f"results/**/{POLICY_FILE}"))
    assert len(files) >= len(POLICIES)
    for path in files:
        data = path.read_bytes()
        assert serialization.to_bytes(serialization.msgpack_restore(data)) == data, path


def test_a_committed_checkpoint_state_reads_and_writes_back_byte_for_byte():
    data = (state_dir(CHECKPOINTS[0]) / "learner.msgpack").read_bytes()
    assert serialization.to_bytes(serialization.msgpack_restore(data)) == data


def test_from_bytes_takes_the_templates_structure_and_rejects_another():
    tree = {"b": np.arange(3, dtype=np.float32), "a": (np.zeros(2, np.int32), {"x": np.float32(1.0)})}
    back = serialization.from_bytes(tree, serialization.to_bytes(tree))
    assert list(back) == ["b", "a"] and isinstance(back["a"], tuple)
    np.testing.assert_array_equal(back["b"], tree["b"])
    assert back["a"][1]["x"] == np.float32(1.0) and back["a"][1]["x"].dtype == np.float32
    with pytest.raises(ValueError, match="missing"):
        serialization.from_bytes({**tree, "c": np.zeros(1)}, serialization.to_bytes(tree))
    with pytest.raises(ValueError, match="items"):
        serialization.from_bytes({"b": tree["b"], "a": (tree["a"][0],)}, serialization.to_bytes(tree))


def test_check_like_names_the_first_leaf_of_another_shape_or_dtype():
    tree = {"w": np.zeros((3, 2), np.float32), "n": (np.int32(4), 7)}
    serialization.check_like(tree, serialization.from_bytes(tree, serialization.to_bytes(tree)))
    wider = {"w": np.zeros((3, 5), np.float32), "n": (np.int32(4), 7)}
    with pytest.raises(ValueError, match=r"the checkpoint's \['w'\] is float32\[3, 5\], this run's is float32\[3, 2\]"):
        serialization.check_like(tree, serialization.from_bytes(tree, serialization.to_bytes(wider)))
    other = {"w": np.zeros((3, 2), np.float32), "n": (np.int64(4), 7)}
    with pytest.raises(ValueError, match=r"\['n'\]\[0\] is int64\[\], this run's is int32\[\]"):
        serialization.check_like(tree, serialization.from_bytes(tree, serialization.to_bytes(other)))


# ---- against flax itself, where it is installed ----------------------------------------------------
def _flax():
    return pytest.importorskip("flax.serialization"), pytest.importorskip("tests.agents.flax_networks")


def test_flax_reads_and_writes_the_same_bytes():
    flax_serialization, _ = _flax()
    for name in INIT_CASES:
        state = _fresh_learner(name).state
        data = serialization.to_bytes(state)
        assert flax_serialization.to_bytes(state) == data
        back = flax_serialization.from_bytes(state, data)
        assert jax.tree_util.tree_structure(back) == jax.tree_util.tree_structure(state)
    assert flax_serialization.to_bytes(every_leaf_kind()) == serialization.to_bytes(every_leaf_kind())


def _paths(tree, prefix=()):
    for key, value in tree.items():
        if isinstance(value, dict):
            yield from _paths(value, (*prefix, key))
        else:
            yield (*prefix, key), value


def _same_params(ours, theirs):
    """The same keys in the same order, and the same bits in every leaf."""
    ours, theirs = list(_paths(ours)), list(_paths(theirs))
    assert [p for p, _ in ours] == [p for p, _ in theirs]
    for (path, a), (_, b) in zip(ours, theirs):
        a, b = np.asarray(a), np.asarray(b)
        assert (a.dtype, a.shape) == (b.dtype, b.shape) and a.tobytes() == b.tobytes(), path


@pytest.mark.parametrize("hidden_sizes, channels", list(itertools.product([(32, 16, 8), (8,)], [1, 0, 3])))
def test_the_networks_are_the_flax_modules_in_parameters_and_program(hidden_sizes, channels):
    """Same key, same parameters; same parameters, the same traced program (so the same numbers)."""
    _, flax_networks = _flax()
    key = jax.random.PRNGKey(3)
    obs = windows(3)
    act = unit_actions(3)
    pairs = [
        (networks.Actor(ACTION_DIM, hidden_sizes, channels, -20.0, 2.0, sds),
         flax_networks.Actor(ACTION_DIM, hidden_sizes, channels, -20.0, 2.0, sds), (obs,))
        for sds in (True, False)
    ] + [
        (ours(hidden_sizes, channels, layer_norm), theirs(hidden_sizes, channels, layer_norm), (obs, act))
        for ours, theirs in ((networks.TwinCritic, flax_networks.TwinCritic), (networks.Critic, flax_networks.Critic))
        for layer_norm in (False, True)
    ] + [(networks.ValueNet(hidden_sizes, channels), flax_networks.ValueNet(hidden_sizes, channels), (obs,))]
    for ours, theirs, inputs in pairs:
        shapes = (OBS_SHAPE, ACTION_DIM)[: len(inputs)]
        params = ours.init(key, *shapes)
        _same_params(params, theirs.init(key, *inputs))
        assert str(jax.make_jaxpr(ours.apply)(params, *inputs)) == str(jax.make_jaxpr(theirs.apply)(params, *inputs)), ours


def test_the_sac_update_traces_to_the_same_program_with_either_networks():
    """The whole jitted SAC step, lowered, is the same text with the flax networks in it."""
    _, flax_networks = _flax()
    from sesac.agents import sac

    from tests.agents.make_update_reference import reference_inputs

    nets = sac.make_nets(ACTION_DIM, sac=dataclasses.replace(sac.SACConfig(), tau=5e-3))
    network = agent_config("sac", {}).network
    flax_nets = nets._replace(
        actor=flax_networks.Actor(ACTION_DIM, tuple(network.hidden_sizes), network.encoder_channels,
                                  network.log_std_min, network.log_std_max, True),
        critic=flax_networks.TwinCritic(tuple(network.hidden_sizes), network.encoder_channels),
    )
    state = sac.init_state(nets, jax.random.PRNGKey(0), OBS_SHAPE)
    args = (state, reference_inputs(8), jax.random.PRNGKey(1))
    lower = lambda n: sac.update.lower(*args, nets=n, tune_alpha=True).as_text()  # noqa: E731
    assert lower(nets) == lower(flax_nets)
