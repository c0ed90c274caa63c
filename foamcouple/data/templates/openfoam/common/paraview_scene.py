"""ParaView scene of the foamcouple case '$scene_name': the gas (case.foam) and, once 'foamcouple run' has
tracked particles, the particle snapshots (postProcessing/foamcouple/particles/particles.vtp.series) on one
time axis: each snapshot is stamped with the gas time directory its outer iteration wrote alpha.particles
into (the particle time in seconds is the snapshot's field data 'particle_time').

    paraview --script=paraview_scene.py                  # in the ParaView GUI
    pvpython paraview_scene.py                           # an interactive window
    pvbatch paraview_scene.py --screenshot riser.png     # a picture (without DISPLAY: on an Xvfb of its own)
    pvbatch paraview_scene.py --info                     # what the readers deliver, as JSON (no display needed)

--time T shows gas time T (default: the latest time both the gas and the particles have).

The scene: the gas wedge, mirrored about the axis so that it spans the diameter as the particles do, coloured
by alpha.particles (by U where the case has no particle fields), and the parcels of the slab |y| < R/8 through
the axis (those in front of the wedge plane) as spheres coloured by speed, a colour bar with its unit for each;
at the top the gas time directory shown, the outer iteration that wrote it and the particle time [s] of its
snapshot (following the time in the GUI); the sources 'gas' and 'particles' hold everything. A case without
particle snapshots (a gas-only scene, or before 'foamcouple run') shows the gas alone. Written by foamcouple
from templates/openfoam/common/paraview_scene.py; needs ParaView 5.10 or later (Debian 12: 5.11).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import paraview
from paraview import simple

#: this file, in the case's directory (the GUI's --script may not set __file__: then the working directory)
SCRIPT = Path(globals().get("__file__") or "paraview_scene.py").resolve()
CASE = SCRIPT.parent
#: the riser's length over its stretched diameter in the picture
ASPECT = 4.0
SERIES = Path("postProcessing") / "foamcouple" / "particles" / "particles.vtp.series"
#: each coloured field's colour-bar title, with its unit
TITLES = {"alpha.particles": "alpha.particles [-]", "U": "U magnitude [m/s]", "speed": "parcel speed [m/s]"}
#: the annotation at the top, at the view's time (t_value, the gas time directory) from the snapshot's field data
PARTICLE_NOTE = ("'gas time directory %g   outer iteration %d   particles at %.3g s' "
                 "% (t_value, outer_iteration[0], particle_time[0])")
GAS_NOTE = "'gas time directory %g' % t_value"


def times(source):
    """The source's time values as a list (ParaView gives a bare number for a single one)."""
    values = source.TimestepValues
    if values is None:
        return []
    return [float(t) for t in values] if hasattr(values, "__len__") else [float(values)]


def open_case(case=CASE):
    """(gas, particles): the OpenFOAM reader on case.foam (internal mesh, every cell array) and the reader of the
    particle series, None without one."""
    if not (case / "constant" / "polyMesh").is_dir():
        raise SystemExit(f"paraview_scene.py: {case} has no mesh yet: run 'foamcouple run {case}' first")
    gas = simple.OpenFOAMReader(registrationName="gas", FileName=str(case / "case.foam"))
    gas.MeshRegions = ["internalMesh"]
    gas.Createcelltopointfiltereddata = 0  # cell values, as OpenFOAM stores them
    series = case / SERIES
    particles = simple.OpenDataFile(str(series), registrationName="particles") if series.is_file() else None
    return gas, particles


def shared_times(gas, particles):
    """The time values both readers have (the gas's alone without particles)."""
    gas_times = times(gas)
    if particles is None:
        return gas_times
    particle_times = set(times(particles))
    return [t for t in gas_times if t in particle_times]


def show_scene(gas, particles, view):
    """The gas wedge (mirrored about the axis) by alpha.particles or U and the slab of parcels by speed, seen from
    the side with z (the axis) to the right and r stretched so that the riser fills a wide window."""
    x_min, x_max, _, _, z_min, z_max = gas.GetDataInformation().GetBounds()
    radius = max(abs(x_min), abs(x_max))
    stretch = max(1.0, float(round((z_max - z_min) / (2 * radius) / ASPECT)))
    wedge = simple.Reflect(registrationName="gas, both sides of the axis", Input=gas, Plane="X", CopyInput=1)
    shown = [(simple.Show(wedge, view), "CELLS",
              "alpha.particles" if "alpha.particles" in gas.CellArrays else "U", "Cool to Warm")]
    if particles is not None:
        across = simple.Calculator(registrationName="y", Input=particles, ResultArrayName="y", Function="coordsY")
        slab = simple.Threshold(registrationName="particles, |y| < R/8", Input=across, Scalars=["POINTS", "y"],
                                LowerThreshold=-radius / 8, UpperThreshold=radius / 8, ThresholdMethod="Between")
        points = simple.Show(slab, view)
        points.SetRepresentationType("Points")
        points.RenderPointsAsSpheres = 1
        points.PointSize = 8  # pixels
        shown.append((points, "POINTS", "speed", "Viridis (matplotlib)"))
    for number, (display, association, field, preset) in enumerate(shown):
        display.Scale = [stretch, stretch, 1.0]
        simple.ColorBy(display, (association, field))
        lut = simple.GetColorTransferFunction(field)
        lut.ApplyPreset(preset, True)
        bar = simple.GetScalarBar(lut, view)
        bar.Title, bar.ComponentTitle = TITLES[field], ""
        bar.Orientation = "Horizontal"
        bar.WindowLocation = "Any Location"
        bar.Position = [0.1 + 0.45 * number, 0.05]
        bar.ScalarBarLength = 0.35
        display.SetScalarBarVisibility(view, True)
    note = simple.Text(registrationName="note", Text=f"r stretched x{stretch:g}; z to the right")
    simple.Show(note, view).WindowLocation = "Upper Right Corner"
    simple.Show(time_note(gas, particles), view).WindowLocation = "Upper Left Corner"
    simple.Render(view)  # the first render resets the camera: before it is set
    view.CameraPosition = [0.0, 1.0, 0.0]  # from the side: the wedge plane face on, z to the right, x up
    view.CameraFocalPoint = [0.0, 0.0, 0.0]
    view.CameraViewUp = [1.0, 0.0, 0.0]
    view.CameraParallelProjection = 1
    view.OrientationAxesVisibility = 1
    view.ResetCamera(False)
    width, height = view.ViewSize  # the riser's length across 90 % of the view's width
    view.CameraParallelScale = max(0.55 * (z_max - z_min) * height / width, 1.2 * radius * stretch)


