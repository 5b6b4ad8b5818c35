#!/usr/bin/env python3
"""EXR interoperability check, run by `cargo xtask test` after the test suite.

Reads an EXR written by `strata render` with the reference OpenEXR library (PyPI package `OpenEXR`,
3.x API: `OpenEXR.File(path, separate_channels=True)`, `.header()`, `.channels()` -> numpy arrays)
and holds it against the PNG preview written beside it:

  * channels R, G, B exist and are FLOAT (32-bit);
  * the data window is WIDTH x HEIGHT;
  * every R, G, B value is finite and >= 0, and their mean is > 0;
  * the PNG (decoded here with the standard library only: zlib + struct; 8-bit RGB or RGBA,
    non-interlaced) is the sRGB encoding of the clamped linear values: wherever a linear value
    lies in (0.01, 0.9), round(255 * srgb(value)) must equal the PNG byte within +-1.

Prints one summary line and exits 0 on success; prints the reasons and exits 1 on failure.

Usage: exr_check.py --exr FILE.exr --png FILE.png --width W --height H
"""

import argparse
import struct
import sys
import zlib

# Linear values compared against the PNG: away from black (where 8 bits are coarse relative to the
# value) and away from the clamp at 1.0.
COMPARE_LO, COMPARE_HI = 0.01, 0.9
TOLERANCE = 1  # PNG bytes

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class CheckError(Exception):
    pass


# --- PNG decoding (standard library only) -------------------------------------------------------

def _paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    if pa <= pb and pa <= pc:
        return a
    if pb <= pc:
        return b
    return c


def decode_png(path):
    """Returns (width, height, channels, rows) with rows a list of bytearrays (channels bytes per pixel)."""
    with open(path, "rb") as f:
        data = f.read()
    if not data.startswith(PNG_SIGNATURE):
        raise CheckError(f"{path}: not a PNG file (bad signature)")
    pos = len(PNG_SIGNATURE)
    ihdr = None
    idat = []
    while pos + 8 <= len(data):
        (length, ctype) = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        (crc,) = struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])
        if zlib.crc32(ctype + body) & 0xFFFFFFFF != crc:
            raise CheckError(f"{path}: CRC mismatch in chunk {ctype!r}")
        pos += 12 + length
        if ctype == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif ctype == b"IDAT":
            idat.append(body)
        elif ctype == b"IEND":
            break
    if ihdr is None:
        raise CheckError(f"{path}: no IHDR chunk")
    width, height, depth, color_type, compression, filter_method, interlace = ihdr
    channels = {2: 3, 6: 4}.get(color_type)
    if depth != 8 or channels is None:
        raise CheckError(f"{path}: expected 8-bit RGB or RGBA, got bit depth {depth}, color type {color_type}")
    if compression != 0 or filter_method != 0:
        raise CheckError(f"{path}: unknown compression/filter method {compression}/{filter_method}")
    if interlace != 0:
        raise CheckError(f"{path}: interlaced PNGs are not supported by this check")

    raw = zlib.decompress(b"".join(idat))
    stride = width * channels
    if len(raw) != height * (stride + 1):
        raise CheckError(f"{path}: image data has {len(raw)} bytes, expected {height * (stride + 1)}")
    rows = []
    prev = bytearray(stride)
    bpp = channels
    for y in range(height):
        start = y * (stride + 1)
        ftype = raw[start]
        line = bytearray(raw[start + 1:start + 1 + stride])
        if ftype == 0:
            pass
        elif ftype == 1:  # Sub
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 0xFF
        elif ftype == 2:  # Up
            for i in range(stride):
                line[i] = (line[i] + prev[i]) & 0xFF
        elif ftype == 3:  # Average
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 0xFF
        elif ftype == 4:  # Paeth
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                upleft = prev[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + _paeth(left, prev[i], upleft)) & 0xFF
        else:
            raise CheckError(f"{path}: unknown filter type {ftype} on row {y}")
        rows.append(line)
        prev = line
    return width, height, channels, rows


# --- sRGB ----------------------------------------------------------------------------------------

def srgb_encode(linear):
    """IEC 61966-2-1 transfer function, for linear values in [0, 1]."""
    if linear <= 0.0031308:
        return 12.92 * linear
    return 1.055 * linear ** (1.0 / 2.4) - 0.055


# --- the check -----------------------------------------------------------------------------------

