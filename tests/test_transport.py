"""A results directory as bytes (results/transport.py) and its delivery on
the driver (studies/delivery.py): what arrives is what the worker wrote,
verified against its manifest, or the run is failed with the reason."""

from __future__ import annotations

import json
import os

import pytest

from drake_admittance.results.store import MANIFEST_FILE, read_manifest, write_manifest
from drake_admittance.results.transport import (
    MAX_PACKAGE_BYTES,
    TransportError,
    pack,
    package_size,
    unpack,
)
from drake_admittance.studies.delivery import deliver, deliver_into
from drake_admittance.studies.executor import Executor, Task
from drake_admittance.studies.tasks import sized_results_task


def results_dir(path, files=None):
    path.mkdir()
    for rel, data in (files or {"log.npz": b"\x00\x01" * 100, "metrics.json": b"{}",
                                "figures/a.png": b"png"}).items():
        (path / rel).parent.mkdir(parents=True, exist_ok=True)
        (path / rel).write_bytes(data)
    write_manifest(path, "run", "ok")
    return path


def ok_result(package):
    return {"status": "ok", "metrics": {"x": 1}, "error": "", "wall_time": 1.0,
            "warnings": [], "package": package}


def test_a_package_unpacks_to_the_same_files(tmp_path):
    source = results_dir(tmp_path / "src")
    package = pack(source)
    assert set(package["files"]) == {"log.npz", "metrics.json", "figures/a.png"}
    assert package_size(package) == sum(p.stat().st_size for p in source.rglob("*")
                                        if p.is_file())
    manifest = unpack(package, tmp_path / "dst")
    assert manifest == read_manifest(source)
    for rel in package["files"]:
        assert (tmp_path / "dst" / rel).read_bytes() == (source / rel).read_bytes()


def _forged(package, **changes):
    forged = dict(package, files=dict(package["files"]))
    forged.update(changes)
    return forged


@pytest.mark.parametrize("damage, message", [
    (lambda p: _forged(p, files={**p["files"], "log.npz": b"\x00\x02" * 100}),
     "log.npz arrived with another size or checksum"),
    (lambda p: _forged(p, files={**p["files"], "log.npz": b"short"}),
     "log.npz arrived with another size or checksum"),
    (lambda p: _forged(p, files={k: v for k, v in p["files"].items() if k != "metrics.json"}),
     "lacks metrics.json"),
    (lambda p: _forged(p, files={**p["files"], "extra.txt": b"x"}),
     "a file its manifest does not list: extra.txt"),
    (lambda p: _forged(p, manifest=b"not json"), "manifest is damaged"),
    (lambda p: {"files": {}}, "holds no results package"),
])
def test_a_damaged_package_is_refused_naming_what(tmp_path, damage, message):
    package = damage(pack(results_dir(tmp_path / "src")))
    with pytest.raises(TransportError, match=message):
        unpack(package, tmp_path / "dst")


def test_a_name_outside_the_directory_is_refused_and_nothing_is_written_there(tmp_path):
    package = pack(results_dir(tmp_path / "src"))
    manifest = json.loads(package["manifest"])
    manifest["files"]["../escaped"] = manifest["files"].pop("metrics.json")
    forged = _forged(package, manifest=json.dumps(manifest).encode())
    forged["files"]["../escaped"] = forged["files"].pop("metrics.json")
    (tmp_path / "box").mkdir()
    with pytest.raises(TransportError, match="outside its directory"):
        unpack(forged, tmp_path / "box" / "dst")
    assert not (tmp_path / "box" / "escaped").exists()


def test_the_size_limit_is_inclusive(tmp_path):
    at = results_dir(tmp_path / "at", {"log.npz": b"\x00" * MAX_PACKAGE_BYTES})
    assert package_size(pack(at)) > MAX_PACKAGE_BYTES  # the manifest rides along
    over = results_dir(tmp_path / "over", {"log.npz": b"\x00" * (MAX_PACKAGE_BYTES + 1)})
    with pytest.raises(TransportError, match=r"64\.0 MiB, over the 64\.0 MiB a task may send"):
        pack(over)


def test_deliver_publishes_a_verified_directory(tmp_path):
    source = results_dir(tmp_path / "src")
    result = deliver(ok_result(pack(source)), tmp_path / "runs" / "r0000")
    assert result["status"] == "ok" and "package" not in result
    assert result["bytes"] > 0
    published = tmp_path / "runs" / "r0000"
    assert read_manifest(published)["files"] == read_manifest(source)["files"]
    assert [p.name for p in (tmp_path / "runs").iterdir()] == ["r0000"]  # no temporaries


def test_deliver_fails_a_run_whose_files_are_damaged_or_missing(tmp_path):
    package = pack(results_dir(tmp_path / "src"))
    package["files"]["log.npz"] = b"tampered"
    result = deliver(ok_result(package), tmp_path / "runs" / "r0000")
    assert result["status"] == "failed"
    assert "did not reach the driver" in result["error"] and "log.npz" in result["error"]
    assert not (tmp_path / "runs" / "r0000").exists()
    assert list((tmp_path / "runs").iterdir()) == []
    missing = deliver(ok_result(None), tmp_path / "runs" / "r0001")
    assert missing["status"] == "failed" and "returned no files" in missing["error"]
    member = deliver_into(ok_result(package), tmp_path / "member")
    assert member["status"] == "failed" and not (tmp_path / "member").exists()


def test_a_package_at_the_size_limit_travels_through_dask(tmp_path):
    with Executor(1) as ex:
        results = ex.map([
            Task("at", "", "", function=sized_results_task, args=(MAX_PACKAGE_BYTES,)),
            Task("over", "", "", function=sized_results_task, args=(MAX_PACKAGE_BYTES + 1,)),
        ])
    at = deliver(results["at"], tmp_path / "at")
    assert at["status"] == "ok", at["error"]
    assert (tmp_path / "at" / "log.npz").stat().st_size == MAX_PACKAGE_BYTES
    assert MANIFEST_FILE in os.listdir(tmp_path / "at")
    over = deliver(results["over"], tmp_path / "over")
    assert over["status"] == "failed" and "over the 64.0 MiB" in over["error"]
    assert not (tmp_path / "over").exists()
