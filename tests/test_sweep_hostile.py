"""dusty sweep under hostile input: nothing lost, nothing touched, always bounded (issue 22).

Each test is the repro of one way a sweep once lost a file, ran without bound or printed a traceback.
Memory is capped with ``resource.setrlimit`` in a subprocess, so that a regression fails instead of
swapping; signals are real signals to real processes, with a timeout.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from conftest import ROOT
from test_sweep import make_sweep

from dusty_cli import sweeps
from dusty_cli.cli import app
from dusty_cli.errors import DustyError

PYTHON = sys.executable
LONG = (
    "apartments: [{generate: grid, width: 6, height: 6}]\nsettings: {alpha: [0.5, 0.9], episodes: 50000}\nseeds: 400\n"
)
SMALL = "apartments: [flats/triangle.yaml]\nsettings: {alpha: [0.5, 0.9], episodes: 20}\nseeds: 2\n"


def dusty(*args: str, cwd: Path, memory: int | None = None, **options) -> subprocess.Popen:
    """``dusty ARGS`` in a fresh process (its address space capped at ``memory`` bytes when given)."""
    code = "import sys; from dusty_cli.cli import main; sys.argv = ['dusty', *sys.argv[1:]]; main()"
    if memory is not None:
        code = f"import resource; resource.setrlimit(resource.RLIMIT_AS, ({memory}, {memory})); " + code
    env = {**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": "100"}
    return subprocess.Popen(
        [PYTHON, "-c", code, *args], cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, **options
    )


def finished(process: subprocess.Popen, timeout: float = 120) -> tuple[int, str, str]:
    out, err = process.communicate(timeout=timeout)
    return process.returncode, out.decode(), err.decode()


@pytest.fixture
def small(tmp_path, monkeypatch) -> Path:
    monkeypatch.chdir(tmp_path)
    return make_sweep(tmp_path, SMALL)


# ----------------------------------------------------------------------------
# Data lost or replaced


def test_a_file_that_is_not_results_is_never_shortened(small, runner):
    data = small.with_name("data.json")
    data.write_bytes(b'{"important": 1}')  # no newline at the end: the old repair cut it to nothing
    result = runner.invoke(app, ["sweep", "sweep.yaml", "--out", "data.json", "--jobs", "1"])
    assert (result.exit_code, result.stderr) == (
        1,
        "dusty: error: data.json:1: line 1 is not a sweep result; give another results file with --out, "
        "or move this one away\n",
    )
    assert data.read_bytes() == b'{"important": 1}'


def test_a_results_file_with_a_foreign_last_line_is_left_as_it_is(small):
    sweeps.sweep("sweep.yaml", jobs=1)
    results = small.with_name("sweep.results.jsonl")
    before = results.read_bytes() + b"not a torn result"
    results.write_bytes(before)
    with pytest.raises(DustyError, match=r":5: line 5 is not a sweep result"):
        sweeps.sweep("sweep.yaml", jobs=1)
    assert results.read_bytes() == before


@pytest.mark.parametrize(
    ("out", "what"),
    [("sweep.yaml", "the sweep file itself"), ("flats/triangle.yaml", "an apartment file of the sweep")],
)
def test_out_naming_an_input_is_refused(small, runner, out, what):
    before = (small.parent / out).read_bytes()
    result = runner.invoke(app, ["sweep", "sweep.yaml", "--out", out, "--jobs", "1"])
    assert (result.exit_code, result.stderr) == (
        1,
        f"dusty: error: {out}: is {what}, not a place for the results file; choose another --out\n",
    )
    assert (small.parent / out).read_bytes() == before


def test_out_equal_to_plot_is_refused_before_any_work(small, runner):
    result = runner.invoke(app, ["sweep", "sweep.yaml", "--out", "x.svg", "--plot", "./x.svg", "--jobs", "1"])
    assert (result.exit_code, result.stderr) == (
        2,
        "dusty: error: --plot x.svg: is the sweep's results file; choose another name for the chart\n",
    )
    assert not small.with_name("x.svg").exists() and not small.with_name("x.svg.times.jsonl").exists()


def test_a_second_sweep_onto_the_same_results_file_says_who_holds_it(small):
    import fcntl

    results = small.with_name("sweep.results.jsonl")
    with results.open("a") as held:
        fcntl.flock(held, fcntl.LOCK_EX)  # as a running sweep holds it
        with pytest.raises(DustyError) as raised:
            sweeps.sweep("sweep.yaml", jobs=1)
    assert str(raised.value) == (
        f"sweep.results.jsonl: another sweep (pid {os.getpid()} on {os.uname().nodename}) is writing this "
        "results file; wait for it to finish, or give another --out"
    )
    assert results.read_bytes() == b""
    assert sweeps.sweep(small, jobs=1).ran == 4  # the lock goes with the sweep that held it


def test_two_sweeps_at_once_one_runs_and_the_other_exits_1(tmp_path):
    make_sweep(tmp_path, LONG)
    first = dusty("sweep", "sweep.yaml", "--jobs", "1", cwd=tmp_path)
    try:
        results = tmp_path / "sweep.results.jsonl"
        _wait_for(lambda: _locked_by(results, first.pid))  # the file alone exists a moment before its lock
        code, _, err = finished(dusty("sweep", "sweep.yaml", "--jobs", "1", cwd=tmp_path))
        assert code == 1 and f"another sweep (pid {first.pid} on " in err and err.count("\n") == 1, err
    finally:
        first.send_signal(signal.SIGTERM)
        finished(first)


@pytest.mark.parametrize("kind", ["directory", "fifo", "device", "times-fifo"])
def test_outputs_that_are_not_files_are_refused_up_front(small, kind):
    out = {"directory": "adir", "fifo": "fifo", "device": "/dev/null", "times-fifo": "r.jsonl"}[kind]
    if kind == "directory":
        small.with_name("adir").mkdir()
    elif kind == "fifo":
        os.mkfifo(small.with_name("fifo"))
    elif kind == "times-fifo":
        os.mkfifo(small.with_name("r.times.jsonl"))
    what = {"directory": "a directory", "device": "a character device"}.get(kind, "a FIFO (a named pipe)")
    which = "timings file" if kind == "times-fifo" else "results file"
    shown = "r.times.jsonl" if kind == "times-fifo" else out
    there = Path("/dev/null.times.jsonl").exists()  # an old dusty made it; this one never does
    for check in (False, True):
        with pytest.raises(DustyError) as raised:
            sweeps.sweep(small, out=out, jobs=1, check=check)
        assert str(raised.value) == f"{shown}: is {what}, not a place for the {which}; choose another --out"
    assert Path("/dev/null.times.jsonl").exists() == there
    assert not small.with_name("r.jsonl").exists()


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/full"])
def test_endless_devices_are_never_read(small, device):
    process = dusty("sweep", "sweep.yaml", "--out", device, "--check", cwd=small.parent, memory=2 << 30)
    code, _, err = finished(process, timeout=60)
    assert (code, err) == (
        1,
        f"dusty: error: {device}: is a character device, not a place for the results file; choose another --out\n",
    )


def test_a_results_line_longer_than_the_limit_is_never_read_whole(small, monkeypatch):
    from dusty_cli.sweeps import results as store

    monkeypatch.setattr(store, "MAX_LINE_BYTES", 1000)
    small.with_name("sweep.results.jsonl").write_bytes(b'{"key":"' + b"a" * 5000)
    with pytest.raises(DustyError, match=r"sweep\.results\.jsonl:1: line 1 is not a sweep result"):
        sweeps.sweep("sweep.yaml", jobs=1)


# ----------------------------------------------------------------------------
# Results lines, checked field by field


def _damaged(line: dict, case: str) -> str:
    line = json.loads(json.dumps(line))
    if case == "text-error":
        line["max_error"] = "abc"
    elif case == "null-error":
        line["max_error"] = None
    elif case == "text-episodes":
        line["episodes_run"] = "x"
    elif case == "huge-error":
        line["max_error"] = 1e300
    elif case == "huge-count":
        line["steps"] = 2**70
    elif case == "list-digest":
        line["apartment"]["sha256"] = [line["apartment"]["sha256"]]
    elif case == "infinity":
        return json.dumps(line).replace(f'"max_error": {line["max_error"]}', '"max_error": Infinity')
    elif case == "nan":
        return json.dumps(line).replace(f'"max_error": {line["max_error"]}', '"max_error": NaN')
    elif case == "other-key":
        line["key"] = "0" * 32  # a line copied under another key
    elif case == "other-seed":
        line["seed_index"] = 1 - line["seed_index"]
    return json.dumps(line, separators=(",", ":"))


DAMAGE = [
    "text-error",
    "null-error",
    "text-episodes",
    "huge-error",
    "huge-count",
    "list-digest",
    "infinity",
    "nan",
    "other-key",
    "other-seed",
]


@pytest.mark.parametrize("case", [*DAMAGE, "latin-1", "deep"])
def test_a_damaged_results_line_is_one_line_for_sweep_and_check(small, runner, case):
    sweeps.sweep("sweep.yaml", jobs=1)
    results = small.with_name("sweep.results.jsonl")
    lines = results.read_bytes().splitlines(keepends=True)
    if case == "latin-1":
        bad = lines[1].replace(b'"name":"triangle"', b'"name":"caf\xe9"')
    elif case == "deep":
        bad = b"[" * 100_000 + b"]" * 100_000 + b"\n"
    else:
        bad = _damaged(json.loads(lines[1]), case).encode() + b"\n"
    results.write_bytes(lines[0] + bad + b"".join(lines[2:]))
    before = results.read_bytes()
    message = (
        "dusty: error: sweep.results.jsonl:2: line 2 is not a sweep result; give another results file with --out, "
        "or move this one away\n"
    )
    for args in (["--jobs", "1"], ["--check"], ["--json", "--jobs", "1"]):
        result = runner.invoke(app, ["sweep", "sweep.yaml", *args])
        assert (result.exit_code, result.stderr) == (1, message), args
    assert results.read_bytes() == before


def test_a_line_duplicated_under_another_key_does_not_count_as_a_run(small):
    sweeps.sweep("sweep.yaml", jobs=1)
    results = small.with_name("sweep.results.jsonl")
    first = json.loads(results.read_bytes().splitlines()[0])
    first["key"] = "f" * 32
    results.write_bytes(results.read_bytes() + json.dumps(first, separators=(",", ":")).encode() + b"\n")
    with pytest.raises(DustyError, match=r":5: line 5 is not a sweep result"):
        sweeps.sweep("sweep.yaml", jobs=1)


def test_sweep_json_is_strict_json(small):
    from dataclasses import replace

    from dusty_cli.text.render import dumps
    from dusty_cli.text.sweep import sweep_json

    report = sweeps.sweep("sweep.yaml", jobs=1)
    odd = replace(report.summary[0], max_error_median=float("nan"), max_error_max=float("inf"))
    text = dumps(sweep_json(replace(report, summary=(odd, *report.summary[1:]))))
    data = json.loads(text, parse_constant=lambda word: pytest.fail(f"{word} in sweep --json"))
    assert data["summary"][0]["max_error"]["median"] is None and data["summary"][0]["max_error"]["max"] is None


# ----------------------------------------------------------------------------
# The plan: counted, bounded, generated when needed


def test_a_plan_of_a_billion_combinations_is_refused_with_its_count_in_bounded_memory(tmp_path):
    values = ", ".join(str(1 + i) for i in range(1000))
    make_sweep(
        tmp_path,
        f"apartments: [flats/triangle.yaml]\nsettings:\n  episodes: [{values}]\n  max_steps: [{values}]\n"
        f"  seed: [{values}]\n",
    )
    code, _, err = finished(dusty("sweep", "sweep.yaml", "--check", cwd=tmp_path, memory=2 << 30), timeout=120)
    assert code == 1
    assert err == (
        "dusty: error: sweep.yaml:2:1: 'settings' makes 1,000,000,000 combinations, more than the 100,000 a sweep "
        "runs; list fewer values\n"
    )


def test_a_plan_of_too_many_runs_is_refused_with_its_count(small):
    small.write_text(
        "apartments: [flats/triangle.yaml, flats/square.yaml]\nsettings: {alpha: [0.5, 0.9]}\nseeds: 300000\n",
        encoding="utf-8",
    )
    with pytest.raises(DustyError) as raised:
        sweeps.load_sweep("sweep.yaml")
    assert str(raised.value) == (
        "sweep.yaml:1:13: the sweep makes 1,200,000 runs or more (2 apartments x 2 combinations x 300,000 seeds), "
        "more than the 1,000,000 a sweep runs; list fewer apartments, values or seeds"
    )


def test_a_long_list_of_values_is_checked_in_linear_time(small):
    values = ", ".join(f"0.{i:06d}1" for i in range(60_000))
    small.write_text(f"apartments: [flats/triangle.yaml]\nsettings: {{alpha: [{values}]}}\n", encoding="utf-8")
    code, out, err = finished(dusty("sweep", "sweep.yaml", "--check", "--json", cwd=small.parent), timeout=60)
    assert (code, err) == (0, "") and json.loads(out)["combinations"] == 60_000


def test_generated_apartments_are_made_where_their_runs_run(small):
    import tracemalloc

    specs = ", ".join(f"{{generate: grid, width: 150, height: 150, seed: {seed}}}" for seed in range(4))
    small.write_text(f"apartments: [{specs}]\n", encoding="utf-8")
    tracemalloc.start()
    try:
        plan = sweeps.load_sweep("sweep.yaml")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert [place.kept for place in plan.apartments] == [None] * 4
    assert [place.rooms for place in plan.apartments] == [22_500] * 4
    assert peak < 150 << 20, peak  # one grid's text and plan at a time (a parsed one takes several times that)
    assert plan.apartments[0].apartment.digest == plan.apartments[0].digest


# ----------------------------------------------------------------------------
# Signals and processes


def _children(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(child) for child in text.split()]


def _locked_by(results: Path, pid: int) -> bool:
    """Whether process ``pid`` holds the sweep's lock on ``results`` (as the second sweep would find it)."""
    from dusty_cli.sweeps import results as store

    try:
        handle = os.open(results, os.O_RDONLY)
    except FileNotFoundError:
        return False
    try:
        return store.lock_holder(handle) == pid
    finally:
        os.close(handle)


