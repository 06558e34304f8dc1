"""Animations of a run: GIF (pillow), MP4 (ffmpeg, when installed) or a self-contained HTML
page (matplotlib's ``to_jshtml``: frames embedded, plays in a browser with no server).

Defaults keep files small: 15 frames per second of simulated time at 400 x 400 pixels, so the
paper's 10 s run is 150 frames, a few MB as GIF or HTML.
"""

from __future__ import annotations

import html
import re
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation as mpl_animation  # noqa: E402
from tqdm.auto import tqdm  # noqa: E402

from .figures import as_runs, describe_runs  # noqa: E402
from .shape import (  # noqa: E402
    FORCE_SCALE,
    ShapeArtist,
    draw_force,
    draw_legend,
    legend_extras,
    set_equal_box,
)

#: Suffix -> format written by ``animate``.
FORMATS: dict[str, str] = {".gif": "gif", ".mp4": "mp4", ".html": "html"}
#: Default frames per second of playback, and simulated seconds per playback second.
FPS, SPEED = 15, 1.0
#: to_jshtml's player links Font Awesome from a CDN for its button icons; offline (the point
#: of a self-contained page) the buttons would be blank, so plain-text glyphs replace it.
_BUTTON_GLYPHS = """<style>
.fa { font-style: normal; font-family: monospace; display: inline-block; }
.fa-flip-horizontal { transform: scaleX(-1); }
.fa-minus::before { content: "-"; } .fa-plus::before { content: "+"; }
.fa-fast-backward::before { content: "|<<"; } .fa-fast-forward::before { content: ">>|"; }
.fa-step-backward::before { content: "|<"; } .fa-step-forward::before { content: ">|"; }
.fa-play::before { content: ">"; } .fa-pause::before { content: "||"; }
</style>"""
_FONT_AWESOME_LINK = re.compile(r"<link\s[^>]*font-awesome[^>]*>", re.IGNORECASE)


def frame_indices(t: np.ndarray, fps: float = FPS, speed: float = SPEED,
                  max_frames: int | None = None) -> np.ndarray:
    """Indices of the ticks of ``t`` shown as animation frames.

    ``fps`` frames per playback second, playback at ``speed`` simulated seconds per second,
    at most ``max_frames`` (and never a tick twice).

    Parameters
    ----------
    t : numpy.ndarray
        Sample times of the run, ascending, (K,) [s].
    fps : float
        Playback frames per second (default 15).
    speed : float
        Simulated seconds per playback second (default 1: real time).
    max_frames : int, optional
        Upper bound on the number of frames (at least 2).

    Returns
    -------
    numpy.ndarray
        Unique ascending indices into ``t``, at most ``max_frames`` of them.

    Raises
    ------
    ValueError
        If ``fps`` or ``speed`` is not > 0, or ``max_frames`` is below 2.
    """
    if not fps > 0 or not speed > 0:
        raise ValueError(f"fps and speed must be > 0, got fps={fps}, speed={speed}")
    duration = float(t[-1] - t[0])
    count = max(2, int(round(duration / speed * fps)) + 1)
    if max_frames is not None:
        if max_frames < 2:
            raise ValueError(f"max_frames must be >= 2, got {max_frames}")
        count = min(count, max_frames)
    wanted = np.linspace(t[0], t[-1], min(count, t.size))
    return np.unique(np.searchsorted(t, wanted - 1e-12).clip(0, t.size - 1))


def _build(result, indices: np.ndarray, *, fps: float, dpi: int, size: float, frames: bool,
           tendons: bool, setpoint: bool, force_scale: float):
    model, params = result.model, result.plant_params
    fig = plt.figure(figsize=(size, size), dpi=dpi)
    ax = fig.add_subplot(projection="3d")
    s = np.linspace(0.0, 1.0, 21)
    pts = model.backbone(result.q[indices], s, params=params)  # (F, K, n, 3), one C batch
    tips = pts[:, -1, -1]
    extent = [pts.reshape(-1, 3), np.zeros((1, 3)), tips + force_scale * result.force[indices]]
    if setpoint:
        ghost = ShapeArtist(ax, model, params, color="0.6", alpha=0.6, frames=False, tip=False,
                            label="set point", linestyle="--")
        extent.append(ghost.update(np.asarray(result.scenario.run.set_point, float)))
    robot = ShapeArtist(ax, model, params, color="tab:purple", frames=frames, tendons=tendons,
                        label=f"{result.scenario.controller.name.upper()} run")
    trace = ax.plot([], [], [], color="0.3", lw=0.8, label="tip path")[0]
    ax.plot([0], [0], [0], "ks", ms=6, label="base")
    set_equal_box(ax, np.vstack(extent))
    draw_legend(ax, legend_extras(frames, force_scale if np.any(result.force[indices])
                                  else None))
    clock = ax.text2D(0.98, 0.97, "", transform=ax.transAxes, ha="right", va="top")
    arrow = [None]

    def draw(frame: int):
        k = indices[frame]
        robot.update(result.q[k])
        trace.set_data_3d(tips[: frame + 1, 0], tips[: frame + 1, 1], tips[: frame + 1, 2])
        clock.set_text(f"t = {result.t[k]:.2f} s")
        if arrow[0] is not None:
            arrow[0].remove()
        arrow[0] = draw_force(ax, tips[frame], result.force[k], force_scale, label=False)
        return []

    anim = mpl_animation.FuncAnimation(fig, draw, frames=len(indices), interval=1000.0 / fps,
                                       blit=False)
    return fig, anim


