"""The replay page (figures/animate.py): self-contained, one keyframe per
~1/30 s of log, the robot's transforms equal to forward kinematics of the
logged q, the contact-force arrow at the contact, bad input one line with
exit 2, and (where Chromium is installed) a real browser draws the robot."""

import base64
import json
import os
import re
import shutil
import socket
import subprocess
import sys
import threading

import msgpack
import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from drake_admittance import load_results, run_scenario
from drake_admittance.cli import main
from drake_admittance.config.scenario_file import load_scenario, resolve_scenario_path
from drake_admittance.figures import animate, replay
from drake_admittance.plant.robot_plant import PlantConfig, make_nominal_plant

NAME = "planar_collision_admittance"
# The arm meets the box at t = 2.7 s (see the scenario file).
FINAL_TIME = 3.5


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    _, scenario = load_scenario(resolve_scenario_path("planar_collision_comparison"), NAME,
                                override=f"{{final_time: {FINAL_TIME}}}")
    out = tmp_path_factory.mktemp("animate") / NAME
    outcome = run_scenario(scenario, out, name=NAME, figures=False)
    assert outcome.ok
    return out


@pytest.fixture(scope="module")
def page(run_dir):
    path = animate.write_animation(run_dir)
    assert path == run_dir / animate.ANIMATION_FILE
    return path.read_text(encoding="utf-8")


def commands(page: str) -> list[dict]:
    """The Meshcat commands embedded in the page (msgpack in data: URLs)."""
    blobs = re.findall(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)',
                       page)
    return [msgpack.unpackb(base64.b64decode(b), raw=False, strict_map_key=False)
            for b in blobs]


def tracks(page: str) -> dict[tuple[str, str], list[dict]]:
    """(path, property) -> keyframes of the page's animation."""
    (anim,) = [c for c in commands(page) if c["type"] == "set_animation"]
    out = {}
    for a in anim["animations"]:
        for track in a["clip"]["tracks"]:
            out[(a["path"], track["name"].lstrip("."))] = track["keys"]
    return out


def fk(q: np.ndarray, body: str) -> RigidTransform:
    plant = make_nominal_plant(PlantConfig(robot="planar"))
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q)
    return plant.EvalBodyPoseInWorld(context, plant.GetBodyByName(body))


def pose_of(keys_position, keys_quaternion, frame) -> RigidTransform:
    (p,) = [k["value"] for k in keys_position if k["time"] == frame]
    (x, y, z, w) = [k["value"] for k in keys_quaternion if k["time"] == frame][0]
    from pydrake.common.eigen_geometry import Quaternion

    return RigidTransform(Quaternion(w, x, y, z), p)


def test_page_fetches_nothing_from_outside(page):
    # Anything the page would load: script/link/img/iframe sources, CSS
    # url()/@import, and the targets of fetch(). (URLs inside the bundled
    # scripts' comments and strings are not fetched.)
    assert not re.search(r"<(script|img|iframe|link|source)\b[^>]*\b(src|href)\s*=", page, re.I)
    assert not re.search(r"url\(\s*['\"]?\s*(https?:)?//", page, re.I)
    assert "@import" not in page
    targets = re.findall(r"""fetch\(\s*["']([^"']{0,40})""", page)
    assert targets and all(t.startswith("data:") for t in targets)
    assert page.count("<body>") == 1 and 'id="drake-admittance-caption"' in page


def test_keyframes_are_the_subsampled_log(run_dir, page):
    t = load_results(run_dir).t
    expected = np.unique(np.round((t - t[0]) * replay.FRAMES_PER_SECOND)).size
    assert expected == pytest.approx(FINAL_TIME * 30 + 1, abs=1)
    keys = tracks(page)[(f"/replay/{NAME}/robot/link2", "position")]
    assert [k["time"] for k in keys] == list(range(expected))
    (anim,) = [c for c in commands(page) if c["type"] == "set_animation"]
    assert anim["animations"][0]["clip"]["fps"] == replay.FRAMES_PER_SECOND


