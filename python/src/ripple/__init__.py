"""ripple: deforming-mesh animations in numpy -- files, the .rpl codec, metrics, editing.

An animation is one triangle connectivity and new vertex positions every frame: here a
``float32`` array ``positions[F, V, 3]`` and a ``uint32`` array ``triangles[T, 3]``, held
by :class:`Animation`. Everything runs in ripple's C library (the same one as the
``ripple`` program); arrays go in and come out without copies where numpy allows it.

Worked example (a waving grid: encode at 2 bits per vertex per frame, decode, measure)::

    >>> import numpy as np, ripple
    >>> n = 16
    >>> u, v = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    >>> t = np.arange(24)[:, None, None]
    >>> z = 0.05 * np.sin(6 * u[None] + 0.3 * t)
    >>> pos = np.stack([np.broadcast_to(u, z.shape), np.broadcast_to(v, z.shape), z], -1)
    >>> pos = pos.reshape(24, -1, 3)                   # [frames, vertices, 3]
    >>> q = (np.arange(n)[:, None] * (n + 1) + np.arange(n)[None, :]).ravel()
    >>> tris = np.concatenate([np.stack([q, q + 1, q + n + 2], 1),
    ...                        np.stack([q, q + n + 2, q + n + 1], 1)])
    >>> anim = ripple.Animation(pos.astype(np.float32), tris, frame_rate=24)
    >>> data = ripple.encode(anim.positions, anim.triangles, bpvf=2, frame_rate=24)
    >>> back = ripple.decode(data)
    >>> back.positions.shape
    (24, 289, 3)
    >>> m = ripple.metrics(anim, back, nbytes=len(data))
    >>> 1.9 < m["bpvf"] < 2.1 and m["max_error"] < 0.01
    True
    >>> smooth = ripple.edit(anim, {"edits": [{"type": "band", "gains": [0]}]})

Errors are :class:`Error` subclasses carrying the C status code and the place
(``line``, ``column``, ``byte``, ``frame``, ``vertex``).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import (Any, Dict, Iterator, Mapping, Optional, Sequence, Tuple, TypedDict,
                    Union)

import numpy as np
import numpy.typing as npt

from . import _core
from ._errors import (EmptyError, Error, ExistsError, FileError, FormatError,
                      InvalidArgumentError, LimitError, MismatchError, NonFiniteError,
                      OutOfMemoryError, RangeError, TruncatedError, UnsupportedError)

__all__ = [
    "Animation", "Decoder", "LevelMesh", "load", "save", "encode", "encode_with_stats", "decode",
    "metrics", "PER_FRAME_COLUMNS", "edit", "bpvf", "version",
    "Error", "InvalidArgumentError", "OutOfMemoryError", "FileError", "FormatError",
    "TruncatedError", "LimitError", "MismatchError", "NonFiniteError", "RangeError",
    "ExistsError", "UnsupportedError", "EmptyError",
]

__version__: str = _core.version()

PathLike = Union[str, "os.PathLike[str]"]
ArrayLike = npt.ArrayLike


def version() -> str:
    """The C library's version, ``"MAJOR.MINOR.PATCH"``."""
    return _core.version()


def _positions(x: ArrayLike, what: str = "positions") -> np.ndarray:
    a = np.ascontiguousarray(x, dtype=np.float32)  # no copy when already float32, C order
    if a.ndim == 2 and a.shape[-1] == 3:
        a = a[None]
    if a.ndim != 3 or a.shape[-1] != 3:
        raise InvalidArgumentError(f"{what} must have shape [frames, vertices, 3], not "
                                   f"{list(np.shape(x))}")
    return a


def _indices(x: ArrayLike, what: str) -> np.ndarray:
    a = np.asarray(x)
    if a.ndim != 2 or a.shape[-1] != 3:
        raise InvalidArgumentError(f"{what} must have shape [triangles, 3], not {list(a.shape)}")
    if a.dtype != np.uint32:
        if a.size and not np.issubdtype(a.dtype, np.integer):
            raise InvalidArgumentError(f"{what} must be integers, not {a.dtype}")
        if a.size and (a.min() < 0 or a.max() > 0xFFFFFFFF):
            raise InvalidArgumentError(f"{what}: an index is negative or above 2^32 - 1")
    return np.ascontiguousarray(a, dtype=np.uint32)


