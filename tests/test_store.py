"""The results directory as a store that never loses data: manifests and
--overwrite, races for one --out, partial results beside complete ones,
SIGTERM, stale temporary directories, failures at t = 0, unwritable and
nameless --out, damaged results, numpy warnings, the umask and symlinks.

Each test runs the command line (mostly in a subprocess) on a 0.05 s
horizon of the planar arm and checks the exit code, the one stderr line
and what is on disk afterwards."""

import contextlib
import errno
import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from drake_admittance.diagram import simulate as simulate_module
from drake_admittance.results import store
from drake_admittance.results.directory import ResultsError, load_results
from drake_admittance.results.store import MANIFEST_FILE, clean_stale
from drake_admittance.runs import run as run_module

from cli_helpers import one_line, run_main

PLANAR = "planar_saturation_comparison"
SHORT = "{final_time: 0.05, transient: 0}"
LONG = "{final_time: 1000.0, transient: 0}"
PREFIX = "drake-admittance: "


def run_args(out, *extra, text=SHORT):
    return ["run", PLANAR, "--scenario-text", text, "--out", str(out), "--no-figures",
            *map(str, extra)]


def cli(*args, cwd=None, umask=None):
    return subprocess.run(
        [sys.executable, "-m", "drake_admittance.cli", *map(str, args)],
        capture_output=True, text=True, cwd=cwd, timeout=300,
        preexec_fn=(lambda: os.umask(umask)) if umask is not None else None,
    )


def popen(*args):
    return subprocess.Popen(
        [sys.executable, "-m", "drake_admittance.cli", *map(str, args)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)






def tree(directory: Path) -> dict[str, str]:
    """Every entry below ``directory``: files by checksum, directories and
    symlinks by kind."""
    out = {}
    for root, dirs, files in os.walk(directory):
        for d in dirs:
            out[os.path.relpath(os.path.join(root, d), directory)] = "dir"
        for f in files:
            path = Path(root) / f
            rel = os.path.relpath(path, directory)
            out[rel] = ("link" if path.is_symlink()
                        else hashlib.sha256(path.read_bytes()).hexdigest())
    return out


def no_temporaries(parent: Path) -> None:
    """Nothing named like a run's temporary entries is left in ``parent``."""
    left = [p.name for p in parent.iterdir()
            if p.name.startswith(".") and p.name.endswith((".tmp", ".old", ".probe"))]
    assert left == []


def assert_complete_run(directory: Path) -> None:
    results = load_results(directory)
    assert results.ok and results.t[-1] == pytest.approx(0.05)
    manifest = json.loads((directory / MANIFEST_FILE).read_text())
    on_disk = sorted(p.relative_to(directory).as_posix() for p in directory.rglob("*")
                     if p.is_file() and p.name != MANIFEST_FILE)
    assert sorted(manifest["files"]) == on_disk


def wait_for(predicate, proc, timeout=120.0):
    deadline = time.monotonic() + timeout
    while not predicate():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.05)


# ------------------------------------------------------------------ 1. manifest


def test_overwrite_refuses_a_directory_that_only_looks_like_a_run(tmp_path):
    d = tmp_path / "d"
    (d / "src").mkdir(parents=True)
    for name in ("scenario.yaml", "metrics.json", "precious.txt"):
        (d / name).write_text(name)
    (d / "src" / "main.c").write_text("int main;")
    before = tree(tmp_path)
    proc = cli(*run_args(d, "--overwrite"))
    assert proc.returncode == 2
    line = one_line(proc.stderr)
    assert f"{d}: --out: is a non-empty directory that does not hold a previous run" in line
    assert "precious.txt" in line and "src/" in line
    assert tree(tmp_path) == before


