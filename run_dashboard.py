#!/usr/bin/env python3
"""Start the spurdyn dashboard: `python run_dashboard.py [--host 127.0.0.1] [--port 8080] [--preset NAME|FILE]`.

Open the printed address in a browser. Ctrl-C stops the server. See docs/dashboard.md.
"""
from __future__ import annotations

import argparse
import ipaddress
import contextlib
import os
import signal
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT))
os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="run_dashboard.py", description="spurdyn dashboard: live nonlinear gear dynamics in a browser.")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to bind (default 127.0.0.1, this machine only). Anyone who can reach another "
                        "address can view AND control the dashboard: there is no login.")
    p.add_argument("--port", type=int, default=8080, help="TCP port (default 8080); a busy port is an error")
    p.add_argument("--preset", default=None,
                   help="preset name (python -m solver presets) or a TOML file, e.g. one exported by the dashboard")
    p.add_argument("--speed", type=float, default=None, help="initial speed Ω = ω_mesh/ω_n (default 1.0)")
    p.add_argument("--no-animation", action="store_true", help="start with the 3D animation off (slow machines)")
    p.add_argument("--present", action="store_true",
                   help="start in presentation mode: large text, thick lines, colour-blind-safe colours, a layout "
                        "for a 1280x720 projector (the 'Presentation mode' toggle switches it)")
    c = p.add_argument_group("classroom (docs/classroom.md)")
    c.add_argument("--mode", choices=("shared", "private"), default="shared",
                   help="shared: one state for everyone (lecture, review); private: each browser its own sandbox")
    c.add_argument("--presenter-key", default=None, metavar="auto",
                   help="shared mode: 'auto' generates a key (>= 128 bits) and prints it once to the terminal "
                        "(never to a redirected output). A literal key here is refused: every user sees it in "
                        "`ps`; use --presenter-key-file or SPURDYN_PRESENTER_KEY. Off loopback, a key is "
                        "generated if none is given")
    c.add_argument("--presenter-key-file", default=None, metavar="FILE",
                   help="shared mode: read the presenter key from FILE (a regular file, at most 4 KB, first line)")
    c.add_argument("--max-clients", type=int, default=None, metavar="N",
                   help="at most N browsers; the next one gets a 'dashboard full' notice")
    c.add_argument("--state-file", default=None, metavar="FILE",
                   help="shared mode: save the settings here on change and restore them at start")
    c.add_argument("--workers", type=int, default=1, metavar="N",
                   help="private mode: solver processes per lane (point solves, sweeps), default 1")
    c.add_argument("--time-limit-s", type=float, default=120.0, metavar="S",
                   help="a solver job running longer is stopped and reported, its process restarted (default 120)")
    return p


def _presenter_key(args, loopback: bool) -> tuple[str | None, bool]:
    """(key or None, generated?) from --presenter-key auto / --presenter-key-file / SPURDYN_PRESENTER_KEY.

    SPURDYN_PRESENTER_KEY is removed from os.environ here, whatever the mode: the solver processes are spawned
    with this process's environment and must not inherit the key."""
    from dashboard.classroom.access import generate_key
    from dashboard.classroom.key_source import MIN_KEY_CHARS, read_key_file
    from solver.validation import InputError

    env_key = os.environ.pop("SPURDYN_PRESENTER_KEY", None)
    if args.mode == "private":
        for flag, value in (("--presenter-key", args.presenter_key), ("--presenter-key-file", args.presenter_key_file)):
            if value is not None:
                raise InputError(flag, "only applies to --mode shared (private sandboxes have no presenter)")
        return None, False
    if args.presenter_key is not None and args.presenter_key != "auto":
        raise InputError("--presenter-key", "takes only 'auto': a key on the command line is visible to every "
                                            "user in `ps`; use --presenter-key-file FILE or SPURDYN_PRESENTER_KEY")
    if args.presenter_key is not None and args.presenter_key_file is not None:
        raise InputError("--presenter-key-file", "give either it or --presenter-key auto, not both")
    if args.presenter_key_file is not None:
        return read_key_file(args.presenter_key_file), False
    key = env_key
    if key is not None and key != "auto" and len(key.strip()) < MIN_KEY_CHARS:
        raise InputError("SPURDYN_PRESENTER_KEY", f"has {len(key.strip())} characters, at least {MIN_KEY_CHARS} "
                                                  f"needed (or 'auto')")
    if args.presenter_key == "auto" or key == "auto" or (key is None and not loopback):
        return generate_key(), True
    return key, False


def _open_terminal():
    """The controlling terminal for writing, or None (a service, a detached session): a generated key goes
    there only, never to standard output, which may be a log file."""
    try:
        return open("/dev/tty", "w", encoding="utf-8")
    except OSError:
        return None


def _print_key_once(tty, key: str) -> None:
    tty.write(f"Presenter key: {key}\n  (printed once, to this terminal only, not logged; enter it in the "
              f"Presenter panel to take control)\n")
    tty.close()


