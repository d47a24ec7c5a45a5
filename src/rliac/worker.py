"""The warm worker: a local fork server that runs exploration jobs without start-up.

Every exploration run is a Snakemake job and a Python process of its own, which pays,
before its run, about a second of CPU that the run does not need: importing numpy,
numba and pandas, and loading numba's compiled kernels from their cache
(``benchmarks/bench_job_startup.py``).  Over the 1 480 runs of the ablation that is a
quarter of an hour on 2 cores.  The warm worker pays it once: a server process that has
imported the simulation and called its kernels forks, for each job, a child that runs
the job's function exactly as the job would have, and exits.  Each run stays a job of
its own (its own inputs, outputs, log, exit status, and the same bytes as without the
worker: a forked child starts from the server's state, in which nothing a run reads
from has been kept: every random choice is seeded by the run, and the kernels' scratch
is overwritten before it is read).

How it works
    A job's script calls :func:`submit` with the name of a task (:data:`TASKS`) and its
    arguments.  :func:`submit` connects to the server's Unix socket, sends the request
    (the arguments, the working directory, the environment and the job's standard
    output and error, as file descriptors) and waits for the child's exit status, which
    it returns; the script exits with it.  Without a server, :func:`submit` starts one
    in the background and returns None: the job runs in its own process as usual, and
    the next jobs find the server.  The server forks one child per job (Snakemake
    decides how many run at once), reaps them and sends each exit status to its
    client.  Before the first job of each kind (task, strategy, motivation and
    configuration) the server runs that job once itself on a short budget, into a
    temporary folder, so that its children find every kernel loaded; and it reads each
    set of input files once (:data:`INPUTS`), so that a child starts with them read.

What a job can rely on
    - The child's outputs are written atomically like any job's (:mod:`rliac.atomic`).
    - If the job's process is killed (Snakemake stopped, a job cancelled) the child
      sees the connection close (so does the server, which sends it SIGTERM too) and
      stops as on SIGTERM, by an exception: its temporary files are removed and nothing
      is renamed into place.  This holds even if the server is gone.  (Should that
      exception be lost, as one raised in a finalizer is, the child's watcher sends
      SIGTERM again, twice, then ends the process: nothing is renamed then either, at
      worst a hidden temporary file remains beside an output.)
    - If the server is gone (killed, or timed out) before it forked the child, the job
      runs in its own process; once the child exists, the job's exit status is the
      child's, or 1 with a message naming the worker if the child vanished without one.
    - The server holds no descriptor of the terminal or of the pipes that started it
      (standard input and output are ``/dev/null``, its own messages go to
      ``<socket>.log``), exits after :data:`IDLE_S` seconds without a job (environment
      variable ``RLIAC_WARM_WORKER_IDLE_S``), and is specific to the code and the
      interpreter: its socket's name is a hash of every source file of :mod:`rliac`,
      the Python executable and the environment variables that configure numba and
      the numerical libraries (:func:`worker_key`), so a changed checkout never runs
      in an old server.  Jobs with plugins named outside the package
      (``RLIAC_PLUGINS``, :mod:`rliac.explore.plugins`) are not sent to it: their
      files are not in the hash.

When it is used
    Only when the environment variable ``RLIAC_WARM_WORKER`` is ``1``.  The workflow
    sets it (``onstart``) when its jobs run on the machine of the Snakemake process
    (``workflow.local_exec``), unless it is ``0`` already (``RLIAC_WARM_WORKER=0
    snakemake ...`` turns the worker off), and sets it to ``0`` for any other executor:
    on a cluster, every job runs in its own process as always.  The sockets live in
    ``$RLIAC_WARM_WORKER_DIR`` or ``<tmp>/rliac-worker-<uid>`` (mode 0700; a folder
    that is not the user's own, or open to others, is not used).

A job run by the worker shows, in Snakemake's benchmark file, the wall time of the
job but only the client's CPU time and memory, not its child's (the child is the
server's); the job's log says which process ran it and the child's CPU time and largest
memory (which count the server's share before the fork, as for any forked process).
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import logging
import os
import resource
import selectors
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from collections import OrderedDict
from collections.abc import Mapping
from pathlib import Path
from typing import Any

ENV = "RLIAC_WARM_WORKER"
"""The environment variable that turns the worker on (``1``) or off (anything else)."""

DIR_ENV = "RLIAC_WARM_WORKER_DIR"
"""The environment variable naming the folder of the sockets (default: see module)."""

IDLE_ENV = "RLIAC_WARM_WORKER_IDLE_S"

IDLE_S = 60.0
"""Seconds without a job after which a server exits."""

TASKS: dict[str, tuple[str, str]] = {"simulate": ("rliac.explore.jobs", "simulate_job")}
"""Task name -> (module, function) the server imports and its children call."""

INPUTS: dict[str, tuple[str, tuple[str, ...]]] = {
    "simulate": (
        "load_world",
        ("graph_path", "frames_paths", "centroids_paths", "samples_paths"),
    )
}
"""Task name -> (function of the task's module that reads its inputs, the arguments it
takes): the server reads a job's inputs once, and passes what it read to the children
of every later job with the same input files (``world=``), unchanged since (size,
modification time and inode of each file)."""

MAX_INPUTS = 4
"""Sets of inputs the server keeps (the least recently used one is dropped)."""

WARM_BUDGET_S = 60.0
"""Simulated seconds of the run by which the server loads a kind of job's kernels."""

