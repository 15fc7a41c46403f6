"""Makes the bad-input corpus in this folder (tiny files that must give a clear error, exit 1,
never a panic or a big allocation). Needs only the Python standard library; run once:

    python3 tests/bad/make.py
"""
import os, struct, zlib, gzip

here = os.path.dirname(os.path.abspath(__file__))


def w(name, data):
    with open(os.path.join(here, name), 'wb') as f:
        f.write(data)


def tiff(w_, h_, bits=8, comp=1, spp=1, fmt=1, data=b'', offset=None, count=None, extra=(), next_ifd=0, desc=None,
         rows=None, nstrips=1, le=True):
    """A classic TIFF with one IFD right after the header, then the data."""
    e = '<' if le else '>'
    entries = [(256, 4, 1, w_), (257, 4, 1, h_), (258, 3, 1, bits), (259, 3, 1, comp), (262, 3, 1, 1),
               (277, 3, 1, spp), (278, 4, 1, rows or h_), (339, 3, 1, fmt)] + list(extra)
    n = len(entries) + 2 + (1 if desc else 0)
    ifd_size = 2 + 12 * n + 4
    data_off = 8 + ifd_size + (len(desc) if desc else 0)
    entries.append((273, 4, 1, data_off if offset is None else offset))
    entries.append((279, 4, 1, len(data) if count is None else count))
    if desc:
        entries.append((270, 2, len(desc), 8 + ifd_size))
    entries.sort()
    out = (b'II' if le else b'MM') + struct.pack(e + 'HI', 42, 8)
    out += struct.pack(e + 'H', len(entries))
    for tag, typ, cnt, val in entries:
        if typ == 3 and cnt == 1:
            out += struct.pack(e + 'HHIHH', tag, typ, cnt, val, 0)
        else:
            out += struct.pack(e + 'HHII', tag, typ, cnt, val)
    out += struct.pack(e + 'I', next_ifd)
    if desc:
        out += desc
    return out + data


good = tiff(8, 4, data=bytes(range(32)))
w('tiff_wrong_magic.tif', b'XX' + good[2:])
w('tiff_wrong_version.tif', good[:2] + b'\x2b\x00' + good[4:])
w('tiff_truncated_header.tif', good[:5])
w('tiff_truncated_data.tif', good[:-10])
w('tiff_ifd_past_eof.tif', b'II*\x00' + struct.pack('<I', 10_000) + b'\0' * 8)
w('tiff_ifd_loop.tif', tiff(8, 4, data=bytes(32), next_ifd=8))
w('tiff_huge_dims.tif', tiff(1_000_000, 1_000_000, bits=16, data=bytes(64)))
w('tiff_lying_strip.tif', tiff(30_000, 30_000, data=bytes(64)))
w('tiff_lying_lzw.tif', tiff(30_000, 30_000, comp=5, data=b'\x80\x00\x00'))
w('tiff_zero_width.tif', tiff(0, 4, data=bytes(8)))
w('tiff_jpeg.tif', tiff(8, 4, comp=7, data=bytes(32)))
w('tiff_zstd.tif', tiff(8, 4, comp=50000, data=bytes(32)))
w('tiff_1bit.tif', tiff(8, 4, bits=1, data=bytes(4)))
w('tiff_12bit.tif', tiff(8, 4, bits=12, data=bytes(48)))
w('tiff_half_float.tif', tiff(8, 4, bits=16, fmt=3, data=bytes(64)))
w('tiff_lzw_garbage.tif', tiff(8, 4, comp=5, data=b'\xff' * 20))
w('tiff_deflate_garbage.tif', tiff(8, 4, comp=8, data=b'\x78\x9c' + b'\xff' * 20))
w('tiff_deflate_short.tif', tiff(64, 64, comp=8, data=zlib.compress(bytes(100))))
w('tiff_imagej_lies.tif', tiff(8, 4, data=bytes(32), desc=b'ImageJ=1.53\nimages=50\nchannels=5\nslices=10\n\0'))
w('tiff_ome_bad_xml.tif', tiff(8, 4, data=bytes(32), desc=b'<?xml version="1.0"?><OME><Image><Pixels SizeX="8"\0'))
w('tiff_ome_wrong_size.tif', tiff(8, 4, data=bytes(32), desc=b'<?xml version="1.0"?><OME><Image><Pixels DimensionOrder="XYZCT" SizeX="80" SizeY="4" SizeZ="1" SizeC="1" SizeT="1"/></Image></OME>\0'))
w('tiff_tag_count_huge.tif', tiff(8, 4, data=bytes(32), extra=[(258, 3, 0x7fffffff, 200)]))
w('tiff_empty.tif', b'')

