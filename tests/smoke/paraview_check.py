"""Run with pvbatch: open a case.foam and a particle .vtp.series with ParaView's own readers, print what they hold."""

import json
import sys

from paraview import servermanager
from paraview.simple import OpenDataFile, OpenFOAMReader

case, series = sys.argv[1], sys.argv[2]
reader = OpenFOAMReader(FileName=case)
reader.MeshRegions = ["internalMesh"]
times = list(reader.TimestepValues)
reader.UpdatePipeline(times[-1])
data = servermanager.Fetch(reader)
block = data.GetBlock(0)
cells = block.GetCellData()
names = [cells.GetArrayName(i) for i in range(cells.GetNumberOfArrays())]
parts = OpenDataFile(series)
ptimes = list(parts.TimestepValues)
parts.UpdatePipeline(ptimes[-1])
pdata = servermanager.Fetch(parts)
pnames = [pdata.GetPointData().GetArrayName(i) for i in range(pdata.GetPointData().GetNumberOfArrays())]
print(json.dumps({"times": times, "cell_arrays": names, "n_cells": block.GetNumberOfCells(),
                  "series_times": ptimes, "points": pdata.GetNumberOfPoints(), "point_arrays": pnames}))
