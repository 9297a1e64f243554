"""What a flume measures: free-surface gauges, wall run-up, wall pressure probes, wall load,
the walls' reaction — one module per kind of record, each a registered
:class:`~jsph.observables.core.Observable` that owns its measure, its HDF5 series and its
picture (see :mod:`jsph.observables.core`).

Every observable is a smooth or piecewise-smooth function of the fluid particles, computed
directly against all N particles (there are few observation points, so no neighbour list
is needed) and recorded at every time step inside the compiled chunk; the walls' reaction is
summed in the step itself. Times in s, lengths in m, pressures in Pa.
"""

from jsph.observables.core import (
    OBSERVABLES,
    Fields,
    Gauge,
    Observable,
    Observers,
    Panel,
    Probe,
    Series,
    column,
    layout,
    lines_panel,
    observe,
    recorded,
    register,
)
from jsph.observables.gauges import Gauges, column_flux, column_height, column_kernel
from jsph.observables.load import WallLoad
from jsph.observables.probes import Probes, trailing_mean
from jsph.observables.reaction import Reaction
from jsph.observables.runup import Runup, runup, runup_on_segment
from jsph.observables.wall import DRY_S, WET_S, wall_pressure, wall_readings

# the registry, in the order the records are measured, written and drawn
for _kind in (Gauges, Runup, Probes, WallLoad, Reaction):
    register(_kind)

__all__ = [
    "DRY_S",
    "OBSERVABLES",
    "WET_S",
    "Fields",
    "Gauge",
    "Gauges",
    "Observable",
    "Observers",
    "Panel",
    "Probe",
    "Probes",
    "Reaction",
    "Runup",
    "Series",
    "WallLoad",
    "column",
    "column_flux",
    "column_height",
    "column_kernel",
    "lines_panel",
    "layout",
    "observe",
    "recorded",
    "register",
    "runup",
    "runup_on_segment",
    "trailing_mean",
    "wall_pressure",
    "wall_readings",
]