@dataclass
class Animation:
    """A deforming mesh: one connectivity, positions for every frame.

    Attributes:
        positions: ``float32 [frames, vertices, 3]``.
        triangles: ``uint32 [triangles, 3]`` vertex indices, counter-clockwise = front.
        frame_rate: frames per second (0 when unknown).
        uvs: texture coordinates ``float32 [n, 2]``, or ``None``.
        uv_triangles: ``uint32 [triangles, 3]`` indices into ``uvs`` per corner, or ``None``.
        info: what produced it (a stream's header, an edit's report), else empty.

    The constructor converts its arguments (a copy only when the dtype or layout differ);
    a ``[vertices, 3]`` array is one frame.
    """

    positions: np.ndarray
    triangles: np.ndarray
    frame_rate: float = 0.0
    uvs: Optional[np.ndarray] = None
    uv_triangles: Optional[np.ndarray] = None
    info: Dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.positions = _positions(self.positions)
        self.triangles = _indices(self.triangles, "triangles")
        self.frame_rate = float(self.frame_rate)
        if (self.uvs is None) != (self.uv_triangles is None):
            raise InvalidArgumentError("give both uvs and uv_triangles, or neither")
        if self.uvs is not None:
            self.uvs = np.ascontiguousarray(self.uvs, dtype=np.float32)
            if self.uvs.ndim != 2 or self.uvs.shape[1] != 2:
                raise InvalidArgumentError("uvs must have shape [n, 2]")
            self.uv_triangles = _indices(self.uv_triangles, "uv_triangles")
            if self.uv_triangles.shape != self.triangles.shape:
                raise InvalidArgumentError("uv_triangles must have a row per triangle")

    @property
    def nframes(self) -> int:
        """Number of frames."""
        return int(self.positions.shape[0])

    @property
    def nverts(self) -> int:
        """Vertices per frame."""
        return int(self.positions.shape[1])

    def __repr__(self) -> str:
        uv = f", {len(self.uvs)} uvs" if self.uvs is not None else ""
        return (f"Animation({self.nframes} frames of {self.nverts} vertices, "
                f"{len(self.triangles)} triangles, {self.frame_rate:g} fps{uv})")


def _limits(max_vertices: int, max_triangles: int, max_frames: int) -> Dict[str, int]:
    return {"max_vertices": max_vertices, "max_triangles": max_triangles,
            "max_frames": max_frames}


def load(path: PathLike, *, mesh: Optional[PathLike] = None, max_vertices: int = 0,
         max_triangles: int = 0, max_frames: int = 0) -> Animation:
    """Reads an animation file: OBJ (a file, a folder of frames, a ``frame_%04d.obj``
    pattern), PC2 or MDD (their connectivity from ``mesh``, else the OBJ beside them).

    The arrays are the C reader's own memory, handed to numpy without a copy. The limits
    (0: the library's defaults) cap counts read from the file.

    Example::

        anim = ripple.load("anim.pc2")            # anim.obj beside it gives the mesh
        print(anim.positions.shape, anim.frame_rate)

    Raises:
        FileError, FormatError, TruncatedError, LimitError, MismatchError,
        NonFiniteError, RangeError, EmptyError: naming the file and the line, byte,
        frame or vertex.
    """
    pos, tris, rate, uvs, tuv = _core.load(os.fspath(path),
                                           None if mesh is None else os.fspath(mesh),
                                           **_limits(max_vertices, max_triangles, max_frames))
    return Animation(pos, tris, rate, uvs, tuv)


def _sibling_obj(path: str) -> str:
    root, _ = os.path.splitext(path)
    return root + ".obj"


