"""XDMF beside a run file, so ParaView (or VisIt) opens its snapshots as a time series.

The XDMF file only points into the HDF5 file (``FILE.h5:/snapshots/NNNNNN/...``): nothing is
copied. Each snapshot is a grid of N vertices (``Polyvertex``) with geometry ``XY`` and the
attributes u (vector, padded to 3D by ParaView), rho and p.
"""

from __future__ import annotations

import os

import h5py


def _item(dims: str, precision: int, ref: str) -> str:
    return f'<DataItem Dimensions="{dims}" NumberType="Float" Precision="{precision}" Format="HDF">{ref}</DataItem>'


def _grid(t: float, name: str, h5: str, g) -> str:
    n = g["x"].shape[0]
    ref = f"{h5}:/snapshots/{name}"

    def attribute(field, kind, dims):
        item = _item(dims, g[field].dtype.itemsize, f"{ref}/{field}")
        head = f'        <Attribute Name="{field}" AttributeType="{kind}" Center="Node">\n'
        return head + f"          {item}\n        </Attribute>\n"

    return (
        f'      <Grid Name="t{t:.6f}" GridType="Uniform">\n'
        f'        <Time Value="{t:.9g}"/>\n'
        f'        <Topology TopologyType="Polyvertex" NumberOfElements="{n}"/>\n'
        f'        <Geometry GeometryType="XY">\n          {_item(f"{n} 2", g["x"].dtype.itemsize, ref + "/x")}\n'
        "        </Geometry>\n"
        + attribute("u", "Vector", f"{n} 2")
        + attribute("rho", "Scalar", f"{n}")
        + attribute("p", "Scalar", f"{n}")
        + "      </Grid>\n"
    )


def write_xdmf(path: str, out: str | None = None) -> str:
    """Writes ``FILE.xdmf`` beside run file ``path`` (or at ``out``); returns its path."""
    out = out or os.path.splitext(path)[0] + ".xdmf"
    rel = os.path.relpath(os.path.abspath(path), os.path.dirname(os.path.abspath(out)))
    grids = []
    with h5py.File(path, "r") as f:
        snaps = f["snapshots"]
        if not len(snaps):
            raise ValueError(f"{path}: no snapshots to export")
        for name in sorted(snaps):
            grids.append(_grid(float(snaps[name].attrs["t"]), name, rel, snaps[name]))
    text = (
        '<?xml version="1.0" ?>\n<Xdmf Version="3.0">\n  <Domain>\n'
        '    <Grid Name="particles" GridType="Collection" CollectionType="Temporal">\n'
        + "".join(grids)
        + "    </Grid>\n  </Domain>\n</Xdmf>\n"
    )
    with open(out, "w") as fh:
        fh.write(text)
    return out
