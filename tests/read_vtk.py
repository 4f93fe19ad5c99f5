#!/usr/bin/env python3
"""Read .vtp files (or the .vtp files a .pvd lists) with the real VTK library and summarise them.

Usage: read_vtk.py PATH [PATH ...]

For each .vtp file, prints one JSON object per line on stdout:

    {"file": ..., "points": n, "verts": number of vertex cells, "cells": all cells,
     "arrays": {name: {"type": VTK type name, "components": k, "tuples": m,
                       "min": .., "max": .., "nan_count": .., "first": [tuple 0]}},
     "bounds": [xmin, xmax, ymin, ymax, zmin, zmax]}

Entries read through a .pvd also carry "time", "part" and "name" (the block name, "" if none). min/max ignore NaN (null when the
array is empty or all NaN); non-finite values in "first" are written as the strings "NaN",
"Infinity" and "-Infinity" so the output stays strict JSON. "bounds" is null without points.

Exits 1 (after summarising the files that did read) when any file fails: VTK reports an error,
the XML is malformed, or the data read back disagrees with the counts the file declares, e.g.
zero points where the <Piece> says otherwise. Exits 2 on bad usage.

Only vtkIOXML and its dependencies are imported: `import vtk` would pull in rendering modules,
which need a display on some builds.
"""

import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.util.misc import calldata_type
from vtkmodules.vtkCommonCore import (
    VTK_STRING,
    vtkCommand,
    vtkLogger,
    vtkOutputWindow,
    vtkStringOutputWindow,
)
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader


class ReadError(Exception):
    pass


def _capture_vtk_messages():
    """Route VTK's messages into a string (instead of stderr) so they can be checked; failures
    are reported once, by this script."""
    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
    window = vtkStringOutputWindow()
    vtkOutputWindow.SetInstance(window)
    return window


def declared_counts(path):
    """Sums of the NumberOf* attributes over all <Piece> elements, parsed independently of VTK."""
    counts = {"points": 0, "verts": 0, "cells": 0, "pieces": 0}
    try:
        for event, elem in ET.iterparse(path, events=("end",)):
            if elem.tag == "Piece":
                counts["pieces"] += 1
                n = {k: int(elem.get("NumberOf" + k, "0"))
                     for k in ("Points", "Verts", "Lines", "Strips", "Polys")}
                counts["points"] += n["Points"]
                counts["verts"] += n["Verts"]
                counts["cells"] += n["Verts"] + n["Lines"] + n["Strips"] + n["Polys"]
            # Keep memory flat on big frames: array payloads are not needed here.
            if elem.tag == "DataArray":
                elem.clear()
    except (ET.ParseError, ValueError) as e:
        raise ReadError(f"malformed VTK XML: {e}") from e
    if counts["pieces"] == 0:
        raise ReadError("no <Piece> element")
    return counts


def json_number(v):
    if isinstance(v, float) and not math.isfinite(v):
        return "NaN" if math.isnan(v) else ("Infinity" if v > 0 else "-Infinity")
    return v


def summarise_array(arr):
    data = vtk_to_numpy(arr)
    k = arr.GetNumberOfComponents()
    tuples = arr.GetNumberOfTuples()
    flat = data.reshape(-1)
    info = {
        "type": arr.GetDataTypeAsString(),
        "components": k,
        "tuples": tuples,
        "min": None,
        "max": None,
        "nan_count": 0,
        "first": [],
    }
    if flat.size:
        if np.issubdtype(flat.dtype, np.floating):
            nans = int(np.isnan(flat).sum())
            info["nan_count"] = nans
            if nans < flat.size:
                info["min"] = json_number(float(np.nanmin(flat)))
                info["max"] = json_number(float(np.nanmax(flat)))
        else:
            # .item() keeps 64-bit integers exact (no float rounding).
            info["min"] = flat.min().item()
            info["max"] = flat.max().item()
        first = data[0] if data.ndim > 1 else data[:1]
        info["first"] = [json_number(x) for x in np.asarray(first).tolist()]
    return info


