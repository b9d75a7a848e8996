"""Headless MuJoCo rendering: the OpenGL backend, renderers kept across frames, AprilTag panels
textured with libapriltag's own tag images, and camera frames with their pose.

**Backend.** MuJoCo picks its OpenGL backend from ``MUJOCO_GL`` once, when ``mujoco`` is first
imported, so :func:`select_backend` runs before any ``import mujoco``: importing this module
runs it, and so does every entry point. A ``MUJOCO_GL`` already set is used as it is (``egl``
or ``osmesa`` headless; ``glfw`` or ``glx`` with a display); any other value raises
:class:`RenderError`. Unset, EGL
(Mesa's llvmpipe on machines without a GPU) is probed, then OSMesa, each in a subprocess so that
a failed probe cannot leave this interpreter's OpenGL bound to a broken platform.
:func:`gl_info` reports the backend in use and its ``GL_RENDERER`` / ``GL_VERSION`` strings.

**Renderers.** :class:`Renderer` draws one model: it keeps one ``mujoco.Renderer`` (one GL
context and offscreen framebuffer) per image size for its whole life, never one per frame;
shadows are off unless asked for, and the multisampling of the offscreen buffer
(``offsamples``) is chosen per renderer (0 is about twice as fast as 4 on llvmpipe).

**Frames.** World frame z up, metres, radians. A camera's pose is given in the optical convention
of OpenCV and ViSP (x right, y down, z forward): ``R_world_optical = R_world_mujoco_camera ·
diag(1, −1, −1)`` (a MuJoCo camera looks along its −z axis with +y up). Intrinsics are not
computed here: :func:`camera_intrinsics` hands the camera's ``fovy`` and size to
``vigil._core.camera``, the one place that turns them into a camera model.

**Tags.** :func:`add_tag` puts a thin box into an ``MjSpec`` whose +z face shows tag ``id`` of a
family as libapriltag draws it (``vigil._core.vision.tag_image``), upright and not mirrored: in
the geom's frame the tag's x axis points right and y up as printed, z out of the face, which is
ViSP's tag frame. :func:`tag_corners` gives the corners of its detected square in that frame, in
libapriltag's order.
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any, Self

import numpy as np

HEADLESS = ("egl", "osmesa")
"""Backends probed, in order, when ``MUJOCO_GL`` is unset."""
ACCEPTED = ("egl", "osmesa", "glfw", "glx")
"""Values of ``MUJOCO_GL`` vigil renders with (the last two need a display)."""
INSTALL_HINT = (
    "install Mesa's EGL and OSMesa: `make setup` (Debian packages libegl1 libegl-mesa0 "
    "libgl1-mesa-dri libopengl0 libosmesa6)"
)

_PROBE = """
import mujoco
ctx = mujoco.GLContext(16, 16)
ctx.make_current()
from OpenGL import GL
print(GL.glGetString(GL.GL_RENDERER).decode())
ctx.free()
"""


class RenderError(RuntimeError):
    """MuJoCo cannot render here or was asked for something it cannot draw; the message names
    the backend, camera, size or tag and the reason."""


@dataclass(frozen=True)
class GlInfo:
    """The OpenGL implementation MuJoCo renders with in this process."""

    backend: str
    """``MUJOCO_GL`` in force: ``egl``, ``osmesa``, ``glfw`` or ``glx``."""
    renderer: str
    """``GL_RENDERER``, e.g. ``llvmpipe (LLVM 15.0.6, 256 bits)``."""
    version: str
    """``GL_VERSION``."""
    chosen_by: str
    """``MUJOCO_GL`` (set before vigil started), ``probe`` (selected here) or ``import``
    (``mujoco`` was imported before vigil could choose)."""


_selected: tuple[str, str] | None = None
_info: GlInfo | None = None


def probe(backend: str, timeout: float = 60.0) -> tuple[bool, str]:
    """Whether MuJoCo can open a ``backend`` context here, tried in a fresh interpreter; returns
    the ``GL_RENDERER`` string on success, the last line of the error otherwise."""
    env = dict(os.environ, MUJOCO_GL=backend, PYOPENGL_PLATFORM=backend)
    try:
        out = subprocess.run(
            [sys.executable, "-c", _PROBE],
            check=False,
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
        )
    except subprocess.TimeoutExpired:
        return False, f"timed out after {timeout:.0f} s"
    if out.returncode == 0 and out.stdout.strip():
        return True, out.stdout.strip().splitlines()[-1]
    lines = (out.stderr or out.stdout).strip().splitlines()
    return False, lines[-1] if lines else f"exit status {out.returncode}"


def _imported_backend() -> str:
    """The backend of an already imported ``mujoco``, read from the GL context class it bound."""
    mujoco = sys.modules["mujoco"]
    context = getattr(mujoco, "GLContext", None)
    module = getattr(context, "__module__", "") or ""
    for name in ACCEPTED:
        if module == f"mujoco.{name}" or module.startswith(f"mujoco.{name}."):
            return name
    raise RenderError(
        "mujoco was imported before vigil.render chose an OpenGL backend, and it has none "
        f"(MUJOCO_GL={os.environ.get('MUJOCO_GL')!r}): import vigil.render, or set MUJOCO_GL "
        f"to egl or osmesa, before importing mujoco; {INSTALL_HINT}"
    )


def select_backend() -> str:
    """Makes ``MUJOCO_GL`` (and ``PYOPENGL_PLATFORM``) name a backend MuJoCo can render with and
    returns it. Must run before ``mujoco`` is imported; later calls return the same backend.

    Raises :class:`RenderError` for a ``MUJOCO_GL`` vigil cannot render with, for a
    ``PYOPENGL_PLATFORM`` that contradicts it, and when neither EGL nor OSMesa works (naming
    each one's failure)."""
    global _selected
    if _selected is not None:
        return _selected[0]
    if "mujoco" in sys.modules:
        _selected = (_imported_backend(), "import")
        return _selected[0]
    wanted = os.environ.get("MUJOCO_GL")
    if wanted is not None:
        backend = wanted.strip().lower()
        if backend not in ACCEPTED:
            raise RenderError(
                f"MUJOCO_GL={wanted!r} is not a backend vigil renders with: use egl or osmesa "
                "(headless), glfw or glx (with a display), or unset it to let vigil probe"
            )
        platform = os.environ.get("PYOPENGL_PLATFORM")
        if backend in HEADLESS:
            if platform and platform.strip().lower() != backend:
                raise RenderError(
                    f"MUJOCO_GL={wanted!r} but PYOPENGL_PLATFORM={platform!r}: they must name the "
                    "same platform (unset PYOPENGL_PLATFORM)"
                )
            os.environ["PYOPENGL_PLATFORM"] = backend
        os.environ["MUJOCO_GL"] = backend
        _selected = (backend, "MUJOCO_GL")
        return backend
    failures = []
    for backend in HEADLESS:
        ok, detail = probe(backend)
        if ok:
            os.environ["MUJOCO_GL"] = backend
            os.environ["PYOPENGL_PLATFORM"] = backend
            _selected = (backend, "probe")
            return backend
        failures.append(f"{backend}: {detail}")
    raise RenderError(
        "no headless OpenGL backend works (" + "; ".join(failures) + f"); {INSTALL_HINT}"
    )


def _context_error(err: Exception, what: str) -> RenderError:
    backend = _selected[0] if _selected else os.environ.get("MUJOCO_GL", "")
    hint = INSTALL_HINT
    if _selected is not None and _selected[1] == "import":
        hint = (
            "mujoco was imported before vigil.render could choose a backend: import "
            "vigil.render (or call render.select_backend()) before mujoco, or set MUJOCO_GL=egl"
        )
    return RenderError(
        f"{what}: MuJoCo cannot open an OpenGL context with MUJOCO_GL={backend}: "
        f"{type(err).__name__}: {err}; {hint}"
    )


def gl_info() -> GlInfo:
    """The backend and the OpenGL renderer and version strings of this process (a 16×16
    context is opened once to read them). Raises :class:`RenderError` if none can be opened."""
    global _info
    if _info is not None:
        return _info
    backend = select_backend()
    import mujoco

    try:
        ctx = mujoco.GLContext(16, 16)
        ctx.make_current()
    except Exception as err:  # any backend failure becomes one clear error
        raise _context_error(err, "gl_info") from err
    try:
        from OpenGL import GL

        renderer = GL.glGetString(GL.GL_RENDERER).decode()
        version = GL.glGetString(GL.GL_VERSION).decode()
    finally:
        ctx.free()
    assert _selected is not None
    _info = GlInfo(backend, renderer, version, _selected[1])
    return _info


if "mujoco" not in sys.modules:
    # Importing this module chooses the backend, so that `from vigil import render` followed by
    # `import mujoco` renders. A failure is raised again, with its reason, by the first call
    # that needs OpenGL.
    try:
        select_backend()
    except RenderError:
        pass


def camera_intrinsics(width: int, height: int, fovy: float):
    """The ideal pinhole camera of a MuJoCo camera rendering ``width × height`` pixels with
    vertical field of view ``fovy`` (radians), as ``vigil._core.camera.Camera``. Every
    intrinsics-from-fovy in this module goes through this one call."""
    from vigil._core.camera import Camera

    return Camera.from_fovy(int(width), int(height), float(fovy))


@dataclass(frozen=True)
class CameraFrame:
    """One rendered image of a model camera and where the camera was."""

    image: np.ndarray
    """(height, width) uint8 gray, or (height, width, 3) uint8 RGB; row 0 at the top."""
    rotation: np.ndarray
    """R_world_optical (3×3): the columns are the optical x (right), y (down) and z (forward)
    axes in the world frame."""
    position: np.ndarray
    """The optical centre in the world frame, metres (3,)."""
    fovy: float
    """Vertical field of view, radians."""
    width: int
    height: int

    def pose(self) -> np.ndarray:
        """world_T_optical as a 4×4 homogeneous matrix (maps optical-frame points to world)."""
        out = np.eye(4)
        out[:3, :3] = self.rotation
        out[:3, 3] = self.position
        return out

    def intrinsics(self):
        """This frame's camera model (:func:`camera_intrinsics`)."""
        return camera_intrinsics(self.width, self.height, self.fovy)

    def project(self, points_world: np.ndarray) -> np.ndarray:
        """Pixel coordinates (N×2, vigil's pixel-centre convention) of world points (N×3) in
        this frame: the points moved into the optical frame by this frame's pose, then
        projected by ``vigil._core.camera`` (the one projection of the project)."""
        points = np.asarray(points_world, dtype=float).reshape(-1, 3)
        return np.asarray(self.intrinsics().project((points - self.position) @ self.rotation))


OPTICAL_FROM_MUJOCO = np.diag([1.0, -1.0, -1.0])
"""R_mujoco_camera_optical: a MuJoCo camera frame turned 180° about its x axis."""


class Renderer:
    """Renders a MuJoCo model headless, frame after frame.

    ``data`` is the state drawn (a new ``MjData`` if None); :meth:`set_configuration` updates it
    from a configuration, or the caller runs MuJoCo's position stage on it. ``shadows`` enables
    shadow mapping (off: about ten times faster on a CPU). ``offsamples`` is the number of
    multisamples of the offscreen buffer (the model's ``visual/quality/offsamples`` is left
    alone; 0 turns antialiasing off). One GL context per image size is created on first use
    and kept until :meth:`close`; use the renderer as a context manager to close it."""

    def __init__(
        self,
        model: Any,
        data: Any | None = None,
        *,
        shadows: bool = False,
        offsamples: int = 4,
        max_geom: int = 10000,
    ):
        select_backend()
        import mujoco

        if not (isinstance(offsamples, int) and 0 <= offsamples <= 64):
            raise ValueError(f"offsamples: expected an integer in 0..64, got {offsamples!r}")
        self._mujoco = mujoco
        self.model = model
        self.data = mujoco.MjData(model) if data is None else data
        self.shadows = bool(shadows)
        self.offsamples = offsamples
        self.max_geom = max_geom
        self.option = mujoco.MjvOption()
        self._contexts: dict[tuple[int, int], Any] = {}

    @property
    def contexts(self) -> Mapping[tuple[int, int], Any]:
        """The ``mujoco.Renderer`` kept for each (width, height) rendered so far (read only)."""
        return MappingProxyType(self._contexts)

    def _context(self, width: int, height: int) -> Any:
        key = (int(width), int(height))
        found = self._contexts.get(key)
        if found is not None:
            return found
        if key[0] < 1 or key[1] < 1:
            raise RenderError(f"image size {key[0]}x{key[1]}: width and height must be >= 1")
        mujoco = self._mujoco
        vis = self.model.vis
        saved = (vis.global_.offwidth, vis.global_.offheight, vis.quality.offsamples)
        # MuJoCo sizes the offscreen framebuffer and its multisampling from the model when the
        # context is made; set them for this size only, then give the model its values back.
        vis.global_.offwidth, vis.global_.offheight = key
        vis.quality.offsamples = self.offsamples
        try:
            context = mujoco.Renderer(self.model, key[1], key[0], max_geom=self.max_geom)
        except Exception as err:  # any backend failure becomes one clear error
            raise _context_error(err, f"{key[0]}x{key[1]} renderer") from err
        finally:
            vis.global_.offwidth, vis.global_.offheight, vis.quality.offsamples = saved
        context.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = self.shadows
        self._contexts[key] = context
        return context

    def set_configuration(self, q: np.ndarray) -> None:
        """Sets ``data.qpos = q`` and computes what drawing needs: body, geom, site and camera
        poses (``mj_kinematics``, ``mj_comPos``, ``mj_camlight``)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.model.nq,):
            raise ValueError(f"q: expected shape ({self.model.nq},), got {q.shape}")
        mujoco = self._mujoco
        self.data.qpos[:] = q
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)

    def _draw(self, camera: Any, width: int, height: int) -> np.ndarray:
        context = self._context(width, height)
        context.update_scene(self.data, camera, self.option)
        return context.render()

    def camera_id(self, name: str) -> int:
        """The index of model camera ``name``; RenderError listing the cameras if none."""
        index = self._mujoco.mj_name2id(self.model, self._mujoco.mjtObj.mjOBJ_CAMERA, name)
        if index < 0:
            names = [self.model.camera(c).name for c in range(self.model.ncam)]
            raise RenderError(f"no camera named {name!r} in the model (cameras: {names})")
        return index

    def camera(
        self, name: str, *, size: tuple[int, int] | None = None, gray: bool = False
    ) -> CameraFrame:
        """Renders model camera ``name`` at ``size`` = (width, height) (default: the camera's
        ``resolution``) from the current ``data`` and returns the image with the camera's pose
        (optical frame) and field of view. Raises RenderError for an unknown camera, a camera
        without a resolution when ``size`` is None, or a camera whose projection MuJoCo takes
        from ``sensorsize``/``focal`` instead of ``fovy``."""
        cam = self.camera_id(name)
        if np.any(self.model.cam_sensorsize[cam] > 0):
            raise RenderError(
                f"camera {name!r} sets sensorsize/focal; vigil's camera model reads fovy only"
            )
        if size is None:
            res = tuple(int(v) for v in self.model.cam_resolution[cam])
            if res == (1, 1):
                raise RenderError(
                    f"camera {name!r} has no resolution in the model: pass size=(width, height)"
                )
            size = res
        width, height = (int(v) for v in size)
        rgb = self._draw(cam, width, height)
        image = _gray(rgb) if gray else rgb
        rotation = self.data.cam_xmat[cam].reshape(3, 3) @ OPTICAL_FROM_MUJOCO
        return CameraFrame(
            image=image,
            rotation=rotation,
            position=self.data.cam_xpos[cam].copy(),
            fovy=float(np.radians(self.model.cam_fovy[cam])),
            width=width,
            height=height,
        )

    def view(
        self,
        *,
        lookat: np.ndarray,
        distance: float,
        azimuth: float,
        elevation: float,
        size: tuple[int, int],
    ) -> np.ndarray:
        """An RGB image (height, width, 3) from a free camera orbiting ``lookat`` (world,
        metres) at ``distance`` metres, ``azimuth`` and ``elevation`` in degrees (MuJoCo's
        ``MjvCamera`` conventions: elevation negative looks down)."""
        camera = self._mujoco.MjvCamera()
        camera.lookat[:] = np.asarray(lookat, dtype=float)
        camera.distance, camera.azimuth, camera.elevation = distance, azimuth, elevation
        width, height = (int(v) for v in size)
        return self._draw(camera, width, height)

    def close(self) -> None:
        """Frees every GL context; the renderer cannot draw afterwards."""
        for context in self._contexts.values():
            context.close()
        self._contexts.clear()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _gray(rgb: np.ndarray) -> np.ndarray:
    import cv2

    return np.ascontiguousarray(cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY))


@dataclass(frozen=True)
class TagLayout:
    """Where the detected square lies in a family's tag image (cells; see
    ``vigil._core.vision.family_grid``)."""

    family: str
    total_width: int
    """Cells across the whole image."""
    width_at_border: int
    """Cells across the detected square (its side is the tag size of pose estimation)."""
    border_start: int
    """Cells from the image's edge to the detected square."""