@pytest.mark.parametrize("frame", [0, 40, 81, int(FINAL_TIME * 30)])
def test_transform_is_forward_kinematics_of_logged_q(run_dir, page, frame):
    r = load_results(run_dir)
    i = int(np.argmin(np.abs(r.t - r.t[0] - frame / 30)))
    assert abs(r.t[i] - frame / 30) <= 0.5 * 0.005 + 1e-12  # the log period is 5 ms
    all_tracks = tracks(page)
    for group, q in (("robot", r.q), ("reference", r.q_r), ("desired", r.q_d)):
        for body in ("link1", "link2"):
            path = f"/replay/{NAME}/{group}/{body}"
            X = pose_of(all_tracks[(path, "position")], all_tracks[(path, "quaternion")],
                        frame)
            X_fk = fk(q[i], body)
            np.testing.assert_allclose(X.GetAsMatrix4(), X_fk.GetAsMatrix4(), atol=1e-9)


def test_frame_data_is_forward_kinematics(run_dir):
    r = load_results(run_dir)
    frames = replay.replay_frames(r)
    assert frames.reference == "q_r" and frames.num_frames == int(FINAL_TIME * 30) + 1
    np.testing.assert_array_equal(frames.t, r.t[frames.log_index])
    assert np.all(np.abs(frames.t - frames.frame_numbers / 30) <= 0.0025 + 1e-12)
    k = 100
    np.testing.assert_allclose(frames.body_poses["link2"][k],
                               fk(r.q[frames.log_index[k]], "link2").GetAsMatrix4(),
                               atol=1e-12)
    np.testing.assert_allclose(frames.ghost_poses["link2"][k],
                               fk(r.q_r[frames.log_index[k]], "link2").GetAsMatrix4(),
                               atol=1e-12)
    assert "base" in frames.static_poses and "base" not in frames.body_poses


def test_arrow_is_the_logged_force_at_the_box(run_dir, page):
    r = load_results(run_dir)
    frames = replay.replay_frames(r)
    force = np.linalg.norm(frames.force, axis=1)
    shown = force >= animate.FORCE_SHOWN_ABOVE
    assert 10 < shown.sum() < frames.num_frames  # contact from t = 2.7 s
    assert np.all(np.isfinite(frames.contact_point[shown]))
    # The arrow's tail is at the box surface: within 2 mm of the box in its frame.
    o = r.scenario.plant.obstacle
    X_WO = RigidTransform(RollPitchYaw(np.radians(o.rpy_deg)), o.position)
    half = 0.5 * np.asarray(o.size)
    for p in frames.contact_point[shown]:
        local = X_WO.inverse().multiply(p)
        assert np.all(np.abs(local) <= half + 0.002)
        assert np.min(half - np.abs(local)) <= 0.002  # on the surface, not deep inside
    scale = animate.force_scale(force.max())
    all_tracks = tracks(page)
    path = f"/replay/{NAME}/contact_force"
    visible = {k["time"]: k["value"] for k in all_tracks[(path, "visible")]}
    lengths = {k["time"]: k["value"][2] for k in all_tracks[(f"{path}/shaft", "scale")]}
    for k, frame in enumerate(frames.frame_numbers):
        assert visible[int(frame)] == bool(shown[k])
        if shown[k]:
            assert lengths[int(frame)] == pytest.approx(
                force[k] * scale - animate._HEAD_LENGTH, abs=1e-9)
            X = pose_of(all_tracks[(path, "position")], all_tracks[(path, "quaternion")],
                        int(frame))
            np.testing.assert_allclose(X.rotation().col(2), frames.force[k] / force[k],
                                       atol=1e-9)
    assert f"1 cm = {0.01 / scale:.3g} N" in page