def test_overwrite_replaces_only_exactly_a_previous_run(tmp_path):
    out = tmp_path / "r"
    assert cli(*run_args(out)).returncode == 0
    assert_complete_run(out)
    (out / "notes.md").write_text("my notes")
    before = tree(tmp_path)
    proc = cli(*run_args(out, "--overwrite"))
    assert proc.returncode == 2
    assert one_line(proc.stderr).endswith(
        f"{out}: --out: holds files that are not the previous run's (notes.md); "
        "refusing to replace it")
    assert tree(tmp_path) == before
    # A file of the run changed since is not the run's any more either.
    (out / "notes.md").unlink()
    with open(out / "metrics.json", "a") as f:
        f.write(" ")
    proc = cli(*run_args(out, "--overwrite"))
    assert proc.returncode == 2 and "metrics.json (modified)" in one_line(proc.stderr)
    # Exactly the run's files (one removed is fine): replaced.
    (out / "metrics.json").write_text(json.dumps({"status": "ok"}))
    manifest = json.loads((out / MANIFEST_FILE).read_text())
    manifest["files"]["metrics.json"]["size"] = (out / "metrics.json").stat().st_size
    manifest["files"]["metrics.json"]["sha256"] = hashlib.sha256(
        (out / "metrics.json").read_bytes()).hexdigest()
    (out / MANIFEST_FILE).write_text(json.dumps(manifest))
    (out / "log.npz").unlink()
    proc = cli(*run_args(out, "--overwrite"))
    assert proc.returncode == 0, proc.stderr
    assert_complete_run(out)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


def test_overwrite_of_a_comparison_refuses_foreign_member_files(tmp_path):
    out = tmp_path / "cmp"
    args = ["compare", PLANAR, "--comparison", "planar_saturation", "--scenario-text", SHORT,
            "--out", out, "--no-figures", "--workers", "1"]
    assert cli(*args).returncode == 0
    for member in ("planar_no_saturation", "planar_saturation_compensated"):
        assert_complete_run(out / member)
    (out / "planar_no_saturation" / "mine.txt").write_text("x")
    before = tree(tmp_path)
    proc = cli(*args, "--overwrite")
    assert proc.returncode == 2
    assert "(planar_no_saturation/mine.txt); refusing to replace it" in one_line(proc.stderr)
    assert tree(tmp_path) == before
    (out / "planar_no_saturation" / "mine.txt").unlink()
    # Remade figures are recorded in the manifests: still exactly a previous run.
    assert cli("plot", out).returncode == 0
    assert (out / "planar_no_saturation" / "tracking_error.png").is_file()
    assert cli(*args, "--overwrite").returncode == 0
    no_temporaries(tmp_path)


# ------------------------------------------------------------------ 2. races


def test_a_target_that_appears_during_the_run_is_not_replaced(tmp_path, monkeypatch):
    out = tmp_path / "out"
    real_simulate = run_module.simulate
    winner = {}

    def simulate_while_another_run_finishes(*args, **kwargs):
        log = real_simulate(*args, **kwargs)
        proc = cli(*run_args(out))  # a second run takes the target meanwhile
        assert proc.returncode == 0, proc.stderr
        winner["tree"] = tree(out)
        return log

    monkeypatch.setattr(run_module, "simulate", simulate_while_another_run_finishes)
    code, err = run_main(run_args(out))
    assert code == 2
    line = one_line(err)
    assert f"{out}: --out: appeared while this run was simulating; this run's result was " \
           "kept in " in line
    kept = Path(line.rsplit(" kept in ", 1)[1])
    assert kept.parent == tmp_path and kept.name.startswith("out.conflict-")
    assert tree(out) == winner["tree"]
    assert_complete_run(out)
    assert_complete_run(kept)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["out", kept.name])


def test_two_processes_racing_for_one_new_out_lose_nothing(tmp_path):
    out = tmp_path / "out"
    procs = [popen(*run_args(out)) for _ in range(2)]
    results = [(p.wait(timeout=300), p.communicate()[1]) for p in procs]
    codes = sorted(code for code, _ in results)
    assert codes == [0, 2], results
    assert_complete_run(out)
    loser = next(err for code, err in results if code == 2)
    line = one_line(loser)
    if " kept in " in line:  # the runs overlapped: the loser's result is kept
        assert "--out: appeared while this run was simulating" in line
        kept = Path(line.rsplit(" kept in ", 1)[1])
        assert_complete_run(kept)
        expected = sorted(["out", kept.name])
    else:  # the second started after the first had finished
        assert line.endswith("holds a previous run; pass --overwrite to replace it")
        expected = ["out"]
    assert sorted(p.name for p in tmp_path.iterdir()) == expected


