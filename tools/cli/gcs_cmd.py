"""``duv gcs``: the ground station (live view and recording, commands, parameters, science-log download).

    duv gcs [--connect udp:127.0.0.1:14550] [--rrd FILE | --spawn | --serve] [--key KEYFILE] [--duration S]
        [--signing-store FILE] [--reset-signing-store]
    duv gcs cmd mode NAME | cmd abort | cmd mission start | cmd arm [--force] | cmd disarm [--force]
    duv gcs param list | param get NAME | param set NAME VALUE
    duv gcs log download FILE
    duv gcs mission upload FILE | mission download FILE

``--connect udp:HOST:PORT`` listens there (the default 127.0.0.1:14550 is where the vehicle sends, like
QGroundControl and MAVProxy); ``udpout:HOST:PORT`` sends to a vehicle listening there. Exit codes: 0 done /
accepted, 1 refused or timed out (one line on stderr says which), 2 bad input.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Any

from firmware_py.udp_link import UdpLink, open_udp_link
from protocol.mavlink.signing import load_key
from userinput.errors import ConfigError

DEFAULT_CONNECT = "udp:127.0.0.1:14550"
#: Wall-clock seconds between console status lines and recording flushes.
STATUS_EVERY_S = 0.5
FLUSH_EVERY_S = 1.0


def _common(p: argparse.ArgumentParser, top: bool) -> None:
    # on the subcommands the defaults are SUPPRESSed so `duv gcs --key K cmd ...` keeps the parent's value
    d = (lambda v: v) if top else (lambda v: argparse.SUPPRESS)
    p.add_argument(
        "--connect",
        default=d(DEFAULT_CONNECT),
        metavar="udp:HOST:PORT",
        help=f"listen on udp:HOST:PORT (default {DEFAULT_CONNECT}) or send to udpout:HOST:PORT",
    )
    p.add_argument("--key", default=d(None), metavar="KEYFILE", help="MAVLink 2 signing key file")
    p.add_argument(
        "--signing-store",
        default=d(None),
        metavar="FILE",
        help="signing timestamps kept across restarts; default KEYFILE.sys255.store beside the key",
    )
    p.add_argument(
        "--reset-signing-store",
        action="store_true",
        default=d(False),
        help="start the signing store afresh (deliberately)",
    )
    p.add_argument(
        "--timeout", type=float, default=d(3.0), metavar="S", help="seconds to wait for an answer (default 3)"
    )


def register(sub: Any) -> None:
    p = sub.add_parser("gcs", help="ground station: live view / recording, commands, parameters, logs")
    _common(p, top=True)
    out = p.add_mutually_exclusive_group()
    out.add_argument("--rrd", metavar="FILE", help="record to a Rerun file (with the blueprint)")
    out.add_argument("--spawn", action="store_true", help="open the Rerun viewer")
    out.add_argument(
        "--serve",
        nargs="?",
        const=True,
        default=False,
        metavar="FILE.rrd",
        help="serve Rerun's web viewer on 127.0.0.1 (open the printed URL in a browser): live data, or a "
        "finished recording FILE.rrd (as duv view FILE.rrd --web)",
    )
    p.add_argument(
        "--web-port", type=int, default=9090, metavar="P", help="--serve: HTTP port (default 9090)"
    )
    p.add_argument(
        "--grpc-port", type=int, default=9876, metavar="P", help="--serve: Rerun gRPC port (default 9876)"
    )
    p.add_argument("--duration", type=float, default=math.inf, metavar="S", help="stop after S seconds")
    p.add_argument("--quiet", action="store_true", help="no console status line")
    p.set_defaults(func=run, action=None)
    acts = p.add_subparsers(dest="action", metavar="ACTION", parser_class=type(p))

    cmd = acts.add_parser("cmd", help="send a command, show the COMMAND_ACK")
    _common(cmd, top=False)
    what = cmd.add_subparsers(dest="command_name", metavar="COMMAND", parser_class=type(p))
    what.required = True
    mode = what.add_parser("mode", help="request a mode (DuvMode name, e.g. GLIDE_DOWN)")
    _common(mode, top=False)
    mode.add_argument("name", metavar="NAME")
    _common(
        what.add_parser("abort", help="flight termination: drop weight, full buoyancy (irreversible)"),
        top=False,
    )
    for verb, text in (
        ("arm", "arm the vehicle (refused with the vehicle's PreArm reasons unless --force)"),
        ("disarm", "disarm the vehicle (actuators to their safe targets, no irreversible action)"),
    ):
        a = what.add_parser(verb, help=text)
        _common(a, top=False)
        a.add_argument(
            "--force", action="store_true", help=f"force the {verb} (MAVLink param2 21196: skips the checks)"
        )
    mission = what.add_parser("mission", help="mission commands")
    _common(mission, top=False)
    mission.add_argument("mission_action", choices=["start"])

    prm = acts.add_parser("param", help="list, read or set parameters")
    _common(prm, top=False)
    pwhat = prm.add_subparsers(dest="param_action", metavar="ACTION", parser_class=type(p))
    pwhat.required = True
    _common(pwhat.add_parser("list", help="every parameter"), top=False)
    get = pwhat.add_parser("get", help="one parameter")
    _common(get, top=False)
    get.add_argument("name", metavar="NAME")
    put = pwhat.add_parser("set", help="set one parameter (shows the value in force)")
    _common(put, top=False)
    put.add_argument("name", metavar="NAME")
    put.add_argument("value", metavar="VALUE")

    log = acts.add_parser("log", help="download the science log (lossless, resumable)")
    _common(log, top=False)
    lwhat = log.add_subparsers(dest="log_action", metavar="ACTION", parser_class=type(p))
    lwhat.required = True
    dl = lwhat.add_parser("download", help="download the onboard log to FILE (resumes FILE.part)")
    _common(dl, top=False)
    dl.add_argument("file", metavar="FILE")
    dl.add_argument(
        "--max-log-bytes",
        type=int,
        default=None,
        metavar="N",
        help="refuse a vehicle announcing a larger log (default 268435456, 256 MiB: months of records)",
    )

    mis = acts.add_parser("mission", help="upload or download the mission (the MAVLink mission protocol)")
    _common(mis, top=False)
    mwhat = mis.add_subparsers(dest="mission_action", metavar="ACTION", parser_class=type(p))
    mwhat.required = True
    up = mwhat.add_parser("upload", help="upload FILE (.toml, .plan or waypoint file); validated on board")
    _common(up, top=False)
    up.add_argument("file", metavar="FILE")
    down = mwhat.add_parser("download", help="download to FILE (.toml, .plan, else a waypoint file)")
    _common(down, top=False)
    down.add_argument("file", metavar="FILE")


# ---------------------------------------------------------------------- wiring (tests replace _make_client)
def open_link(spec: str) -> UdpLink:
    """``udp:HOST:PORT`` (listen; answer whoever sends) or ``udpout:HOST:PORT`` (send there)."""
    return open_udp_link(spec, "--connect")


def _make_client(args: argparse.Namespace, recorder: Any = None) -> Any:
    import protocol.mavlink as pm
    from firmware_py.mavlink.signing_storage import default_store_path
    from tools.gcs import Client, GroundStation

    key = load_key(args.key) if args.key else None
    store = None
    if key is not None:  # with a key, always a store: beside it unless named
        store = args.signing_store or default_store_path(args.key, pm.GCS_SYSTEM_ID_DEFAULT)
    elif args.signing_store or args.reset_signing_store:
        raise ConfigError("--signing-store", str(args.signing_store), "keeps signing timestamps: give --key")
    station = GroundStation(
        open_link(args.connect),
        recorder=recorder,
        key=key,
        signing_store=store,
        reset_signing_store=args.reset_signing_store,
    )
    return Client(station)


def run(args: argparse.Namespace) -> int:
    """Dispatch ``duv gcs ...``."""
    if args.timeout <= 0 or not math.isfinite(args.timeout):
        raise ConfigError("--timeout", "S", f"must be a positive number of seconds (got {args.timeout})")
    if args.action == "cmd":
        if args.command_name == "mode":
            from tools.gcs.client import mode_number

            mode_number(args.name)  # bad input before touching the link: exit 2
        return run_cmd(args, _make_client(args))
    if args.action == "param":
        return run_param(args, _make_client(args))
    if args.action == "log":
        return run_log(args, _make_client(args))
    if args.action == "mission":
        return run_mission(args)
    if isinstance(args.serve, str):  # a finished recording: no link, no vehicle
        from tools.cli.view_cmd import serve_file
        from tools.gcs.web import check_recording

        check_recording(Path(args.serve))
        return serve_file(Path(args.serve), args.web_port, args.grpc_port, args.duration)
    return run_monitor(args)


def _timeout(exc: Exception) -> int:
    print(f"duv gcs: error: {exc}", file=sys.stderr)
    return 1


def _send_gcs_heartbeat(client: Any) -> None:
    st = client.station
    from tools.gcs.client import gcs_heartbeat

    st.send(gcs_heartbeat(st.mav))


def _connect(client: Any, timeout_s: float) -> None:
    """Say hello (so a udpout vehicle learns us) and wait for the vehicle's HEARTBEAT."""
    _send_gcs_heartbeat(client)
    client.wait_heartbeat(timeout_s)