def save(anim: Animation, path: PathLike, *, force: bool = False,
         mesh_path: Optional[PathLike] = None) -> None:
    """Writes an animation: ``.obj`` (one frame), an OBJ pattern (``"f_%04d.obj"``) or an
    existing folder, ``.pc2``, ``.mdd``. A PC2 / MDD holds positions only: its connectivity
    is written to ``mesh_path``, by default the ``.obj`` of the same name beside it (as
    ``ripple convert`` does), so that :func:`load` finds it again.

    Outputs are written to temporary files and renamed when complete; an existing output
    is an :class:`ExistsError` unless ``force``.
    """
    p = os.fspath(path)
    ext = os.path.splitext(p)[1].lower()
    mp: Optional[str] = None
    if ext in (".pc2", ".mdd"):
        mp = os.fspath(mesh_path) if mesh_path is not None else _sibling_obj(p)
    _core.save(p, anim.positions, anim.triangles, anim.frame_rate, anim.uvs,
               anim.uv_triangles, force, mp)


# The encoder's options, as `ripple encode` names them (with '_' for '-'), and the
# rpl_encoder_params field each sets; names take one of the strings listed.
_NAMES = {
    "relax": {"isotropic": 0, "anisotropic": 2},
    "sweep_start": {"cluster": 0, "even-row": 1, "even-mean": 2, "propagate": 3},
    "hierarchy": {"static": 0, "adaptive": 1, "auto": 2},
    "block_start": {"seamless": 0, "seamless-last": 1, "iframe": 2},
}
_FIELDS = {
    "keyframe_interval": "keyframe_interval", "rdo_lambda": "rdo_lambda",
    "max_deviation": "max_deviation", "tangent_ratio": "tangent_ratio",
    "iframe_ratio": "iframe_ratio", "level_ratio": "level_ratio", "relax": "relax_rule",
    "feature_sigma": "feature_sigma", "sweeps": "gs_sweeps", "sweep_step": "gs_step",
    "sweep_start": "sweep_start", "long_term_lag": "long_term_lag", "hierarchy": "hierarchy",
    "teleport": "teleport", "block_threshold": "block_threshold", "block_start": "block_start",
    "min_block": "min_block", "threads": "threads", "adapt_first_level": "adapt_first_level",
    "block_trial": "block_trial", "trial_frames": "trial_frames", "metadata": "metadata",
    "latency": "latency", "window_search": "window_search",
}


def _encoder_params(options: Mapping[str, Any], allowed: Optional[Sequence[str]] = None
                    ) -> Dict[str, Any]:
    p: Dict[str, Any] = {}
    for k, v in options.items():
        if k not in _FIELDS or (allowed is not None and k not in allowed):
            raise TypeError(f"unknown option {k!r}")
        if v is None:
            continue
        if k in _NAMES:
            if v not in _NAMES[k]:
                raise InvalidArgumentError(f"{k}: {v!r} is not one of {sorted(_NAMES[k])}")
            v = _NAMES[k][v]
        elif k in ("teleport", "block_trial", "window_search"):
            v = 1 if v else 0
        elif k == "long_term_lag":
            v = {"auto": -1, "off": 0}.get(v, v) if isinstance(v, str) else v
            if isinstance(v, str):
                raise InvalidArgumentError(f"long_term_lag: 'auto', 'off' or 2..64, not {v!r}")
        elif k == "metadata":
            v = str(v)
        p[_FIELDS[k]] = v
    return p


class EncodeStats(TypedDict):
    """What :func:`encode_with_stats` reports (byte counts include the chunk framing)."""
    total_bytes: int
    header_bytes: int
    mesh_bytes: int
    hierarchy_bytes: int
    coef_bytes: int
    transition_bytes: int
    meta_bytes: int
    levels: int
    diagonal: float
    max_error_bound: float
    blocks: int
    random_access_blocks: int
    swaps: int
    rep_changes: int
    teleports: int
    passes: int
    chosen_rel_step: float
    measured_max_error: float
    block_trials: int
    coarse_bytes: float


