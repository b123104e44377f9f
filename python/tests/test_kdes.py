"""The kdes Python module against the C++ API: identical descriptors (kdes_python_reference
writes the C++ outputs), identical features and predictions (the command-line tools),
NumPy views without copies, exceptions carrying the C++ message, the GIL released."""
import json
import os
import subprocess
import threading

import numpy as np
import pytest

import kdes
from conftest import BINARY, SHARED, SOURCE, SYNTHETIC, app, run

FRAME = SYNTHETIC / "box" / "box_1" / "box_1_1_3_depthcrop.png"


def reference(tmp_path, frame=FRAME):
    exe = os.environ.get("KDES_PY_REFERENCE")
    assert exe and os.path.exists(exe), "KDES_PY_REFERENCE (kdes_python_reference) is not built"
    subprocess.run([exe, str(frame), str(tmp_path)], check=True, timeout=300)

    def load(name):
        n, d = map(int, (tmp_path / f"{name}.shape").read_text().split())
        values = np.fromfile(tmp_path / f"{name}.f32", dtype=np.float32).reshape(n, d)
        pos = tmp_path / f"{name}.pos.f32"
        return values, (np.fromfile(pos, dtype=np.float32).reshape(n, 2) if pos.exists() else None)

    return load


def test_version_is_the_tools_version():
    out = run(app("kdes_info"), "--version")
    assert out.strip() == f"kdes {kdes.__version__}"


def test_load_frame_gives_views_of_the_frame():
    f = kdes.load_frame(str(FRAME.with_name("box_1_1_3_crop.png")))  # any of the frame's files
    assert f.name == "box_1_1_3" and f.category == "box" and f.instance == "box_1"
    assert f.depth.dtype == np.uint16 and f.depth.ndim == 2
    assert f.rgb.dtype == np.uint8 and f.rgb.shape == f.depth.shape + (3,)
    assert f.mask.dtype == np.uint8 and f.mask.shape == f.depth.shape
    # No copies: views of the C++ frame, read-only, and the same memory each time.
    assert not f.depth.flags.owndata and not f.depth.flags.writeable
    assert np.shares_memory(f.depth, f.depth) and f.depth.__array_interface__["data"][0] == \
        f.depth.__array_interface__["data"][0]
    assert f.rgb.strides[2] == -1  # RGB view of OpenCV's BGR memory
    # A frame made from the arrays is the same frame (rgb round trip through BGR).
    g = kdes.Frame(np.array(f.depth), rgb=np.array(f.rgb), mask=np.array(f.mask), top_left=f.top_left, name=f.name)
    assert np.array_equal(g.depth, f.depth) and np.array_equal(g.rgb, f.rgb) and np.array_equal(g.mask, f.mask)
    assert g.top_left == f.top_left
    top_left = tuple(int(v) - 1 for v in FRAME.with_name("box_1_1_3_loc.txt").read_text().replace(",", " ").split()[:2])
    assert f.top_left == top_left


def test_descriptors_equal_the_cpp_api(tmp_path):
    ref = reference(tmp_path)
    f = kdes.load_frame(str(FRAME))
    cloud = kdes.back_project(f)
    assert cloud.shape == f.depth.shape + (3,) and cloud.dtype == np.float32
    valid = f.depth > 0
    assert np.allclose(cloud[valid][:, 2], f.depth[valid] / 1000.0, atol=1e-6)
    ours = {
        "gradient": kdes.GradientKDES().compute(f.depth),
        "lbp": kdes.LBPKDES().compute(f.depth),
        "color": kdes.ColorKDES().compute(f.rgb),
        "rgb_gradient": kdes.GradientKDES().compute(f.rgb),
        "size": kdes.SizeKDES().compute(cloud),
        "kpca": kdes.KPCAShape().compute(cloud),
        "spin": kdes.SpinKDES().compute(cloud.reshape(-1, 3), height=cloud.shape[0], width=cloud.shape[1]),
    }
    for name, d in ours.items():
        values, pos = ref(name)
        assert d.features.dtype == np.float32 and d.features.shape == values.shape, name
        assert np.array_equal(d.features, values), name
        assert np.array_equal(d.positions, pos), name
        assert not d.features.flags.owndata  # a view of the C++ result
    values, _ = ref("covariance")
    cov = kdes.covariance_descriptor(f)
    assert cov.shape == (253,) and np.array_equal(cov, values[0])
    # Parameters as keyword arguments (the config's names).
    assert kdes.GradientKDES(dim=50).compute(f.depth).features.shape[1] == 50
    other = kdes.SpinKDES(radius=0.04, normals={"half_window": 3}).compute(cloud).features
    assert other.shape[1] == 200 and not np.array_equal(other, ours["spin"].features)
    assert kdes.covariance_descriptor(f, "PCN").shape == (45,)  # 9 features (x, y, z, r, g, b, normal): 9 * 10 / 2