_NOT_KIND = (
    "seed",
    "out_table",
    "out_log",
    "graph_path",
    "frames_paths",
    "centroids_paths",
    "samples_paths",
)
"""Arguments that do not change which kernels a job calls (its seed, its files)."""
_KEY_ENV_PREFIXES = ("NUMBA_", "OMP_", "OPENBLAS_", "MKL_", "PYTHON")
_HEADER = struct.Struct("!Q")
_MAX_SOCKET_PATH = 107  # bytes of a Unix socket's path on Linux (sun_path, NUL excluded)
_SRC = Path(__file__).resolve().parents[1]  # the folder holding this rliac package


# --------------------------------------------------------------------------- naming
def enabled(environ: Mapping[str, str] | None = None) -> bool:
    """Whether jobs should ask a warm worker (``RLIAC_WARM_WORKER=1``)."""
    return (os.environ if environ is None else environ).get(ENV) == "1"


def configure_environment(local_exec: bool) -> None:
    """What the workflow does before its first job: ``RLIAC_WARM_WORKER=1`` when the jobs
    run on this machine, unless it is ``0`` already; ``0`` for any other executor."""
    if not local_exec:
        os.environ[ENV] = "0"
    elif os.environ.get(ENV) != "0":
        os.environ[ENV] = "1"


def worker_key() -> str:
    """A hash of what a server's state depends on: every source file of the package,
    the interpreter, and the environment variables that configure numba, the numerical
    libraries and Python (``NUMBA_*``, ``OMP_*``, ``OPENBLAS_*``, ``MKL_*``,
    ``PYTHON*``)."""
    h = hashlib.sha256()
    h.update(f"{sys.executable}\0{sys.version}\0{sys.prefix}\0".encode())
    for name in sorted(os.environ):
        if name.startswith(_KEY_ENV_PREFIXES):
            h.update(f"{name}={os.environ[name]}\0".encode())
    package = _SRC / "rliac"
    for path in sorted(package.rglob("*.py")):
        h.update(str(path.relative_to(package)).encode() + b"\0")
        h.update(path.read_bytes())
    return h.hexdigest()[:20]


def socket_dir(create: bool = True) -> Path | None:
    """The folder of the sockets, made (mode 0700) if missing; None if it is not this
    user's own or others may enter it."""
    default = Path(tempfile.gettempdir()) / f"rliac-worker-{os.getuid()}"
    d = Path(os.environ.get(DIR_ENV) or default)
    try:
        if create:
            d.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = d.stat()
    except OSError:
        return None
    if st.st_uid != os.getuid() or st.st_mode & 0o077:
        return None
    return d