# ------------------------------------------------------------------ 3. partial results


def test_a_partial_run_never_replaces_a_complete_one(tmp_path):
    out = tmp_path / "r"
    assert cli(*run_args(out)).returncode == 0
    before = tree(out)
    proc = cli(*run_args(out, "--overwrite", "--wall-time-limit", "1e-4",
                         text="{final_time: 1000.0, transient: 0}"))
    assert proc.returncode == 1
    line = one_line(proc.stderr, "drake-admittance: simulation timed out: ")
    assert line.endswith(f"; the complete earlier result in {out} was kept")
    kept = Path(line.split(": ")[2])
    assert kept.parent == tmp_path and kept.name.startswith("r.timeout-")
    assert tree(out) == before
    assert json.loads((kept / "metrics.json").read_text())["status"] == "timeout"
    assert json.loads((kept / MANIFEST_FILE).read_text())["status"] == "timeout"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["r", kept.name])


# ------------------------------------------------------------------ 4. SIGTERM


def test_sigterm_stops_the_run_like_ctrl_c(tmp_path):
    out = tmp_path / "long"
    proc = popen(*run_args(out, text=LONG))
    try:
        wait_for(lambda: list(tmp_path.glob(".long.*.tmp")), proc)
        time.sleep(0.5)
        proc.send_signal(signal.SIGTERM)
        _, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143
    line = one_line(stderr, "drake-admittance: simulation interrupted: ")
    assert line.endswith("interrupted (SIGTERM)")
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "interrupted" and "SIGTERM" in metrics["error"]
    with np.load(out / "log.npz") as log:
        assert 0 < log["t"][-1] < 1000.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long"]


# ------------------------------------------------------------------ 5. stale leftovers


def _start_time(pid):
    stat = Path(f"/proc/{pid}/stat").read_text()
    return stat[stat.rindex(")") + 2:].split()[19]


def test_the_next_run_removes_stale_temporaries_of_its_target_only(tmp_path):
    out = tmp_path / "out"
    proc = popen(*run_args(out, text=LONG))
    try:
        wait_for(lambda: list(tmp_path.glob(".out.*.tmp")), proc)
        proc.kill()  # SIGKILL: no handler runs
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    killed = list(tmp_path.glob(".out.*.tmp"))
    assert len(killed) == 1
    me, started = os.getpid(), _start_time(os.getpid())
    reused = tmp_path / f".out.{me}.{int(started) + 1}.0123abcd.tmp"  # pid reused since
    alive = tmp_path / f".out.{me}.{started}.0123abcd.tmp"  # its owner still runs
    not_ours = tmp_path / ".out.backup.tmp"
    other_target = tmp_path / f".other.{me}.{int(started) + 1}.0123abcd.tmp"
    for d in (reused, alive, not_ours, other_target):
        d.mkdir()
        (d / "f").write_text("x")
    proc = cli(*run_args(out))
    assert proc.returncode == 0, proc.stderr
    assert_complete_run(out)
    assert not killed[0].exists() and not reused.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["out", alive.name, not_ours.name, other_target.name])


def test_an_earlier_result_moved_aside_by_a_killed_run_is_restored(tmp_path):
    out = tmp_path / "out"
    assert cli(*run_args(out)).returncode == 0
    before = tree(out)
    aside = tmp_path / f".out.{os.getpid()}.1.0123abcd.old"
    out.rename(aside)
    assert clean_stale(out) == [aside]
    assert tree(out) == before and not aside.exists()


# ------------------------------------------------------------------ 8. failure at t = 0