def encode_with_stats(positions: ArrayLike, triangles: ArrayLike, *,
                      bpvf: Optional[float] = None, max_error: Optional[float] = None,
                      step: Optional[float] = None, quality: Optional[float] = None,
                      frame_rate: float = 0.0, **options: Any) -> Tuple[bytes, EncodeStats]:
    """:func:`encode`, and what the encoder reports (sizes, levels, blocks, passes)."""
    pos = _positions(positions)
    tris = _indices(triangles, "triangles")
    targets = {"bpvf": bpvf, "max_error": max_error, "step": step, "quality": quality}
    given = [k for k, v in targets.items() if v is not None]
    if len(given) > 1:
        raise InvalidArgumentError(f"give at most one of bpvf, max_error, step, quality "
                                   f"(got {', '.join(given)})")
    p = _encoder_params(options)
    if step is not None:
        p["rel_step"] = float(step)
    if bpvf is not None:
        p["target_bpvf"] = float(bpvf)
    if max_error is not None:
        p["max_error"] = float(max_error)
    if quality is not None:
        p["quality"] = float(quality)
    data, stats = _core.encode(pos, tris, float(frame_rate), p)
    return data, stats


def encode(positions: ArrayLike, triangles: ArrayLike, *, bpvf: Optional[float] = None,
           max_error: Optional[float] = None, step: Optional[float] = None,
           quality: Optional[float] = None, frame_rate: float = 0.0, **options: Any) -> bytes:
    """Compresses an animation into a complete ``.rpl`` stream.

    Args:
        positions: ``[frames, vertices, 3]`` (float32 is used without a copy).
        triangles: ``[triangles, 3]`` vertex indices.
        bpvf: target rate in bits per vertex per frame (the whole stream within +-5%).
        max_error: bound on every vertex's error on every frame, relative to the
            bounding-box diagonal (guaranteed: the decoded result is measured).
        step: quantisation step relative to the diagonal (default 0.001).
        quality: 1 (coarsest) .. 100 (finest).
        frame_rate: frames per second stored in the stream (0: unknown).
        **options: the options of ``ripple encode`` with ``_`` for ``-``:
            ``keyframe_interval``, ``hierarchy`` ("auto", the default / "static" /
            "adaptive"), ``teleport``
            (bool), ``block_threshold``, ``block_start`` ("seamless", "seamless-last",
            "iframe"), ``min_block``, ``adapt_first_level``, ``block_trial`` (bool),
            ``trial_frames``, ``threads``, ``rdo_lambda``,
            ``max_deviation``, ``tangent_ratio``, ``iframe_ratio`` (0, the default: by
            the keyframe interval, 0.6 in one block, 0.5 in two, 0.25 in more),
            ``level_ratio``,
            ``relax`` ("isotropic" / "anisotropic"), ``feature_sigma``, ``sweeps``,
            ``sweep_step``, ``sweep_start``, ``long_term_lag`` ("auto", "off", 2..64),
            ``latency`` (frames of look-ahead: P-frames coded in windows of up to that
            many, default 32; 0 codes each on its own), ``window_search`` (bool, default
            True: each window's length chosen by rate; False: fixed windows, faster), ``metadata`` (text stored in the
            stream).

    At most one of ``bpvf``, ``max_error``, ``step``, ``quality``. Deterministic: the same
    input and options give the same bytes. An unknown option is a ``TypeError``; a bad
    value an :class:`InvalidArgumentError`, an unreachable target a :class:`RangeError`.

    Example::

        data = ripple.encode(anim.positions, anim.triangles, max_error=1e-3,
                             keyframe_interval=30, hierarchy="adaptive")
    """
    return encode_with_stats(positions, triangles, bpvf=bpvf, max_error=max_error, step=step,
                             quality=quality, frame_rate=frame_rate, **options)[0]


@dataclass(frozen=True)
class LevelMesh:
    """The mesh of a pyramid level (level of detail): frames decoded at level ``k > 0`` hold
    only its vertices, a subset of the full mesh's, in this order.

    Attributes:
        level: the level (0: the full mesh).
        vertex_ids: ``uint32 [n]``, increasing: the index of each of the level's vertices in
            a full (level 0) frame of the same stream. A level-k frame is bit for bit
            ``full_frame[vertex_ids]``: the decoder synthesises less, and the temporal state
            is exact whatever level each frame is decoded at. Level 0: ``arange(vertices)``.
        triangles: ``uint32 [t, 3]`` indices into the level's vertices (level 0: the
            stream's triangles).
        generation: changes whenever a block changes the hierarchy (streams encoded with
            ``hierarchy="adaptive"``): the level's vertices and triangles are then new.
        first_frame: the first frame (of those read) that has this mesh.
    """

    level: int
    vertex_ids: np.ndarray
    triangles: np.ndarray
    generation: int
    first_frame: int