def animate(result, path: str | Path, *, fps: float = FPS, speed: float = SPEED,
            max_frames: int | None = None, dpi: int = 80, size: float = 5.0,
            frames: bool = True, tendons: bool = False, setpoint: bool = True,
            force_scale: float = FORCE_SCALE, overwrite: bool = False,
            progress: bool = True) -> Path:
    """Write an animation of the robot's shape during ``result`` to ``path``.

    Parameters
    ----------
    result : SimulationResult
        The run to animate.
    path : str or Path
        ``.gif`` (pillow), ``.mp4`` (needs ffmpeg on PATH) or ``.html`` (self-contained page
        with the frames embedded and a player; no server needed).
    fps : float
        Playback frames per second (default 15).
    speed : float
        Simulated seconds per playback second (default 1: real time).
    max_frames : int, optional
        Upper bound on the number of frames.
    dpi, size : int, float
        Resolution: the frame is ``size`` inches square at ``dpi`` (default 400 x 400 px).
    frames, tendons, setpoint : bool
        Module tip frames, tendon routing, the set-point ghost.
    force_scale : float
        Tip force arrow length per newton [m/N].
    overwrite : bool
        Replace an existing file (default: an existing ``path`` is a ValueError).
    progress : bool
        A tqdm progress bar of the frames on stderr (shown on a terminal or in a notebook);
        False: none.

    Returns
    -------
    Path
        The written file.
    """
    path = Path(path)
    kind = FORMATS.get(path.suffix.lower())
    if kind is None:
        raise ValueError(f"animation path must end in one of {sorted(FORMATS)}, got {path}")
    if path.is_dir():
        raise ValueError(f"animation path {path} is a directory, not a file name")
    if path.exists() and not overwrite:
        raise ValueError(f"animation path {path} exists; pass overwrite=True to replace it")
    if path.parent.exists() and not path.parent.is_dir():
        raise ValueError(f"animation path {path}: {path.parent} is not a directory")
    if kind == "gif":
        try:
            import PIL  # noqa: F401
        except ImportError:
            raise ImportError("writing a GIF needs pillow: pip install msrm_sym[animation]"
                              ) from None
    if kind == "mp4" and not mpl_animation.writers.is_available("ffmpeg"):
        raise ValueError(f"{path}: writing .mp4 needs ffmpeg on PATH (Debian package "
                         "ffmpeg); write a .gif or .html instead")
    indices = frame_indices(result.t, fps, speed, max_frames)
    fig, anim = _build(result, indices, fps=fps, dpi=dpi, size=size, frames=frames,
                       tendons=tendons, setpoint=setpoint, force_scale=force_scale)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"animation path {path}: cannot create {path.parent} "
                         f"({exc.strerror or exc})") from None
    bar = tqdm(total=len(indices), desc=f"animate {path.name}", unit="frame", leave=False,
               disable=None if progress else True)

    def advance(_frame: int, _total: int | None) -> None:
        bar.update()

    try:
        if kind == "gif":
            anim.save(path, writer=mpl_animation.PillowWriter(fps=fps), dpi=dpi,
                      progress_callback=advance)
        elif kind == "mp4":
            anim.save(path, writer=mpl_animation.FFMpegWriter(fps=fps), dpi=dpi,
                      progress_callback=advance)
        else:
            # JPEG frames: ~40 % of the PNG size for this line art (10 s run: ~4.5 MB).
            # Animation.to_jshtml writes this page too, but without a progress callback.
            with matplotlib.rc_context({"animation.embed_limit": 200.0,  # MB
                                        "animation.frame_format": "jpeg"}), \
                    tempfile.TemporaryDirectory() as tmp:
                page = Path(tmp, "player.html")
                anim.save(str(page), writer=mpl_animation.HTMLWriter(
                    fps=fps, embed_frames=True, default_mode="loop"),
                    progress_callback=advance)
                player = page.read_text(encoding="utf-8")
            player = _FONT_AWESOME_LINK.sub(lambda _: _BUTTON_GLYPHS, player)
            title = html.escape(f"msrm_sym: {describe_runs(as_runs(result))} "
                                f"({result.t[-1] - result.t[0]:.2f} s)")
            path.write_text(
                "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                f"<title>{title}</title>\n</head>\n<body>\n<h3>{title}</h3>\n{player}\n"
                "</body>\n</html>\n", encoding="utf-8")
    finally:
        bar.close()
        plt.close(fig)
    return path
