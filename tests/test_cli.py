"""The ``sb3-hrl2e`` command: plot on a fixture of zoo evaluation logs, video, evaluate errors."""

import json
import shutil
import subprocess
import zipfile

import numpy as np
import pytest

from sb3_hrl2e import HRL2E
from sb3_hrl2e.zoo.cli import build_parser, latest_model, load_model
from sb3_hrl2e.zoo.cli import main as cli_main
from sb3_hrl2e.zoo.plots import plot_success
from sb3_hrl2e.zoo.runs import load_success_curves
from sb3_hrl2e.zoo.video import count_frames


def _write_logs(folder, algo, env_name, seed, rates, episodes=4):
    run = folder / algo / f"{env_name}_{seed + 1}"
    run.mkdir(parents=True)
    timesteps = np.arange(1, len(rates) + 1) * 10_000
    successes = np.array([[i < round(r * episodes) for i in range(episodes)] for r in rates])
    np.savez(run / "evaluations.npz", timesteps=timesteps, results=-np.ones((len(rates), episodes)),
             ep_lengths=np.full((len(rates), episodes), 500), successes=successes)


@pytest.fixture
def logs(tmp_path):
    folder = tmp_path / "logs"
    _write_logs(folder, "hrl2e", "hrl2e-AntMaze-v0", 0, [0, 0.25, 0.5, 1.0])
    _write_logs(folder, "hrl2e", "hrl2e-AntMaze-v0", 1, [0, 0.5, 0.75, 1.0, 1.0])  # longer: cut to 4
    _write_logs(folder, "hiro", "hrl2e-AntMaze-v0", 0, [0, 0, 0.25, 0.5])
    return folder


def test_success_curves_are_cut_to_the_shortest_run(logs):
    steps, rates = load_success_curves(logs, "hrl2e", "hrl2e/AntMaze-v0")
    assert rates.shape == (2, 4) and list(steps) == [10_000, 20_000, 30_000, 40_000]
    np.testing.assert_allclose(rates.mean(axis=0), [0, 0.375, 0.625, 1.0])