def _level_mesh(t: Tuple[int, int, int, Optional[np.ndarray], np.ndarray],
                vertices: int) -> LevelMesh:
    """A LevelMesh from _core's (level, generation, first_frame, ids or None, triangles)."""
    level, generation, first_frame, vids, tris = t
    if vids is None:  # level 0: the identity
        vids = np.arange(vertices, dtype=np.uint32)
    return LevelMesh(level, vids, tris, generation, first_frame)


def decode(data: Union[bytes, bytearray, memoryview], *, level: int = 0, max_vertices: int = 0,
           max_triangles: int = 0, max_frames: int = 0, max_memory: int = 0) -> Animation:
    """Decodes a whole ``.rpl`` stream into an :class:`Animation` (positions written by the
    decoder straight into the numpy array; ``info`` holds the stream's header: vertices,
    triangles, frames, frame rate, levels, relative step, blocks, keyframe interval, and the
    ``level`` decoded).

    ``level`` (level of detail): 0 the full mesh; ``k > 0`` the pyramid's level k (a level
    beyond the stream's coarsest, ``info["levels"] - 1``, gives the coarsest): positions
    ``[frames, n, 3]`` of the level's n vertices, ``triangles`` the level's, and
    ``info["meshes"]`` the :class:`LevelMesh` list: one, unless the stream's hierarchy changes
    with its blocks, then one from each frame whose block changes the level's mesh (its
    ``first_frame``; ``triangles`` is the first's). Frame f's positions are bit for bit the
    full decode's at ``meshes[i].vertex_ids`` for the mesh in force at f.

    The stream format carries no texture coordinates today, so ``uvs`` is ``None``.
    Limits (0: defaults) cap what a hostile stream may ask for; ``max_memory`` bounds the
    decoder's heap. Errors name the stream byte (``.byte``).

    Example::

        anim = ripple.decode(open("anim.rpl", "rb").read())
        coarse = ripple.decode(open("anim.rpl", "rb").read(), level=2)
        ids = coarse.info["meshes"][0].vertex_ids     # one hierarchy for the whole stream
        assert (coarse.positions == anim.positions[:, ids]).all()
    """
    _check_level(level)
    pos, tris, rate, info, meshes = _core.decode(data, max_vertices=max_vertices,
                                                 max_triangles=max_triangles,
                                                 max_frames=max_frames, max_memory=max_memory,
                                                 level=level)
    if info["level"] > 0:
        info["meshes"] = [_level_mesh(m, info["vertices"]) for m in meshes]
        tris = info["meshes"][0].triangles
    return Animation(pos, tris, rate, info=info)