def tag_layout(family: str) -> TagLayout:
    """The layout of ``family``'s tag image; ValueError for an unknown family."""
    from vigil._core import vision

    grid = vision.family_grid(family)
    layout = TagLayout(
        grid["name"], grid["total_width"], grid["width_at_border"], grid["border_start"]
    )
    if 2 * layout.border_start + layout.width_at_border != layout.total_width:
        raise RenderError(f"{family}: the detected square is not centred in the tag image {grid}")
    return layout


def tag_texture(family: str, tag_id: int, *, cell_px: int = 16) -> np.ndarray:
    """Tag ``tag_id`` of ``family`` as libapriltag draws it, each cell ``cell_px`` pixels
    square (nearest-neighbour, so the cells stay sharp): an RGB uint8 image, row 0 at the top,
    as printed. ValueError for an unknown family or an id out of range."""
    from vigil._core import vision

    if not (isinstance(cell_px, int) and cell_px >= 1):
        raise ValueError(f"cell_px: expected a positive integer, got {cell_px!r}")
    cells = vision.tag_image(family, int(tag_id))
    big = np.repeat(np.repeat(cells, cell_px, axis=0), cell_px, axis=1)
    return np.ascontiguousarray(np.repeat(big[:, :, None], 3, axis=2))


def tag_corners(size: float, thickness: float = 0.002) -> np.ndarray:
    """The corners (4×3, metres) of the detected square of a panel made by :func:`add_tag`
    with tag ``size``, in the panel geom's frame (on its +z face), in libapriltag's order:
    bottom-left, bottom-right, top-right, top-left of the upright tag: vigil-geom's corner
    model (``vigil._core.servo.tag_corner_points``) on the face."""
    from vigil._core import servo

    return servo.tag_corner_points(size) + np.array([0.0, 0.0, thickness / 2.0])


