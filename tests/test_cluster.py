"""Studies on a cluster that shares no disk with the driver: a hand-started
``dask scheduler`` and one ``dask worker`` in a mount namespace of its own,
with a tmpfs over the sweep's parent directory, so the worker cannot see
the driver's ``--out`` (as a Kubernetes pod without a shared volume).
Results must come back through Dask, complete and verified.

Needs ``unshare --mount`` as root; where that is not permitted the cluster
tests are skipped with the reason."""

from __future__ import annotations

import csv
import os
import shutil
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from drake_admittance.results.store import foreign_files, read_manifest
from drake_admittance.studies.executor import THREAD_ENV

from cli_helpers import one_line, run_main

BIN = Path(sys.executable).parent
PLANAR = ("base: {file: planar_saturation_comparison, scenario: planar_saturation_uncompensated,"
          " overrides: {final_time: %s}}\n")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _unshare_problem() -> str | None:
    if shutil.which("unshare") is None:
        return "unshare (util-linux) is not installed"
    probe = subprocess.run(["unshare", "--mount", "sh", "-c", "mount -t tmpfs tmpfs /mnt"],
                           capture_output=True, text=True, timeout=30)
    if probe.returncode != 0:
        return f"unshare --mount with a tmpfs is not permitted here: {probe.stderr.strip()}"
    return None


def _wait_for(predicate, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.2)
    raise AssertionError(f"timed out waiting for {what}")


