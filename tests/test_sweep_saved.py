"""A sweep saved before the experiment layer moved into ``sb3_hrl2e.zoo`` is continued by ``--resume``.

``fixtures/v0.1.0/sweep/`` holds the three Tune files of a one-trial sweep (HIRO on PointMaze, 300
steps) run by the code before the move (``sb3_hrl2e.sweep``): ``tuner.pkl``, the search algorithm's
``basic-variant-state-*.json`` and ``experiment_state-*.json``, each naming ``sb3_hrl2e.sweep.grid``
(and ``tuner.pkl`` ``sb3_hrl2e.sweep.progress``) in its pickles."""

import json
import pickle
import shutil
from pathlib import Path

import pytest

pytest.importorskip("ray")
from ray import cloudpickle, tune  # noqa: E402

from sb3_hrl2e.zoo.sweep import grid  # noqa: E402
from sb3_hrl2e.zoo.sweep.progress import SweepProgress  # noqa: E402
from sb3_hrl2e.zoo.sweep.saved import current_module, upgrade, upgrade_json  # noqa: E402
from sb3_hrl2e.zoo.sweep.trial import run_trial  # noqa: E402

FIXTURE = Path(__file__).parent / "fixtures" / "v0.1.0" / "sweep"
FILES = sorted(p.name for p in FIXTURE.iterdir())


@pytest.fixture
def earlier(tmp_path):
    """A copy of the earlier sweep's Tune experiment folder."""
    folder = tmp_path / "sweep"
    shutil.copytree(FIXTURE, folder)
    return folder


def _unpickled(value: dict):
    """A JSON object of Tune's, with a pickle under ``CLOUDPICKLE_FALLBACK`` loaded."""
    return cloudpickle.loads(bytes.fromhex(value["value"])) if value.get("_type") == "CLOUDPICKLE_FALLBACK" else value


def _trial(folder: Path) -> dict:
    """The state of the experiment's trial, as Tune reads it (its pickles loaded)."""
    (state,) = folder.glob("experiment_state-*.json")
    return json.loads(json.loads(state.read_text())["trial_data"][0][0], object_hook=_unpickled)


def test_the_mapping_moves_only_the_sweeps_earlier_path():
    assert current_module("sb3_hrl2e.sweep.grid") == "sb3_hrl2e.zoo.sweep.grid"
    assert current_module("sb3_hrl2e.sweep") == "sb3_hrl2e.zoo.sweep"
    for unchanged in ("sb3_hrl2e.zoo.sweep.grid", "sb3_hrl2e.sweeps", "sb3_hrl2e.hrl2e.policies", "ray.tune.tune_config"):
        assert current_module(unchanged) == unchanged


def test_the_earlier_files_do_not_load_as_they_are(earlier):
    assert FILES == ["basic-variant-state-2026-12-22_02-45-55.json", "experiment_state-2026-12-22_02-45-55.json", "tuner.pkl"]
    with pytest.raises(ModuleNotFoundError, match="sb3_hrl2e.sweep"):
        cloudpickle.loads((earlier / "tuner.pkl").read_bytes())
    with pytest.raises(ModuleNotFoundError, match="sb3_hrl2e.sweep"):
        _trial(earlier)


def test_upgrade_rewrites_the_three_files_under_todays_paths(earlier):
    assert upgrade(str(earlier)) == FILES
    tuner = cloudpickle.loads((earlier / "tuner.pkl").read_bytes())
    assert tuner["_tune_config"].trial_name_creator is grid.trial_name
    assert [type(c) for c in tuner["_run_config"].callbacks] == [SweepProgress]
    searcher = cloudpickle.loads(next(earlier.glob("basic-variant-state-*.json")).read_bytes())
    assert searcher["_uuid_prefix"]
    trial = _trial(earlier)
    assert trial["trial_name_creator"] is grid.trial_name and trial["config"]["algo"] == "hiro"
    for path in earlier.iterdir():
        assert b"sb3_hrl2e.sweep." not in path.read_bytes() and b"sb3_hrl2e.sweep.".hex().encode() not in path.read_bytes()


def test_upgrade_leaves_files_of_todays_paths_alone(earlier):
    upgrade(str(earlier))
    before = {path.name: path.read_bytes() for path in earlier.iterdir()}
    assert upgrade(str(earlier)) == []
    assert {path.name: path.read_bytes() for path in earlier.iterdir()} == before


def test_the_upgraded_sweep_restores_with_its_trial_and_callback(earlier):
    upgrade(str(earlier))
    tuner = tune.Tuner.restore(str(earlier), run_trial, resume_errored=True)
    (result,) = tuner.get_results()
    assert result.config["algo"] == "hiro" and result.config["seed"] == 0 and result.metrics["done"]


def test_upgrade_json_reaches_pickles_inside_json_documents_held_as_strings():
    old = pickle.dumps(grid.trial_name, protocol=0).replace(b"sb3_hrl2e.zoo.sweep", b"sb3_hrl2e.sweep")
    inner = json.dumps({"f": {"_type": "CLOUDPICKLE_FALLBACK", "value": old.hex()}, "n": 1})
    upgraded = upgrade_json({"trial_data": [[inner, "{}"]], "plain": "{not json"})
    assert upgraded["plain"] == "{not json" and upgraded["trial_data"][0][1] == "{}"
    inner = json.loads(upgraded["trial_data"][0][0])
    assert inner["n"] == 1 and cloudpickle.loads(bytes.fromhex(inner["f"]["value"])) is grid.trial_name