# --------------------------------------------------------------------------- messages
def _send(conn: socket.socket, message: Mapping[str, Any], fds: list[int] | None = None) -> None:
    body = json.dumps(message).encode()
    header = _HEADER.pack(len(body))
    if fds:
        socket.send_fds(conn, [header], fds)
        conn.sendall(body)
    else:
        conn.sendall(header + body)


def _recv_exact(conn: socket.socket, n: int) -> bytes:
    chunks = []
    while n:
        chunk = conn.recv(n)
        if not chunk:
            raise EOFError("connection closed")
        chunks.append(chunk)
        n -= len(chunk)
    return b"".join(chunks)


def _recv(conn: socket.socket, with_fds: int = 0) -> tuple[dict[str, Any], list[int]]:
    if with_fds:
        header, fds, _, _ = socket.recv_fds(conn, _HEADER.size, with_fds)
        if not header:
            raise EOFError("connection closed")
        header += _recv_exact(conn, _HEADER.size - len(header))
    else:
        header, fds = _recv_exact(conn, _HEADER.size), []
    (size,) = _HEADER.unpack(header)
    return json.loads(_recv_exact(conn, size)), list(fds)


# --------------------------------------------------------------------------- client
def submit(task: str, kwargs: Mapping[str, Any], log_path: str | None) -> int | None:
    """Run task ``task`` (:data:`TASKS`) with keyword arguments ``kwargs`` (JSON values)
    in the warm worker, logging to ``log_path``.

    Returns the child's exit status (0: done), or None when no worker ran it: the worker
    is off, none is up (one is started for the next jobs), plugins are named outside the
    package (``RLIAC_PLUGINS``, :mod:`rliac.explore.plugins`: a server could hold an old
    version of them), or the server refused or vanished before it forked a child.  The
    caller then runs the task itself.
    """
    if not enabled() or task not in TASKS:
        return None
    if os.environ.get("RLIAC_PLUGINS", "").strip():
        return None  # modules from outside the package: the server's key cannot see them
    d = socket_dir()
    if d is None:
        return None
    try:
        key = worker_key()
    except OSError:
        return None
    path = d / f"{key}.sock"
    if len(os.fsencode(path)) + 16 > _MAX_SOCKET_PATH:  # the server binds a longer name first
        return None
    conn = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        conn.connect(str(path))
    except (FileNotFoundError, ConnectionRefusedError):
        conn.close()
        start_server(key)
        return None
    except OSError:
        conn.close()
        return None
    request = {
        "task": task,
        "kwargs": dict(kwargs),
        "log": None if log_path is None else str(log_path),
        "cwd": os.getcwd(),
        "env": dict(os.environ),
    }
    with conn:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
            _send(conn, request, [1, 2])
            reply, _ = _recv(conn)
        except (OSError, EOFError, ValueError, TypeError):
            return None  # no child was forked (or the arguments are not JSON): run it here
        if "pid" not in reply:
            return None  # refused
        pid = int(reply["pid"])
        while True:
            try:
                reply, _ = _recv(conn)
            except (OSError, EOFError, ValueError):
                print(
                    f"rliac error: the warm worker's child {pid} ended without an exit "
                    f"status (server log: {path}.log)",
                    file=sys.stderr,
                )
                return 1
            if "exit" in reply:
                return int(reply["exit"])


def start_server(key: str) -> None:
    """Start a server for ``key`` in the background (it exits at once if one is up)."""
    d = socket_dir()
    if d is None:
        return
    code = f"import sys; sys.path.insert(0, {str(_SRC)!r}); from rliac.worker import main; main()"
    with contextlib.suppress(OSError):
        with open(d / f"{key}.sock.log", "ab") as err:
            subprocess.Popen(
                [sys.executable, "-c", code, "serve", key],
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=err,
                start_new_session=True,
                close_fds=True,
                cwd="/",
            )


