"""The CLI's simulator functions: scripted demo (with EGL video) and the Fig. 2 plot."""

import imageio.v2 as imageio
import pytest

from aac_rl.envs import PegInHoleConfig
from aac_rl.envs.demo import plot_ft_traces, run_scripted_demo


def test_run_scripted_demo_writes_video(tmp_path):
    video = tmp_path / "demo.mp4"
    result = run_scripted_demo(PegInHoleConfig(), episodes=2, seed=0, video_path=str(video))
    assert result["success_rate"] == 1.0
    assert 10 < result["mean_steps"] < 200
    # Eq. (5): -0.1 per step, then 1 - N / 200 on the successful N-th step.
    n = result["mean_steps"]
    assert result["mean_return"] == pytest.approx(-0.1 * (n - 1) + 1 - n / 200, abs=1e-5)
    frames = imageio.mimread(video)
    assert len(frames) >= result["mean_steps"] / 2 and frames[0].shape == (240, 320, 3)


def test_the_arm_video_shows_the_cell_camera_and_a_wrong_camera_is_named(tmp_path):
    config = PegInHoleConfig(robot="irb4600", action_mode="impedance", episode_steps=5)
    videos = {camera: tmp_path / f"{camera.replace('/', '_')}.mp4"
              for camera in ("front", "robot/cell")}
    for camera, video in videos.items():
        run_scripted_demo(config, episodes=1, seed=0, video_path=str(video), camera=camera)
    front, cell = (imageio.mimread(video)[0] for video in videos.values())
    assert front.shape == cell.shape == (240, 320, 3) and (front != cell).mean() > 0.5
    with pytest.raises(ValueError, match=r"camera='robot/cell' is invalid for robot='cartesian'"):
        run_scripted_demo(PegInHoleConfig(), episodes=1, seed=0, camera="robot/cell")


def test_plot_ft_traces(tmp_path):
    path = plot_ft_traces(str(tmp_path / "fig2.png"), clearances_mm=(0.5, 1.5),
                          frictions=(0.5, 1.0))
    assert path.endswith("fig2.png")
    assert imageio.imread(path).shape[0] > 300