def check(exr_path, png_path, width, height):
    try:
        import numpy as np
        import OpenEXR
    except ImportError as e:
        raise CheckError(f"cannot import the OpenEXR Python bindings or numpy: {e}")

    try:
        exr = OpenEXR.File(exr_path, separate_channels=True)
    except Exception as e:  # the bindings raise RuntimeError/OSError depending on version
        raise CheckError(f"OpenEXR could not read {exr_path}: {e}")

    header = exr.header()
    channels = exr.channels()
    names = sorted(channels)
    for name in ("R", "G", "B"):
        if name not in channels:
            raise CheckError(f"{exr_path}: no channel {name!r} (channels: {', '.join(names) or 'none'})")
        ptype = channels[name].type()
        if ptype != OpenEXR.FLOAT:
            raise CheckError(f"{exr_path}: channel {name} is {ptype}, expected FLOAT (32-bit)")

    (xmin, ymin), (xmax, ymax) = (tuple(int(v) for v in corner) for corner in header["dataWindow"])
    dw, dh = xmax - xmin + 1, ymax - ymin + 1
    if (dw, dh) != (width, height):
        raise CheckError(f"{exr_path}: data window is {dw}x{dh}, expected {width}x{height}")

    rgb = np.stack([np.asarray(channels[n].pixels, dtype=np.float32) for n in ("R", "G", "B")], axis=-1)
    if rgb.shape != (height, width, 3):
        raise CheckError(f"{exr_path}: pixel arrays have shape {rgb.shape[:2]}, expected ({height}, {width})")
    if not np.all(np.isfinite(rgb)):
        bad = int(np.count_nonzero(~np.isfinite(rgb)))
        raise CheckError(f"{exr_path}: {bad} R/G/B values are NaN or infinite")
    if np.any(rgb < 0):
        bad = int(np.count_nonzero(rgb < 0))
        raise CheckError(f"{exr_path}: {bad} R/G/B values are negative (min {float(rgb.min()):.6g})")
    mean = float(rgb.mean())
    if not mean > 0:
        raise CheckError(f"{exr_path}: the image is black (mean of R, G, B is {mean})")

    pw, ph, pch, rows = decode_png(png_path)
    if (pw, ph) != (width, height):
        raise CheckError(f"{png_path}: PNG is {pw}x{ph}, expected {width}x{height}")

    compared = 0
    worst = 0
    mismatches = []
    for y in range(height):
        row = rows[y]
        for x in range(width):
            for c in range(3):
                v = float(rgb[y, x, c])
                if not (COMPARE_LO < v < COMPARE_HI):
                    continue
                expected = int(round(255.0 * srgb_encode(v)))
                got = row[x * pch + c]
                diff = abs(got - expected)
                compared += 1
                worst = max(worst, diff)
                if diff > TOLERANCE:
                    mismatches.append((x, y, "RGB"[c], v, expected, got))
    if compared == 0:
        raise CheckError(f"no linear value lies in ({COMPARE_LO}, {COMPARE_HI}): nothing to compare against the PNG")
    if mismatches:
        lines = [f"{png_path}: {len(mismatches)} of {compared} values differ from the sRGB-encoded EXR by more "
                 f"than {TOLERANCE} (max {worst}); first ones (x, y, channel, linear, expected byte, PNG byte):"]
        lines += [f"  {x} {y} {c} {v:.6f} {e} {g}" for (x, y, c, v, e, g) in mismatches[:10]]
        raise CheckError("\n".join(lines))

    extra = [n for n in names if n not in ("R", "G", "B")]
    extra_note = f" (+{', '.join(extra)})" if extra else ""
    return (f"EXR check passed: OpenEXR {OpenEXR.__version__} read {width}x{height} R,G,B FLOAT{extra_note}, "
            f"all finite and >= 0, mean {mean:.4g}; PNG matches sRGB(EXR) within +-{TOLERANCE} "
            f"on {compared} values in ({COMPARE_LO}, {COMPARE_HI}) (max diff {worst})")


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--exr", required=True)
    parser.add_argument("--png", required=True)
    parser.add_argument("--width", type=int, required=True)
    parser.add_argument("--height", type=int, required=True)
    args = parser.parse_args(argv)
    try:
        print(check(args.exr, args.png, args.width, args.height), flush=True)
    except CheckError as e:
        print(f"EXR check FAILED: {e}", file=sys.stderr, flush=True)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