def test_plot_writes_png_and_svg_with_one_line_per_algorithm(logs, tmp_path):
    fig = plot_success(logs, "hrl2e/AntMaze-v0", ["hrl2e", "hiro"], tmp_path / "fig3")
    assert len(fig.axes[0].get_lines()) == 2
    assert (tmp_path / "fig3.png").stat().st_size > 1000 and (tmp_path / "fig3.svg").is_file()
    assert (tmp_path / "fig3.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_command(logs, tmp_path, capsys):
    import matplotlib.pyplot as plt

    open_before = plt.get_fignums()
    cli_main(["plot", "-f", str(logs), "--env", "AntMaze", "--algos", "hrl2e", "hiro", "-o", str(tmp_path / "p.png"), "--ci"])
    assert plt.get_fignums() == open_before  # the command closes its figure
    assert (tmp_path / "p.png").is_file() and (tmp_path / "p.svg").is_file()
    with pytest.raises(SystemExit, match=r"'td3'.*'hiro', 'hrl2e'"):
        cli_main(["plot", "-f", str(logs), "--algos", "td3"])
    with pytest.raises(SystemExit, match=r"no evaluation logs .*only when training evaluates.*--eval-freq 5000"):
        cli_main(["plot", "-f", str(tmp_path / "empty"), "--algos", "hrl2e"])


@pytest.fixture(scope="module")
def saved_model(tmp_path_factory):
    path = tmp_path_factory.mktemp("model") / "hrl2e_antmaze.zip"
    HRL2E("AntMaze", policy_kwargs=dict(net_arch=[32, 32]), buffer_size=100, seed=0).save(path)
    return path


def test_latest_run_lookup_skips_run_folders_without_a_model(saved_model, tmp_path):
    runs = tmp_path / "logs" / "hrl2e"
    (runs / "hrl2e-AntMaze-v0_1").mkdir(parents=True)
    with pytest.raises(ValueError, match=r"no run of hrl2e on hrl2e-AntMaze-v0 with a hrl2e-AntMaze-v0.zip .*sb3-hrl2e train"):
        latest_model(tmp_path / "logs", "hrl2e", "AntMaze")
    (runs / "hrl2e-AntMaze-v0_2").mkdir()
    shutil.copy(saved_model, runs / "hrl2e-AntMaze-v0_2" / "hrl2e-AntMaze-v0.zip")
    (runs / "hrl2e-AntMaze-v0_3").mkdir()  # a run stopped before saving
    assert latest_model(tmp_path / "logs", "hrl2e", "AntMaze") == runs / "hrl2e-AntMaze-v0_2" / "hrl2e-AntMaze-v0.zip"
    with pytest.raises(ValueError, match=r"run 3 of hrl2e on hrl2e-AntMaze-v0 has no hrl2e-AntMaze-v0.zip; runs that have one: \[2\]"):
        latest_model(tmp_path / "logs", "hrl2e", "AntMaze", exp_id=3)


def test_evaluate_gives_the_success_rate_with_its_wilson_interval(saved_model, tmp_path, capsys):
    out = tmp_path / "e.json"
    cli_main(["evaluate", str(saved_model), "--env", "AntMaze", "-n", "2", "--max-episode-steps", "5", "--json", str(out)])
    assert "success rate 0.00 [0.00, 0.66] (0 of 2, 95% Wilson interval), mean return " in capsys.readouterr().out
    report = json.loads(out.read_text())
    assert report["successes"] == [False, False] and report["success_rate"] == 0.0
    interval = report["success_interval"]
    assert (interval["method"], interval["confidence"], interval["low"]) == ("wilson", 0.95, 0.0)
    assert interval["high"] == pytest.approx(1.96**2 / (2 + 1.96**2), abs=1e-3)  # k = 0: z^2 / (n + z^2)


def test_evaluate_on_antpush_reports_where_the_block_ended(saved_model, tmp_path, capsys):
    from sb3_hrl2e import HIRO

    push = tmp_path / "hiro_antpush.zip"
    HIRO("AntPush", policy_kwargs=dict(net_arch=[8]), buffer_size=100, seed=0).save(push)
    cli_main(["evaluate", str(push), "--env", "AntPush", "-n", "2", "--max-episode-steps", "3", "--json", str(tmp_path / "p.json")])
    assert ", out of its cell in 0 of 2 (written to" in capsys.readouterr().out
    report = json.loads((tmp_path / "p.json").read_text())
    assert report["block_moved"] == [False, False] and report["block_moved_share"] == 0.0
    assert len(report["block_distances"]) == 2 and report["mean_block_distance"] < 0.05  # 3 steps: the ant is 4 away
    assert np.abs(report["block_displacements"]).max() < 0.05 and np.shape(report["block_displacements"]) == (2, 2)
    cli_main(["evaluate", str(saved_model), "--env", "AntMaze", "-n", "1", "--max-episode-steps", "2", "--json", str(tmp_path / "m.json")])
    assert "block_distances" not in json.loads((tmp_path / "m.json").read_text())  # no block in the maze


def test_evaluate_errors_name_the_accepted_values(saved_model, tmp_path):
    with pytest.raises(SystemExit, match=r"'hac2'.*'hiro', 'hrl2e'"):
        cli_main(["evaluate", str(saved_model), "--algo", "hac2", "--env", "AntMaze"])
    with zipfile.ZipFile(tmp_path / "other.zip", "w") as archive:  # an SB3 agent of another library
        archive.writestr("data", json.dumps({"policy_class": "x"}))
    with pytest.raises(SystemExit, match="from its folders nor its data: pass --algo"):
        cli_main(["evaluate", str(tmp_path / "other.zip"), "--env", "AntMaze"])
    with pytest.raises(SystemExit, match=r"'AntMase'.*AntMaze"):
        cli_main(["evaluate", str(saved_model), "--algo", "hrl2e", "--env", "AntMase"])


@pytest.mark.parametrize("suffix", [".mp4", ".gif"])
def test_video_writes_a_playable_file(saved_model, tmp_path, suffix, needs_gl, capsys):
    import imageio.v3 as iio

    out = tmp_path / f"episode{suffix}"
    cli_main(["video", str(saved_model), "--algo", "hrl2e", "--env", "AntMaze", "-n", "12", "-o", str(out)])
    frames = iio.imread(out)
    assert frames.shape[0] == 12 and frames.shape[-1] == 3 and frames.std() > 0
    printed = capsys.readouterr()
    assert f"wrote {out} (12 frames)" in printed.out
    progress = printed.err.splitlines()  # captured, not a terminal: a few lines, not one a frame
    assert len(progress) == 5 and progress[0] == f"recording {out}: started (12 frames)"
    assert progress[-1].startswith(f"recording {out}: done, 12 of 12 frames")


def test_video_follows_by_default_looking_from_the_start_towards_the_target():
    from sb3_hrl2e.zoo.video import follow_azimuth

    assert build_parser().parse_args(["video"]).camera == "follow"
    start = np.array([0.05, -0.05, 0.75])
    assert follow_azimuth(start, np.array([0.0, 16.0])) == pytest.approx(90.2, abs=0.1)  # AntMaze: +y
    assert follow_azimuth(start, np.array([16.0, 0.0])) == pytest.approx(0.2, abs=0.1)  # AntCorridor: +x
    assert follow_azimuth(start, None) == 90.0


def _ant_pixels(frame):
    """Pixels of the ant's colour (gymnasium's ant, rgba 0.8 0.6 0.4, lit): neither the floor, the
    walls nor the markers have it."""
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return int(((r > 120) & (g > 0.55 * r) & (g < 0.9 * r) & (b < 0.8 * g)).sum())


def _record_watched(model, camera, out):
    """Record 20 steps of AntMaze from ``camera``, noting at each rendered frame the camera's lookat
    and distance and the torso's position; returns them with the frames."""
    from sb3_hrl2e.common.evaluation import make_evaluation_env
    from sb3_hrl2e.zoo.video import record_episode, torso_position

    env = make_evaluation_env("AntMaze", "hiro", max_episode_steps=20, render_mode="rgb_array")
    viewer, render, seen = env.unwrapped.mujoco_renderer._get_viewer("rgb_array"), env.render, []

    def watched_render():
        seen.append((viewer.cam.lookat.copy(), viewer.cam.distance, torso_position(env), render()))
        return seen[-1][-1]

    env.render = watched_render
    assert record_episode(model, env, out, n_steps=20, camera=camera) == 20
    env.close()
    return map(np.array, zip(*seen))


def test_the_follow_camera_tracks_the_torso_close_up_and_top_shows_the_maze(saved_model, tmp_path, needs_gl):
    from sb3_hrl2e.zoo.video import FOLLOW_DISTANCE

    _, model = load_model(saved_model, "hrl2e")
    lookats, distances, torsos, follow = _record_watched(model, "follow", tmp_path / "follow.gif")
    np.testing.assert_allclose(lookats, torsos, atol=1e-9)
    assert np.ptp(torsos[:, :2], axis=0).max() > 0.01 and set(distances) == {FOLLOW_DISTANCE}
    lookats, distances, _, top = _record_watched(model, "top", tmp_path / "top.gif")
    assert np.ptp(lookats, axis=0).max() == 0 and distances[0] > 30  # the maze's top-down camera, which stays put
    # the ant is about 100 pixels across close up, a speck from the top
    assert min(map(_ant_pixels, follow)) > 1000 and max(map(_ant_pixels, top)) < 100


def _block_pixels(frame):
    """(row, column) of the pixels of the AntPush block's red (rgba 0.9 0.1 0.1, lit); of what a
    video shows only the subgoal marker has it too, and an agent without a hierarchy state draws none."""
    r, g, b = (frame[..., i].astype(int) for i in range(3))
    return np.argwhere((r > 60) & (g < 0.5 * r) & (b < 0.5 * r))


def _first_antpush_frame(camera, joints, visible, out):
    """The first frame a video of AntPush renders from ``camera``, the block's (x, y) joints put at
    ``joints`` (by the agent, at its first step) and its geom drawn or not (``visible``)."""
    from sb3_hrl2e.common.evaluation import make_evaluation_env
    from sb3_hrl2e.zoo.video import record_episode
    from tests.test_trajectories import PushesTheBlock

    env = make_evaluation_env("AntPush", "hiro", max_episode_steps=2, render_mode="rgb_array")
    task = env.unwrapped
    task.model.geom_rgba[task.model.geom("block_2_2_geom").id, 3] = float(visible)
    render, frames = env.render, []
    env.render = lambda: frames.append(render()) or frames[-1]
    record_episode(PushesTheBlock(task, joints), env, out, n_steps=1, camera=camera)
    env.close()
    return frames[0]


@pytest.mark.parametrize("camera", ["follow", "top"])
def test_the_video_of_antpush_shows_the_block(camera, tmp_path, needs_gl):
    rest = _block_pixels(_first_antpush_frame(camera, (0.0, 0.0), True, tmp_path / "rest.gif"))
    assert len(rest) > 1000  # 4 ahead of the ant in the follow view, its cell from the top
    assert len(_block_pixels(_first_antpush_frame(camera, (0.0, 0.0), False, tmp_path / "hidden.gif"))) == 0  # they are the block's
    moved = _block_pixels(_first_antpush_frame(camera, (8.0, 0.0), True, tmp_path / "moved.gif"))  # into cell (2, 3)
    if camera == "follow":  # out of the close-up, which looks along +y from the start
        assert len(moved) == 0
    else:  # a cell (8) to the right: about 77 pixels of the 480-pixel top view
        assert len(moved) == pytest.approx(len(rest), rel=0.05)
        assert moved[:, 1].mean() - rest[:, 1].mean() == pytest.approx(77, abs=10)
        assert moved[:, 0].mean() == pytest.approx(rest[:, 0].mean(), abs=2)


def test_frame_count_is_what_the_file_holds(tmp_path):
    import imageio

    frames = [np.zeros((8, 8, 3), np.uint8)] * 5 + [np.full((8, 8, 3), 255, np.uint8)]
    imageio.mimsave(tmp_path / "merged.gif", frames, duration=33, loop=0)
    imageio.mimsave(tmp_path / "all.mp4", frames, fps=30, macro_block_size=1)
    assert count_frames(tmp_path / "merged.gif") == 2 and count_frames(tmp_path / "all.mp4") == 6


@pytest.mark.skipif(shutil.which("sb3-hrl2e") is None, reason="package not installed (pip install -e .)")
def test_console_script_is_installed():
    result = subprocess.run(["sb3-hrl2e", "--help"], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0
    assert all(cmd in result.stdout for cmd in ("train", "evaluate", "plot", "video"))