# --------------------------------------------------------------------------- child
_TERMINABLE = [False]
"""Whether SIGTERM stops the process (the server, a child running its job), or is
ignored (a child that has finished its job and is leaving)."""


_STOPPED = [0]
"""The exit status a SIGTERM set (0: none).  The exception it raises may reach the job's
caller as another one (a ``SystemError`` when it interrupts a compiled kernel's call), or
be lost (raised in a finalizer, whose exceptions Python ignores): a child's watcher sends
SIGTERM again, then ends the process (:func:`_watch_client`)."""

STOP_GRACE_S = 2.0
"""Seconds a child's watcher waits after each SIGTERM before the next one (three in
all), then it ends the process with ``os._exit``."""


def _terminate(signum, frame):  # noqa: ARG001
    if _TERMINABLE[0]:
        _STOPPED[0] = 128 + signum
        raise SystemExit(128 + signum)


def _watch_client(conn: socket.socket) -> None:
    """In a child: once its client has gone (the connection closed: the job's process was
    killed), stop the job as SIGTERM does, even if the server is gone too."""
    conn.settimeout(None)
    while True:
        try:
            data = conn.recv(1)
        except OSError:
            return
        if not data:
            for _ in range(3):
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(STOP_GRACE_S)
            os._exit(128 + signal.SIGTERM)  # the job did not stop: nothing was renamed


def _run_child(request: dict[str, Any], fds: list[int], inputs: Any = None) -> int:
    """In the forked child: become the job (descriptors, folder, environment), run it."""
    os.dup2(fds[0], 1)
    os.dup2(fds[1], 2)
    for fd in fds:
        os.close(fd)
    os.chdir(request["cwd"])
    os.environ.clear()
    os.environ.update(request["env"])
    from rliac.errors import RliacError
    from rliac.logs import configure

    logger = configure(request["log"], mode="a")  # after the job's own lines
    logger.info("run by the warm worker (server %d, child %d)", os.getppid(), os.getpid())
    module, name = TASKS[request["task"]]
    func = getattr(sys.modules[module], name)
    extra = {} if inputs is None else {"world": inputs}
    try:
        func(**request["kwargs"], logger=logger, **extra)
    except RliacError as exc:
        logger.error("%s", exc)
        print(f"rliac error: {exc}", file=sys.stderr)
        return 1
    except BaseException as exc:
        _TERMINABLE[0] = False  # another SIGTERM must not cut the report short
        if _STOPPED[0]:  # SIGTERM: the job's process is gone, or the server was stopped
            logger.error("stopped (exit status %d)", _STOPPED[0])
            return _STOPPED[0]
        if isinstance(exc, SystemExit):
            logger.error("stopped (exit status %s)", exc.code)
            return exc.code if isinstance(exc.code, int) else 1
        logger.exception("unexpected error")
        traceback.print_exc()
        return 1
    finally:
        usage = resource.getrusage(resource.RUSAGE_SELF)
        logger.info(
            "the warm worker's child used %.2f s of CPU, %d MiB at most",
            usage.ru_utime + usage.ru_stime,
            usage.ru_maxrss // 1024,
        )
        logging.shutdown()
    return 0