def add_tag(
    spec: Any,
    *,
    name: str,
    family: str,
    tag_id: int,
    size: float,
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0),
    quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0),
    body: Any | None = None,
    cell_px: int = 16,
    thickness: float = 0.002,
    emission: float = 0.0,
    texture_file: str | Path | None = None,
) -> Any:
    """Adds to ``spec`` (a ``mujoco.MjSpec``) an AprilTag panel: a box ``thickness`` thick
    whose +z face shows tag ``tag_id`` of ``family`` with its white surround, upright as
    printed when the geom frame's y axis points up. ``size`` is the side of the detected
    square (metres; the panel is ``size · total_width / width_at_border`` across). The geom is
    placed at ``pos``/``quat`` (w, x, y, z) in ``body`` (default the world body) and is named
    ``name``; its texture and material are named ``name`` too. With ``texture_file`` the PNG is
    written there and referenced by path (so ``spec.to_xml()`` is loadable); otherwise the
    pixels are embedded in the spec. Returns the geom.

    Raises ValueError for an unknown family, an id out of range or a size that is not
    positive."""
    import cv2

    select_backend()
    import mujoco

    if not (size > 0 and thickness > 0):
        raise ValueError(
            f"tag {name!r}: size and thickness must be positive, got {size}, {thickness}"
        )
    layout = tag_layout(family)
    pixels = tag_texture(family, tag_id, cell_px=cell_px)
    texture = spec.add_texture(name=name, type=mujoco.mjtTexture.mjTEXTURE_2D)
    if texture_file is not None:
        texture_file = Path(texture_file)
        texture_file.parent.mkdir(parents=True, exist_ok=True)
        if not cv2.imwrite(str(texture_file), pixels):
            raise OSError(f"{texture_file}: cannot write the tag texture PNG")
        texture.file = str(texture_file)
    else:
        texture.width, texture.height, texture.nchannel = pixels.shape[1], pixels.shape[0], 3
        texture.data = pixels.tobytes()
    material = spec.add_material(name=name, rgba=[1, 1, 1, 1], specular=0.0, shininess=0.0)
    material.emission = emission
    material.reflectance = 0.0
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = name
    half = 0.5 * size * layout.total_width / layout.width_at_border
    parent = spec.worldbody if body is None else body
    return parent.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half, half, thickness / 2.0],
        pos=list(pos),
        quat=list(quat),
        material=name,
        rgba=[1, 1, 1, 1],
        contype=0,
        conaffinity=0,
    )
