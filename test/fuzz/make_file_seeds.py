#!/usr/bin/python3
# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Writes the seed corpora of the file-reader fuzz targets from the committed test data: each
seed is one valid file of its reader (test/fuzz/check_seeds.sh checks that the reader accepts it),
prefixed by the selector byte where the target has one (see each fuzz_<target>.cpp).

  /usr/bin/python3 test/fuzz/make_file_seeds.py
"""
import os

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORPUS = os.path.join(REPO, "fuzz", "corpus")


def read(rel):
    with open(os.path.join(REPO, rel), "rb") as f:
        return f.read()


def write(target, name, data):
    os.makedirs(os.path.join(CORPUS, target), exist_ok=True)
    with open(os.path.join(CORPUS, target, name), "wb") as f:
        f.write(data)


def npy_seeds():
    out = os.path.join(CORPUS, "npy_file")
    os.makedirs(out, exist_ok=True)
    np.save(os.path.join(out, "depth_f4.npy"), np.linspace(0.5, 9, 48, dtype=np.float32).reshape(6, 8))
    np.save(os.path.join(out, "depth_u2.npy"), np.full((3, 4), 1234, dtype=np.uint16))
    np.save(os.path.join(out, "rgb_u1.npy"), (np.arange(6 * 8 * 3) % 256).astype(np.uint8).reshape(6, 8, 3))
    np.save(os.path.join(out, "rgb_f8.npy"), np.linspace(0, 1, 6 * 4 * 3).reshape(6, 4, 3))
    np.save(os.path.join(out, "tensor_1x1.npy"), np.ones((1, 1, 4, 5), dtype=np.float32))


def kitti_seeds():   # selector: 0 object calibration, 1 raw calibration folder, 2 Velodyne scan
    raw = "test/data/eval/kitti_raw/2011_09_26/"
    write("kitti_files", "object_calib", b"\x00" + read("test/data/eval/kitti_object/calib/000000.txt"))
    write("kitti_files", "raw_calib", b"\x01" + read(raw + "calib_cam_to_cam.txt") + read(raw + "calib_velo_to_cam.txt"))
    write("kitti_files", "velodyne_scan", b"\x02" + read("test/data/eval/kitti_object/velodyne/000000.bin")[:16 * 40])


def list_seeds():    # selector: the DepthEncoding; files as fuzz_dataset_list.cpp lays them out
    write("dataset_list", "png_auto", b"\x00# image depth\nrgb.png depth.png\n")
    write("dataset_list", "npy_metres_none", b"\x07rgb.png depth.npy 518.8579\nrgb.png None\n\nrgb.png depth.npy\n")
    write("dataset_list", "kitti_scan", b"\x02rgb.png velodyne/000000.bin\nrgb.png depth.png\n")


def pgm_seeds():     # NYU's raw Kinect frame layout: P5, 16-bit little-endian disparities
    v = np.array([[500, 700, 1000, 2047], [600, 800, 1091, 1093], [0, 1, 2, 3]], dtype="<u2")
    write("nyu_raw_pgm", "kinect_4x3.pgm", b"P5\n# NYU raw\n4 3\n65535\n" + v.tobytes())


def nyu_mat_seeds():   # fuzz_nyu_mat's encoding: flags, then per dataset rank-2, extents-1, type, data
    images = bytes([4 - 2, 2 - 1, 3 - 1, 4 - 1, 3 - 1, 0]) + bytes(range(2 * 3 * 4 * 3))   # 2 x 3 x W4 x H3 uint8
    depths = bytes([3 - 2, 2 - 1, 4 - 1, 3 - 1, 2]) + np.linspace(0.5, 9, 2 * 4 * 3, dtype="<f4").tobytes()
    write("nyu_mat", "two_frames", bytes([3]) + images + depths)
    write("nyu_mat", "split_second_frame", bytes([7]) + images + depths + bytes([2]) + b"2 ")


if __name__ == "__main__":
    npy_seeds()
    kitti_seeds()
    list_seeds()
    pgm_seeds()
    nyu_mat_seeds()
    print("wrote the file-reader seeds under", CORPUS)