def read_vtp(path, messages):
    if not os.path.isfile(path):
        raise ReadError("no such file")
    declared = declared_counts(path)

    errors = []

    @calldata_type(VTK_STRING)
    def on_error(_obj, _event, message):
        errors.append(str(message).strip())

    seen = len(messages.GetOutput() or "")
    reader = vtkXMLPolyDataReader()
    reader.AddObserver(vtkCommand.ErrorEvent, on_error)
    reader.SetFileName(path)
    if not reader.CanReadFile(path):
        raise ReadError("vtkXMLPolyDataReader cannot read this file")
    reader.Update()
    text = (messages.GetOutput() or "")[seen:]
    if errors or reader.GetErrorCode() != 0 or "ERROR" in text:
        detail = " | ".join(m for m in errors + [text.strip()] if m)
        detail = detail or f"error code {reader.GetErrorCode()}"
        raise ReadError("VTK reported an error: " + " ".join(detail.split()))

    out = reader.GetOutput()
    n_points = out.GetNumberOfPoints()
    n_verts = out.GetNumberOfVerts()
    n_cells = out.GetNumberOfCells()
    problems = []
    if n_points != declared["points"]:
        problems.append(f"read {n_points} points, file declares {declared['points']}")
    if n_verts != declared["verts"]:
        problems.append(f"read {n_verts} vertex cells, file declares {declared['verts']}")
    if n_cells != declared["cells"]:
        problems.append(f"read {n_cells} cells, file declares {declared['cells']}")

    arrays = {}
    pd = out.GetPointData()
    for i in range(pd.GetNumberOfArrays()):
        arr = pd.GetAbstractArray(i)
        name = arr.GetName()
        if pd.GetArray(i) is None:
            problems.append(f"array {name!r} is not numeric")
            continue
        info = summarise_array(pd.GetArray(i))
        if info["tuples"] != n_points:
            problems.append(f"array {name!r} has {info['tuples']} tuples for {n_points} points")
        arrays[name] = info
    if problems:
        raise ReadError("; ".join(problems))

    return {
        "file": path,
        "points": n_points,
        "verts": n_verts,
        "cells": n_cells,
        "arrays": arrays,
        "bounds": [json_number(b) for b in out.GetBounds()] if n_points else None,
    }


def pvd_entries(path):
    """(time, part, name, absolute file) for each <DataSet>; files are relative to the .pvd."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        raise ReadError(f"cannot parse collection: {e}") from e
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        raise ReadError("not a VTK Collection file")
    base = os.path.dirname(os.path.abspath(path))
    entries = []
    for ds in root.iter("DataSet"):
        file = ds.get("file")
        if not file:
            raise ReadError("<DataSet> without a file attribute")
        try:
            time = float(ds.get("timestep", "0"))
            part = int(ds.get("part", "0"))
        except ValueError as e:
            raise ReadError(f"bad <DataSet> attribute: {e}") from e
        name = ds.get("name", "")
        entries.append((time, part, name, os.path.normpath(os.path.join(base, file))))
    return entries


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    messages = _capture_vtk_messages()
    failed = 0

    def emit(path, extra):
        nonlocal failed
        try:
            summary = read_vtp(path, messages)
        except ReadError as e:
            print(f"read_vtk.py: {path}: {e}", file=sys.stderr)
            failed += 1
            return
        summary.update(extra)
        print(json.dumps(summary, allow_nan=False), flush=True)

    for arg in argv[1:]:
        if arg.lower().endswith(".pvd"):
            try:
                entries = pvd_entries(arg)
            except ReadError as e:
                print(f"read_vtk.py: {arg}: {e}", file=sys.stderr)
                failed += 1
                continue
            for time, part, name, file in entries:
                emit(file, {"time": time, "part": part, "name": name})
        else:
            emit(arg, {})
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