def run_cmd(args: argparse.Namespace, client: Any) -> int:
    """``duv gcs cmd ...``: 0 when ACCEPTED, 1 otherwise (or on timeout)."""
    from tools.gcs.client import GcsTimeoutError, mode_number, result_name

    if args.command_name == "mode":
        mode_number(args.name)  # bad input is exit 2, not a timeout
    try:
        _connect(client, args.timeout)
        if args.command_name == "mode":
            result, what = client.set_mode(args.name, args.timeout), f"mode {args.name.upper()}"
        elif args.command_name == "abort":
            result, what = client.abort(args.timeout), "abort"
        elif args.command_name in ("arm", "disarm"):
            force = bool(getattr(args, "force", False))
            verb = client.arm if args.command_name == "arm" else client.disarm
            result = verb(force, args.timeout)
            what = args.command_name + (" (forced)" if force else "")
        else:
            result, what = client.mission_start(args.timeout), "mission start"
    except GcsTimeoutError as exc:
        return _timeout(exc)
    print(f"{what}: COMMAND_ACK {result_name(result)}")
    for _, _, text in client.station.statustexts:
        print(f"  vehicle: {text}")
    return 0 if result == 0 else 1


def run_mission(args: argparse.Namespace, client: Any = None) -> int:
    """``duv gcs mission upload FILE | download FILE``: 0 when the vehicle ACKs ACCEPTED, else 1."""
    from firmware_py.core.mission import mission_from_items, mission_to_items
    from tools.gcs.client import GcsTimeoutError
    from tools.gcs.mission_client import run_transfer
    from tools.mission_convert import load_plan_file, to_plan, to_toml, to_waypoints
    from tools.run_mission import load_mission_file

    path = Path(args.file)
    items = None
    if args.mission_action == "upload":  # bad input before touching the link: exit 2
        m = load_mission_file(str(path)) if path.suffix == ".toml" else load_plan_file(path)
        items = mission_to_items(m)
    elif path.is_dir() or not path.parent.is_dir():
        raise ConfigError(str(path), "FILE", "must be a file in an existing directory")
    client = client if client is not None else _make_client(args)
    try:
        _connect(client, args.timeout)
        tr = run_transfer(client, items, args.timeout)
    except GcsTimeoutError as exc:
        return _timeout(exc)
    for text in tr.texts:
        print(f"  vehicle: {text}")
    if tr.result != 0:
        what = "no MISSION_ACK" if tr.result < 0 else f"MISSION_ACK {tr.result}"
        print(f"duv gcs: error: mission {args.mission_action} failed: {what}", file=sys.stderr)
        return 1
    took = tr.t_done_s - tr.t_start_s
    if items is not None:
        print(f"mission upload: {len(items)} items ACCEPTED in {took:.1f} s ({tr.sent} messages sent)")
        return 0
    mission = mission_from_items(tr.items, str(path), name=path.stem)
    if path.suffix == ".toml":
        text = to_toml(mission)
    elif path.suffix == ".plan":
        import json

        text = json.dumps(to_plan(mission), indent=4, allow_nan=False) + "\n"
    else:
        text = to_waypoints(mission)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)
    print(f"mission download: {len(tr.items)} items in {took:.1f} s -> {path}")
    return 0