def test_errors_are_python_exceptions_with_the_cpp_message(tmp_path):
    missing = tmp_path / "apple_1_1_1_depthcrop.png"
    with pytest.raises(kdes.FrameError, match="apple_1_1_1_depthcrop.png"):
        kdes.load_frame(str(missing))
    assert issubclass(kdes.FrameError, RuntimeError)
    not_model = tmp_path / "x.h5"
    not_model.write_bytes(b"not hdf5")
    with pytest.raises(kdes.ModelFileError, match="x.h5"):
        kdes.Recognizer.load(str(not_model))
    with pytest.raises(ValueError, match="no_such_parameter"):
        kdes.GradientKDES(no_such_parameter=1)
    with pytest.raises(ValueError, match="dtype"):
        kdes.GradientKDES().compute(np.zeros((20, 20), dtype=np.float64))


def test_store_extractor_and_recognizer_equal_the_tools(trained):
    store = kdes.FeatureStore.load(str(trained / "features.h5"))
    assert set(store.features) == {"depth-gradient", "size"}
    n = len(store)
    assert store.features["size"].shape[0] == n and store.features["size"].dtype == np.float32
    assert not store.features["size"].flags.owndata  # a view of the loaded store
    assert set(store.instance_labels) == {"box_1", "mug_2"} and set(store.labels) == {"box", "mug"}
    only = kdes.FeatureStore.load(str(trained), descriptors=["size"])
    assert set(only.features) == {"size"} and np.array_equal(only.features["size"], store.features["size"])
    with pytest.raises(ValueError, match='no descriptor "spin"'):
        kdes.FeatureStore.load(str(trained), descriptors=["spin"])

    ex = kdes.FeatureExtractor(str(trained / "codebooks.h5"))
    frames = store.frames[:3]
    for row, name in enumerate(frames):
        category, instance = name.split("_")[0], "_".join(name.split("_")[:2])
        f = kdes.load_frame(str(SYNTHETIC / category / instance / f"{name}_depthcrop.png"))
        x = ex.extract(f)
        for d in ("depth-gradient", "size"):
            assert np.array_equal(x[d], store.features[d][row]), (name, d)
    # A subset of the codebooks' descriptors.
    assert set(kdes.FeatureExtractor(str(trained), ["size"]).extract(f)) == {"size"}

    model = kdes.Recognizer.load(str(trained / "model.h5"))
    assert model.label_kind == "category" and sorted(model.classes) == ["box", "mug"]
    inputs = [str(SYNTHETIC / n.split("_")[0] / "_".join(n.split("_")[:2]) / f"{n}_depthcrop.png") for n in frames]
    lines = run(app("kdes_predict"), "--model", trained / "model.h5", *inputs, "--json").splitlines()
    for line, path in zip(lines, inputs):
        j = json.loads(line)
        f = kdes.load_frame(path)
        label, score = model.predict(f)
        assert label == j["label"] and score == j["score"]
        assert model.scores(f) == j["scores"]
    # Features from the store give the same predictions as the frames.
    preds = model.predict_features({d: store.features[d][:3] for d in ("depth-gradient", "size")})
    assert [p[0] for p in preds] == [json.loads(l)["label"] for l in lines]
    assert [p[1] for p in preds] == pytest.approx([json.loads(l)["score"] for l in lines], abs=1e-9)


def test_train_equals_kdes_train(trained):
    metrics = kdes.train(str(trained), protocol="instance-lso")
    cli = json.loads((trained / "metrics.json").read_text())
    assert [r["name"] for r in metrics["results"]] == [r["name"] for r in cli["results"]]
    for a, b in zip(metrics["results"], cli["results"]):
        assert a["accuracy"] == b["accuracy"], a["name"]
    store = kdes.FeatureStore.load(str(trained))
    assert kdes.train(store, protocol="instance-lso", descriptors=["size"])["results"][0]["accuracy"] == \
        next(r for r in cli["results"] if r["name"] == "size")["accuracy"]


