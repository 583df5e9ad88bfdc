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


def test_plot_ft_traces(tmp_path):
    path = plot_ft_traces(str(tmp_path / "fig2.png"), clearances_mm=(0.5, 1.5),
                          frictions=(0.5, 1.0))
    assert path.endswith("fig2.png")
    assert imageio.imread(path).shape[0] > 300