def _wait_for(condition, timeout: float = 60) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            pytest.fail("timed out")
        time.sleep(0.05)


def _gone(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return True
    return state in ("Z", "X")


linux_only = pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="reads /proc (Linux)")


@linux_only
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_stops_a_sweep_of_many_jobs_at_once_with_one_line(tmp_path, signum):
    make_sweep(tmp_path, LONG)
    process = dusty("sweep", "sweep.yaml", "--jobs", "64", cwd=tmp_path)
    _wait_for(lambda: len(_children(process.pid)) >= 2)
    workers = _children(process.pid)
    process.send_signal(signum)
    code, _, err = finished(process, timeout=10)
    assert len(workers) <= sweeps.JOBS_PER_CORE * sweeps.default_jobs()
    name = "interrupted" if signum == signal.SIGINT else "stopped by SIGTERM"
    assert err == (
        f"dusty: error: sweep {name}; the runs that finished are in the results file, run the same command "
        "again to resume\n"
    )
    assert code == (130 if signum == signal.SIGINT else 128 + signum)
    assert all(_gone(worker) for worker in workers)


@linux_only
def test_workers_die_with_their_parent(tmp_path):
    make_sweep(tmp_path, LONG)
    process = dusty("sweep", "sweep.yaml", "--jobs", "2", cwd=tmp_path)
    _wait_for(lambda: len(_children(process.pid)) == 2)
    workers = _children(process.pid)
    process.kill()
    finished(process)
    _wait_for(lambda: all(_gone(worker) for worker in workers), timeout=10)


