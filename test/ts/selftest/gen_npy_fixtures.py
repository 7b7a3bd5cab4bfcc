#!/usr/bin/env python3
"""Regenerates data/tsselftest/npy/*.npy, reference files written by NumPy itself.

Run with a Python that has NumPy (Debian: /usr/bin/python3 with python3-numpy):
    /usr/bin/python3 test/ts/selftest/gen_npy_fixtures.py
The values follow value(k) in test_npy.cpp, k being the C-order flat index.
"""
import os
import numpy as np

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "tsselftest", "npy")

DTYPES = ["|u1", "|i1", "<u2", "<i2", "<i4", "<i8", "<f2", "<f4", "<f8"]
SHAPES = {"1d": (5,), "2d": (3, 4), "4d": (2, 3, 4, 5)}


def values(dtype, count):
    k = np.arange(count, dtype=np.float64)
    if dtype[1] == "f":
        return k * 0.5 - 3.0                        # exact in every float width used here
    if dtype[1] == "u":
        return (k * 7) % 251                         # fits u1
    return (k * 7) % 251 - 125                       # fits i1


def name(dtype):
    return dtype[1:]


def main():
    os.makedirs(OUT, exist_ok=True)
    for dt in DTYPES:
        for tag, shape in SHAPES.items():
            a = values(dt, int(np.prod(shape))).reshape(shape).astype(dt)
            np.save(os.path.join(OUT, f"{name(dt)}_{tag}.npy"), a)
    # Edge cases and files our reader must reject.
    np.save(os.path.join(OUT, "i8_big.npy"), np.array([1, 2, 2**40], dtype="<i8"))
    np.save(os.path.join(OUT, "f4_bigendian.npy"), np.arange(4, dtype=">f4"))
    np.save(os.path.join(OUT, "f4_fortran.npy"), np.asfortranarray(np.arange(6, dtype="<f4").reshape(2, 3)))
    np.save(os.path.join(OUT, "f8_scalar.npy"), np.array(2.5, dtype="<f8"))
    np.save(os.path.join(OUT, "f4_empty.npy"), np.zeros((0, 3), dtype="<f4"))
    with open(os.path.join(OUT, "f4_v2.npy"), "wb") as f:
        np.lib.format.write_array(f, values("<f4", 6).reshape(2, 3).astype("<f4"), version=(2, 0))


if __name__ == "__main__":
    main()