def test_desired_hand_path_is_a_line_through_x_d(run_dir, tmp_path):
    # A planar log with an x_d signal (the task-space admittance logs one):
    # here the end frame's desired position p_ee_d.
    d = shutil.copytree(run_dir, tmp_path / "with_x_d")
    with np.load(d / "log.npz") as data:
        signals = {k: data[k] for k in data.files}
    signals["x_d"] = signals["p_ee_d"]
    np.savez_compressed(d / "log.npz", **signals)
    page = animate.write_animation(d).read_text(encoding="utf-8")
    (line,) = [c for c in commands(page)
               if c["type"] == "set_object" and c["path"] == f"/replay/{NAME}/x_d"]
    assert line["object"]["object"]["type"] == "Line"
    data = line["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]
    vertices = np.frombuffer(data.data, dtype=np.float32).reshape(-1, 3)
    _, index = replay.select_frames(signals["t"])
    np.testing.assert_allclose(vertices, signals["x_d"][index], atol=1e-6)
    assert "Purple line: the desired hand path x_d." in page


def test_force_scale_is_a_round_number():
    assert animate.force_scale(18.0) == pytest.approx(0.02)  # 18 N -> 36 cm
    assert animate.force_scale(80.0) == pytest.approx(0.005)
    assert animate.force_scale(0.4) == pytest.approx(1.0)
    assert animate.force_scale(0.0) > 0


def test_meshcat_server_is_closed_and_ports_do_not_clash(run_dir, tmp_path):
    frames = replay.replay_frames(load_results(run_dir))
    _, port = animate.render_page([frames], "<div></div>", "t", 0.01, None)
    with socket.socket() as s, pytest.raises(OSError):
        s.settimeout(2.0)
        s.connect(("127.0.0.1", port))
    # Two at once.
    copies = [shutil.copytree(run_dir, tmp_path / f"copy{i}") for i in range(2)]
    errors = []

    def work(d):
        try:
            animate.write_animation(d)
        except Exception as e:  # reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(d,)) for d in copies]
    for th in threads:
        th.start()
    for th in threads:
        th.join(timeout=120)
    assert not errors
    assert all((d / animate.ANIMATION_FILE).stat().st_size > 100_000 for d in copies)


def truncated_copy(run_dir, tmp_path, rows: int, status: str, nan_tail: int = 0):
    d = shutil.copytree(run_dir, tmp_path / f"{status}_run")
    with np.load(d / "log.npz") as data:
        signals = {k: data[k][:rows] for k in data.files}
    if nan_tail:
        signals["q"][-nan_tail:] = np.nan
    np.savez_compressed(d / "log.npz", **signals)
    metrics = {"status": status, "scenario_name": NAME, "error": "stopped"}
    (d / "metrics.json").write_text(json.dumps(metrics))
    return d, signals["t"]


@pytest.mark.parametrize("status", ["failed", "interrupted"])
def test_replays_an_incomplete_run_up_to_its_log_end(run_dir, tmp_path, status):
    d, t = truncated_copy(run_dir, tmp_path, rows=301, status=status, nan_tail=3)
    assert main(["animate", str(d)]) == 0
    page = (d / animate.ANIMATION_FILE).read_text(encoding="utf-8")
    last_finite = t[-4]
    keys = tracks(page)[(f"/replay/{NAME}/robot/link2", "position")]
    assert keys[-1]["time"] == round(last_finite * 30)
    assert f"status <b>{status}</b>" in page
    assert (f"t = 0.000–{t[-1]:.3f} s logged; replay ends at t = {last_finite:.3f} s "
            f"(non-finite values from t = {t[-3]:.6g} s on)") in page


def test_animation_html_is_replaced(run_dir, tmp_path):
    d = shutil.copytree(run_dir, tmp_path / "again")
    (d / animate.ANIMATION_FILE).write_text("old")
    assert main(["animate", str(d)]) == 0
    assert (d / animate.ANIMATION_FILE).read_text().startswith("<!DOCTYPE html>")
    assert not [p for p in d.iterdir() if p.name.endswith(".tmp")]


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("drake-admittance: error: "), err
    return err[0]


def test_bad_directories_are_one_line_exit_2(run_dir, tmp_path, capsys):
    assert main(["animate", str(tmp_path / "missing")]) == 2
    assert "missing: not a directory" in one_error_line(capsys)
    d = shutil.copytree(run_dir, tmp_path / "damaged")
    (d / "animation.html").unlink(missing_ok=True)
    (d / "log.npz").write_bytes(b"not an archive")
    assert main(["animate", str(d)]) == 2
    assert f"{d / 'log.npz'}: unreadable" in one_error_line(capsys)
    (d / "log.npz").unlink()
    (d / "metrics.json").write_text(json.dumps({"status": "failed", "error": "x"}))
    assert main(["animate", str(d)]) == 2
    assert f"{d / 'log.npz'}: missing" in one_error_line(capsys)
    (d / "scenario.yaml").unlink()
    assert main(["animate", str(d)]) == 2
    assert "scenario.yaml: missing" in one_error_line(capsys)
    assert not (d / animate.ANIMATION_FILE).exists()


def test_comparison_with_nothing_logged_is_one_line_exit_2(run_dir, tmp_path, capsys):
    d = tmp_path / "cmp"
    for name in ("a", "b"):
        member = shutil.copytree(run_dir, d / name)
        (member / "log.npz").unlink()
        (member / "metrics.json").write_text(json.dumps({"status": "failed", "error": "x"}))
    (d / "comparison.json").write_text(json.dumps({"scenarios": ["a", "b"]}))
    assert main(["animate", str(d)]) == 2
    assert f"{d}: no member logged anything" in one_error_line(capsys)
    for bad in ("{", "[]", '{"scenarios": ["../a"]}', '{"scenarios": []}'):
        (d / "comparison.json").write_text(bad)
        assert main(["animate", str(d)]) == 2
        assert f"{d / 'comparison.json'}: " in one_error_line(capsys)
    # One member alone: its missing log is named.
    (d / "comparison.json").write_text(json.dumps({"scenarios": ["a"]}))
    assert main(["animate", str(d)]) == 2
    assert f"{d / 'a' / 'log.npz'}: missing" in one_error_line(capsys)


def test_run_and_compare_write_the_page(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "planar_collision_comparison", "--scenario-name", NAME,
                 "--scenario-text", "{final_time: 0.2}", "--out", str(out), "--no-figures",
                 "--animation"]) == 0
    assert (out / animate.ANIMATION_FILE).is_file()
    out = tmp_path / "compare"
    assert main(["compare", "planar_collision_comparison", "--scenario-name", NAME,
                 "--scenario-name", "planar_collision_impedance", "--scenario-text",
                 "{final_time: 0.2}", "--out", str(out), "--workers", "1", "--no-figures",
                 "--animation"]) == 0
    page = (out / animate.ANIMATION_FILE).read_text(encoding="utf-8")
    offsets = {}
    for c in commands(page):
        if c["type"] == "set_transform" and c["path"] in (
                f"/replay/{NAME}", "/replay/planar_collision_impedance"):
            offsets[c["path"]] = np.asarray(c["matrix"]).reshape(4, 4).T[:3, 3]
    assert len(offsets) == 2
    a, b = offsets.values()
    assert np.linalg.norm(a - b) > 0.5  # side by side, apart
    assert f"Left to right:</b> {NAME}, planar_collision_impedance" in page


