# Opens results.xmf with ParaView's default reader (what the GUI and
# paraview.simple.OpenDataFile pick) and prints, per time step, what it holds,
# as one JSON line per step: time, block, points, cells, point arrays.
# usage: pvpython python/examples/paraview_open.py out/quick/results.xmf
import json
import os
import sys

from paraview import servermanager
from paraview.simple import OpenDataFile

path = os.path.abspath(sys.argv[1])  # ParaView 5.11's XDMF 3 reader mis-joins a bare relative name
reader = OpenDataFile(path)
print(json.dumps({"reader": reader.GetXMLName()}))
for t in list(reader.TimestepValues) or [0.0]:
    reader.UpdatePipeline(t)
    data = servermanager.Fetch(reader)
    blocks = [data]
    if data.IsA("vtkCompositeDataSet"):  # the spatial collection: particles, exchanger
        blocks, it = [], data.NewIterator()
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            blocks.append(it.GetCurrentDataObject())
            it.GoToNextItem()
    for k, b in enumerate(blocks):
        pd = b.GetPointData()
        arrays = {pd.GetArrayName(i): pd.GetArray(i).GetNumberOfComponents() for i in range(pd.GetNumberOfArrays())}
        first = {name: [pd.GetArray(name).GetComponent(0, c) for c in range(n)] for name, n in arrays.items()}
        tracer = pd.GetArray("tracer")
        print(json.dumps({"time": t, "block": k, "points": b.GetNumberOfPoints(), "cells": b.GetNumberOfCells(),
                          "arrays": arrays, "first_point": list(b.GetPoint(0)) if b.GetNumberOfPoints() else None,
                          "first_values": first,
                          "tracers": sum(tracer.GetValue(i) for i in range(tracer.GetNumberOfTuples()))
                          if tracer else None}))