class Decoder:
    """The streaming decoder: feed bytes in pieces of any size, take frames as they come,
    seek through the stream's index, choose the level of detail on any frame.

    Memory stays bounded by the stream's mesh (the library allocates nothing per P-frame);
    only the input not consumed yet is held.

    Example (a file read in 4 KiB pieces, every frame's centroid)::

        dec = ripple.Decoder()
        with open("anim.rpl", "rb") as f:
            while chunk := f.read(4096):
                dec.feed(chunk)
                for xyz in dec:               # the frames this input completed
                    print(dec.last_frame, xyz.mean(axis=0))
        dec.finish()                          # TruncatedError if the stream was cut

    Seeking: ``dec.seek(120)`` repositions the decoder on the block holding frame 120 and
    returns that block's stream offset; go on feeding from :attr:`fed_until` (the offset
    itself, unless the input not consumed yet already covers it) and the next frame read is
    120. Only input not consumed yet is held, so memory stays bounded however long the
    stream.

    Level of detail: ``Decoder(level=2)`` or ``dec.set_level(2)`` on any frame: the frames
    read from then on hold the pyramid's level 2 (a level beyond the coarsest gives the
    coarsest), fewer vertices at less synthesis. :attr:`mesh` is the frame's
    :class:`LevelMesh` (its vertex ids into a full frame and its triangles)::

        dec = ripple.Decoder(level=1)
        dec.feed(data)
        for xyz in dec:
            m = dec.mesh                      # the same object until the mesh changes
            draw(xyz, m.triangles)            # xyz: float32 [len(m.vertex_ids), 3]
            if dec.last_frame == 10:
                dec.set_level(0)              # frame 11 on: the full mesh
    """

    def __init__(self, *, level: int = 0, max_vertices: int = 0, max_triangles: int = 0,
                 max_frames: int = 0, max_memory: int = 0) -> None:
        _check_level(level)
        self._d = _core.Decoder(max_vertices=max_vertices, max_triangles=max_triangles,
                                max_frames=max_frames, max_memory=max_memory, level=level)
        self._ended = False
        self._mesh_of: Any = None  # the _core tuple self._mesh was made from
        self._mesh: Optional[LevelMesh] = None

    def feed(self, data: Union[bytes, bytearray, memoryview]) -> None:
        """Appends input (copied: the caller may reuse its buffer)."""
        self._d.feed(data)

    @property
    def info(self) -> Optional[Dict[str, Any]]:
        """The stream's header once its MESH, HIER and INDX chunks were fed, else None."""
        return self._d.info()

    @property
    def triangles(self) -> Optional[np.ndarray]:
        """The full mesh's connectivity ``uint32 [T, 3]`` once known (a copy), else None
        (a level's own: :attr:`mesh`)."""
        return self._d.triangles()

    @property
    def last_frame(self) -> int:
        """Index of the frame read last (-1 before any, and after a seek)."""
        return self._d.last_frame

    @property
    def fed_until(self) -> int:
        """The stream offset just past the input held: where the next :meth:`feed` goes."""
        return self._d.fed_until

    @property
    def ended(self) -> bool:
        """True once every frame has been read and the stream's END chunk seen."""
        return self._ended

    @property
    def level(self) -> int:
        """The level of detail asked for last (the frames' own: ``mesh.level``)."""
        return int(self._d.level)

    def prepare(self) -> bool:
        """Does now, from the input fed so far, the work the next frame and the one after it
        would otherwise pay for as they are read (``rpl_decoder_prepare()``): at load time,
        the stream's set-up, its first I-frame and its first window, so that the first frames
        cost what the others do. True when done; False when the input fed does not reach that
        far yet (feed more and call it again). Errors raise as :meth:`read_frame` does; an
        error in the window it decodes is raised after the frames before it, as without it.
        The decoded frames are the same either way."""
        return bool(self._d.prepare())

    def set_level(self, level: int) -> None:
        """Sets the level of detail of the frames read from now on (0: the full mesh; a
        level beyond the stream's coarsest gives the coarsest). Possible on any frame."""
        _check_level(level)
        self._d.set_level(level)

    @property
    def mesh(self) -> Optional[LevelMesh]:
        """The :class:`LevelMesh` of the frame read last (None before any, and after a
        seek): the same object while the frames' level and mesh stay, a new one when the
        level changes or a block changes the level's mesh (compare with ``is``)."""
        t = self._d.mesh()  # _core makes a new tuple only when the mesh changes
        if t is None:
            return None
        if t is not self._mesh_of:
            self._mesh = _level_mesh(t, self._d.info()["vertices"])
            self._mesh_of = t
        return self._mesh

    def read_frame(self, *, out: Optional[np.ndarray] = None,
                   normals: Optional[np.ndarray] = None) -> Optional[np.ndarray]:
        """The next frame as ``float32 [n, 3]``, n the vertices of its level (the full mesh's
        at level 0; :attr:`mesh`), or None when more input is needed or the stream has ended
        (see :attr:`ended`). ``out``: a ``float32 [m, 3]`` array with m at least n (the full
        mesh's vertex count always fits): the frame is written into it without allocating and
        returned as ``out`` itself when m == n, else as the view ``out[:n]``. ``normals``: an
        array of the same kind that receives the unit area-weighted vertex normals of the
        decoded positions (of the level's triangles).
        """
        r = self._d.read_frame(out, normals)
        if r is Ellipsis:
            self._ended = True
            return None
        return r

    def __iter__(self) -> Iterator[np.ndarray]:
        """The frames the input fed so far completes (each a new array)."""
        while True:
            f = self.read_frame()
            if f is None:
                return
            yield f

    def seek(self, frame: int) -> int:
        """Positions the decoder on ``frame``; returns the stream byte to feed from."""
        self._ended = False
        return int(self._d.seek(frame))

    def finish(self) -> None:
        """Says the input has ended: raises :class:`TruncatedError` (naming the byte) unless
        the stream was complete."""
        self._d.finish()


