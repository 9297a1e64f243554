"""The observables' contract and registry: what a scene records, and one object per kind of
record that owns its measure, its HDF5 series and its picture.

A kind of record (:class:`Observable`, one module each in this package, registered by
:func:`register` in the order the records are made, as :mod:`jsph.observables` lists
them) is, like diffrax's ``SaveAt(fn=...)``, a function of the fluid's state:

- :meth:`Observable.measure` — its values at one step, inside the compiled chunk (jax, with
  the scene's static :class:`Observers`);
- :meth:`Observable.finish` — what the host does to a chunk's values before they are kept
  (the probes' moving average), with a carry across chunks;
- :meth:`Observable.series` — its HDF5 groups: path, attributes, and which recorded values
  each dataset takes (the same list creates the file's groups and writes them);
- :meth:`Observable.panels` — its picture, read from a run file, as panels of named figures.

Adding a kind of record touches its own module and its line in the package's registry
(and the scene builder that fills :class:`Observers` from a scene file's table). Times in
s, lengths in m, pressures in Pa.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple, Optional

import jax.numpy as jnp
import numpy as np

from jsph.kernels import Kernel
from jsph.observables import wall

Array = jnp.ndarray


class Gauge(NamedTuple):
    """A free-surface gauge at ``x`` (m) over a bed at height ``bed`` (m)."""

    name: str
    x: float
    bed: float = 0.0


class Probe(NamedTuple):
    """A pressure probe centred at the point (``x``, ``y``) (m) of a straight wall at rest, a
    sensor ``size`` (m) across (0: a point) whose face lies along the unit vector ``tangent``
    (the wall's direction; (0, 1) on a vertical wall)."""

    name: str
    x: float
    y: float
    size: float = 0.0
    tangent: tuple[float, float] = (0.0, 1.0)

    def offsets(self, dx: float) -> np.ndarray:
        """Heights (m) of the sensor's sampling points relative to its centre: the midpoints
        of ``n`` equal parts of the sensor, n = ⌈size / (δx/4)⌉ (one point for a point probe;
        the fitted field is smooth on the kernel's scale, so δx/4 resolves it)."""
        n = max(1, math.ceil(self.size / (0.25 * dx) - 1e-9))
        return (np.arange(n) + 0.5) * self.size / n - 0.5 * self.size


@dataclass(frozen=True)
class Observers:
    """The observables of a scene (static).

    Attributes:
      h: still-water level (m).
      dx: particle spacing (m).
      gauges: free-surface gauges.
      mirror_walls: indices of the vertical walls across which gauges mirror particles.
      runup_wall: index of the straight wall whose run-up is recorded, or None.
      runup_bed: the height of that wall's foot (m); run-up is runup_bed - h when no fluid
        touches it.
      runup_segment: the ends ((x, y), (x, y)) (m) of that wall when it slopes (a beach, at
        rest), or None for a vertical wall (read at its current x: it may move).
      probes: pressure probes.
      probe_wall: index of the wall the probes and the wall load refer to (moves with it).
      probe_origin: that wall's first vertex at rest (m): the probes move with its offset.
      wall_line: (y_bottom, y_top) of the wall-load line (m), or None.
      wall_segment: the wall-load line's ends ((x, y), (x, y)) (m), from the foot up, on a
        sloping or level wall (at rest), or None: on a vertical wall the line runs up
        ``wall_line`` at the wall's current x (it may move).
      wall_normal: the unit normal of the probes' wall from the fluid into it (the direction of
        the load its pressure makes).
      probe_average: trailing moving average of the probes over this many steps (1: none;
        a window in s is turned into steps by the scene builder).
      wall_names: the scene's wall names, by index (for the records' attributes).
      reach: the kernel's support (m), within which of a wall the probes look for particles.
      reaction_walls: indices of the walls whose reaction — the force and moment the fluid
        exerts on them through their ghosts and contact force, the step's mean — is recorded
        (:func:`jsph.solver.rhs_and_reaction`; computed in the step, not here).
      probe_wall_ends: the ends ((x, y), (x, y)) (m, at rest) of the probes' straight wall, or
        None; when that wall's reaction is recorded, the probes also read it (see
        :attr:`reads_reaction`).
    """

    h: float
    dx: float
    gauges: tuple[Gauge, ...] = ()
    mirror_walls: tuple[int, ...] = ()
    runup_wall: Optional[int] = None
    runup_bed: float = 0.0
    runup_segment: Optional[tuple[tuple[float, float], tuple[float, float]]] = None
    probes: tuple[Probe, ...] = ()
    probe_wall: Optional[int] = None
    probe_origin: tuple[float, float] = (0.0, 0.0)
    wall_line: Optional[tuple[float, float]] = None
    wall_segment: Optional[tuple[tuple[float, float], tuple[float, float]]] = None
    wall_normal: tuple[float, float] = (0.0, 0.0)
    probe_average: int = 1
    wall_names: tuple[str, ...] = ()
    reach: float = 0.0
    reaction_walls: tuple[int, ...] = ()
    probe_wall_ends: Optional[tuple[tuple[float, float], tuple[float, float]]] = None

    @property
    def reads_reaction(self) -> bool:
        """Whether the probes also read the wall's reaction (``reaction_probes``, see
        :func:`jsph.observables.probes.reaction_reading`): they have a wall whose reaction is
        recorded."""
        return bool(self.probes) and self.probe_wall_ends is not None and self.probe_wall in self.reaction_walls

    @property
    def probe_columns(self) -> int:
        """The probes' averaged columns: the fit's reading per probe, then the reaction's."""
        return len(self.probes) * (2 if self.reads_reaction else 1)

    def near_wall_capacity(self, n_fluid: int) -> int:
        """How many particles the probes' and the wall load's sums take (see
        :func:`jsph.observables.wall.wall_readings`): those within ``reach`` (m, the kernel's
        support at the scene's ε; 0: every particle) of the wall segment their points span,
        bounded by 1.5 particles per δx² of that neighbourhood (the density band allows
        1.25), and 0 (every particle) where that is more than half the fluid."""
        if self.reach <= 0.0 or self.probe_wall is None:
            return 0
        _, pts = self.wall_samples()
        if not len(pts):
            return 0
        w, h = np.ptp(pts, axis=0)
        area = 2.0 * self.reach * (w + h) + w * h + math.pi * self.reach**2  # the points' box, widened by the reach
        capacity = math.ceil(1.5 * area / self.dx**2) + 16
        return 0 if capacity > n_fluid // 2 else capacity

    def wall_samples(self) -> tuple[list[int], np.ndarray]:
        """The points the wall is read at, [M, 2] (m, at rest, static): each probe's sampling
        points along its face (their probe's index in ``owners``), then the wall-load line's
        (no owner)."""
        rows = [
            (k, (pr.x + d * pr.tangent[0], pr.y + d * pr.tangent[1]))
            for k, pr in enumerate(self.probes)
            for d in pr.offsets(self.dx)
        ]
        if self.wall_segment is not None:
            (xa, ya), (xb, yb) = self.wall_segment
            f = self.wall_line_s() / self.wall_line_length
            line_pts = np.stack([xa + f * (xb - xa), ya + f * (yb - ya)], axis=1)
        else:
            line = self.wall_line_y() if self.wall_line is not None else np.zeros(0)
            line_pts = np.stack([np.full(len(line), self.probe_origin[0]), line], axis=1)
        return [k for k, _ in rows], np.concatenate([np.array([p for _, p in rows]).reshape(-1, 2), line_pts])

    def wall_name(self, index: Optional[int]) -> str:
        """The name of wall ``index`` ("" when unknown)."""
        return self.wall_names[index] if index is not None and index < len(self.wall_names) else ""

    @property
    def wall_line_length(self) -> float:
        """The wall-load line's length along its wall (m)."""
        if self.wall_segment is not None:
            (xa, ya), (xb, yb) = self.wall_segment
            return math.hypot(xb - xa, yb - ya)
        return self.wall_line[1] - self.wall_line[0] if self.wall_line is not None else 0.0

    @property
    def wall_line_points(self) -> int:
        if self.wall_line is None:
            return 0
        return max(1, int(round(self.wall_line_length / self.dx)))

    def wall_line_s(self) -> np.ndarray:
        """Distances (m) along the wall from its foot of the wall-load sampling points, the
        midpoints of one cell of about δx each (float64, static)."""
        n = self.wall_line_points
        return (np.arange(n) + 0.5) * self.wall_line_length / n

    def wall_line_y(self) -> np.ndarray:
        """Heights (m) of the wall-load sampling points, one per δx cell (float64, static)."""
        y0, y1 = self.wall_line
        n = self.wall_line_points
        return y0 + (np.arange(n) + 0.5) * (y1 - y0) / n


class Fields(NamedTuple):
    """What an observable reads of one fluid state.

    Attributes:
      kernel: the scene's 2D kernel.
      wall_points: [W, 2] a point of each wall at this time (m) (from the wall state).
      x, vol, p: particle positions [N, 2] (m), volumes [N] (m²), pressures [N] (Pa).
      eps: smoothing length (m).
      u: particle velocities [N, 2] (m/s), or None.
      wall: the pressure (Pa) [M] at the points ``wall_points_at`` [M, 2] (m, moved with the
        wall) of :meth:`Observers.wall_samples`, read once for every observable of that wall
        (the probes' faces, then the load's line), or None when the scene reads no wall.
      wall_points_at: those points (m), or None.
    """

    kernel: Kernel
    wall_points: Array
    x: Array
    vol: Array
    p: Array
    eps: Array
    u: Optional[Array] = None
    wall: Optional[Array] = None
    wall_points_at: Optional[Array] = None


class Series(NamedTuple):
    """One HDF5 group of per-step series: ``path`` (``gauges/G1``, ``runup``, ...), its
    ``attrs``, and ``columns``: (dataset, key, index) — the dataset takes, at every recorded
    step, the recorded values ``key`` at ``index`` (a tuple over the axes after the step's).
    Every group also has ``t``."""

    path: str
    attrs: dict
    columns: tuple[tuple[str, str, tuple], ...]


class Panel(NamedTuple):
    """One panel of a figure of a run file's records: ``draw(fig, ax)`` draws it in the
    figure ``figure`` (the PNG's suffix; panels of one figure stack in the order drawn and
    share their x axis), ``height`` inches tall; the figure is titled ``title`` and its x axis
    labelled ``xlabel`` (its first panel's and its last's)."""

    figure: str
    draw: Callable[[Any, Any], None]
    height: float = 3.0
    title: str = ""
    xlabel: str = "t (s)"


def lines_panel(figure: str, lines: list, ylabel: str, title: str, height: float = 3.0) -> Panel:
    """A :class:`Panel` of time series: ``lines`` of (label or None, t [K] (s), values [K]),
    the y axis labelled ``ylabel``; a legend when they are labelled."""

    def draw(fig, ax):
        for label, t, y in lines:
            ax.plot(t, y, lw=1, label=label)
        ax.set_ylabel(ylabel)
        if any(label for label, _, _ in lines):
            ax.legend(fontsize=8)

    return Panel(figure, draw, height, title)


def wall_title(group) -> str:
    """The title of a figure of the wall an HDF5 ``group`` (with a ``wall`` attribute) is of."""
    wall = group.attrs.get("wall", "")
    return f"the {wall} wall" if wall else "the wall"


class Observable:
    """A kind of record (see the module's docstring). ``name`` names it in the registry;
    ``reads_wall``: its measure reads ``Fields.wall`` (the wall's pressure, read once for all)."""

    name: str = ""
    reads_wall: bool = False

    def present(self, obs: Observers) -> bool:
        """Whether the scene records it."""
        raise NotImplementedError

    def measure(self, obs: Observers, fields: Fields) -> dict:
        """Its values at one step (jax arrays, by key). Default: none (a record made
        elsewhere, e.g. in the step)."""
        return {}

    def finish(self, obs: Observers, rec: dict, carry: np.ndarray) -> tuple[dict, np.ndarray]:
        """A chunk's records ``rec`` (numpy, by key, [K, ...]) as kept, and the ``carry`` into
        the next chunk. Default: as measured."""
        return rec, carry

    def carry0(self, obs: Observers) -> np.ndarray:
        """The carry before the first chunk (see :meth:`finish`)."""
        return np.zeros((0,))

    def series(self, obs: Observers, dt: float) -> list[Series]:
        """Its HDF5 groups (``dt``: the time step, s)."""
        raise NotImplementedError

    def panels(self, f) -> list[Panel]:
        """Its picture from the open run file ``f`` (h5py), [] when ``f`` has none of it."""
        return []


OBSERVABLES: dict[str, Observable] = {}


def register(kind: type) -> type:
    """Registers an instance of the :class:`Observable` ``kind`` by its name (last in order;
    :mod:`jsph.observables` registers the shipped kinds)."""
    OBSERVABLES[kind.name] = kind()
    return kind


def recorded(obs: Optional[Observers]) -> list[Observable]:
    """The registered kinds that ``obs`` records, in the registry's order."""
    return [] if obs is None else [k for k in OBSERVABLES.values() if k.present(obs)]


def layout(obs: Optional[Observers], dt: float = 0.0) -> list[Series]:
    """Every HDF5 group the observables ``obs`` write (``dt``: the time step, s)."""
    return [s for k in recorded(obs) for s in k.series(obs, dt)]


def column(rec: dict, key: str, index: tuple) -> Optional[np.ndarray]:
    """The recorded values ``rec[key]`` [K, ...] at ``index``, [K]; None when not recorded."""
    return None if key not in rec else np.asarray(rec[key])[(slice(None),) + tuple(index)]


def observe(
    obs: Observers,
    kernel: Kernel,
    wall_points: Array,
    x: Array,
    vol: Array,
    p: Array,
    eps: Array,
    u: Optional[Array] = None,
) -> dict:
    """Every recorded observable's values of one fluid state (jax, inside the chunk).

    Args:
      obs: what to record.
      kernel: the scene's 2D kernel (for the probes).
      wall_points: [W, 2] a point of each wall at this time (m) (from the wall state).
      x, vol, p: particle positions [N, 2] (m), volumes [N] (m²), pressures [N] (Pa).
      eps: smoothing length (m).
      u: particle velocities [N, 2] (m/s), for the gauges' flux (None: no flux).

    Returns a dict by key — ``eta`` [gauges] (m), ``q`` [gauges] (m²/s, with ``u``),
    ``runup`` [] (m), ``probes`` [probes] (Pa), ``force`` [] (N/m), ``moment`` [] (N m/m,
    about the wall's foot), ``p_max`` [] (Pa) — each present only when the scene has it.
    """
    fields = Fields(kernel, wall_points, x, vol, p, eps, u)
    out = {}
    for kind in recorded(obs):
        if kind.reads_wall and fields.wall is None:
            pw, pts = wall.read(obs, kernel, wall_points, x, p, vol, eps)
            fields = fields._replace(wall=pw, wall_points_at=pts)
        out.update(kind.measure(obs, fields))
    return out