def test_a_nan_payload_position_is_bad_input_naming_the_field(tmp_path):
    """Refused before anything is built or written (a run that does fail at
    t = 0 is the next test's)."""
    out = tmp_path / "nan"
    text = ("{plant: {robot: planar, payload_position: [.nan, 0, 0], payload_mass: 1.0}, "
            "final_time: 0.05, transient: 0}")
    proc = cli(*run_args(out, text=text))
    assert proc.returncode == 2, proc.stderr
    assert "plant.payload_position[0]" in one_line(proc.stderr, "drake-admittance: error: ")
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_a_system_raising_at_initialization_fails_the_run_cleanly(tmp_path, monkeypatch):
    class FailingSimulator(simulate_module.Simulator):
        def Initialize(self, *args, **kwargs):
            raise RuntimeError("a system failed to initialize")

    monkeypatch.setattr(simulate_module, "Simulator", FailingSimulator)
    out = tmp_path / "init"
    code, err = run_main(run_args(out))
    assert code == 1
    assert one_line(err, "drake-admittance: simulation failed: ") == (
        f"drake-admittance: simulation failed: {out}: at t = 0 s: RuntimeError: "
        "a system failed to initialize")
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["status"] == "failed" and metrics["simulated_time_reached"] == 0.0
    assert not (out / "log.npz").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["init"]


def test_finite_prefix_of_empty_logs():
    signals = {"t": np.empty(0), "q": np.empty((0, 2)), "weights_norm": np.empty((0, 3))}
    prefix, non_finite = simulate_module.finite_prefix(signals)
    assert not non_finite
    assert {k: v.shape for k, v in prefix.items()} == {k: v.shape for k, v in signals.items()}


# ------------------------------------------------------------------ 10. unwritable --out


@contextlib.contextmanager
def tmpfs(path: Path, options: str):
    path.mkdir()
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(path)],
                          capture_output=True)
    if proc.returncode != 0:
        pytest.skip("cannot mount a tmpfs here")
    try:
        yield path
    finally:
        subprocess.run(["umount", str(path)], check=True)


def _check_refused_at_once(proc, out, expected):
    assert proc.returncode == 2
    line = one_line(proc.stderr)
    assert line.startswith(f"drake-admittance: error: {out}: --out: ") and expected in line


def test_out_below_a_file_or_under_proc_is_refused_at_once(tmp_path):
    (tmp_path / "file").write_text("x")
    out = tmp_path / "file" / "out"
    _check_refused_at_once(cli(*run_args(out)), out, f"{tmp_path / 'file'} is not a directory")
    _check_refused_at_once(cli(*run_args("/proc/out")), "/proc/out", "cannot write in /proc")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_out_on_a_read_only_or_full_filesystem_is_refused_at_once(tmp_path):
    with tmpfs(tmp_path / "ro", "size=64k,ro") as ro:
        _check_refused_at_once(cli(*run_args(ro / "out")), ro / "out",
                               "Read-only file system")
    with tmpfs(tmp_path / "full", "size=16k") as full:
        (full / "fill").write_bytes(b"\0" * 16384)
        _check_refused_at_once(cli(*run_args(full / "out")), full / "out",
                               "No space left on device")
        assert sorted(p.name for p in full.iterdir()) == ["fill"]


def test_a_disk_filling_up_during_the_write_keeps_the_old_results(tmp_path):
    # Room for one result (and the writability probe) but not for two.
    with tmpfs(tmp_path / "disk", "size=28k") as disk:
        out = disk / "r"
        assert cli(*run_args(out)).returncode == 0
        before = tree(disk)
        proc = cli(*run_args(out, "--overwrite"))
        assert proc.returncode == 1
        assert one_line(proc.stderr) == (
            f"drake-admittance: error: {out}: could not write the results: "
            "No space left on device")
        assert tree(disk) == before