# ------------------------------------------------------------- the browser

def require_chromium() -> None:
    if animate.find_chromium() is not None:
        return
    if os.environ.get("CI") == "true":
        pytest.fail("chromium is not installed; .ci/run installs Debian's chromium package")
    pytest.skip("no chromium on PATH (Debian: apt-get install chromium)")


def screenshot(page_path, png, size=(1000, 700), budget_ms=3000) -> np.ndarray:
    require_chromium()
    animate.screenshot(page_path, png, size=size, budget_ms=budget_ms)
    from PIL import Image

    return np.asarray(Image.open(png).convert("RGB"), dtype=float) / 255.0


def test_browser_draws_and_plays_the_replay(run_dir, page, tmp_path):
    image = screenshot(run_dir / animate.ANIMATION_FILE, tmp_path / "shot.png")
    assert image.shape == (700, 1000, 3)
    # Not blank: many distinct colours and real contrast.
    assert image.std() > 0.05
    assert len(np.unique((image * 31).astype(int).reshape(-1, 3), axis=0)) > 200
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    # planar_two_link.urdf: link 1 blue (0.2, 0.3, 0.8), link 2 orange (0.9, 0.5, 0.1),
    # shaded; the background is grey.
    blue = (b > 0.35) & (b - r > 0.25) & (b - g > 0.2)
    orange = (r > 0.55) & (r - b > 0.35) & (g > 0.2) & (g < 0.75) & (r - g > 0.15)
    assert blue.sum() > 300 and orange.sum() > 300, (blue.sum(), orange.sum())
    # It plays: a second of (virtual) time earlier the arm was elsewhere.
    early = screenshot(run_dir / animate.ANIMATION_FILE, tmp_path / "early.png",
                       budget_ms=2000)
    moved = (np.abs(early - image).max(axis=2) > 0.1).sum()
    assert moved > 2000, moved


def test_an_animated_run_can_still_be_replaced_with_overwrite(tmp_path):
    """The page is recorded in the run's manifest, so --overwrite treats the
    directory as exactly a previous run's files."""
    out = tmp_path / "run"
    args = [sys.executable, "-m", "drake_admittance.cli", "run",
            "planar_saturation_comparison", "--scenario-text", "{final_time: 0.05}",
            "--out", str(out), "--animation"]
    first = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert first.returncode == 0, first.stderr
    assert (out / "animation.html").is_file()
    manifest = json.loads((out / "manifest.json").read_text())
    assert "animation.html" in manifest["files"]
    again = subprocess.run(args + ["--overwrite"], capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