def _check_level(level: int) -> None:
    if isinstance(level, bool) or not isinstance(level, int) or not 0 <= level < 1 << 32:
        raise InvalidArgumentError(f"level: {level!r} is not an integer in [0, 2^32)")


class Metrics(TypedDict, total=False):
    """The numbers of ``ripple eval --json`` (docs/metrics.md defines them)."""
    frames: int
    vertices: int
    diagonal: float
    rms: float
    max_error: float
    max_error_abs: float
    kg: float
    normal_mean_deg: float
    normal_rms_deg: float
    normal_p95_deg: float
    normal_count: int
    normal_degenerate: int
    sted: float
    sted_s: float
    sted_t: float
    bytes: int
    bpvf: float
    per_frame: Dict[str, np.ndarray]


#: The per-frame columns of ``metrics(..., per_frame=True)["per_frame"]`` (rpl_metrics_frame,
#: the rows of ``ripple eval --per-frame``), in the order the C table has them.
PER_FRAME_COLUMNS = ("rms", "max_error", "max_error_abs", "kg", "normal_mean_deg",
                     "normal_rms_deg", "normal_count", "sted_s", "sted_t")


def _frames_of(x: Union[Animation, ArrayLike], what: str) -> np.ndarray:
    return x.positions if isinstance(x, Animation) else _positions(x, what)


def metrics(reference: Union[Animation, ArrayLike], decoded: Union[Animation, ArrayLike],
            triangles: Optional[ArrayLike] = None, *, nbytes: Optional[int] = None,
            per_frame: bool = False) -> Metrics:
    """Rate and distortion of ``decoded`` against ``reference``: the same numbers, computed
    by the same code, as ``ripple eval ORIGINAL DECODED --json`` (RMS and maximum error
    relative to the original's bounding-box diagonal, KG error, normal-angle errors,
    STED). ``triangles`` defaults to the reference Animation's; ``nbytes`` (a stream's size)
    adds ``bytes`` and ``bpvf``. ``per_frame=True`` adds ``per_frame``: a dict of float64
    arrays of one value per frame (``PER_FRAME_COLUMNS``: the columns of ``ripple eval
    --per-frame``, errors relative to the whole sequence's diagonal, ``kg`` the frame's own).

    Example::

        m = ripple.metrics(anim, ripple.decode(data), nbytes=len(data), per_frame=True)
        print(m["bpvf"], m["kg"], m["normal_mean_deg"])
        worst = int(m["per_frame"]["max_error"].argmax())   # the frame to look at
    """
    if triangles is None:
        if not isinstance(reference, Animation):
            raise InvalidArgumentError("give triangles (or an Animation as the reference)")
        triangles = reference.triangles
    r = _frames_of(reference, "reference")
    d = _frames_of(decoded, "decoded")
    if per_frame:
        m, table = _core.metrics(r, d, _indices(triangles, "triangles"), True)
        m["per_frame"] = {name: table[:, k] for k, name in enumerate(PER_FRAME_COLUMNS)}
    else:
        m = _core.metrics(r, d, _indices(triangles, "triangles"))
    if nbytes is not None:
        m["bytes"] = int(nbytes)
        m["bpvf"] = _core.bpvf(int(nbytes), m["vertices"], m["frames"])
    return m


def bpvf(nbytes: int, vertices: int, frames: int) -> float:
    """Bits per vertex per frame of ``nbytes`` bytes: ``8 nbytes / (vertices frames)``."""
    return _core.bpvf(int(nbytes), int(vertices), int(frames))


Script = Union[str, "os.PathLike[str]", Mapping[str, Any]]