hdr = b'NRRD0004\ntype: uint16\ndimension: 3\nsizes: 4 3 2\nendian: little\n'
raw = bytes(48)
w('nrrd_no_magic.nrrd', b'NRRX0004\n' + hdr[9:] + b'encoding: raw\n\n' + raw)
w('nrrd_truncated_raw.nrrd', hdr + b'encoding: raw\n\n' + raw[:20])
w('nrrd_huge_sizes.nrrd', hdr.replace(b'4 3 2', b'100000 100000 100000') + b'encoding: raw\n\n' + raw)
w('nrrd_huge_gzip.nrrd', hdr.replace(b'4 3 2', b'30000 30000 30') + b'encoding: gzip\n\n' + gzip.compress(raw))
w('nrrd_gzip_garbage.nrrd', hdr + b'encoding: gzip\n\n' + b'\x1f\x8b\x08\x00' + b'\xff' * 30)
w('nrrd_gzip_short.nrrd', hdr + b'encoding: gzip\n\n' + gzip.compress(raw[:10]))
w('nrrd_bzip2_garbage.nrrd', hdr + b'encoding: bzip2\n\n' + b'BZh91AY&SY' + b'\x00' * 30)
w('nrrd_hex.nrrd', hdr + b'encoding: hex\n\n' + b'00' * 48)
w('nrrd_block.nrrd', hdr.replace(b'uint16', b'block') + b'encoding: raw\n\n' + raw)
w('nrrd_bad_type.nrrd', hdr.replace(b'uint16', b'quaternion') + b'encoding: raw\n\n' + raw)
w('nrrd_byteskip_minus5.nrrd', hdr + b'byte skip: -5\nencoding: raw\n\n' + raw)
w('nrrd_dim5.nrrd', hdr.replace(b'dimension: 3\nsizes: 4 3 2', b'dimension: 5\nsizes: 1 1 4 3 2') + b'encoding: raw\n\n' + raw)
w('nrrd_sizes_mismatch.nrrd', hdr.replace(b'4 3 2', b'4 3') + b'encoding: raw\n\n' + raw)
w('nrrd_zero_size.nrrd', hdr.replace(b'4 3 2', b'4 0 2') + b'encoding: raw\n\n' + raw)
w('nrrd_bad_number.nrrd', hdr.replace(b'4 3 2', b'4 x 2') + b'encoding: raw\n\n' + raw)
w('nrrd_no_endian.nrrd', hdr.replace(b'endian: little\n', b'') + b'encoding: raw\n\n' + raw)
w('nrrd_ascii_short.nrrd', hdr + b'encoding: ascii\n\n1 2 3\n')
w('nrrd_ascii_word.nrrd', hdr + b'encoding: ascii\n\n' + b'1 2 three ' * 16)
w('nrrd_no_blank_line.nrrd', hdr + b'encoding: raw\n')
w('nrrd_missing_data_file.nhdr', hdr + b'encoding: raw\ndata file: does_not_exist.raw\n')
w('nrrd_lineskip_past_end.nrrd', hdr + b'line skip: 1000\nencoding: gzip\n\n' + gzip.compress(raw))
# A mask must be uint8, a label volume uint32: these are refused by read_mask / read_labels.
w('mask_uint16.msk', hdr + b'encoding: raw\n\n' + raw)
w('labels_uint8.lbl', hdr.replace(b'uint16', b'uint8').replace(b'endian: little\n', b'') + b'encoding: raw\n\n' + raw[:24])
