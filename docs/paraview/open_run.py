"""Open a rupture run in ParaView with sensible defaults.

In the ParaView GUI: View → Python Shell → Run Script, after setting RUN below; or from a
shell:

    pvpython docs/paraview/open_run.py out/membrane_rupture            # interactive window
    pvpython docs/paraview/open_run.py out/membrane_rupture --screenshot view.png [--time T]
    pvpython docs/paraview/open_run.py out/membrane_rupture --report   # JSON summary, no window

What it sets up, block by block (`frames.pvd` names its blocks after the frame files):
- `liquid`: Point Gaussian spheres of half the particle spacing, coloured by `pressure`, the
  colour range taken from the liquid alone;
- `walls`: light grey points at 15 % opacity, so the walls do not hide the liquid nor set its
  colour range;
- shell parts: surface with edges, coloured by `damage_0` when there is damage, else by
  `displacement` magnitude; eroded elements are hidden by VTK's ghost flag (the `eroded` cell
  array keeps them for a Threshold);
- peridynamic parts: points coloured by `damage`.
The view goes to the last frame (or --time T) and fits the camera to the data.
"""

import json
import os
import sys

from paraview import simple as pv

RUN = None  # set to a run folder when running from the GUI's Python shell


def top_blocks(reader):
    """(name, selector) for each block of a .pvd reader's output."""
    info = reader.GetDataInformation().DataInformation
    assembly = info.GetHierarchy()
    out = []
    if assembly is None:
        return out
    for node in assembly.GetChildNodes(0, False):
        name = assembly.GetNodeName(node)
        out.append((name, "/Root/" + name))
    return out


def spacing_of(data):
    """A particle spacing estimate: the mean distance to the bounding-box volume per point."""
    b = data.GetBounds()
    n = max(data.GetNumberOfPoints(), 1)
    extents = [b[1] - b[0], b[3] - b[2], b[5] - b[4]]
    used = [e for e in extents if e > 0]
    if not used:
        return 1.0
    vol = 1.0
    for e in used:
        vol *= e
    return (vol / n) ** (1.0 / len(used))


def open_run(path, view=None):
    pvd = path if path.endswith(".pvd") else os.path.join(path, "frames.pvd")
    if not os.path.exists(pvd):
        raise SystemExit(f"open_run.py: {pvd} not found (is this a rupture output folder?)")
    reader = pv.PVDReader(registrationName="rupture", FileName=pvd)
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    view = view or pv.GetActiveViewOrCreate("RenderView")
    scene = pv.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    reader.UpdatePipeline(times[-1])
    # Colour ranges are taken at the last frame (at t = 0 a liquid at rest has p = 0).
    view.ViewTime = times[-1]
    scene.AnimationTime = times[-1]
    blocks = []
    for name, selector in top_blocks(reader):
        block = pv.ExtractBlock(registrationName=name, Input=reader, Selectors=[selector])
        block.UpdatePipeline(times[-1])
        data = pv.servermanager.Fetch(block)
        leaf = first_leaf(data)
        disp = pv.Show(block, view)
        style(name, disp, leaf)
        blocks.append({"name": name, "block": block, "data": leaf})
    pv.Hide(reader, view)
    three_d = any(b["data"] is not None and is_3d(b["data"]) for b in blocks)
    if three_d:
        # Scenes put gravity along -z: look from the front-right, z up.
        view.CameraFocalPoint = [0.0, 0.0, 0.0]
        view.CameraPosition = [1.0, -1.6, 0.9]
        view.CameraViewUp = [0.0, 0.0, 1.0]
    view.ResetCamera()
    return reader, view, times, blocks


def is_3d(data):
    b = data.GetBounds()
    return b[5] - b[4] > 0.0


