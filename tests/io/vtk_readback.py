#!/usr/bin/env python3
"""Reads every VTK file vtk_samples writes with VTK's own legacy reader (python3-vtk9) and
checks point and cell counts, that every array is there with its components, and every value
(relative 1e-9: the writers print 10 significant digits).

Usage: vtk_readback.py <vtk_samples executable> <directory>
Exit 77 (ctest SKIP_RETURN_CODE) when the vtk module is not installed.
"""
import os
import subprocess
import sys

try:
    from vtkmodules.vtkIOLegacy import vtkGenericDataObjectReader
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
except ImportError:
    print("vtk_readback: python3 has no vtk module (Debian: python3-vtk9); skipped")
    sys.exit(77)


def read(path):
    if path.endswith(".vtp"):  # XML PolyData, binary appended arrays
        reader = vtkXMLPolyDataReader()
        reader.SetFileName(path)
        reader.Update()
        return reader.GetOutput()
    reader = vtkGenericDataObjectReader()
    reader.SetFileName(path)
    reader.ReadAllScalarsOn()
    reader.ReadAllVectorsOn()
    reader.Update()
    return reader.GetOutput()


def check_file(directory, name, points, cells, arrays, tolerance=1e-9):
    errors = []
    data = read(os.path.join(directory, name))
    if data is None:
        return [f"{name}: VTK read nothing"]
    if data.GetNumberOfPoints() != points:
        errors.append(f"{name}: {data.GetNumberOfPoints()} points, expected {points}")
    if data.GetNumberOfCells() != cells:
        errors.append(f"{name}: {data.GetNumberOfCells()} cells, expected {cells}")
    for array_name, where, components, values in arrays:
        attributes = data.GetCellData() if where == "cell" else data.GetPointData()
        a = data.GetPoints().GetData() if array_name == "points" else attributes.GetArray(array_name)
        if a is None:
            errors.append(f"{name}: array '{array_name}' ({where} data) is missing")
            continue
        if a.GetNumberOfComponents() != components:
            errors.append(f"{name}: '{array_name}' has {a.GetNumberOfComponents()} components, expected {components}")
            continue
        if a.GetNumberOfTuples() * components != len(values):
            errors.append(f"{name}: '{array_name}' has {a.GetNumberOfTuples()} tuples, expected "
                          f"{len(values) // components}")
            continue
        for k, expected in enumerate(values):
            if array_name == "points":  # the coordinates, compared as an array
                got = data.GetPoint(k // 3)[k % 3]
            else:
                got = a.GetComponent(k // components, k % components)
            if abs(got - expected) > tolerance * max(abs(expected), 1e-300) and got != expected:
                errors.append(f"{name}: '{array_name}'[{k}] = {got!r}, expected {expected!r}")
                break
    return errors


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    writer, directory = sys.argv[1], sys.argv[2]
    subprocess.run([writer, directory], check=True)
    files = []
    with open(os.path.join(directory, "manifest.txt")) as manifest:
        for line in manifest:
            words = line.split()
            if words[0] == "file":
                tolerance = float(words[4]) if len(words) > 4 else 1e-9
                files.append((words[1], int(words[2]), int(words[3]), [], tolerance))
            elif words[0] == "array":
                files[-1][3].append((words[1], words[2], int(words[3]), [float(x) for x in words[4:]]))
    errors = []
    for name, points, cells, arrays, tolerance in files:
        errors += check_file(directory, name, points, cells, arrays, tolerance)
    # The check itself must see the failure it guards against: a "nan" in the first array
    # makes VTK's reader drop that array's values and every array after it.
    from vtkmodules.vtkCommonCore import vtkObject
    vtkObject.GlobalWarningDisplayOff()  # the reader's complaints about the nan are expected
    name, points, cells, arrays, tolerance = files[1]
    with open(os.path.join(directory, name)) as f:
        text = f.read()
    first = text.index("LOOKUP_TABLE default\n") + len("LOOKUP_TABLE default\n")
    end = text.index("\n", first)
    with open(os.path.join(directory, "with_nan.vtk"), "w") as f:
        f.write(text[:first] + "nan" + text[end:])
    if not check_file(directory, "with_nan.vtk", points, cells, arrays):
        errors.append("self-check: a file with a nan passed the read-back check")
    for e in errors:
        print("vtk_readback:", e)
    print(f"vtk_readback: {len(files)} files, {sum(len(f[3]) for f in files)} arrays, "
          f"{'FAILED' if errors else 'all read back by VTK'}")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
