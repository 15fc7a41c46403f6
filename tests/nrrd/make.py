"""Makes the tiny NRRD variants in this folder with pynrrd (run once; files committed, expected
CRC-32s hard-coded in tests/it/io_nrrd.rs):

    /tmp/v/bin/pip install numpy pynrrd && /tmp/v/bin/python tests/nrrd/make.py
"""
import os
import numpy as np, nrrd

here = os.path.dirname(os.path.abspath(__file__))
X, Y, Z = 7, 6, 5


def ramp(dtype, shape=(X, Y, Z)):
    n = int(np.prod(shape))
    if np.dtype(dtype).kind == 'f':
        a = np.arange(n) * 0.37 - 5.0
    else:
        info = np.iinfo(dtype)
        a = np.arange(n) * 7919 % min(int(info.max) - int(info.min) + 1, 2**40) + int(info.min)
    return a.astype(dtype).reshape(shape, order='F')


for dt in ['int8', 'uint8', 'int16', 'uint16', 'int32', 'uint32', 'int64', 'uint64', 'float32', 'float64']:
    nrrd.write(os.path.join(here, f'{dt}_raw.nrrd'), ramp(dt), {'encoding': 'raw', 'spacings': [0.5, 0.25, 2.0]})
nrrd.write(os.path.join(here, 'uint16_be_gzip.nrrd'), ramp('uint16'), {'encoding': 'gzip', 'endian': 'big'})
nrrd.write(os.path.join(here, 'float32_be_raw.nrrd'), ramp('float32'), {'encoding': 'raw', 'endian': 'big'})
nrrd.write(os.path.join(here, 'int16_bzip2.nrrd'), ramp('int16'), {'encoding': 'bzip2'})
nrrd.write(os.path.join(here, 'uint8_ascii.nrrd'), ramp('uint8'), {'encoding': 'ascii'})
nrrd.write(os.path.join(here, 'uint16_detached.nhdr'), ramp('uint16'), {'encoding': 'gzip'}, detached_header=True)
nrrd.write(os.path.join(here, 'dirs.nrrd'), ramp('uint8'),
           {'space': 'left-posterior-superior',
            'space directions': np.array([[0.3, 0, 0], [0, 0.4, 0], [0, 0, 1.2]]), 'space units': ['mm', 'mm', 'mm']})
# 4-D: channels first (kinds vector) and channels last (kinds list via 4th axis).
nrrd.write(os.path.join(here, 'chan_first.nrrd'), ramp('uint16', (3, X, Y, Z)),
           {'kinds': ['vector', 'domain', 'domain', 'domain'], 'encoding': 'gzip'})
nrrd.write(os.path.join(here, 'chan_last.nrrd'), ramp('uint8', (X, Y, Z, 2)),
           {'kinds': ['domain', 'domain', 'domain', 'list'], 'encoding': 'raw'})
