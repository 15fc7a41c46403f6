"""Makes the tiny TIFF variants in this folder with tifffile (run once; the files are committed
and their expected CRC-32s are hard-coded in tests/it/io_tiff.rs):

    python3 -m venv /tmp/v && /tmp/v/bin/pip install numpy tifffile imagecodecs
    /tmp/v/bin/python tests/tiff/make.py
"""
import os, zlib, json
import numpy as np, tifffile

here = os.path.dirname(os.path.abspath(__file__))
rng = np.random.default_rng(7)
Z, Y, X = 4, 19, 21


def ramp(dtype, shape=(Z, Y, X)):
    n = int(np.prod(shape))
    if np.dtype(dtype).kind == 'f':
        a = (np.arange(n) * 0.37 - 5.0).astype(dtype)
    else:
        info = np.iinfo(dtype)
        a = (np.arange(n) * 7919 % (int(info.max) - int(info.min) + 1) + int(info.min)).astype(dtype)
    a = a.reshape(shape)
    # Some smooth areas so the compressors have runs to find.
    a[..., : X // 3] = a[..., :1]
    return a


files = {}


def put(name, arr, **kw):
    if 'photometric' not in kw and not kw.get('imagej') and not kw.get('ome'):
        kw['photometric'] = 'minisblack'
    tifffile.imwrite(os.path.join(here, name), arr, **kw)
    files[name] = kw


put('u8_none.tif', ramp(np.uint8))
put('u16_none.tif', ramp(np.uint16))
put('f32_none.tif', ramp(np.float32))
put('i8_none.tif', ramp(np.int8))
put('i16_none.tif', ramp(np.int16))
put('i32_none.tif', ramp(np.int32))
put('u32_none.tif', ramp(np.uint32))
put('f64_none.tif', ramp(np.float64))
put('u8_lzw.tif', ramp(np.uint8), compression='lzw')
put('u16_lzw_pred.tif', ramp(np.uint16), compression='lzw', predictor=True)
put('u16_zip_pred_be.tif', ramp(np.uint16), compression='zlib', predictor=True, byteorder='>')
put('f32_zip_floatpred.tif', ramp(np.float32), compression='zlib', predictor=3)
put('f32_lzw_be.tif', ramp(np.float32), compression='lzw', byteorder='>')
put('u8_packbits.tif', ramp(np.uint8), compression='packbits')
put('u16_strips.tif', ramp(np.uint16), rowsperstrip=4)
put('u16_tiles_zip.tif', ramp(np.uint16, (Z, 40, 37)), tile=(16, 16), compression='zlib')
put('u8_tiles.tif', ramp(np.uint8, (Z, 40, 37)), tile=(16, 32))
put('u16_bigtiff.tif', ramp(np.uint16), bigtiff=True)
put('u8_bigtiff_lzw_be.tif', ramp(np.uint8), bigtiff=True, compression='lzw', byteorder='>')
put('rgb_chunky.tif', rng.integers(0, 255, (Y, X, 3), dtype=np.uint8), photometric='rgb')
put('rgb_planar_u16.tif', ramp(np.uint16, (3, Y, X)), photometric='rgb', planarconfig='separate')
# ImageJ hyperstack with time: TZCYX
put('imagej_tzc.tif', ramp(np.uint16, (2, 3, 2, Y, X)), imagej=True,
    resolution=(1 / 0.25, 1 / 0.25), metadata={'axes': 'TZCYX', 'spacing': 1.5, 'unit': 'um', 'min': 0.0, 'max': 3000.0})
# OME-TIFF with channels, slices and times; tifffile writes DimensionOrder XYZCT here.
put('ome_tczyx.ome.tif', ramp(np.uint8, (2, 3, 4, Y, X)), ome=True,
    metadata={'axes': 'TCZYX', 'PhysicalSizeX': 0.4, 'PhysicalSizeY': 0.4, 'PhysicalSizeZ': 2.0,
              'Channel': {'Name': ['dapi', 'gfp', 'rfp']}})
# Hand-written OME-XML: DimensionOrder XYCZT (C fastest), one bare TiffData (all planes in order).
czt = ramp(np.uint16, (2, 3, 2, Y, X))  # T, Z, C
xml = ('<?xml version="1.0" encoding="UTF-8"?><OME xmlns="http://www.openmicroscopy.org/Schemas/OME/2016-06">'
       '<Image ID="Image:0"><Pixels ID="Pixels:0" DimensionOrder="XYCZT" Type="uint16" SizeX="%d" SizeY="%d" '
       'SizeZ="3" SizeC="2" SizeT="2" PhysicalSizeX="0.1" PhysicalSizeY="0.2" PhysicalSizeZ="0.3" '
       'PhysicalSizeXUnit="nm"><Channel ID="Channel:0:0" Name="a"/><Channel ID="Channel:0:1" Name="b"/>'
       '<TiffData/></Pixels></Image></OME>') % (X, Y)
tifffile.imwrite(os.path.join(here, 'ome_xyczt.ome.tif'), czt.reshape(-1, Y, X), description=xml,
                 metadata=None, photometric='minisblack')
files['ome_xyczt.ome.tif'] = {}
# tifffile shaped with axes
put('shaped_czyx.tif', ramp(np.uint8, (2, Z, Y, X)), metadata={'axes': 'CZYX'})

out = {}
for name in sorted(files):
    with tifffile.TiffFile(os.path.join(here, name)) as t:
        s = t.series[0]
        a = s.asarray()
        axes = s.axes
    print(name, axes, a.shape, a.dtype)
    out[name] = (axes, a.shape, str(a.dtype))
json.dump(out, open('/tmp/io-work/tiff_variants.json', 'w'))

# ImageJ's layout for stacks over 4 GB: one IFD, `images=` planes back to back (made by hand).
import struct
planes = ramp(np.uint8, (5, Y, X))
desc = b'ImageJ=1.53t\nimages=5\nslices=5\nunit=micron\nspacing=0.7\nloop=false\n\0'
entries = [(256, 4, 1, X), (257, 4, 1, Y), (258, 3, 1, 8), (259, 3, 1, 1), (262, 3, 1, 1),
           (277, 3, 1, 1), (278, 4, 1, Y)]
n = len(entries) + 3
ifd_size = 2 + 12 * n + 4
data_off = 8 + ifd_size + len(desc)
entries += [(270, 2, len(desc), 8 + ifd_size), (273, 4, 1, data_off), (279, 4, 1, X * Y)]
entries.sort()
blob = b'II' + struct.pack('<HI', 42, 8) + struct.pack('<H', len(entries))
for tag, typ, cnt, val in entries:
    blob += struct.pack('<HHIHH', tag, typ, cnt, val, 0) if typ == 3 else struct.pack('<HHII', tag, typ, cnt, val)
blob += struct.pack('<I', 0) + desc + planes.tobytes()
open(os.path.join(here, 'imagej_contiguous.tif'), 'wb').write(blob)
with tifffile.TiffFile(os.path.join(here, 'imagej_contiguous.tif')) as t:
    print('imagej_contiguous.tif', t.series[0].axes, t.series[0].shape, len(t.pages))