# --------------------------------------------------------------------------- server
class _Server:
    """The fork server's loop (one thread: a selector over the socket and the jobs)."""

    def __init__(self, key: str, d: Path, idle_s: float) -> None:
        self.key = key
        self.path = d / f"{key}.sock"
        self.idle_s = idle_s
        self.children: dict[int, socket.socket] = {}  # pid -> its client's connection
        self.warm: set[str] = set()
        self.read: OrderedDict[tuple, Any] = OrderedDict()  # inputs by their files' stat
        self.sel = selectors.DefaultSelector()
        self.listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        tmp = d / f"{key}.{os.getpid()}.tmp"
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        self.listener.bind(str(tmp))
        self.listener.listen(64)
        with contextlib.suppress(FileNotFoundError):
            self.path.unlink()  # a dead server's (we hold the lock)
        os.rename(tmp, self.path)
        self.inode = self.path.stat().st_ino
        self.sel.register(self.listener, selectors.EVENT_READ, None)
        self.last = time.monotonic()

    def owns_socket(self) -> bool:
        try:
            return self.path.stat().st_ino == self.inode
        except OSError:
            return False

    def loop(self) -> None:
        while True:
            for sk, _ in self.sel.select(timeout=0.2):
                if sk.fileobj is self.listener:
                    self.accept()
                else:
                    self.client_closed(sk.data)
            self.reap()
            if self.children:
                self.last = time.monotonic()
            elif time.monotonic() - self.last > self.idle_s or not self.owns_socket():
                return

    def accept(self) -> None:
        try:
            conn, _ = self.listener.accept()
        except OSError:
            return
        self.last = time.monotonic()
        fds: list[int] = []
        try:
            conn.settimeout(10.0)
            request, fds = _recv(conn, with_fds=2)
            if request.get("task") not in TASKS or len(fds) != 2:
                raise ValueError(f"bad request: task {request.get('task')!r}, {len(fds)} fds")
            inputs = self.inputs(request)
            self.warm_up(request, inputs)
            pid = os.fork()
        except Exception as exc:  # refuse: the client runs the job itself
            print(f"{time.strftime('%H:%M:%S')} refused a job: {exc!r}", file=sys.stderr)
            for fd in fds:
                os.close(fd)
            with contextlib.suppress(OSError):
                _send(conn, {"refused": repr(exc)})
            conn.close()
            return
        if pid == 0:  # the child: whatever happens, it ends in os._exit
            code = 1
            try:
                try:
                    _TERMINABLE[0] = True
                    self.sel.close()  # the child's descriptors only: nothing unregistered
                    self.listener.close()
                    for other in self.children.values():
                        other.close()
                    threading.Thread(target=_watch_client, args=(conn,), daemon=True).start()
                    code = _run_child(request, fds, inputs)
                finally:
                    _TERMINABLE[0] = False
                _send(conn, {"exit": code})
            except BaseException:  # noqa: S110 (the exit status says it)
                pass
            finally:
                os._exit(code)
        for fd in fds:
            os.close(fd)
        conn.settimeout(None)
        try:
            _send(conn, {"pid": pid})
        except OSError:
            os.kill(pid, signal.SIGTERM)
        self.children[pid] = conn
        self.sel.register(conn, selectors.EVENT_READ, pid)

    def client_closed(self, pid: int) -> None:
        """The client sends nothing after its request: a readable connection is closed."""
        conn = self.children.get(pid)
        if conn is None:
            return
        try:
            closed = not conn.recv(1, socket.MSG_PEEK)
        except OSError:
            closed = True
        self.sel.unregister(conn)  # data instead (a client out of protocol): the child watches
        if closed:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGTERM)

    def reap(self) -> None:
        while self.children:
            try:
                pid, status = os.waitpid(-1, os.WNOHANG)
            except ChildProcessError:
                return
            if pid == 0:
                return
            conn = self.children.pop(pid, None)
            if conn is None:
                continue
            code = os.waitstatus_to_exitcode(status)
            with contextlib.suppress(OSError, KeyError, ValueError):
                self.sel.unregister(conn)
            with contextlib.suppress(OSError):
                _send(conn, {"exit": code if code >= 0 else 128 - code})
            conn.close()

    def inputs(self, request: dict[str, Any]) -> Any:
        """The request's inputs as read by the server (:data:`INPUTS`), or None (the
        child reads them: no reader for the task, a file missing or unreadable)."""
        if request["task"] not in INPUTS:
            return None
        name, params = INPUTS[request["task"]]
        kwargs = request["kwargs"]
        args = {k: kwargs[k] for k in params}
        paths = []
        for value in args.values():
            paths += value if isinstance(value, list) else [value]
        try:
            stats = []
            for path in paths:
                st = os.stat(Path(request["cwd"], path))
                stats.append((str(path), st.st_size, st.st_mtime_ns, st.st_ino, st.st_dev))
        except (OSError, TypeError):
            return None
        key = (request["task"], request["cwd"], tuple(stats))
        if key in self.read:
            self.read.move_to_end(key)
            return self.read[key]
        module = sys.modules[TASKS[request["task"]][0]]
        here = os.getcwd()
        try:
            os.chdir(request["cwd"])
            value = getattr(module, name)(**args)
        except Exception:  # the child meets (and reports) the same error
            return None
        finally:
            os.chdir(here)
        self.read[key] = value
        while len(self.read) > MAX_INPUTS:
            self.read.popitem(last=False)
        return value

    def warm_up(self, request: dict[str, Any], inputs: Any = None) -> None:
        """Run the request's kind of job once on a short budget, into a temporary folder
        (every kernel that kind of job calls is then loaded in the server), on
        ``inputs`` (:meth:`inputs`: what the children get; a run only reads them) when
        the server has read them, else reading its own."""
        kwargs = dict(request["kwargs"])
        kind = {k: v for k, v in kwargs.items() if k not in _NOT_KIND}
        key = json.dumps([request["task"], kind], sort_keys=True, default=str)
        if key in self.warm:
            return
        self.warm.add(key)
        module, name = TASKS[request["task"]]
        func = getattr(sys.modules[module], name)
        if request["task"] == "simulate":
            sim = dict(kwargs["simulation"])
            budget = float(sim.get("time_budget_s", WARM_BUDGET_S))
            sim["time_budget_s"] = min(budget, WARM_BUDGET_S)
            kwargs["simulation"] = sim
        here = os.getcwd()
        quiet = logging.getLogger("rliac.worker.warm-up")
        quiet.addHandler(logging.NullHandler())
        quiet.propagate = False
        with tempfile.TemporaryDirectory(prefix="rliac-warm-") as tmp:
            kwargs["out_table"] = str(Path(tmp) / "run.tsv")
            kwargs["out_log"] = str(Path(tmp) / "run.mcap")
            try:
                os.chdir(request["cwd"])
                func(**kwargs, logger=quiet, **({} if inputs is None else {"world": inputs}))
            except Exception as exc:  # the child will meet (and report) the same error
                print(f"warm-up of {name} failed: {exc!r}", file=sys.stderr)
            finally:
                os.chdir(here)

    def close(self) -> None:
        if self.owns_socket():
            with contextlib.suppress(OSError):
                self.path.unlink()
        self.sel.close()
        self.listener.close()


