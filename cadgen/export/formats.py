"""The solid and mesh file formats: STEP (parts and the coloured assembly) and 3MF.

Knows: the STEP writer's fixed timestamp, OCCT placements from 4x4 matrices and a minimal
3MF (core spec, millimetres). May import the ground floor and, lazily, build123d and OCP.
(STL files are trimesh's; see :mod:`cadgen.export.meshes`.)
"""
from __future__ import annotations

import errno
import io
import os
import zipfile
from pathlib import Path
from xml.sax.saxutils import escape

import numpy as np

from ..fileio import atomic_write
from .cache import tmp_name

__all__ = ["FORMATS", "STEP_TIMESTAMP", "matrix_to_location", "write_3mf", "write_assembly_step",
           "write_step"]

FORMATS = ("step", "stl", "3mf", "dxf", "svg")
STEP_TIMESTAMP = "2000-01-01T00:00:00"
_VERTEX = '<vertex x="%.6f" y="%.6f" z="%.6f"/>\n'
_TRIANGLE = '<triangle v1="%d" v2="%d" v3="%d"/>\n'


def matrix_to_location(M):
    """A build123d ``Location`` of a 4x4 homogeneous matrix (rotation and translation)."""
    from build123d import Location
    from OCP.gp import gp_Trsf
    t = gp_Trsf()
    t.SetValues(*(float(M[i, j]) for i in range(3) for j in range(4)))
    return Location(t)


def write_step(path: Path, shape, label: str) -> None:
    """STEP of one shape labelled ``label``, written atomically with the fixed timestamp."""
    from build123d import export_step
    shape.label = label
    tmp = tmp_name(path)
    try:
        if export_step(shape, str(tmp), timestamp=STEP_TIMESTAMP) is False:
            raise OSError(errno.EIO, "OpenCascade could not write the STEP file", str(tmp))
        os.replace(tmp, path)
    except BaseException:   # a full disk leaves no temporary behind
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def write_assembly_step(path: Path, name: str, parts) -> None:
    """STEP of an assembly ``name``: parts = [(instance name, Part, 4x4 pose, rgba colour)]."""
    from build123d import Color, Compound
    children = []
    for inst, part, M, colour in parts:
        c = part.moved(matrix_to_location(M))
        c.label = inst
        c.color = Color(*colour)
        children.append(c)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_step(path, Compound(children=children), name)


def write_3mf(path: Path, objects: list[dict]) -> None:
    """A minimal 3MF (core spec, millimetres): objects with a name, a colour, a mesh and a
    transform. objects: [{"name", "colour" (rgba 0..1), "vertices", "faces", "matrix" (4x4)}]."""
    cols = []
    for o in objects:
        r, g, b, a = (int(round(255 * c)) for c in o["colour"])
        cols.append(f'#{r:02X}{g:02X}{b:02X}{a:02X}')
    out = io.StringIO()
    out.write('<?xml version="1.0" encoding="UTF-8"?>\n'
              '<model unit="millimeter" xml:lang="en-US" '
              'xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">\n'
              '<metadata name="Application">cadgen</metadata>\n<resources>\n'
              '<basematerials id="1">\n')
    for o, c in zip(objects, cols):
        out.write(f'<base name="{escape(o["name"])}" displaycolor="{c}"/>\n')
    out.write('</basematerials>\n')
    for k, o in enumerate(objects):
        oid = k + 2
        out.write(f'<object id="{oid}" name="{escape(o["name"])}" type="model" pid="1" pindex="{k}">'
                  '<mesh><vertices>\n')
        # one %-format over all coordinates: the same text as per-vertex f-strings, ~3x faster
        out.write(_VERTEX * len(o["vertices"]) % tuple(np.asarray(o["vertices"], float).ravel().tolist()))
        out.write('</vertices><triangles>\n')
        out.write(_TRIANGLE * len(o["faces"]) % tuple(np.asarray(o["faces"], np.int64).ravel().tolist()))
        out.write('</triangles></mesh></object>\n')
    out.write('</resources>\n<build>\n')
    for k, o in enumerate(objects):
        M = o["matrix"]
        vals = [M[0, 0], M[1, 0], M[2, 0], M[0, 1], M[1, 1], M[2, 1], M[0, 2], M[1, 2], M[2, 2],
                M[0, 3], M[1, 3], M[2, 3]]
        out.write(f'<item objectid="{k + 2}" transform="{" ".join(f"{v:.9g}" for v in vals)}"/>\n')
    out.write('</build>\n</model>\n')
    buf = io.BytesIO()
    # deflate level 1: the same XML, ~5x faster to compress than the default 6, a little larger
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as z:
        z.writestr("[Content_Types].xml",
                   '<?xml version="1.0" encoding="UTF-8"?>\n<Types xmlns="http://schemas.openxmlformats.org/'
                   'package/2006/content-types"><Default Extension="rels" ContentType="application/'
                   'vnd.openxmlformats-package.relationships+xml"/><Default Extension="model" '
                   'ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>')
        z.writestr("_rels/.rels",
                   '<?xml version="1.0" encoding="UTF-8"?>\n<Relationships xmlns="http://schemas.'
                   'openxmlformats.org/package/2006/relationships"><Relationship Target="/3D/'
                   '3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/'
                   '2013/01/3dmodel"/></Relationships>')
        z.writestr("3D/3dmodel.model", out.getvalue())
    atomic_write(path, buf.getvalue())
