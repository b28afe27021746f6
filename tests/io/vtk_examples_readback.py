#!/usr/bin/env python3
"""Runs an example program in a fresh directory and reads every VTK file it wrote with VTK's
own readers (python3-vtk9), as ParaView would: legacy .vtk files with the legacy reader, XML
PolyData .vtp files (binary appended arrays) with vtkXMLPolyDataReader. The reader must report
no error, find every array the file declares (a non-finite value makes VTK's legacy reader stop
and drop the arrays after it), and every value must be finite.

Usage: vtk_examples_readback.py <directory> <example executable> [arguments...]
Exit 77 (ctest SKIP_RETURN_CODE) when the vtk module is not installed.
"""
import glob
import math
import os
import shutil
import subprocess
import sys

try:
    from vtkmodules.vtkCommonCore import vtkCommand
    from vtkmodules.vtkIOLegacy import vtkGenericDataObjectReader
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
except ImportError:
    print("vtk_examples_readback: python3 has no vtk module (Debian: python3-vtk9); skipped")
    sys.exit(77)


def declared_arrays(path):
    """Names of the arrays the file declares: SCALARS and VECTORS lines of a legacy file, the
    Name attributes of the DataArray elements in a .vtp file's XML header."""
    names = []
    if path.endswith(".vtp"):
        with open(path, "rb") as f:
            header = f.read().split(b"<AppendedData", 1)[0].decode("ascii", errors="replace")
        for piece in header.split("<DataArray")[1:]:
            if 'Name="' in piece.split("/>", 1)[0]:
                name = piece.split('Name="', 1)[1].split('"', 1)[0]
                if name not in ("connectivity", "offsets"):
                    names.append(name)
        return names
    with open(path, "r", encoding="ascii", errors="replace") as f:
        for line in f:
            words = line.split()
            if len(words) >= 2 and words[0] in ("SCALARS", "VECTORS"):
                names.append(words[1])
    return names


def check(path):
    errors = []
    xml = path.endswith(".vtp")
    reader = vtkXMLPolyDataReader() if xml else vtkGenericDataObjectReader()
    reported = []
    reader.AddObserver(vtkCommand.ErrorEvent, lambda obj, event: reported.append(event))
    reader.SetFileName(path)
    if not xml:
        reader.ReadAllScalarsOn()
        reader.ReadAllVectorsOn()
    reader.Update()
    data = reader.GetOutput()
    name = os.path.basename(path)
    if reported or data is None:
        return [f"{name}: VTK's reader reported an error"]
    if data.GetNumberOfPoints() == 0:
        errors.append(f"{name}: no points")
    found = {}
    for attributes in (data.GetPointData(), data.GetCellData()):
        for k in range(attributes.GetNumberOfArrays()):
            a = attributes.GetArray(k)
            found[a.GetName()] = a
    for wanted in declared_arrays(path):
        a = found.get(wanted)
        if a is None:
            errors.append(f"{name}: array '{wanted}' declared in the file but not read")
            continue
        for t in range(a.GetNumberOfTuples()):
            for c in range(a.GetNumberOfComponents()):
                v = a.GetComponent(t, c)
                if not math.isfinite(v):
                    errors.append(f"{name}: '{wanted}'[{t}][{c}] = {v}")
                    break
    return errors


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    directory, command = sys.argv[1], sys.argv[2:]
    shutil.rmtree(directory, ignore_errors=True)
    os.makedirs(directory)
    run = subprocess.run(command, cwd=directory, stdout=subprocess.DEVNULL)
    if run.returncode != 0:
        print(f"vtk_examples_readback: {command[0]} exited with {run.returncode}")
        return 1
    files = sorted(glob.glob(os.path.join(directory, "*.vtk")) + glob.glob(os.path.join(directory, "*.vtp")))
    if not files:
        print(f"vtk_examples_readback: {command[0]} wrote no .vtk file")
        return 1
    errors = [e for f in files for e in check(f)]
    for e in errors:
        print("vtk_examples_readback:", e)
    print(f"vtk_examples_readback: {len(files)} file(s) from {os.path.basename(command[0])}, "
          f"{len(errors)} problem(s)")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
