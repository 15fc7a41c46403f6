"""Peer tools timed on inputs written by `fluorender bench` (same bytes), one JSON object on stdout.

    python peers.py vtk-render MANIFEST.json SIZE
    python peers.py clesperanto RAW NX NY NZ DTYPE
    python peers.py skimage-label RAW NX NY NZ
    python peers.py skimage-threshold RAW NX NY NZ DTYPE

A tool that cannot be imported is reported as {"missing": "..."}; nothing is ever reported as 0.
"""
import json
import sys
import time


def best(f, reps=3):
    f()  # warm-up (JIT, uploads)
    times = []
    for _ in range(reps):
        t = time.perf_counter()
        f()
        times.append((time.perf_counter() - t) * 1e3)
    return min(times)


def load(raw, nx, ny, nz, dtype="u8"):
    import numpy as np
    dt = {"u8": np.uint8, "u16": np.uint16}[dtype]
    return np.fromfile(raw, dtype=dt).reshape(int(nz), int(ny), int(nx))


def vtk_render(manifest, size):
    try:
        import numpy as np
        import vtk
        from vtk.util import numpy_support
    except Exception as e:  # noqa: BLE001
        return {"missing": f"vtk: {e}"}
    m = json.load(open(manifest))
    size = int(size)
    ren = vtk.vtkRenderer()
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.AddRenderer(ren)
    win.SetSize(size, size)
    for ch in m["channels"]:
        sx, sy, sz = ch["size"]
        a = np.fromfile(ch["raw"], dtype=np.uint8).reshape(sz, sy, sx)
        img = vtk.vtkImageData()
        img.SetDimensions(sx, sy, sz)
        img.SetOrigin(*ch["offset"])
        img.GetPointData().SetScalars(numpy_support.numpy_to_vtk(a.ravel(), deep=True, array_type=vtk.VTK_UNSIGNED_CHAR))
        mapper = vtk.vtkSmartVolumeMapper()
        mapper.SetInputData(img)
        prop = vtk.vtkVolumeProperty()
        col = vtk.vtkColorTransferFunction()
        r, g, b = ch["color"]
        col.AddRGBPoint(0, 0, 0, 0)
        col.AddRGBPoint(255, r, g, b)
        op = vtk.vtkPiecewiseFunction()
        op.AddPoint(0, 0)
        op.AddPoint(255, 0.7)
        prop.SetColor(col)
        prop.SetScalarOpacity(op)
        vol = vtk.vtkVolume()
        vol.SetMapper(mapper)
        vol.SetProperty(prop)
        ren.AddVolume(vol)
    ren.ResetCamera()
    ms = best(win.Render)
    return {"tool": "vtk", "version": vtk.vtkVersion.GetVTKVersion(), "window": win.GetClassName(),
            "channels": len(m["channels"]), "size": size, "ms": ms}


def clesperanto(raw, nx, ny, nz, dtype):
    try:
        import numpy as np
        import pyclesperanto_prototype as cle
    except Exception as e:  # noqa: BLE001
        return {"missing": f"pyclesperanto-prototype: {e}"}
    a = load(raw, nx, ny, nz, dtype).astype(np.float32)
    g = cle.push(a)
    out = {}
    ops = {
        "box": lambda: cle.mean_box(g, radius_x=1, radius_y=1, radius_z=1),
        "gauss": lambda: cle.gaussian_blur(g, sigma_x=1.0, sigma_y=1.0, sigma_z=1.0),
        "median": lambda: cle.median_box(g, radius_x=1, radius_y=1, radius_z=1),
        "min": lambda: cle.minimum_box(g, radius_x=1, radius_y=1, radius_z=1),
        "max": lambda: cle.maximum_box(g, radius_x=1, radius_y=1, radius_z=1),
        "sobel": lambda: cle.sobel(g),
        "laplacian": lambda: cle.laplace_box(g),
    }
    for name, f in ops.items():
        try:
            out[name] = best(lambda: cle.pull(f()), reps=2)
        except Exception as e:  # noqa: BLE001
            out[name] = {"error": str(e)}
    return {"tool": "pyclesperanto-prototype", "version": cle.__version__,
            "device": str(cle.get_device().name), "ms": out}


def skimage_label(raw, nx, ny, nz):
    try:
        import skimage
        from skimage.measure import label
    except Exception as e:  # noqa: BLE001
        return {"missing": f"scikit-image: {e}"}
    a = load(raw, nx, ny, nz) > 0
    res = {}
    ms = best(lambda: res.__setitem__("l", label(a, connectivity=3)), reps=2)
    return {"tool": "scikit-image", "version": skimage.__version__, "ms": ms, "count": int(res["l"].max())}


def skimage_threshold(raw, nx, ny, nz, dtype):
    try:
        import numpy as np
        import skimage
        from skimage.filters import threshold_mean, threshold_otsu
    except Exception as e:  # noqa: BLE001
        return {"missing": f"scikit-image: {e}"}
    a = load(raw, nx, ny, nz, dtype)
    full = float(np.iinfo(a.dtype).max)
    vals = {}
    ms_otsu = best(lambda: vals.__setitem__("otsu", float(threshold_otsu(a)) / full))
    ms_mean = best(lambda: vals.__setitem__("mean", float(threshold_mean(a)) / full))
    return {"tool": "scikit-image", "version": skimage.__version__, "otsu": vals["otsu"], "mean": vals["mean"],
            "otsu_ms": ms_otsu, "mean_ms": ms_mean}


if __name__ == "__main__":
    cmd, args = sys.argv[1], sys.argv[2:]
    f = {"vtk-render": vtk_render, "clesperanto": clesperanto, "skimage-label": skimage_label,
         "skimage-threshold": skimage_threshold}[cmd]
    try:
        print(json.dumps(f(*args)))
    except Exception as e:  # noqa: BLE001
        print(json.dumps({"error": f"{type(e).__name__}: {e}"}))
