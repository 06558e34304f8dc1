"""Pictures of the robot's shape (plot_shape) and animations of a run (GIF, HTML,
MP4), through the API and ``msrm-sym simulate --animate``; the HTML is opened in headless
Chromium where it is installed (Debian package ``chromium``, installed by .ci/run)."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

import msrm_sym as ms
from msrm_sym.analysis.animation import frame_indices
from msrm_sym.cli import main

#: The module's heavy fixture is built once, on one worker (make test: --dist loadgroup).
pytestmark = pytest.mark.xdist_group("browser")

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def short_run():
    """0.6 s of PD with the paper scenario's first force pulse moved to 0.2-0.5 s."""
    return ms.simulate(controller="pd", duration=0.6,
                       forces=[{"start": 0.2, "end": 0.5, "force": [2.0, 1.0, 0.0]}])


def _lines(ax):
    return [line for line in ax.lines if len(line.get_data_3d()[0]) > 1]


def test_plot_shape_of_a_configuration_draws_the_backbone():
    model = ms.SymbolicModel()
    q = np.array([3.0, 0.5, -2.0, 1.2])
    fig = ms.plot_shape(q, model=model, tip_force=[1.0, 0.0, 0.0], setpoint=np.zeros(4))
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    pts = model.backbone(q, np.linspace(0, 1, 21))
    drawn = [np.column_stack(line.get_data_3d()) for line in _lines(ax)]
    for i in range(2):  # both module arcs are among the drawn lines
        assert any(d.shape == pts[:, i].shape and np.allclose(d, pts[:, i]) for d in drawn)
    assert ax.get_zlim()[0] > ax.get_zlim()[1]  # gravity (+z) drawn downwards
    assert len(ax.collections) == 1  # the tip force arrow
    labels = ax.get_legend_handles_labels()[1]
    assert "set point" in labels


def test_plot_shape_of_a_run_at_several_instants(short_run):
    fig = ms.plot_shape(short_run, t=[0.0, 0.3, 0.6], reference=True)
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert [lab for lab in labels if lab.startswith("t =")] == [
        "t = 0.00 s", "t = 0.30 s", f"t = {short_run.t[-1]:.2f} s"]  # 0.6 s: last tick
    assert len(fig.axes[0].collections) == 1  # only t = 0.3 s has a force
    with pytest.raises(ValueError, match="outside the run"):
        ms.plot_shape(short_run, t=5.0)


def test_frame_indices_follow_fps_and_speed():
    t = np.arange(10_000) * 1e-3  # a 10 s run at 1 kHz
    assert frame_indices(t).size == 151  # 15 frames per second of playback, real time
    assert frame_indices(t, speed=2.0).size == 76
    assert frame_indices(t, max_frames=10).size == 10
    idx = frame_indices(t[:50], fps=1000)  # never the same tick twice
    assert np.array_equal(idx, np.unique(idx))


def test_animate_rejects_an_unknown_format(short_run, tmp_path):
    with pytest.raises(ValueError, match=r"must end in one of \['.gif', '.html', '.mp4'\]"):
        ms.animate(short_run, tmp_path / "run.avi")


def test_animate_mp4_needs_ffmpeg(short_run, tmp_path):
    from matplotlib import animation

    path = tmp_path / "run.mp4"
    if not animation.writers.is_available("ffmpeg"):
        with pytest.raises(ValueError, match="needs ffmpeg"):
            ms.animate(short_run, path, max_frames=3)
    else:
        assert ms.animate(short_run, path, max_frames=3).stat().st_size > 0


@pytest.fixture(scope="module")
def cli_animations(tmp_path_factory):
    """``msrm-sym simulate --animate run.gif --animate run.html`` on a 0.3 s run."""
    out = tmp_path_factory.mktemp("simulate")
    gif, page = out / "run.gif", out / "run.html"
    code = main(["simulate", "--duration", "0.3", "--controller", "pd", "--out", str(out),
                 "--animate", str(gif), "--animate", str(page)])
    assert code == 0
    return gif, page


def test_cli_writes_a_gif(cli_animations):
    gif, _ = cli_animations
    with Image.open(gif) as im:
        assert im.format == "GIF"
        assert im.n_frames == frame_indices(np.arange(300) * 1e-3).size  # 0.3 s at 15 fps


def test_cli_writes_a_self_contained_html(cli_animations):
    _, page = cli_animations
    text = page.read_text()
    assert text.startswith("<!DOCTYPE html>")
    assert "data:image/jpeg;base64," in text
    assert "http://" not in text and "https://" not in text  # nothing fetched from outside


@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (Debian package "
                    "chromium; .ci/run installs it): the HTML animation is not opened")
def test_html_animation_renders_in_headless_chromium(cli_animations, tmp_path):
    """The page loads without script errors and the player shows the first frame: the
    screenshot is not blank and contains the robot's colour (tab:purple)."""
    _, page = cli_animations
    shot = tmp_path / "shot.png"
    proc = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr",
         "--v=0", "--virtual-time-budget=3000", f"--screenshot={shot}",
         "--window-size=800,600", page.as_uri()],
        capture_output=True, text=True, timeout=90)
    assert proc.returncode == 0, proc.stderr[-2000:]
    errors = [line for line in proc.stderr.splitlines()
              if "CONSOLE" in line or "Uncaught" in line or "SyntaxError" in line]
    assert not errors, "\n".join(errors)
    pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=float)
    assert pixels.std() > 10.0  # not a blank page
    purple = np.array([148.0, 103.0, 189.0])
    near = np.linalg.norm(pixels - purple, axis=-1) < 40.0
    assert near.sum() > 50  # the embedded frame was decoded and drawn


def test_shape_snapshots_draws_one_panel_per_run(short_run, tmp_path):
    from msrm_sym.analysis.shape import shape_snapshots

    path = shape_snapshots({"PD": short_run, "PD again": short_run}, tmp_path,
                           times=(0.0, 0.3, 0.6, 5.0))
    with Image.open(path) as im:
        assert im.size[0] > 1.5 * im.size[1]  # two panels side by side


def test_animate_refuses_to_overwrite_and_bad_paths_are_value_errors(short_run, tmp_path):
    """animate silently overwrote files and raised OSError subclasses for bad paths."""
    path = tmp_path / "run.html"
    path.write_text("keep me")
    with pytest.raises(ValueError, match="exists; pass overwrite=True"):
        ms.animate(short_run, path, max_frames=2)
    assert path.read_text() == "keep me"
    assert ms.animate(short_run, path, max_frames=2, overwrite=True).stat().st_size > 100
    (tmp_path / "dir.html").mkdir()
    blocker = tmp_path / "file"
    blocker.write_text("")
    for bad, match in ((tmp_path / "dir.html", "is a directory"),
                       (blocker / "run.html", "is not a directory")):
        with pytest.raises(ValueError, match=match):
            ms.animate(short_run, bad, max_frames=2)
