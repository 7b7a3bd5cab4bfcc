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
CORPUS = os.path.join(REPO, "test", "fuzz", "corpus")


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


def ac3d_seeds():    # tstdepth_synth's street world: a TORCS-like .acc (normals, strip, 2 textures) and a plain .ac
    write("ac3d_model", "torcs_strip.acc",
          b'AC3Db\nMATERIAL "" rgb 0.4 0.4 0.4 amb 0.8 0.8 0.8 emis 0 0 0 spec 0.5 0.5 0.5 shi 50 trans 0\n'
          b'OBJECT world\nkids 2\nOBJECT group\nname "TKMN0_g"\nkids 1\nOBJECT poly\nname "TKMN0"\n'
          b'texture "road.rgb" base\ntexture empty_texture_no_mapping skids\nnumvert 4\n'
          b'0 1.6 0 0 1 0\n0 1.6 10 0 1 0\n5 1.6 0 0 1 0\n5 1.6 10 0 1 0\nnumsurf 1\nSURF 0x34\nmat 0\n'
          b'refs 4\n0 0 1 0 1\n1 0 0 0 0\n2 1 1 1 1\n3 1 0 1 0\nkids 0\n')
    write("ac3d_model", "loc_rot_polygon.ac",
          b'AC3Db\nMATERIAL "red" rgb 1 0 0 amb 0.2 0.2 0.2 emis 0 0 0 spec 0 0 0 shi 10 trans 0\n'
          b'OBJECT world\nkids 1\nOBJECT poly\nname "box"\ndata 3\nabc\ntexrep 2 2\ntexoff 0.5 0\n'
          b'rot 0 -1 0 1 0 0 0 0 1\nloc 1 2 3\ncrease 30\nnumvert 3\n0 0 0\n1 0 0\n0 1 0\nnumsurf 2\n'
          b'SURF 0x20\nmat 0\nrefs 3\n0 0 0\n1 1 0\n2 0 1\nSURF 0x02\nmat 0\nrefs 2\n0 0 0\n1 1 0\nkids 0\n')


def sgi_seeds():     # 8-bit SGI images, verbatim RGB and run-length grey + alpha
    def header(storage, xs, ys, zs):
        h = bytearray(512)
        h[0:4] = bytes([0x01, 0xda, storage, 1])
        h[4:12] = (3).to_bytes(2, "big") + xs.to_bytes(2, "big") + ys.to_bytes(2, "big") + zs.to_bytes(2, "big")
        return bytes(h)
    write("sgi_image", "verbatim_rgb_3x2.rgb", header(0, 3, 2, 3) + bytes(range(18)))
    rows = [bytes([0x03, 7, 0x00]), bytes([0x83, 0, 128, 255, 0x00])]   # grey run, alpha literal
    offset = 512 + 16
    table = offset.to_bytes(4, "big") + (offset + 3).to_bytes(4, "big") + (3).to_bytes(4, "big") + (5).to_bytes(4, "big")
    write("sgi_image", "rle_grey_alpha_3x1.rgba", header(1, 3, 1, 2) + table + b"".join(rows))


if __name__ == "__main__":
    npy_seeds()
    kitti_seeds()
    list_seeds()
    pgm_seeds()
    nyu_mat_seeds()
    ac3d_seeds()
    sgi_seeds()
    print("wrote the file-reader seeds under", CORPUS)