def time_note(gas, particles):
    """The annotation of the time shown (source 'time', following the view's time): the gas time directory, and
    with particles the outer iteration and the particle time [s] of the snapshot there."""
    return simple.PythonAnnotation(registrationName="time", Input=particles if particles is not None else gas,
                                   ArrayAssociation="Field Data",
                                   Expression=PARTICLE_NOTE if particles is not None else GAS_NOTE)


def go_to(time):
    """Every view of the session to ``time`` (the animation plays the readers' time values)."""
    scene = simple.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = time


def info(gas, particles, time):
    """What the readers deliver at ``time``, as a dict for JSON: the time values of both and of both together,
    the gas's cell count and cell arrays there, the picture's time annotation, the particles' point count, point
    arrays, particle time [s] and outer iteration there (no particle keys without particles)."""
    gas.UpdatePipeline(time)
    note = time_note(gas, particles)
    note.UpdatePipeline(time)
    found = {"time": time, "gas_times": times(gas), "shared_times": shared_times(gas, particles),
             "cells": gas.GetDataInformation().GetNumberOfCells(), "cell_arrays": sorted(gas.CellData.keys()),
             "annotation": note.GetClientSideObject().GetOutput().GetRowData().GetAbstractArray(0).GetValue(0)}
    if particles is not None:
        particles.UpdatePipeline(time)
        field = particles.FieldData
        found |= {"particle_times": times(particles), "points": particles.GetDataInformation().GetNumberOfPoints(),
                  "point_arrays": sorted(particles.PointData.keys()),
                  **{name: field[name].GetRange()[0] for name in ("particle_time", "outer_iteration")
                     if name in field.keys()}}
    return found


def on_own_display(argv, size):
    """Run this script with ``argv`` under pvbatch on an X server of its own and return its exit status: Xvfb
    writes the free display number it took to ``-displayfd`` once it accepts connections (no race for a number,
    no client before the server is up, as ``xvfb-run -a`` has), ``-noreset`` keeps it from re-initialising when a
    client leaves, and it is stopped once that pvbatch has exited (stopped under a ParaView still connected,
    ParaView aborts)."""
    xvfb, pvbatch = shutil.which("Xvfb"), shutil.which("pvbatch")
    if xvfb is None or pvbatch is None:
        raise SystemExit("paraview_scene.py: --screenshot needs an X display: set DISPLAY, or install Xvfb and "
                         "pvbatch (apt-get install xvfb paraview)")
    read_end, write_end = os.pipe()
    screen = f"{max(size[0], 1280)}x{max(size[1], 1024)}x24"
    server = subprocess.Popen([xvfb, "-displayfd", str(write_end), "-screen", "0", screen, "-nolisten", "tcp",
                               "-noreset"], pass_fds=(write_end,), stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)  # not a pipe: one nobody reads stalls the server
    os.close(write_end)
    try:
        with os.fdopen(read_end, "rb") as ready:
            number = ready.readline().strip().decode()
        if not number:
            raise SystemExit(f"paraview_scene.py: Xvfb did not start (exit status {server.wait(timeout=10)})")
        return subprocess.run([pvbatch, str(SCRIPT), *argv], env={**os.environ, "DISPLAY": f":{number}"}).returncode
    finally:
        server.terminate()
        server.wait(timeout=30)


def main(argv):
    parser = argparse.ArgumentParser(prog="paraview_scene.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("--screenshot", metavar="PNG", help="save a picture and quit (pvbatch)")
    parser.add_argument("--info", action="store_true",
                        help="print what the readers deliver at the time shown, as one line of JSON, and quit "
                             "(no rendering: needs no display)")
    parser.add_argument("--time", type=float, help="the gas time to show (default: the latest shared one)")
    parser.add_argument("--size", type=int, nargs=2, default=[1600, 600], metavar=("W", "H"),
                        help="picture size in pixels")
    args = parser.parse_args(argv)
    if args.screenshot and not os.environ.get("DISPLAY") and not paraview.fromGUI:
        raise SystemExit(on_own_display(argv, args.size))
    gas, particles = open_case()
    shared = shared_times(gas, particles)
    time = args.time if args.time is not None else (shared[-1] if shared else 0.0)
    if args.info:
        print(json.dumps(info(gas, particles, time)))
        return
    gas.UpdatePipeline(time)
    view = simple.GetActiveViewOrCreate("RenderView")
    if args.screenshot:
        view.ViewSize = args.size
    show_scene(gas, particles, view)
    go_to(time)
    simple.Render(view)
    if args.screenshot:
        simple.SaveScreenshot(args.screenshot, view, ImageResolution=args.size)
    elif not paraview.fromGUI:
        simple.Interact(view)


if __name__ in ("__main__", "__vtkconsole__"):  # pvpython and pvbatch; the GUI's --script runs it as the latter
    main([] if paraview.fromGUI else sys.argv[1:])