@linux_only
@pytest.mark.parametrize("signum", [signal.SIGKILL, signal.SIGTERM])
def test_a_killed_worker_is_one_line(tmp_path, signum):
    make_sweep(tmp_path, LONG)
    process = dusty("sweep", "sweep.yaml", "--jobs", "2", cwd=tmp_path)
    _wait_for(lambda: len(_children(process.pid)) == 2)
    os.kill(_children(process.pid)[0], signum)
    code, _, err = finished(process, timeout=30)
    assert (code, err) == (
        1,
        f"dusty: error: a process of the sweep stopped unexpectedly (killed by {signal.Signals(signum).name}); "
        "the runs that finished are in the results file; run the sweep again to resume\n",
    )


def test_jobs_are_capped_at_a_multiple_of_the_cores_and_at_the_runs(small, monkeypatch):
    from dusty_cli.sweeps import engines

    monkeypatch.setattr(engines, "default_jobs", lambda: 2)
    assert engines.jobs_for(4096, 20) == 2 * sweeps.JOBS_PER_CORE
    assert engines.jobs_for(4096, 3) == 3
    assert engines.jobs_for(None, 100) == 2
    assert engines.jobs_for(1, 100) == 1
    assert sweeps.sweep(small, jobs=4096).ran == 4


# ----------------------------------------------------------------------------
# Dask