def _check_state_file(path: Path) -> None:
    """A path the server can write its state to, or InputError (exit 2) now rather than a failure per write.
    A file there that cannot be read (a FIFO, a link to a device, bad JSON) is not an error: it is reported
    and replaced by the first write (docs/classroom.md)."""
    import tempfile

    from solver.validation import InputError

    if path.is_dir():
        raise InputError("--state-file", f"is a directory: {path} (give a file name in it)")
    parent = path.absolute().parent
    if not parent.is_dir():
        raise InputError("--state-file", f"directory does not exist: {parent}")
    try:  # what each write does: a temporary file in that directory, then a rename
        fd, probe = tempfile.mkstemp(prefix=path.name + ".", suffix=".probe", dir=parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        raise InputError("--state-file", f"cannot write in {parent}: {err.strerror or err}") from None


def _is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


class _StopRequest:
    """Ctrl-C (SIGINT) or SIGTERM, turned into one clean stop.

    Both are handled explicitly: a shell that starts a program in the background (a script's `cmd &`, a CI runner)
    sets SIGINT to "ignore", and Python keeps an inherited "ignore", so "Ctrl-C stops" would silently not hold; a
    service manager stops with SIGTERM, which by default kills without closing. A signal during the start only
    records the request (the threads being started are then closed once the start is done); a second signal, or one
    while serving, interrupts the wait at once."""

    def __init__(self):
        self.requested = False
        self.serving = False

    def handle(self, signum, frame):
        again = self.requested
        self.requested = True
        if self.serving or again:
            raise KeyboardInterrupt

    @contextlib.contextmanager
    def installed(self):
        before = {sig: signal.signal(sig, self.handle) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield self
        finally:
            for sig, handler in before.items():
                signal.signal(sig, handler)

    def wait(self) -> None:
        """Return once a stop is requested (at once if one came during the start)."""
        try:
            self.serving = True
            while not self.requested:
                # short naps: a process-directed signal may be taken by one of the server's threads, and then
                # Python runs the handler only when the main thread next wakes (a long sleep hung the stop)
                time.sleep(0.25)
        except KeyboardInterrupt:
            pass
        finally:
            self.serving = False


def main(argv: list[str] | None = None) -> int:
    with _StopRequest().installed() as stop:
        return _main(argv, stop)


def _main(argv: list[str] | None, stop: _StopRequest) -> int:
    args = build_parser().parse_args(argv)
    from solver.validation import InputError, in_range

    try:
        if not 1 <= args.port <= 65535:
            raise InputError("--port", f"must be in 1..65535, got {args.port}")
        if not args.host.strip():
            raise InputError("--host", "must be an address, got an empty string (that would mean every interface)")
        if args.preset is not None and not args.preset.strip():
            raise InputError("--preset", "must be a preset name or a TOML file, got an empty string")
        if args.max_clients is not None and args.max_clients < 1:
            raise InputError("--max-clients", f"must be >= 1, got {args.max_clients}")
        if not 1 <= args.workers <= 64:
            raise InputError("--workers", f"must be in 1..64, got {args.workers}")
        in_range("--time-limit-s", args.time_limit_s, lo=0.5, hi=86400.0, unit="s")
        if args.state_file is not None:
            if args.mode != "shared":
                raise InputError("--state-file", "only applies to --mode shared")
            _check_state_file(Path(args.state_file).expanduser())
        key, generated = _presenter_key(args, _is_loopback(args.host))
        from dashboard.app import serve
        from dashboard.case_library import CaseLibrary
        from dashboard.export import read_dashboard_comments
        from presets import DEFAULT_PRESET
        from solver.textfile import read_input_text

        preset, extra, view = args.preset or DEFAULT_PRESET, {}, {}
        path = Path(preset)
        if path.suffix == ".toml" or path.exists():
            if not path.is_file():
                raise InputError("--preset", f"file not found: {path}")
            label = CaseLibrary.label_for_file(str(path))
            extra[label] = str(path)
            view = read_dashboard_comments(read_input_text(path, "--preset"))  # bounded, regular file, UTF-8
            preset = label
        speed = args.speed if args.speed is not None else view.get("speed", 1.0)
        speed = in_range("--speed", speed, lo=0.05, hi=5.0)
        if not _is_loopback(args.host):
            if key:
                print(f"WARNING: binding to {args.host}: anyone who can reach this address can view the dashboard; "
                      f"CONTROL needs the presenter key, which travels unencrypted (no TLS). Prefer 127.0.0.1 "
                      f"behind an authenticating TLS proxy.", file=sys.stderr)
            else:
                print(f"WARNING: binding to {args.host}: anyone who can reach this address can view and CONTROL "
                      f"the dashboard (there is no authentication). Prefer 127.0.0.1 behind an authenticating "
                      f"proxy.", file=sys.stderr)
        tty = _open_terminal() if generated else None
        if generated and tty is None:
            from dashboard.app import port_is_free

            if not port_is_free(args.host, args.port):  # the more basic problem first
                raise InputError("--port", f"{args.port} is already in use on {args.host}; choose another port")
            raise InputError("--presenter-key", "a generated key can only be shown on a terminal and there is "
                                                "none; give the key with --presenter-key-file FILE or "
                                                "SPURDYN_PRESENTER_KEY")
        dash = serve(host=args.host, port=args.port, preset=preset, speed=speed, animation=not args.no_animation,
                     extra_presets=extra, view=view, mode=args.mode, presenter_key=key,
                     max_clients=args.max_clients, state_file=args.state_file, workers=args.workers,
                     time_limit_s=args.time_limit_s, present=args.present)
    except InputError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # e.g. an address that is not on this machine
        print(f"error: cannot serve on {args.host}:{args.port}: {err}", file=sys.stderr)
        return 2
    try:  # from here on every way out closes the server, its worker processes and the state file
        shown = "localhost" if args.host in ("127.0.0.1", "localhost") else args.host
        if generated:
            _print_key_once(tty, key)
        how = f"{args.mode} mode" + (", presenter key set" if key else "") + (
            f", at most {args.max_clients} browsers" if args.max_clients else "")
        print(f"spurdyn dashboard on http://{shown}:{dash.port}/  (preset {preset}, Ω = {speed:g}; {how}; "
              f"Ctrl-C stops)", flush=True)
        stop.wait()
    except KeyboardInterrupt:  # a second signal before the wait began
        pass
    finally:
        dash.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
