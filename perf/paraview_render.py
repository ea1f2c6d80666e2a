"""@file paraview_render.py
Renders one time of a jetsph XDMF series (DIR/series.xmf written by io::SnapshotWriter) to a PNG,
offscreen, with ParaView's pvbatch: particles as points coloured by |v| (or any written field).

    tools/render_snapshot.sh OUT/series.xmf frame.png            # last snapshot, coloured by |v|
    tools/render_snapshot.sh OUT/series.xmf frame.png 0 --color rho
    # which is:  xvfb-run -a pvbatch perf/paraview_render.py SERIES PNG [TIME_INDEX] [options]

Needs Debian's paraview + python3-paraview (+ xvfb for a display-less machine). TIME_INDEX counts
the snapshots from 0; negative counts from the end (default -1, the last one).
"""
import argparse
import os
import sys

from paraview import simple as pv


# Camera direction (from the focal point towards the camera) and view-up vector.
CAMERAS = {"side": ([0, -1, 0], [0, 0, 1]), "top": ([0, 0, 1], [0, 1, 0]),
           "iso": ([1, -1, 1], [0, 0, 1])}


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("series", help="series.xmf written by jetsph")
    ap.add_argument("png", help="output image")
    ap.add_argument("time_index", nargs="?", type=int, default=-1,
                    help="snapshot index, negative from the end (default: last)")
    ap.add_argument("--color", default="v",
                    help="field to colour by (Vec3 fields by magnitude; default v)")
    ap.add_argument("--size", type=int, nargs=2, default=[1280, 960], metavar=("W", "H"))
    ap.add_argument("--point-size", type=float, default=3.0)
    ap.add_argument("--view", choices=sorted(CAMERAS), default="side",
                    help="side: along +y with z (gravity) up; top: down -z; iso (default side)")
    return ap.parse_args()


def open_series(path):
    """Xdmf3ReaderS reads XDMF 3 (in parallel); the legacy XDMFReader (XDMF 2) is the fallback."""
    for make, prop in (("Xdmf3ReaderS", "FileName"), ("Xdmf3ReaderT", "FileName"),
                       ("XDMFReader", "FileNames")):
        if hasattr(pv, make):
            try:
                reader = getattr(pv, make)(**{prop: [path]})
                reader.UpdatePipelineInformation()
                return reader
            except Exception as err:  # noqa: BLE001 -- try the next reader, report if none works
                print(f"paraview_render: {make} failed on {path}: {err}", file=sys.stderr)
    sys.exit(f"paraview_render: no XDMF reader could open {path}")


def main():
    args = parse_args()
    if not os.path.isfile(args.series):
        sys.exit(f"paraview_render: {args.series}: no such file")
    reader = open_series(args.series)
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    if not -len(times) <= args.time_index < len(times):
        sys.exit(f"paraview_render: time index {args.time_index} outside 0..{len(times) - 1}")
    t = times[args.time_index]
    reader.UpdatePipeline(t)

    view = pv.CreateView("RenderView")
    view.ViewSize = args.size
    view.ViewTime = t
    view.OrientationAxesVisibility = 1
    view.Background = [1.0, 1.0, 1.0]
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0

    display = pv.Show(reader, view)
    display.SetRepresentationType("Points")
    display.PointSize = args.point_size
    n_points = reader.GetDataInformation().GetNumberOfPoints()
    arrays = reader.PointData.keys()
    if n_points > 0:  # an empty snapshot renders as an empty frame with its time label
        if args.color not in arrays:
            sys.exit(f"paraview_render: no field '{args.color}' in {args.series} "
                     f"(have: {', '.join(arrays)})")
        n_comp = reader.PointData[args.color].GetNumberOfComponents()
        pv.ColorBy(display, ("POINTS", args.color, "Magnitude" if n_comp > 1 else ""))
        display.RescaleTransferFunctionToDataRange(True, False)
        display.SetScalarBarVisibility(view, True)
        bar = pv.GetScalarBar(pv.GetColorTransferFunction(args.color), view)
        bar.Title = args.color
        bar.ComponentTitle = "magnitude" if n_comp > 1 else ""
        bar.TitleColor = [0.0, 0.0, 0.0]
        bar.LabelColor = [0.0, 0.0, 0.0]

    label = pv.Text(Text=f"t = {t:.6g} s   ({os.path.basename(args.series)}, snapshot "
                         f"{args.time_index % len(times)} of {len(times)})")
    text = pv.Show(label, view)
    text.Color = [0.0, 0.0, 0.0]
    text.WindowLocation = "Upper Left Corner"

    direction, up = CAMERAS[args.view]
    view.CameraFocalPoint = [0.0, 0.0, 0.0]
    view.CameraPosition = direction
    view.CameraViewUp = up
    view.CameraParallelProjection = 1  # particle layers stay straight
    view.ResetCamera()
    pv.Render(view)
    pv.SaveScreenshot(args.png, view, ImageResolution=args.size)
    print(f"paraview_render: wrote {args.png} (t = {t:.6g} s, "
          f"{n_points} points)")


if __name__ == "__main__":
    main()