@pytest.mark.parametrize(
    ("address", "why"),
    [
        ("ucx://host:1234", "dusty connects to Dask schedulers over tcp, not ucx"),
        ("tls://host:8786", "dusty connects to Dask schedulers over tcp, not tls"),
        ("unix://", "dusty connects to Dask schedulers over tcp, not unix"),
        ("inproc://x", "an inproc address works only inside the Python process that started that cluster"),
        ("garbage", "a scheduler address is tcp://HOST:PORT"),
        ("tcp://", "a scheduler address is tcp://HOST:PORT"),
        ("tcp://host:0", "a scheduler address is tcp://HOST:PORT"),
    ],
)
def test_a_scheduler_address_dusty_cannot_use_is_one_line_at_once(small, runner, address, why):
    pytest.importorskip("distributed")
    result = runner.invoke(app, ["sweep", "sweep.yaml", "--scheduler", address])
    assert (result.exit_code, result.stderr) == (
        2,
        f"dusty: error: --scheduler {address!r}: {why}; give the address 'dask scheduler' prints, like "
        "tcp://HOST:8786\n",
    )
    assert not small.with_name("sweep.results.jsonl").exists()


def test_a_scheduler_that_goes_away_mid_sweep_is_one_line_and_the_runs_stay(tmp_path):
    pytest.importorskip("distributed")
    make_sweep(tmp_path, SMALL.replace("seeds: 2", "seeds: 40"))
    script = textwrap.dedent(
        """
        import sys
        import distributed
        from dusty_cli import sweeps
        cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                           dashboard_address=None)
        def progress(total):
            def told(done):
                if done >= 2 and cluster.status.name != "closed":
                    cluster.close()
            return told
        try:
            sweeps.sweep("sweep.yaml", scheduler=cluster.scheduler_address, progress=progress)
        except sweeps.SweepError as error:
            print(error)
        """
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([PYTHON, "-c", script], cwd=tmp_path, env=env, capture_output=True, timeout=120)
    said = done.stdout.decode()
    assert done.returncode == 0, done.stderr.decode()[-2000:]
    assert said.startswith(("lost the Dask scheduler (", "Dask workers died running the sweep (")), said
    assert said.endswith("the runs that finished are in the results file; run the sweep again to resume\n")
    kept = (tmp_path / "sweep.results.jsonl").read_bytes().splitlines()
    assert kept and all(sweeps.results.parse_line(line + b"\n") for line in kept)


def test_a_scheduler_that_is_not_there_is_one_line_and_a_prompt_exit(small):
    pytest.importorskip("distributed")
    import socket

    with socket.socket() as taken:  # bound, never listening: every connection is refused
        taken.bind(("127.0.0.1", 0))
        address = f"tcp://127.0.0.1:{taken.getsockname()[1]}"
        started = time.monotonic()
        code, out, err = finished(dusty("sweep", "sweep.yaml", "--scheduler", address, cwd=small.parent), timeout=60)
        seconds = time.monotonic() - started
    assert (code, out) == (1, "")
    assert err == (
        f"dusty: error: cannot reach the Dask scheduler at {address} (Timed out trying to connect to {address} "
        f"after {sweeps.engines.CONNECT_SECONDS} s); start one with 'dask scheduler' or check the address\n"
    )
    assert seconds < sweeps.engines.CONNECT_SECONDS + 20  # no wait for a client's teardown after the line
    assert not small.with_name("sweep.results.jsonl").exists()


@linux_only
def test_a_scheduler_process_killed_mid_sweep_is_one_line_from_the_command(tmp_path):
    pytest.importorskip("distributed")
    make_sweep(tmp_path, LONG)
    bin_dir = Path(PYTHON).parent
    if not (bin_dir / "dask").exists():
        pytest.skip("the dask command is not installed beside this Python")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "cwd": tmp_path, "env": env}
    address_file = tmp_path / "scheduler.json"
    scheduler = subprocess.Popen(
        [bin_dir / "dask", "scheduler", "--port", "0", "--no-dashboard", "--scheduler-file", address_file], **quiet
    )
    worker = None
    try:
        _wait_for(lambda: address_file.exists() and address_file.stat().st_size > 0)
        address = json.loads(address_file.read_text())["address"]
        worker = subprocess.Popen(
            [bin_dir / "dask", "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard"], **quiet
        )
        process = dusty("sweep", "sweep.yaml", "--scheduler", address, cwd=tmp_path)
        results = tmp_path / "sweep.results.jsonl"
        _wait_for(lambda: results.exists() and results.read_bytes().count(b"\n") >= 1)
        scheduler.kill()
        code, _, err = finished(process, timeout=60)
    finally:
        for child in (scheduler, worker):
            if child is not None and child.poll() is None:
                child.kill()
                child.wait(timeout=30)
    assert code == 1
    assert err.startswith("dusty: error: lost the Dask scheduler (") and err.count("\n") == 1, err
    assert err.endswith("); the runs that finished are in the results file; run the sweep again to resume\n")
    kept = results.read_bytes().splitlines()
    assert kept and all(sweeps.results.parse_line(line + b"\n") for line in kept)


