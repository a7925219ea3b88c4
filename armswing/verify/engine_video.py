"""An animated GIF of a MuJoCo replay, rendered offscreen.

MuJoCo renders through OpenGL. Without a display, :func:`armswing.verify.engine.require_mujoco`
selects EGL (``MUJOCO_GL=egl``) unless ``MUJOCO_GL`` is set; where no OpenGL context
can be made at all, :func:`write_gif` raises :class:`NoRenderingError` with one line
saying so, and the replay's numbers stand without the picture.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from armswing.verify.engine_report import FPS

#: pixels
WIDTH, HEIGHT = 480, 320


class NoRenderingError(RuntimeError):
    """No OpenGL context for offscreen rendering."""


def render_frames(model, frames: list[np.ndarray]) -> list[np.ndarray]:
    """RGB images ``(HEIGHT, WIDTH, 3)`` of the ``qpos`` frames, from the side camera."""
    import mujoco

    try:
        renderer = mujoco.Renderer(model, HEIGHT, WIDTH)
    except Exception as exc:  # the GL back-ends raise assorted types
        raise NoRenderingError(
            f"no OpenGL for offscreen rendering ({type(exc).__name__}: {exc}); "
            "try MUJOCO_GL=egl or MUJOCO_GL=osmesa"
        ) from None
    data = mujoco.MjData(model)
    images = []
    try:
        for qpos in frames:
            data.qpos[:] = qpos
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera="side")
            images.append(renderer.render().copy())
    finally:
        renderer.close()
    return images


def write_gif(model, frames: list[np.ndarray], path: str | Path) -> Path:
    """Write the replay's frames as a GIF at :data:`~armswing.verify.engine_report.FPS`."""
    from PIL import Image

    images = [Image.fromarray(a) for a in render_frames(model, frames)]
    if not images:
        raise ValueError("no frames to write")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp.gif")
    images[0].save(tmp, save_all=True, append_images=images[1:], duration=round(1000 / FPS), loop=0)
    tmp.replace(path)
    return path