def serve(key: str, idle_s: float | None = None) -> int:
    """Serve jobs on the socket of ``key`` until idle for ``idle_s`` seconds (default
    ``RLIAC_WARM_WORKER_IDLE_S`` or :data:`IDLE_S`).  Returns 0 at once if another
    server holds ``key`` or if ``key`` is not this code's (:func:`worker_key`)."""
    d = socket_dir()
    if d is None:
        return 0
    lock = open(d / f"{key}.lock", "w")  # noqa: SIM115 (held for the server's life)
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return 0  # another server is up (or starting)
    if worker_key() != key:
        return 0
    if idle_s is None:
        idle_s = float(os.environ.get(IDLE_ENV) or IDLE_S)
    _TERMINABLE[0] = True
    signal.signal(signal.SIGTERM, _terminate)  # inherited by the children
    import importlib

    for module, _ in TASKS.values():
        importlib.import_module(module)
    server = _Server(key, d, idle_s)
    print(f"{time.strftime('%H:%M:%S')} server {os.getpid()} up on {server.path}", file=sys.stderr)
    try:
        server.loop()
    finally:
        server.close()
        print(f"{time.strftime('%H:%M:%S')} server {os.getpid()} down", file=sys.stderr)
    return 0


def main(argv: list[str] | None = None) -> None:
    """``python -c '...main()' serve KEY``: what :func:`start_server` runs."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2 or args[0] != "serve":
        raise SystemExit("usage: serve KEY")
    raise SystemExit(serve(args[1]))
