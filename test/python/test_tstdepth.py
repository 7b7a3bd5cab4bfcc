# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""The Python module tstdepth, specified against independent references: the C++ command-line
tool, numpy and cv2, and values computed by hand.

Run by ctest (python_bindings), which sets PYTHONPATH to build/python and TSTDEPTH_BUILD_DIR, or
by hand: PYTHONPATH=build/python /usr/bin/python3 -m pytest -q test/python
"""
import gc
import math
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

import tstdepth

REPO = Path(__file__).resolve().parents[2]
MODEL = str(REPO / "models" / "tst.onnx")
DEMO = str(REPO / "samples" / "data" / "nyu_119.png")
BUILD = Path(os.environ.get("TSTDEPTH_BUILD_DIR", REPO / "build"))
SIZE = (320, 240)  # network input (width, height): small, to keep the suite short


@pytest.fixture(scope="module")
def estimator():
    return tstdepth.DepthEstimator(MODEL, tstdepth.Params(input_size=SIZE))


@pytest.fixture(scope="module")
def image():
    img = cv2.imread(DEMO)
    assert img is not None, DEMO
    return img


@pytest.fixture(scope="module")
def depth(estimator, image):
    return estimator.estimate(image)


def assert_valid_depth(d, shape):
    assert d.dtype == np.float32
    assert d.shape == shape
    assert np.isfinite(d).all()
    assert (d > 0).all()


# ---- DepthEstimator ------------------------------------------------------------------------------

def test_estimate_equals_what_the_cli_writes(depth, tmp_path):
    cli = BUILD / "bin" / "tstdepth_estimate"
    if not cli.exists():
        pytest.skip(f"{cli} is not built")
    out = tmp_path / "depth.png"
    subprocess.run([str(cli), f"--model={MODEL}", f"--input={DEMO}", f"--output={out}", "--size=240x320"],
                   check=True, capture_output=True, timeout=120)
    mm = cv2.imread(str(out), cv2.IMREAD_UNCHANGED)
    assert mm.dtype == np.uint16 and mm.shape == depth.shape
    # The CLI rounds metres * 1000 to integers: 1 mm plus the rounding.
    assert np.abs(depth - mm / 1000.0).max() <= 1.5e-3


def test_params_defaults_are_the_cpp_defaults():
    p = tstdepth.Params()
    assert tstdepth.DepthEstimator.Params is tstdepth.Params
    assert p.input_size == (0, 0)
    assert p.mean == (-1, -1, -1, -1) and p.std == (-1, -1, -1, -1)
    assert (p.min_depth, p.max_depth, p.fx, p.fy) == (0, 0, 0, 0)
    assert p.flip_average is False
    assert p.interpolation == cv2.INTER_LINEAR
    assert p.precision == tstdepth.PRECISION_FP32
    assert p.backend == cv2.dnn.DNN_BACKEND_OPENCV and p.target == cv2.dnn.DNN_TARGET_CPU
    assert repr(p).startswith("Params(input_size=(0, 0), mean=(-1.0, -1.0, -1.0, -1.0)")


def test_params_fields_round_trip_and_reject_bad_values():
    p = tstdepth.Params(input_size=(64, 48), mean=(0.5, 0.4, 0.3), fx=500.0, interpolation=cv2.INTER_NEAREST)
    assert p.input_size == (64, 48) and p.mean == (0.5, 0.4, 0.3, 0.0) and p.fx == 500.0
    assert p.interpolation == cv2.INTER_NEAREST
    p.std = (0.2, 0.2, 0.2, 0.0)
    assert p.std == (0.2, 0.2, 0.2, 0.0)
    with pytest.raises(TypeError, match="width, height"):
        p.input_size = 320
    with pytest.raises(ValueError, match=">= 0"):
        p.input_size = (-1, 240)
    with pytest.raises(TypeError, match="3 or 4 numbers"):
        p.mean = (0.5, 0.5)


def test_flip_average_is_the_mean_with_the_mirrored_prediction(estimator, image, depth):
    averaged = tstdepth.DepthEstimator(MODEL, tstdepth.Params(input_size=SIZE, flip_average=True))
    assert averaged.get_params().flip_average is True
    reference = 0.5 * (depth + estimator.estimate(np.ascontiguousarray(image[:, ::-1]))[:, ::-1])
    result = averaged.estimate(image)
    # the image is resized to the network size before the mirror, the reference after: rounding
    assert np.abs(result - reference).max() <= 1e-3
    assert np.abs(result - depth).max() > 1e-2  # the trained network is not mirror-symmetric


def test_get_params_and_model_queries(estimator):
    p = estimator.get_params()
    assert p.input_size == SIZE
    assert min(p.mean[:3]) > 0 and min(p.std[:3]) > 0  # resolved from the model
    assert estimator.get_network_input_size((1234, 567)) == SIZE  # no fx: always input_size
    assert estimator.get_model_max_depth() > 0
    assert estimator.get_metadata("tstdepth.variant") == "TST"
    assert estimator.get_metadata("no.such.key") == ""


def test_last_timings_are_of_the_last_estimate(estimator, image):
    estimator.estimate(image)
    forward_ms, total_ms = estimator.get_last_timings()
    assert 0 < forward_ms <= total_ms


def test_estimate_gives_depth_of_the_image_size(depth, image):
    assert_valid_depth(depth, image.shape[:2])


@pytest.mark.parametrize("kind", ["grey", "bgra", "uint16", "float32", "non_contiguous"])
def test_estimate_takes_every_image_type(estimator, image, kind):
    small = cv2.resize(image, (160, 120), interpolation=cv2.INTER_AREA)
    converted = {
        "grey": lambda: cv2.cvtColor(small, cv2.COLOR_BGR2GRAY),
        "bgra": lambda: cv2.cvtColor(small, cv2.COLOR_BGR2BGRA),
        "uint16": lambda: small.astype(np.uint16) * 257,
        "float32": lambda: small.astype(np.float32) / 255,
        "non_contiguous": lambda: small[:, ::-1],
    }[kind]()
    assert_valid_depth(estimator.estimate(converted), (120, 160))


def test_16bit_image_gives_the_8bit_depth(estimator, image, depth):
    # 257 * v / 65535 == v / 255: the same normalised image.
    assert np.abs(estimator.estimate(image.astype(np.uint16) * 257) - depth).max() <= 1e-4


def test_non_contiguous_image_equals_its_contiguous_copy(estimator, image):
    view = image[:, ::-1]
    assert not view.flags.c_contiguous
    np.testing.assert_array_equal(estimator.estimate(view), estimator.estimate(np.ascontiguousarray(view)))


def test_alpha_channel_is_ignored(estimator, image, depth):
    bgra = cv2.cvtColor(image, cv2.COLOR_BGR2BGRA)
    bgra[..., 3] = 7
    np.testing.assert_allclose(estimator.estimate(bgra), depth, atol=1e-5)


def test_estimate_batch_equals_estimate_per_image(estimator, image, depth):
    grey = cv2.cvtColor(cv2.resize(image, (200, 150)), cv2.COLOR_BGR2GRAY)
    batch = estimator.estimate_batch([image, grey])
    assert isinstance(batch, list) and len(batch) == 2
    np.testing.assert_allclose(batch[0], depth, atol=1e-4)
    np.testing.assert_allclose(batch[1], estimator.estimate(grey), atol=1e-4)


def test_returned_depth_owns_its_memory(image):
    est = tstdepth.DepthEstimator(MODEL, tstdepth.Params(input_size=(64, 48)))
    d = est.estimate(image)
    kept = d.copy()
    del est
    gc.collect()
    assert d.flags.writeable
    d[0, 0] = 1.0  # ours to change
    d[0, 0] = kept[0, 0]
    np.testing.assert_array_equal(d, kept)


# ---- bad input raises, never crashes ---------------------------------------------------------------

BAD_IMAGES = {
    "int64": (lambda img: img.astype(np.int64), TypeError, "dtype int64"),
    "float64": (lambda img: img.astype(np.float64) / 255, TypeError, "dtype float64"),
    "bool": (lambda img: img > 0, TypeError, "dtype bool"),
    "1-D": (lambda img: img.ravel(), ValueError, "1-D"),
    "4-D": (lambda img: img[None], ValueError, "4-D"),
    "2 channels": (lambda img: img[..., :2], ValueError, "2 channels"),
    "5 channels": (lambda img: np.dstack([img, img[..., :2]]), ValueError, "5 channels"),
    "empty": (lambda img: img[:0], ValueError, "empty"),
    "None": (lambda img: None, TypeError, "None"),
    "str": (lambda img: "room.jpg", TypeError, "numpy array"),
}


@pytest.mark.parametrize("name", list(BAD_IMAGES))
def test_bad_image_raises_with_what_to_fix(estimator, image, depth, name):
    make, error, text = BAD_IMAGES[name]
    with pytest.raises(error, match=text) as info:
        estimator.estimate(make(image))
    assert str(info.value).startswith("DepthEstimator.estimate: image ")  # names the call and argument
    np.testing.assert_array_equal(estimator.estimate(image), depth)  # still works afterwards


def test_cpp_error_is_tstdepth_error_with_the_cpp_message(estimator):
    assert issubclass(tstdepth.Error, RuntimeError)
    with pytest.raises(tstdepth.Error, match="at least 2x2 pixels") as info:
        estimator.estimate(np.zeros((1, 1, 3), np.uint8))
    assert info.value.func and info.value.code == -5  # cv::Error::StsBadArg


def test_bad_image_in_a_batch_is_named(estimator, image):
    with pytest.raises(TypeError, match=r"images\[1\] has dtype float64"):
        estimator.estimate_batch([image, image.astype(np.float64)])
    with pytest.raises(TypeError, match="list"):
        estimator.estimate_batch(image)


def test_missing_model_raises_tstdepth_error(tmp_path):
    missing = str(tmp_path / "missing.onnx")
    with pytest.raises(tstdepth.Error, match="does not exist") as info:
        tstdepth.DepthEstimator(missing)
    assert missing in str(info.value)


def test_model_that_is_not_a_depth_model_raises():
    with pytest.raises(tstdepth.Error, match="TST depth model"):
        tstdepth.DepthEstimator(str(REPO / "test" / "data" / "bad" / "classifier.onnx"))


# ---- depth utilities -----------------------------------------------------------------------------

def test_colorize_depth_maps_the_range_to_the_ends_of_the_colormap():
    d = np.array([[1.0, 5.0, 0.0, np.nan]], np.float32)
    bgr = tstdepth.colorize_depth(d, 1.0, 5.0)  # default colormap: COLORMAP_TURBO
    assert bgr.dtype == np.uint8 and bgr.shape == (1, 4, 3)
    lut = cv2.applyColorMap(np.array([[255, 0]], np.uint8), cv2.COLORMAP_TURBO)
    np.testing.assert_array_equal(bgr[0, 0], lut[0, 0])  # nearest -> top of the colormap
    np.testing.assert_array_equal(bgr[0, 1], lut[0, 1])  # farthest -> bottom
    np.testing.assert_array_equal(bgr[0, 2:], 0)  # invalid -> black
    jet = tstdepth.colorize_depth(d, 1.0, 5.0, cv2.COLORMAP_JET)
    np.testing.assert_array_equal(jet[0, 0], cv2.applyColorMap(np.array([[255]], np.uint8), cv2.COLORMAP_JET)[0, 0])
    with pytest.raises(TypeError, match="float32"):
        tstdepth.colorize_depth(d.astype(np.float64))


def test_depth_to_point_cloud_back_projects_and_invalid_is_nan():
    d = np.full((4, 5), 2.0, np.float32)
    d[0, 0] = 0
    d[3, 4] = np.nan
    fx, fy, cx, cy = 500.0, 400.0, 2.0, 1.5
    K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]])
    xyz = tstdepth.depth_to_point_cloud(d, K)
    assert xyz.dtype == np.float32 and xyz.shape == (4, 5, 3)
    u, v = 3, 1
    np.testing.assert_allclose(xyz[v, u], [(u - cx) * 2 / fx, (v - cy) * 2 / fy, 2], rtol=1e-6)
    assert np.isnan(xyz[0, 0]).all() and np.isnan(xyz[3, 4]).all()
    np.testing.assert_array_equal(tstdepth.depth_to_point_cloud(d, K.astype(np.float32)), xyz)
    with pytest.raises(ValueError, match="3x3"):
        tstdepth.depth_to_point_cloud(d, np.eye(4))


def test_write_point_cloud_ply_header_counts_the_valid_points(tmp_path):
    d = np.full((4, 5), 2.0, np.float32)
    d[0, :2] = 0  # 2 invalid points of 20
    xyz = tstdepth.depth_to_point_cloud(d, np.array([[500.0, 0, 2], [0, 500, 2], [0, 0, 1]]))
    path = tmp_path / "cloud.ply"
    tstdepth.write_point_cloud_ply(str(path), xyz)
    lines = path.read_text().splitlines()
    assert "element vertex 18" in lines
    assert len(lines) == lines.index("end_header") + 1 + 18
    tstdepth.write_point_cloud_ply(path, xyz, np.zeros((4, 5, 3), np.uint8))  # a pathlib.Path too
    assert "property uchar red" in path.read_text()
    with pytest.raises(tstdepth.Error, match="cannot write"):
        tstdepth.write_point_cloud_ply(str(tmp_path / "no" / "such" / "folder.ply"), xyz)


# ---- evaluation ----------------------------------------------------------------------------------

# Ground truth whose values times 1.25 are exact in float32, so that pred / gt is exactly 1.25.
GT = np.array([[1.0, 1.5, 2.0, 3.0], [4.0, 1.0, 2.0, 0.0]], np.float32)  # one invalid pixel


def test_evaluate_depth_by_hand():
    m = tstdepth.evaluate_depth(GT * 1.25, GT)
    g = GT[GT > 0].astype(np.float64)
    assert m.valid_pixels == 7
    assert m.delta1 == 0.0  # max(d/g, g/d) = 1.25 is not < 1.25
    assert m.delta2 == 1.0 and m.delta3 == 1.0
    assert m.abs_rel == pytest.approx(0.25)
    assert m.sq_rel == pytest.approx(np.mean((0.25 * g) ** 2 / g))
    assert m.rmse == pytest.approx(math.sqrt(np.mean((0.25 * g) ** 2)))
    assert m.rmse_log == pytest.approx(math.log(1.25))
    assert m.log10 == pytest.approx(math.log10(1.25))
    assert m.silog == pytest.approx(0.0, abs=1e-6)  # a constant log error has no variance
    assert m.scale == 1.0
    assert "delta1=0.0000" in repr(m)
    with pytest.raises(AttributeError):
        m.delta1 = 1.0


def test_evaluate_depth_median_scaling_undoes_a_global_scale():
    m = tstdepth.evaluate_depth(GT * 1.25, GT, median_scaling=True)
    assert m.scale == pytest.approx(0.8)
    assert m.delta1 == 1.0 and m.abs_rel == pytest.approx(0.0, abs=1e-7)


def test_evaluate_depth_mask_protocol_and_errors():
    mask = np.zeros(GT.shape, bool)
    mask[0] = True
    assert tstdepth.evaluate_depth(GT, GT, mask=mask).valid_pixels == 4
    assert tstdepth.evaluate_depth(GT.astype(np.float64), GT, tstdepth.EVAL_NONE).delta1 == 1.0
    with pytest.raises(ValueError, match="protocol"):
        tstdepth.evaluate_depth(GT, GT, protocol=7)
    with pytest.raises(tstdepth.Error):
        tstdepth.evaluate_depth(GT, np.zeros_like(GT))  # no valid pixel


def test_accumulator_is_the_mean_over_images():
    acc = tstdepth.DepthMetricsAccumulator(tstdepth.EVAL_NONE)
    a = acc.evaluate(GT * 1.25, GT)
    acc.add(tstdepth.DepthMetrics(delta1=1.0, abs_rel=0.0, valid_pixels=5))
    assert acc.count() == 2 and len(acc.per_image()) == 2
    mean = acc.mean()
    assert mean.delta1 == pytest.approx(0.5)
    assert mean.abs_rel == pytest.approx(a.abs_rel / 2)
    assert mean.valid_pixels == 12
    acc.reset()
    assert acc.count() == 0
    with pytest.raises(tstdepth.Error):
        acc.mean()


# ---- models and files ----------------------------------------------------------------------------

def test_compute_complexity_counts_the_bundled_model():
    c = tstdepth.compute_complexity(MODEL, (640, 480))
    assert c.params == 1795847  # the number tstdepth_info prints (sample_cli test)
    assert c.macs > 0 and c.uncounted_layer_types == []


def test_read_camera_intrinsics_reads_the_calibration_sample_layout(tmp_path):
    path = tmp_path / "calib.yml"
    path.write_text("%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
                    "   rows: 3\n   cols: 3\n   dt: d\n"
                    "   data: [ 518.8579, 0., 325.5824, 0., 519.4696, 253.7362, 0., 0., 1. ]\n")
    K, size = tstdepth.read_camera_intrinsics(str(path))
    assert size == (640, 480)
    assert K.dtype == np.float64 and K.shape == (3, 3)
    np.testing.assert_array_equal(K, [[518.8579, 0, 325.5824], [0, 519.4696, 253.7362], [0, 0, 1]])
    with pytest.raises(tstdepth.Error, match="cannot open"):
        tstdepth.read_camera_intrinsics(str(tmp_path / "missing.yml"))


def test_npy_round_trips_with_numpy(tmp_path):
    a = np.arange(24, dtype=np.float32).reshape(2, 4, 3) / 7
    tstdepth.save_npy(str(tmp_path / "a.npy"), a)
    np.testing.assert_array_equal(np.load(tmp_path / "a.npy"), a)
    b = np.arange(12, dtype=np.uint16).reshape(3, 4)
    np.save(tmp_path / "b.npy", b)
    loaded = tstdepth.load_npy(str(tmp_path / "b.npy"))
    assert loaded.dtype == np.uint16
    np.testing.assert_array_equal(loaded, b)
    with pytest.raises(TypeError, match="int64"):
        tstdepth.save_npy(str(tmp_path / "c.npy"), b.astype(np.int64))


def test_read_depth_decodes_millimetres(tmp_path):
    mm = np.array([[0, 1000, 2500], [65535, 1, 42]], np.uint16)
    cv2.imwrite(str(tmp_path / "d.png"), mm)
    for encoding in (tstdepth.DEPTH_AUTO, tstdepth.DEPTH_MILLIMETRES):
        d = tstdepth.read_depth(str(tmp_path / "d.png"), encoding)
        assert d.dtype == np.float32
        np.testing.assert_allclose(d, mm / 1000.0, rtol=1e-6)
    with pytest.raises(tstdepth.Error):
        tstdepth.read_depth(str(tmp_path / "missing.png"))


def test_fp32_precision_is_always_supported():
    assert tstdepth.is_precision_supported(tstdepth.PRECISION_FP32)
    assert isinstance(tstdepth.is_precision_supported(tstdepth.PRECISION_BF16), bool)


def test_int8_precision_follows_the_cpu(image):
    # PRECISION_INT8 runs where AVX512-VNNI does (and the AVX-512 kernels are on); elsewhere the
    # estimator refuses it with a Python exception naming what is missing
    assert tstdepth.PRECISION_INT8 == 2
    vnni = "avx512_vnni" in open("/proc/cpuinfo").read() and os.environ.get("TSTDEPTH_DISABLE_AVX512", "0") == "0"
    assert tstdepth.is_precision_supported(tstdepth.PRECISION_INT8) == vnni
    params = tstdepth.Params(input_size=SIZE, precision=tstdepth.PRECISION_INT8)
    if vnni:
        d = tstdepth.DepthEstimator(MODEL, params).estimate(image)
        ref = tstdepth.DepthEstimator(MODEL, tstdepth.Params(input_size=SIZE)).estimate(image)
        # close to float32, relative to the depth: INT8's bar is a d1 loss <= 0.01 (the bundled-model
        # tests); on this frame the mean relative difference measured 1.0 % with the TST bundled
        # until 2026-12-24 and 2.7 % with today's (d1 on the 200 held-out frames: -0.002 / -0.003)
        rel = np.abs(d - ref) / ref
        assert rel.max() > 0 and rel.mean() < 0.05, (rel.max(), rel.mean())
    else:
        with pytest.raises(tstdepth.Error, match="AVX512-VNNI"):
            tstdepth.DepthEstimator(MODEL, params)


# ---- threads -------------------------------------------------------------------------------------

def test_estimate_releases_the_gil(image, depth):
    estimators = [tstdepth.DepthEstimator(MODEL, tstdepth.Params(input_size=SIZE)) for _ in range(2)]
    results, windows = [None, None], [[], []]

    def work(i):
        for _ in range(2):
            t0 = time.perf_counter()
            results[i] = estimators[i].estimate(image)
            windows[i].append((t0, time.perf_counter()))

    ticks, done = [], threading.Event()

    def tick():  # Python code on a third thread
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    ticker = threading.Thread(target=tick)
    workers = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    ticker.start()
    for w in workers:
        w.start()
    for w in workers:
        w.join(timeout=120)
    done.set()
    ticker.join()
    assert not any(w.is_alive() for w in workers)
    for r in results:
        np.testing.assert_allclose(r, depth, atol=1e-5)
    # Were the GIL held through a forward, the ticker could not run while one is in flight.
    longest = max((w for ws in windows for w in ws), key=lambda w: w[1] - w[0])
    assert sum(longest[0] < t < longest[1] for t in ticks) >= 3


# ---- the Python sample ---------------------------------------------------------------------------

SAMPLE = REPO / "samples" / "python" / "estimate_folder.py"


def test_sample_estimates_a_folder(tmp_path, depth):
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, str(SAMPLE), "--model", MODEL, "--input", str(REPO / "samples" / "data"),
                          "--output", str(out), "--size", "240x320"], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    mm = cv2.imread(str(out / "nyu_119_depth.png"), cv2.IMREAD_UNCHANGED)
    assert mm.dtype == np.uint16
    assert np.abs(depth - mm / 1000.0).max() <= 1.5e-3
    color = cv2.imread(str(out / "nyu_119_color.png"), cv2.IMREAD_UNCHANGED)
    assert color.shape == depth.shape + (3,) and color.dtype == np.uint8


@pytest.mark.parametrize("case", ["missing input", "not a model", "bad size"])
def test_sample_fails_clearly_on_bad_input(tmp_path, case):
    args = {"missing input": ["--model", MODEL, "--input", str(tmp_path / "nothing")],
            "not a model": ["--model", str(REPO / "test" / "data" / "bad" / "classifier.onnx"), "--input", DEMO],
            "bad size": ["--model", MODEL, "--input", DEMO, "--size", "320"]}[case]
    run = subprocess.run([sys.executable, str(SAMPLE), *args, "--output", str(tmp_path / "out")],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode != 0
    assert {"missing input": "neither an image file nor a folder", "not a model": "TST depth model",
            "bad size": "HxW"}[case] in run.stderr