class Cluster:
    def __init__(self, root: Path):
        self.hidden = root / "study"  # the driver's --out parent; a tmpfs on the worker
        self.hidden.mkdir()
        (self.hidden / "driver-only").write_text("the worker must not see this\n")
        self.address = f"tcp://127.0.0.1:{_free_port()}"
        env = dict(os.environ, DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="1")
        self.scheduler = subprocess.Popen(
            [str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port",
             self.address.rsplit(":", 1)[1], "--no-dashboard"],
            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        worker = (f"mount -t tmpfs tmpfs '{self.hidden}' && exec '{BIN / 'dask'}' worker "
                  f"{self.address} --nthreads 1 --nworkers 1 --host 127.0.0.1 "
                  "--no-dashboard --death-timeout 60")
        self.worker = subprocess.Popen(["unshare", "--mount", "sh", "-c", worker],
                                       env=dict(env, **THREAD_ENV),
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        from distributed import Client

        self.client = _wait_for(lambda: self._client(Client), 60, "the scheduler")
        self.client.wait_for_workers(1, timeout=120)

    def _client(self, Client):
        try:
            return Client(self.address, timeout="2s")
        except OSError:
            return None

    def worker_pids(self) -> list[int]:
        return list(self.client.run(os.getpid).values())

    def close(self):
        self.client.close()
        for proc in (self.worker, self.scheduler):
            proc.terminate()
        for proc in (self.worker, self.scheduler):
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    problem = _unshare_problem()
    if problem:
        print(f"skipping the cluster tests: {problem}")
        pytest.skip(problem)
    c = Cluster(tmp_path_factory.mktemp("cluster"))
    try:
        yield c
    finally:
        c.close()


def _verified(directory: Path) -> dict:
    """The manifest of a results directory that holds exactly its files."""
    manifest = read_manifest(directory)
    assert manifest is not None, f"{directory}: no valid manifest"
    assert manifest["files"], directory
    assert foreign_files(directory, manifest) == [], directory
    for rel in manifest["files"]:
        assert (directory / rel).is_file(), f"{directory / rel} missing"
    return manifest


def _rows(out: Path) -> list[dict]:
    with open(out / "results.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_the_worker_cannot_see_the_drivers_directory(cluster):
    seen = cluster.client.run(os.listdir, str(cluster.hidden))
    assert list(seen.values()) == [[]], seen
    assert (cluster.hidden / "driver-only").is_file()


def test_a_sweep_on_the_cluster_brings_every_run_directory_back(cluster):
    spec = cluster.hidden / "spec.yaml"
    spec.write_text(PLANAR % 0.3 + textwrap.dedent("""\
        parameters: {saturation.tau_max: {values: [0.5, 1.0, 1.65]}}
        metrics: [tracking_error.rms]
        """))
    out = cluster.hidden / "sweep"
    code, err = run_main(["sweep", spec, "--out", out, "--scheduler", cluster.address,
                          "--no-figures"])
    assert code == 0, err
    assert "Dask dashboard" not in err  # this scheduler runs without one
    rows = _rows(out)
    assert [r["status"] for r in rows] == ["ok"] * 3, rows
    for row in rows:
        manifest = _verified(out / "runs" / row["id"])
        assert {"log.npz", "metrics.json", "scenario.yaml"} <= set(manifest["files"])
        assert float(row["tracking_error.rms[0]"]) > 0
    # Nothing of the sweep was written where the worker could see it.
    assert list(cluster.client.run(os.listdir, str(cluster.hidden)).values()) == [[]]


def test_a_comparison_on_the_cluster_brings_every_member_back(cluster):
    out = cluster.hidden / "cmp"
    code, err = run_main(["compare", "planar_saturation_comparison", "--comparison",
                          "planar_saturation", "--scenario-text", "{final_time: 0.3}",
                          "--scheduler", cluster.address, "--out", out])
    assert code == 0, err
    _verified(out)
    members = [d for d in out.iterdir() if d.is_dir()]
    assert len(members) == 3, members
    for member in members:
        _verified(member)
    assert any(p.suffix == ".png" for p in out.iterdir())  # the overlaid figures


def test_a_worker_killed_mid_sweep_leaves_every_row(cluster, tmp_path):
    spec = cluster.hidden / "long.yaml"
    spec.write_text(PLANAR % 3.0 + textwrap.dedent("""\
        parameters: {saturation.tau_max: {values: [0.5, 1.0, 1.65, 2.0]}}
        """))
    out = cluster.hidden / "killed"
    driver = subprocess.Popen(
        [sys.executable, "-m", "drake_admittance.cli", "sweep", str(spec), "--out", str(out),
         "--scheduler", cluster.address, "--no-figures"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for(lambda: (out / "results.csv").is_file() and any(
            r["status"] == "ok" for r in _rows(out)), 240, "the first finished run")
        time.sleep(0.5)  # the next run is under way
        for pid in cluster.worker_pids():
            os.kill(pid, signal.SIGKILL)
        stdout, stderr = driver.communicate(timeout=400)
    finally:
        driver.kill()
    rows = _rows(out)
    assert len(rows) == 4, rows
    assert all(r["status"] in ("ok", "crashed") for r in rows), rows
    assert sum(r["status"] == "ok" for r in rows) >= 1
    for row in rows:
        if row["status"] == "ok":
            _verified(out / "runs" / row["id"])
        else:
            assert row["error"], row
    cluster.client.wait_for_workers(1, timeout=120)  # the nanny started a new worker


# ------------------------------------------------------------- bad input


def test_a_scheduler_that_refuses_is_one_line_after_a_bounded_wait(tmp_path):
    from drake_admittance.studies.executor import CONNECT_TIMEOUT

    spec = tmp_path / "spec.yaml"
    spec.write_text(PLANAR % 0.2 + "parameters: {saturation.tau_max: {values: [1.0]}}\n")
    start = time.monotonic()
    code, err = run_main(["sweep", spec, "--out", tmp_path / "out", "--scheduler",
                          f"tcp://127.0.0.1:{_free_port()}"])
    elapsed = time.monotonic() - start
    assert code == 2
    assert "--scheduler tcp://127.0.0.1:" in one_line(err)
    assert elapsed < CONNECT_TIMEOUT + 15, elapsed
    assert not (tmp_path / "out").exists()  # nothing written before the cluster answered


@pytest.mark.parametrize("content, what", [
    (None, "cannot read it"),
    ("{}", "holds no scheduler address"),
    ("not json", "holds no scheduler address"),
])
def test_a_bad_scheduler_file_is_one_line(tmp_path, content, what):
    path = tmp_path / "scheduler.json"
    if content is not None:
        path.write_text(content)
    code, err = run_main(["compare", "planar_saturation_comparison", "--comparison",
                          "planar_saturation", "--out", tmp_path / "out",
                          "--scheduler-file", path])
    assert code == 2
    line = one_line(err)
    assert f"--scheduler-file {path}: {what}" in line, line


def test_dashboard_without_bokeh_is_one_line_naming_the_extra(tmp_path, monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "bokeh" else real(name, *a))
    spec = tmp_path / "spec.yaml"
    spec.write_text(PLANAR % 0.2 + "parameters: {saturation.tau_max: {values: [1.0]}}\n")
    code, err = run_main(["sweep", spec, "--out", tmp_path / "out", "--dashboard"])
    assert code == 2
    assert "pip install 'drake_admittance[dashboard]'" in one_line(err)
    assert not (tmp_path / "out").exists()


def test_dashboard_prints_its_url_and_serves_the_page(tmp_path):
    """With bokeh (the dashboard extra) the local cluster's dashboard runs on
    this machine; its URL is printed and the page is Dask's status page. (A
    headless browser shows only the page's frame: bokeh's plots need the
    live websocket that Chromium's virtual time does not drive.)"""
    import re
    import urllib.request

    pytest.importorskip("bokeh")
    spec = tmp_path / "spec.yaml"
    spec.write_text(PLANAR % 0.1 + "parameters: {saturation.tau_max: {values: [1.0]}}\n")
    seen = {}

    def fetch(url):
        with urllib.request.urlopen(url, timeout=30) as page:
            seen[url] = page.read().decode("utf-8", "replace")

    from drake_admittance.studies.spec import parse_spec
    from drake_admittance.studies.sweep import run_sweep

    run_sweep(parse_spec(spec.read_text()), tmp_path / "out", dashboard=True,
              on_dashboard=fetch, figures=False, progress=False)
    (url, page), = seen.items()
    assert re.fullmatch(r"http://127\.0\.0\.1:\d+/status", url), url
    assert "Dask Diagnostic UI" in page and "Task Stream" in page


def test_a_users_arm_travels_with_its_tasks(cluster):
    """A sweep over a user's URDF (with a mesh it references) that only the
    driver has: the model's files go with each task, and each run's
    scenario.yaml keeps the driver's path."""
    from test_arms import ARM_URDF, OBJ, USER_SCENARIO

    arm = cluster.hidden / "my_arm"
    (arm / "meshes").mkdir(parents=True)
    (arm / "meshes" / "link.obj").write_text(OBJ)
    (arm / "meshes" / "link.mtl").write_text("newmtl a\nKd 1 1 1\n")
    (arm / "arm3.urdf").write_text(ARM_URDF.replace(
        '<sphere radius="0.03"/>', '<mesh filename="meshes/link.obj"/>'))
    (arm / "arm.yaml").write_text(USER_SCENARIO.replace("final_time: 3.0", "final_time: 0.3")
                                  .replace("transient: 0.5", "transient: 0.1")
                                  + "  plant: {robot: {file: arm3.urdf}}\n")
    spec = arm / "spec.yaml"
    spec.write_text(f"base: {{file: {arm / 'arm.yaml'}, scenario: arm}}\n"
                    "parameters: {observer.K_p: {values: [5.0, 10.0]}}\n")
    out = cluster.hidden / "arm_sweep"
    code, err = run_main(["sweep", spec, "--out", out, "--scheduler", cluster.address,
                          "--no-figures"])
    assert code == 0, err
    rows = _rows(out)
    assert [r["status"] for r in rows] == ["ok", "ok"], rows
    for row in rows:
        _verified(out / "runs" / row["id"])
        assert str(arm / "arm3.urdf") in (out / "runs" / row["id"] / "scenario.yaml").read_text()
    assert list(cluster.client.run(os.listdir, str(cluster.hidden)).values()) == [[]]