def first_leaf(data):
    """The dataset inside a (possibly nested) composite dataset, or None."""
    if data is None:
        return None
    if not data.IsA("vtkCompositeDataSet"):
        return data
    it = data.NewIterator()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        leaf = it.GetCurrentDataObject()
        if leaf is not None:
            return leaf
        it.GoToNextItem()
    return None


def cell_arrays(leaf):
    cd = leaf.GetCellData()
    return [cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())]


def point_arrays(leaf):
    pd = leaf.GetPointData()
    return [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())]


def style(name, disp, leaf):
    if leaf is None:
        return
    points = point_arrays(leaf)
    cells = cell_arrays(leaf)
    if name == "liquid":
        disp.SetRepresentationType("Point Gaussian")
        disp.GaussianRadius = 0.5 * spacing_of(leaf)
        pv.ColorBy(disp, ("POINTS", "pressure"))
        disp.RescaleTransferFunctionToDataRange(True, False)
        disp.SetScalarBarVisibility(pv.GetActiveView(), True)
    elif name == "walls":
        disp.SetRepresentationType("Points")
        disp.ColorArrayName = ["POINTS", ""]
        disp.AmbientColor = disp.DiffuseColor = [0.8, 0.8, 0.8]
        disp.Opacity = 0.15
    elif leaf.IsA("vtkUnstructuredGrid"):
        disp.SetRepresentationType("Surface With Edges")
        if "damage_0" in cells:
            pv.ColorBy(disp, ("CELLS", "damage_0"))
        elif "displacement" in points:
            pv.ColorBy(disp, ("POINTS", "displacement", "Magnitude"))
        disp.RescaleTransferFunctionToDataRange(True, False)
    elif "damage" in points:
        disp.SetRepresentationType("Points")
        pv.ColorBy(disp, ("POINTS", "damage"))


def report(blocks, times):
    """What ParaView read: per block, its points, cells, cells hidden by the ghost flag and
    arrays (the check the test suite runs)."""
    out = {"times": len(times), "last_time": times[-1], "blocks": []}
    for b in blocks:
        leaf = b["data"]
        entry = {"name": b["name"], "points": 0, "cells": 0, "hidden_cells": 0, "arrays": []}
        if leaf is not None:
            entry["points"] = leaf.GetNumberOfPoints()
            entry["cells"] = leaf.GetNumberOfCells()
            entry["arrays"] = point_arrays(leaf) + cell_arrays(leaf)
            ghost = leaf.GetCellData().GetArray("vtkGhostType")
            if ghost is not None:
                entry["hidden_cells"] = sum(
                    1 for i in range(ghost.GetNumberOfTuples()) if int(ghost.GetValue(i)) & 32
                )
        out["blocks"].append(entry)
    return out


def main(argv):
    args = argv[1:]
    path = RUN
    shot = None
    want_report = False
    time = None
    i = 0
    while i < len(args):
        a = args[i]
        if a == "--screenshot":
            shot = args[i + 1]
            i += 1
        elif a == "--time":
            time = float(args[i + 1])
            i += 1
        elif a == "--report":
            want_report = True
        elif a in ("-h", "--help"):
            print(__doc__)
            return 0
        else:
            path = a
        i += 1
    if path is None:
        print(__doc__, file=sys.stderr)
        return 2
    reader, view, times, blocks = open_run(path)
    if time is not None:
        view.ViewTime = time
    if want_report:
        print(json.dumps(report(blocks, times)))
    if shot:
        view.ViewSize = [1200, 900]
        pv.Render(view)
        pv.SaveScreenshot(shot, view, ImageResolution=[1200, 900])
    if not want_report and not shot:
        pv.Interact(view) if hasattr(pv, "Interact") else pv.Render(view)
    return 0


if __name__ == "__main__":
    code = main(sys.argv)
    sys.stdout.flush()
    sys.stderr.flush()
    # Under xvfb-run, ParaView 5.11's render window aborts while tearing down the X
    # connection at exit ("bad X server connection"), after the work is done: leave at once.
    os._exit(code)