# ----------------------------------------------------------------------------
# apartments: globs and what is not a file


def test_a_glob_through_symbolic_link_loops_ends(small):
    loop = small.with_name("loop")
    loop.mkdir()
    (loop / "self").symlink_to(loop)
    (loop / "up").symlink_to(small.parent)
    (loop / "a.yaml").write_text((small.parent / "flats" / "triangle.yaml").read_text(), encoding="utf-8")
    small.write_text("apartments: ['loop/**/*.yaml']\n", encoding="utf-8")
    plan = sweeps.load_sweep("sweep.yaml")
    assert [place.path for place in plan.apartments] == ["loop/a.yaml"]


def test_a_glob_never_takes_in_the_results_file(small):
    (small.parent / "flats" / "t.results.jsonl").write_text("", encoding="utf-8")
    small.write_text("apartments: ['flats/*']\n", encoding="utf-8")
    sweeps.sweep(small, jobs=1, out="flats/t.results.jsonl")
    again = sweeps.sweep(small, jobs=1, out="flats/t.results.jsonl")
    assert (again.ran, again.skipped) == (0, 2)


def test_a_glob_that_walks_too_far_is_refused(small, monkeypatch):
    from dusty_cli.sweeps import globs

    monkeypatch.setattr(globs, "MAX_ENTRIES", 3)
    small.write_text("apartments: ['**/*.yaml']\n", encoding="utf-8")
    with pytest.raises(DustyError) as raised:
        sweeps.load_sweep("sweep.yaml")
    assert (
        str(raised.value) == "sweep.yaml:1:14: '**/*.yaml' looks at more than 3 files and folders; narrow the pattern"
    )


@pytest.mark.parametrize(
    ("kind", "said"),
    [
        ("fifo", "is a FIFO (a named pipe), not an apartment file"),
        ("/dev/zero", "is a character device, not an apartment file"),
        ("loop", "a symbolic link loop"),
    ],
)
def test_an_apartment_that_is_not_a_file_gets_its_own_message(small, kind, said):
    if kind == "fifo":
        os.mkfifo(small.with_name("fifo"))
    elif kind == "loop":
        small.with_name("loop").symlink_to("loop")
    small.write_text(f"apartments: [{kind}]\n", encoding="utf-8")
    with pytest.raises(DustyError) as raised:
        sweeps.load_sweep("sweep.yaml")
    assert str(raised.value) == (
        f"sweep.yaml:1:14: '{kind}': {said}; give an apartment file (relative to the sweep file)"
    )


def test_the_command_line_names_the_scheduler_variable_the_engines_read():
    from dusty_cli.cli import sweep as command

    assert command.SCHEDULER_ENV == sweeps.SCHEDULER_ENV