def test_train_a_model_equals_kdes_train_save_model(trained, tmp_path):
    # kdes.train(protocol=None) is eval::trainRecognizer, as kdes_train --save-model: the
    # same classes and the same scores on every frame of the store.
    saved = tmp_path / "model.h5"
    rec = kdes.train(str(trained), protocol=None, save_model=str(saved))
    cli = kdes.Recognizer.load(str(trained / "model.h5"))
    assert rec.classes == cli.classes and rec.descriptors == cli.descriptors and rec.label_kind == "category"
    store = kdes.FeatureStore.load(str(trained))
    X = {d: store.features[d] for d in ("depth-gradient", "size")}
    assert rec.predict_features(X) == cli.predict_features(X)
    assert kdes.Recognizer.load(str(saved)).predict_features(X) == cli.predict_features(X)
    # A FeatureStore object stays usable (train copies it).
    rec2 = kdes.train(store, protocol=None, descriptors=["size"], label="instance")
    assert rec2.label_kind == "instance" and sorted(rec2.classes) == ["box_1", "mug_2"]
    assert store.features["size"].shape[0] == len(store)


def test_train_options_are_kdes_trains(trained, tmp_path):
    # kdes_train's flags as arguments: the same metrics (but the wall time) ...
    cli_json = tmp_path / "weights.json"
    run(app("kdes_train"), trained, "--protocol", "instance-lso", "--combine", "--block-weights", "size=2",
        "--json", cli_json)
    metrics = kdes.train(str(trained), protocol="instance-lso", combine=True, block_weights="size=2")
    cli = json.loads(cli_json.read_text())
    metrics.pop("seconds"), cli.pop("seconds")
    assert metrics == cli
    # ... and its messages for malformed values.
    with pytest.raises(ValueError, match="--block-weights: "):
        kdes.train(str(trained), protocol="instance-lso", block_weights="no-such=2")


def test_predict_inputs_equals_kdes_predict(trained):
    model = kdes.Recognizer.load(str(trained / "model.h5"))
    args = ("--model", trained / "model.h5", SYNTHETIC, "--instance", "box_1,mug_2", "--subsample", "9")
    lines = run(app("kdes_predict"), *args, "--json").splitlines()
    r = kdes.predict_inputs(model, [str(SYNTHETIC)], instance=["box_1", "mug_2"], subsample=9, evaluate=True)
    assert r["failed"] == {}
    assert r["predictions"] == [json.loads(line) for line in lines]
    # --evaluate prints the per-frame lines, then the summary the library makes.
    assert run(app("kdes_predict"), *args, "--evaluate").endswith(r["summary"])
    assert 0 <= r["accuracy"] <= 1
    with pytest.raises(RuntimeError, match="no frame matches --instance box_9"):
        kdes.predict_inputs(model, [str(SYNTHETIC)], instance=["box_9"])


def test_extract_equals_kdes_extract(trained, tmp_path):
    out = tmp_path / "x"
    r = kdes.extract(str(SYNTHETIC), str(out), descriptors="depth-gradient,size", config=str(trained / "config.json"),
                     instance=["box_1", "mug_2"], subsample=2, threads=2)
    assert r["merged"] and r["store"] == str(out / "features.h5") and r["failed_total"] == 0
    for f in ("features.h5", "codebooks.h5"):
        assert (out / f).read_bytes() == (trained / f).read_bytes(), f
    # A second run reuses the codebooks and every part.
    again = kdes.extract(str(SYNTHETIC), str(out), descriptors="depth-gradient,size",
                         config=str(trained / "config.json"), instance=["box_1", "mug_2"], subsample=2)
    assert again["computed"] == 0 and again["already_done"] == r["computed"]


def test_long_calls_release_the_gil():
    f = kdes.load_frame(str(FRAME))
    cloud = np.ascontiguousarray(np.tile(kdes.back_project(f), (3, 3, 1)))
    spin = kdes.SpinKDES()
    counts, done = [0], threading.Event()

    def work():
        for _ in range(3):
            spin.compute(cloud)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        counts[0] += 1
    t.join()
    # With the GIL held by compute(), this loop could not run while it works.
    assert counts[0] > 1000, counts[0]