def _script(script: Script) -> Tuple[str, Optional[str], bool]:
    """(text or path, name for messages, is a file)."""
    if isinstance(script, Mapping):
        return json.dumps(script), "script", False
    if isinstance(script, str) and script.lstrip().startswith("{"):
        return script, "script", False
    p = os.fspath(script)
    return p, p, True


def edit(animation: Union[Animation, bytes, bytearray, memoryview], script: Script, *,
         basis_smoothing: int = 0, basis_frames: int = 1, frame: int = 0, ratio: float = 0.75,
         min_vertices: int = 32, hierarchy: str = "static", teleport: bool = True,
         block_threshold: Optional[float] = None, min_block: Optional[int] = None,
         adapt_first_level: Optional[int] = None) -> Animation:
    """Edits an animation in its multiresolution pyramid, as ``ripple edit`` does.

    Args:
        animation: an :class:`Animation`, or a ``.rpl`` stream (bytes): decoded, and each of
            its blocks edited on the hierarchy it was coded with.
        script: the edit script (docs/editing.md "Script format"): a dict (or list-free
            JSON object) such as ``{"edits": [{"type": "band", "gains": [0, 0.5]}]}``, a str
            of JSON text, or the path of a script file (its folder resolves the images and
            trajectories it names).
        basis_smoothing: process each frame with the pyramids of the frames within this
            many on each side and average (0: off).
        basis_frames: frames sharing one pyramid (0: one per block).
        frame, ratio, min_vertices: the hierarchy's reference frame and decimation (an
            Animation only).
        hierarchy: "static", or "adaptive" (the time-varying hierarchy of
            ``ripple encode --hierarchy adaptive``: ``teleport``, ``block_threshold``,
            ``min_block``, ``adapt_first_level`` as there).

    Returns:
        The edited Animation (its ``info``: blocks, levels, edit counts, bases used, pyramids
        built).

    Raises:
        FormatError: a bad script, naming ``script:line:column`` or the edit and member
        (``script: edits[2] (drag): 'level' 7 out of range 0..3``); FileError: a missing
        script, image or trajectory; NonFiniteError: an edit leaving the float range (the
        frame and vertex).

    Example::

        pinned = ripple.edit(anim, {"edits": [
            {"type": "constraint", "vertex": 0, "target": [0, 0, 0.2]},
            {"type": "band", "gains": [0.5], "keys": [[0, 0], [23, 1]]}]})
    """
    text, name, from_file = _script(script)
    if hierarchy not in _NAMES["hierarchy"]:
        raise InvalidArgumentError(f"hierarchy: 'static' or 'adaptive', not {hierarchy!r}")
    adapt: Dict[str, Any] = {"hierarchy": hierarchy, "teleport": teleport}
    for k, v in (("block_threshold", block_threshold), ("min_block", min_block),
                 ("adapt_first_level", adapt_first_level)):
        if v is not None:
            if hierarchy != "adaptive":
                raise InvalidArgumentError(f"{k} is for hierarchy='adaptive'")
            adapt[k] = v
    if not teleport and hierarchy != "adaptive":
        raise InvalidArgumentError("teleport is for hierarchy='adaptive'")
    params: Dict[str, Any] = {"basis_smoothing": basis_smoothing, "basis_frames": basis_frames,
                              "reference_frame": frame, "remove_fraction": ratio,
                              "min_vertices": min_vertices,
                              "adapt": _encoder_params(adapt)}
    for k in ("basis_smoothing", "basis_frames", "reference_frame", "min_vertices"):
        if params[k] < 0:
            raise InvalidArgumentError(f"{k} must be >= 0")
    if isinstance(animation, Animation):
        out, report = _core.edit(animation.positions, animation.triangles, animation.uvs,
                                 animation.uv_triangles, text, name, from_file, params)
        return Animation(out, animation.triangles, animation.frame_rate, animation.uvs,
                         animation.uv_triangles, info=report)
    if hierarchy != "static" or frame or ratio != 0.75 or min_vertices != 32:
        raise InvalidArgumentError("a stream is edited on its own hierarchies: hierarchy, "
                                   "frame, ratio and min_vertices are for Animations")
    out, tris, rate, report = _core.edit_stream(animation, text, name, from_file, params)
    return Animation(out, tris, rate, info=report)
