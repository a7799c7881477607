"""``load(path, safe=True)`` unpickles nothing from the file; ``.npz`` replay buffers are pickle-free."""

import base64
import json
import zipfile
from pathlib import Path

import cloudpickle
import numpy as np
import pytest

from sb3_hrl2e import HAC, HIRO, HRL2E
from sb3_hrl2e.common.safe_load import UnsafeFieldError
from tests.toy_env import PointEnv, assert_same_networks_and_optimizers, deterministic_actions

SMALL = dict(policy_kwargs=dict(net_arch=[16, 16]), learning_starts=50, batch_size=16, buffer_size=1000, c=4, seed=0)
GATES = dict(gate_learning_starts=80, gate_batch_size=16)  # the Gates train (and their optimizer has a state) within 200 steps
FIXTURES = Path(__file__).parent / "fixtures" / "v0.1.0"


class CreatesMarker:
    """Unpickling this creates the file ``path`` (what a malicious agent file could do)."""

    def __init__(self, path):
        self.path = str(path)

    def __reduce__(self):
        return open, (self.path, "w")


def craft(source, target, fields):
    """A copy of the agent zip ``source`` whose ``data`` fields are replaced by ``fields``."""
    with zipfile.ZipFile(source) as archive:
        entries = {name: archive.read(name) for name in archive.namelist()}
    data = json.loads(entries["data"])
    data.update(fields)
    entries["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(target, "w") as archive:
        for name, content in entries.items():
            archive.writestr(name, content)
    return target


def pickled(obj, readable=None):
    """A ``data`` value as SB3 stores one it cannot write as JSON, with ``readable`` fields beside it."""
    return {":type:": str(type(obj)), ":serialized:": base64.b64encode(cloudpickle.dumps(obj)).decode(), **(readable or {})}


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    folder = tmp_path_factory.mktemp("agents")
    models = {}
    for cls in (HRL2E, HIRO, HAC):
        model = cls(PointEnv(), **SMALL, **(GATES if cls is HRL2E else {}))
        model.learn(200)
        model.save(folder / cls.__name__)
        models[cls] = (model, folder / f"{cls.__name__}.zip")
    return models


def test_pickled_payloads_that_readable_fields_replace_never_run(saved, tmp_path):
    _, path = saved[HRL2E]
    marker = tmp_path / "marker"
    data = json.loads(zipfile.ZipFile(path).read("data"))
    # every pickled field's payload becomes the marker, its readable description stays as SB3 wrote it
    poisoned = {key: {**value, ":serialized:": pickled(CreatesMarker(marker))[":serialized:"]}
                for key, value in data.items() if isinstance(value, dict) and ":serialized:" in value}
    assert {"policy_class", "observation_space", "action_space", "lr_schedule", "train_freq", "_last_obs"} <= set(poisoned)
    crafted = craft(path, tmp_path / "crafted.zip", poisoned)
    loaded = HRL2E.load(crafted, safe=True)
    assert not marker.exists()
    np.testing.assert_array_equal(deterministic_actions(loaded), deterministic_actions(saved[HRL2E][0]))
    with pytest.raises(ValueError):  # the crafted file is malicious: a normal load runs its payloads, then fails
        HRL2E.load(crafted)
    assert marker.exists()


@pytest.mark.parametrize("field, value, named", [
    ("action_noise", "marker", "action_noise"),
    ("policy_kwargs", "marker", "policy_kwargs"),
    ("learning_rate", "marker", "learning_rate"),
    ("observation_space", {":type:": "<class 'gymnasium.spaces.dict.Dict'>"}, "observation_space"),
    ("policy_class", {":type:": "<class 'abc.ABCMeta'>", "__module__": "somewhere.else"}, "policy_class"),
])
def test_fields_only_unpickling_could_restore_are_refused_by_name(saved, tmp_path, field, value, named):
    _, path = saved[HRL2E]
    marker = tmp_path / "marker"
    payload = pickled(CreatesMarker(marker)) if value == "marker" else {**value, **pickled(CreatesMarker(marker))}
    crafted = craft(path, tmp_path / "crafted.zip", {field: payload})
    with pytest.raises(UnsafeFieldError, match=f"field '{named}' cannot be loaded safely") as refusal:
        HRL2E.load(crafted, safe=True)
    assert refusal.value.field == named and "safe=False" in str(refusal.value)
    assert not marker.exists()


def test_the_zoos_constant_schedules_load_as_their_value(saved, tmp_path):
    """rl-baselines3-zoo turns a config's learning_rate into a ConstantSchedule, pickled with its readable val."""
    from stable_baselines3.common.utils import ConstantSchedule

    model, path = saved[HRL2E]
    marker = tmp_path / "marker"
    zoo_like = {**pickled(CreatesMarker(marker)), ":type:": str(ConstantSchedule), "val": 0.001}
    loaded = HRL2E.load(craft(path, tmp_path / "crafted.zip", {"learning_rate": zoo_like}), safe=True)
    assert loaded.learning_rate == 0.001 and loaded.lr_schedule(0.5) == 0.001 and not marker.exists()
    np.testing.assert_array_equal(deterministic_actions(loaded), deterministic_actions(model))


def test_summarised_bounds_are_refused(saved, tmp_path):
    _, path = saved[HRL2E]
    data = json.loads(zipfile.ZipFile(path).read("data"))
    space = {**data["action_space"], "low": "[-1. -1. ... -1.]"}
    with pytest.raises(UnsafeFieldError, match="field 'action_space'.*not printed in full"):
        HRL2E.load(craft(path, tmp_path / "crafted.zip", {"action_space": space}), safe=True)


@pytest.mark.parametrize("cls", [HRL2E, HIRO, HAC])
def test_safe_load_acts_like_a_normal_load_and_keeps_learning(saved, cls):
    model, path = saved[cls]
    normal, safe = cls.load(path), cls.load(path, safe=True)
    np.testing.assert_array_equal(deterministic_actions(safe), deterministic_actions(normal))
    assert_same_networks_and_optimizers(normal, safe)
    assert safe.observation_space == model.observation_space and safe.action_space == model.action_space
    assert type(safe.policy) is type(model.policy) and safe.goal_bound == model.goal_bound
    safe.set_env(PointEnv())
    safe.learn(100, reset_num_timesteps=False)
    assert safe.num_timesteps == 300 and safe.replay_buffer.size() >= 100  # (HAC adds hindsight transitions)


@pytest.mark.parametrize("name, cls", [("hrl2e", HRL2E), ("hiro", HIRO)])
def test_zips_of_version_0_1_0_load_safely_with_their_env_or_are_refused(name, cls):
    path = FIXTURES / f"{name}_point.zip"
    with pytest.raises(UnsafeFieldError, match="field 'goal_bound'.*before safe loading pickled it; pass env="):
        cls.load(path, safe=True)
    model = cls.load(path, env=PointEnv(), safe=True)
    np.testing.assert_allclose(deterministic_actions(model, n_steps=60), np.load(FIXTURES / f"{name}_point_actions.npy"),
                               rtol=0, atol=1e-6)
    assert model.goal_bound == [2.0, 2.0]


@pytest.mark.parametrize("cls", [HRL2E, HAC])
def test_npz_replay_buffers_round_trip_exactly(cls, tmp_path):
    model = cls(PointEnv(), **SMALL)
    model.learn(150)
    model.save_replay_buffer(tmp_path / "buffers.npz")
    other = cls(PointEnv(), **{**SMALL, "seed": 1})
    other.load_replay_buffer(tmp_path / "buffers.npz")
    for attr in model.replay_buffer_attributes.values():
        mine, theirs = vars(getattr(model, attr)), vars(getattr(other, attr))
        for key, value in mine.items():
            if isinstance(value, np.ndarray):
                np.testing.assert_array_equal(theirs[key], value, err_msg=f"{attr}.{key}")
            elif isinstance(value, (int, float, bool)):
                assert theirs[key] == value, f"{attr}.{key}"
    assert other.replay_buffer.pos == model.replay_buffer.pos > 0
    other.learn(50)  # the loaded buffers are the model's own objects, filled: learning goes on
    assert other.replay_buffer.size() >= model.replay_buffer.size() + 50


def test_npz_buffers_of_another_size_or_setting_are_refused(tmp_path):
    model = HRL2E(PointEnv(), **SMALL)
    model.learn(60)
    model.save_replay_buffer(tmp_path / "buffers.npz")
    with pytest.raises(ValueError, match="low_level buffer saved with buffer_size=1000, this model has 500"):
        HRL2E(PointEnv(), **{**SMALL, "buffer_size": 500}).load_replay_buffer(tmp_path / "buffers.npz")
    with pytest.raises(ValueError, match="saved with n_low_level_policies=3, but this model has n_low_level_policies=1"):
        HIRO(PointEnv(), **SMALL).load_replay_buffer(tmp_path / "buffers.npz")


def test_npz_buffer_file_with_a_pickled_array_is_refused_unread(tmp_path):
    model = HRL2E(PointEnv(), **SMALL)
    model.save_replay_buffer(tmp_path / "buffers.npz")
    marker = tmp_path / "marker"
    with np.load(tmp_path / "buffers.npz") as archive:
        arrays = {key: archive[key] for key in archive.files}
    arrays["low_level/observations"] = np.array([CreatesMarker(marker)], dtype=object)
    np.savez(tmp_path / "crafted.npz", **arrays)
    with pytest.raises(ValueError, match="allow_pickle=False"):
        HRL2E(PointEnv(), **SMALL).load_replay_buffer(tmp_path / "crafted.npz")
    assert not marker.exists()


def test_commands_load_safely_by_default(saved, tmp_path):
    from sb3_hrl2e.zoo import cli, enjoy

    _, path = saved[HRL2E]
    marker = tmp_path / "marker"
    crafted = craft(path, tmp_path / "crafted.zip", {"_last_obs": pickled(CreatesMarker(marker))})
    algo, model = cli.load_model(crafted, "hrl2e")
    assert algo == "hrl2e" and isinstance(model, HRL2E) and not marker.exists()
    cli.load_model(crafted, "hrl2e", safe=False)
    assert marker.exists()
    parser = cli.build_parser()
    for command in ("evaluate", "video", "trajectories"):
        assert parser.parse_args([command, "agent.zip"]).safe is True
        assert parser.parse_args([command, "agent.zip", "--no-safe"]).safe is False
    assert enjoy.zoo_argv(["--algo", "hiro"])[1] is True and enjoy.zoo_argv(["--no-safe"])[1] is False


def test_enjoy_loads_through_safe_loading(saved, tmp_path):
    import rl_zoo3.enjoy

    from sb3_hrl2e.zoo import register

    _, path = saved[HRL2E]
    marker = tmp_path / "marker"
    crafted = craft(path, tmp_path / "crafted.zip", {"_last_obs": pickled(CreatesMarker(marker))})
    try:
        register.register_algorithms(safe=True)
        assert isinstance(rl_zoo3.enjoy.ALGOS["hrl2e"].load(crafted, custom_objects={}, device="cpu"), HRL2E)
        assert not marker.exists()
    finally:
        register.register_algorithms()
    assert rl_zoo3.enjoy.ALGOS["hrl2e"] is HRL2E


def test_run_files_are_read_without_python_objects(tmp_path):
    import yaml

    from sb3_hrl2e.zoo.register import read_run_file

    zoo_written = tmp_path / "args.yml"
    zoo_written.write_text("!!python/object/apply:collections.OrderedDict\n- - - algo\n    - hrl2e\n  - - env\n    - hrl2e/AntMaze-v0\n")
    assert read_run_file(zoo_written) == {"algo": "hrl2e", "env": "hrl2e/AntMaze-v0"}
    marker = tmp_path / "marker"
    crafted = tmp_path / "config.yml"
    crafted.write_text(f"env: !!python/object/apply:builtins.open ['{marker}', 'w']\n")
    with pytest.raises(yaml.constructor.ConstructorError):
        read_run_file(crafted)
    assert not marker.exists()