def run_param(args: argparse.Namespace, client: Any) -> int:
    """``duv gcs param ...``."""
    from tools.gcs.client import GcsTimeoutError

    value: float | None = None
    if args.param_action == "set":
        try:
            value = float(args.value)
        except ValueError:
            raise ConfigError(
                "duv gcs param set", "VALUE", f"must be a number (got {args.value!r})"
            ) from None
    if args.param_action in ("get", "set") and not 1 <= len(args.name) <= 16:
        raise ConfigError("duv gcs param", "NAME", f"must be 1-16 characters (got {args.name!r})")
    try:
        _connect(client, args.timeout)
        if args.param_action == "list":
            for name, v in client.param_list(max(args.timeout, 10.0)).items():
                print(f"{name:<16} {v:.9g}")
            return 0
        if args.param_action == "get":
            print(f"{args.name} = {client.param_get(args.name, args.timeout):.9g}")
            return 0
        assert value is not None
        now = client.param_set(args.name, value, args.timeout)
    except GcsTimeoutError as exc:
        return _timeout(exc)
    ok = math.isclose(now, value, rel_tol=1e-6, abs_tol=1e-9)
    print(f"{args.name} = {now:.9g}" + ("" if ok else f" (refused: {value:g} not set)"))
    for _, _, text in client.station.statustexts:
        print(f"  vehicle: {text}")
    return 0 if ok else 1