def test_a_write_error_after_the_run_keeps_the_old_results(tmp_path, monkeypatch):
    out = tmp_path / "r"
    assert cli(*run_args(out)).returncode == 0
    before = tree(tmp_path)

    def disk_full(*args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(run_module, "write_metrics", disk_full)
    code, err = run_main(run_args(out, "--overwrite"))
    assert code == 1
    assert one_line(err) == (f"drake-admittance: error: {out}: could not write the results: "
                             "No space left on device")
    assert tree(tmp_path) == before


# ------------------------------------------------------------------ 11. nameless --out


@pytest.mark.parametrize("out", [".", ""])
def test_out_without_a_name_of_its_own_is_refused_at_once(tmp_path, out):
    (tmp_path / "keep.txt").write_text("x")
    proc = cli(*run_args(out), cwd=tmp_path)
    assert proc.returncode == 2
    assert one_line(proc.stderr) == (
        f"drake-admittance: error: --out: must name a directory to create or replace, got "
        f"'{out}'")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.txt"]


@pytest.mark.parametrize("out", ["..", "/", "a/.."])
def test_other_nameless_outs_are_refused(tmp_path, monkeypatch, out):
    monkeypatch.chdir(tmp_path)
    code, err = run_main(run_args(out))
    assert code == 2
    assert one_line(err) == (
        f"drake-admittance: error: --out: must name a directory to create or replace, got "
        f"'{out}'")
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ 13. damaged results


def _truncate_log(d):
    data = (d / "log.npz").read_bytes()
    (d / "log.npz").write_bytes(data[: len(data) // 2])


def _garbage_log(d):
    (d / "log.npz").write_bytes(b"\x93NUMPY garbage \xff" * 10)


def _text_log(d):
    with open(d / "log.npz", "wb") as f:
        np.savez(f, t=np.array(["a", "b"]))


DAMAGES = {
    "truncated log.npz": ("log.npz", _truncate_log),
    "garbage log.npz": ("log.npz", _garbage_log),
    "non-numeric log.npz": ("log.npz", _text_log),
    "metrics.json a list": ("metrics.json", lambda d: (d / "metrics.json").write_text("[1]")),
    "non-UTF-8 scenario.yaml": ("scenario.yaml",
                                lambda d: (d / "scenario.yaml").write_bytes(b"\xff\xfe: 1")),
}


@pytest.fixture(scope="module")
def good_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("good") / "r"
    assert cli(*run_args(out)).returncode == 0
    return out


@pytest.mark.parametrize("damage", list(DAMAGES))
def test_damaged_results_are_one_line_errors_naming_the_file(good_run, tmp_path, damage):
    import shutil

    d = tmp_path / "r"
    shutil.copytree(good_run, d)
    file, spoil = DAMAGES[damage]
    spoil(d)
    before = tree(tmp_path)
    proc = cli("plot", d)
    assert proc.returncode == 2
    assert one_line(proc.stderr).startswith(f"drake-admittance: error: {d / file}: ")
    assert tree(tmp_path) == before
    with pytest.raises(ResultsError, match=str(d / file)):
        load_results(d)


def test_a_comparison_json_without_scenarios_is_a_one_line_error(good_run, tmp_path):
    import shutil

    shutil.copytree(good_run, tmp_path / "c" / "r")
    (tmp_path / "c" / "comparison.json").write_text("{}")
    before = tree(tmp_path)
    proc = cli("plot", tmp_path / "c")
    assert proc.returncode == 2
    assert one_line(proc.stderr) == (
        f"drake-admittance: error: {tmp_path / 'c' / 'comparison.json'}: scenarios: "
        "must be a non-empty list of member names")
    assert tree(tmp_path) == before


# ------------------------------------------------------------------ 16. numpy warnings


def test_a_diverging_run_prints_no_numpy_warnings(tmp_path):
    out = tmp_path / "div"
    text = ("{final_time: 2.0, transient: 0, controller: !AdaptiveNNConfig {K_v: [1000.0]}, "
            "simulator: {integration_scheme: explicit_euler, use_error_control: false, "
            "max_step_size: 0.05}}")
    proc = cli("run", PLANAR, "--scenario-name", "planar_no_saturation", "--scenario-text",
               text, "--out", out, "--no-figures")
    assert proc.returncode == 1
    lines = proc.stderr.strip().splitlines()
    assert all(line.startswith(PREFIX) for line in lines), proc.stderr
    assert [ln for ln in lines if not ln.startswith(PREFIX + "warning: ")] == [
        ln for ln in lines if ln.startswith(f"{PREFIX}simulation failed: {out}: ")]
    assert len(lines) >= 1 and "RuntimeWarning" not in proc.stderr
    assert json.loads((out / "metrics.json").read_text())["status"] == "failed"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["div"]


# ------------------------------------------------------------------ 17. umask, symlinks


def test_results_respect_the_umask(tmp_path):
    out = tmp_path / "r"
    assert cli(*run_args(out), umask=0o027).returncode == 0
    assert out.stat().st_mode & 0o777 == 0o750
    assert {p.stat().st_mode & 0o777 for p in out.iterdir()} == {0o640}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]


def test_a_symlinked_out_is_written_through(tmp_path):
    real = tmp_path / "real"
    link = tmp_path / "link"
    link.symlink_to(real)  # dangling: the run creates its target
    proc = cli(*run_args(link))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == str(link)
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert_complete_run(real)
    proc = cli(*run_args(link, "--overwrite"))
    assert proc.returncode == 0, proc.stderr
    assert link.is_symlink()
    assert_complete_run(real)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link", "real"]


# ------------------------------------------------------------------ publishing


@pytest.fixture(params=["renameat2", "plain renames"])
def renames(request, monkeypatch):
    """Publishing with the kernel's renameat2, and with its fallback."""
    if request.param == "plain renames":
        monkeypatch.setattr(store, "_renameat2", None)
    elif store._renameat2 is None:
        pytest.skip("no renameat2 here")


def _pending(target, content, **kwargs):
    pending = store.PendingDir(target, **kwargs)
    (pending.path / "metrics.json").write_text(content)
    return pending


def test_publish_new_replace_keep_and_conflict(tmp_path, renames):
    t = tmp_path / "t"
    assert _pending(t, "a").publish("ok") == (t, "")
    assert (t / "metrics.json").read_text() == "a"
    assert json.loads((t / MANIFEST_FILE).read_text())["files"]["metrics.json"]["size"] == 1
    assert _pending(t, "bb", overwrite=True).publish("ok") == (t, "")
    assert (t / "metrics.json").read_text() == "bb"
    # A partial result is kept beside the complete one.
    kept, note = _pending(t, "partial", overwrite=True).publish("failed")
    assert kept.name.startswith("t.failed-") and (kept / "metrics.json").read_text() == "partial"
    assert note == f"the complete earlier result in {t} was kept"
    assert (t / "metrics.json").read_text() == "bb"
    # A directory appearing under the target name during the run is not replaced.
    u = tmp_path / "u"
    pending = _pending(u, "mine")
    u.mkdir()
    (u / "theirs.txt").write_text("theirs")
    with pytest.raises(store.PublishConflict, match="appeared while this run was simulating"
                       ) as conflict:
        pending.publish("ok")
    assert (conflict.value.kept / "metrics.json").read_text() == "mine"
    assert sorted(p.name for p in u.iterdir()) == ["theirs.txt"]
    # An empty directory appearing there is as good as none.
    v = tmp_path / "v"
    pending = _pending(v, "v")
    v.mkdir()
    assert pending.publish("ok") == (v, "")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["t", kept.name, "u", conflict.value.kept.name, "v"])


def test_plot_into_a_read_only_directory_is_one_line(good_run, tmp_path):
    import shutil

    with tmpfs(tmp_path / "ro", "size=1m") as fs:
        shutil.copytree(good_run, fs / "r")
        before = tree(fs)
        subprocess.run(["mount", "-o", "remount,ro", str(fs)], check=True)
        proc = cli("plot", fs / "r")
        assert proc.returncode == 1
        assert one_line(proc.stderr).startswith(
            f"drake-admittance: error: {fs / 'r'}: could not write the figures: "
            "Read-only file system")
        assert tree(fs) == before


def test_files_added_during_the_replacement_are_kept(tmp_path, renames, monkeypatch):
    t = tmp_path / "t"
    _pending(t, "a").publish("ok")
    pending = _pending(t, "b", overwrite=True)
    real_swap = store._swap

    def swap_after_another_program_writes(new, target):
        (target / "late.txt").write_text("late")  # after the check, before the move
        return real_swap(new, target)

    monkeypatch.setattr(store, "_swap", swap_after_another_program_writes)
    path, note = pending.publish("ok")
    assert path == t and (t / "metrics.json").read_text() == "b"
    kept = Path(note.rsplit(" kept in ", 1)[1])
    assert kept.name.startswith("t.previous-")
    assert (kept / "late.txt").read_text() == "late"
    assert (kept / "metrics.json").read_text() == "a"
