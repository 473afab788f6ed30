"""Renders docs/figures/paraview-strain.png from a `gelcrawl run --vtk DIR` series with VTK
itself (pyvista, off-screen): the gel at one sample coloured by strain, inside the lower half of
the ratchet wall. Not part of CI (pyvista and the vtk wheel are large); the picture is committed.

    gelcrawl run --quiet --vtk /tmp/crawl-vtk
    python scripts/render-paraview.py /tmp/crawl-vtk docs/figures/paraview-strain.png [TIME_S]
"""

import sys

import pyvista as pv


def main():
    series, out = sys.argv[1], sys.argv[2]
    t = float(sys.argv[3]) if len(sys.argv) > 3 else 120.0
    reader = pv.get_reader(f"{series}/run.pvd")
    times = reader.time_values
    k = min(range(len(times)), key=lambda i: abs(times[i] - t))
    reader.set_active_time_value(times[k])
    blocks = reader.read()
    gel, wall = blocks[0], blocks[1]
    # the wall around the gel, its lower half (z < 0), so the gel shows
    x0, x1 = gel.bounds[0], gel.bounds[1]
    wall = wall.clip_box([x0 - 6e-3, x1 + 6e-3, -1, 1, -1, 1], invert=False)
    wall = wall.clip(normal="z", origin=(0, 0, 0), invert=True)
    pv.OFF_SCREEN = True
    p = pv.Plotter(off_screen=True, window_size=(1400, 560))
    p.set_background("white")
    p.add_mesh(wall, color="#9aa4ad", opacity=0.55, smooth_shading=True)
    p.add_mesh(
        gel,
        scalars="strain",
        preference="cell",
        cmap="coolwarm",
        clim=(-0.25, 0.25),
        scalar_bar_args={"title": "strain", "color": "black", "vertical": True},
        smooth_shading=False,
    )
    p.add_text(f"gelcrawl run --vtk: t = {times[k] / 60:.1f} min", color="black", font_size=11)
    p.camera_position = "xz"
    p.camera.azimuth = 0
    p.camera.elevation = 25
    p.reset_camera()
    p.camera.zoom(1.6)
    p.screenshot(out)
    print(f"wrote {out} (t = {times[k]} s)")


if __name__ == "__main__":
    main()