def run_log(args: argparse.Namespace, client: Any) -> int:
    """``duv gcs log download FILE``: 0 when the verified log is written; 1 (partial kept) otherwise."""
    from tools.gcs.client import GcsTimeoutError
    from tools.gcs.logdl import MAX_LOG_BYTES, LogDownloader

    out = Path(args.file)
    max_bytes = getattr(args, "max_log_bytes", None)
    max_bytes = MAX_LOG_BYTES if max_bytes is None else max_bytes
    if not 0 < max_bytes <= 2**32 - 1:
        raise ConfigError("--max-log-bytes", str(max_bytes), "must be in [1, 4294967295] (LOG_ENTRY.size)")
    if out.is_dir() or not out.parent.is_dir():
        raise ConfigError(str(out), "FILE", "must be a file in an existing directory")
    dl = LogDownloader(client.station, path=out, max_bytes=max_bytes)
    try:
        _connect(client, args.timeout)
        # the whole download may take minutes on a slow link; give up only after `timeout` of silence
        last_progress = client.clock()
        held = -1
        while not dl.step(client.clock()):
            client.station.poll()
            if dl.oversize >= 0 and dl.size < 0:
                print(
                    f"duv gcs: error: the vehicle announced a log of {dl.oversize} bytes, more than "
                    f"--max-log-bytes {max_bytes}; refused (nothing allocated or written)",
                    file=sys.stderr,
                )
                dl.close()
                return 1
            now_held = dl.n_chunks - dl.missing
            if now_held != held:
                held, last_progress = now_held, client.clock()
            elif client.clock() - last_progress > max(args.timeout, 10.0):
                raise GcsTimeoutError(f"download stalled at {dl.received_bytes} of {max(dl.size, 0)} bytes")
            client.pump()
    except GcsTimeoutError as exc:
        dl.save_partial(out)
        dl.close()
        return _timeout(exc)
    except KeyboardInterrupt:
        dl.save_partial(out)  # Ctrl-C keeps what arrived: the same command resumes
        dl.close()
        raise
    if dl.no_log:
        print("duv gcs: error: the vehicle has no log", file=sys.stderr)
        dl.close()
        return 1
    dl.save(out)
    print(f"{out}: {dl.size} bytes, CRC-32 ok, {dl.sample_count} CTD samples ({dl.requests_sent} requests)")
    return 0


def run_monitor(args: argparse.Namespace) -> int:
    """``duv gcs``: receive, record / view, print a status line until --duration or Ctrl-C."""
    import rerun as rr

    from tools.gcs import RerunRecorder, build_blueprint

    if args.duration <= 0:
        raise ConfigError("--duration", "S", f"must be positive (got {args.duration})")
    recorder = None
    rec = None
    web = None
    if args.serve:
        import signal

        from tools.gcs.web import WebViewer

        def _stop(signum: int, frame: object) -> None:
            raise KeyboardInterrupt  # SIGTERM stops like Ctrl-C: the finally below closes the web server

        signal.signal(signal.SIGTERM, _stop)

        web = WebViewer(args.web_port, args.grpc_port)
        rec = web.recording()
        recorder = RerunRecorder(rec, flush_rows=0)
        print(f"web viewer: {web.url}", file=sys.stderr, flush=True)
    elif args.rrd or args.spawn:
        rec = rr.RecordingStream("duv", send_properties=False)
        if args.rrd:
            Path(args.rrd).parent.mkdir(parents=True, exist_ok=True)
            rec.save(args.rrd, default_blueprint=build_blueprint())
        else:
            rec.spawn(default_blueprint=build_blueprint())
        recorder = RerunRecorder(rec, flush_rows=0)
    client = _make_client(args, recorder)
    st = client.station
    t0 = time.monotonic()
    next_status = next_flush = next_hb = t0
    tty = sys.stderr.isatty()
    try:
        while time.monotonic() - t0 < args.duration:
            st.poll()
            now = time.monotonic()
            if now >= next_hb:  # the vehicle's ground-link liveness and peer learning
                _send_gcs_heartbeat(client)
                next_hb = now + 1.0
            if recorder is not None and now >= next_flush:
                recorder.flush()
                next_flush = now + FLUSH_EVERY_S
            if not args.quiet and now >= next_status:
                line = (
                    st.status_line() if st.state.heartbeats else f"waiting for the vehicle on {args.connect}"
                )
                print(("\r" + line) if tty else line, end="" if tty else "\n", file=sys.stderr, flush=True)
                next_status = now + (STATUS_EVERY_S if tty else 10.0)
            time.sleep(0.005)
    except KeyboardInterrupt:
        pass
    finally:
        if recorder is not None:
            recorder.close()
        if rec is not None:
            rec.flush()
            rec.disconnect()
        if web is not None:
            web.close()
        if tty and not args.quiet:
            print(file=sys.stderr)
    print(f"received {st.messages} messages, link {st.link_quality_pct:.1f} %", file=sys.stderr)
    return 0
