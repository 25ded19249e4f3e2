"""``taskgrasp lidar``: read a real Hokuyo URG-04LX or Velodyne HDL-32E (or a capture) and write
what it measured. ``lidar hokuyo`` writes JSON (sensor description, scans with ranges in m and
null where the device sent no return, the dropped-scan count); ``lidar velodyne`` writes JSON
(turns with points in the sensor frame, x forward, y left, z up, m; laser ids; intensities) or a
PLY of the points. A timeout or an unusable device is a TaskgraspError: one line, exit 2."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from taskgrasp.cli_common import count_arg, write_json
from taskgrasp.outputs import Outputs
from taskgrasp.cloud import PointCloud
from taskgrasp.drivers import HokuyoURG, VelodyneHDL32
from taskgrasp.errors import InvalidInputError

__all__ = ["add_lidar_parser"]


#: Scans or turns one command takes: 10^5 URG scans are about 3 hours at 10 Hz, 10^5 HDL-32E
#: turns 3 hours at 10 Hz, and both are held in memory until the output is written.
MAX_TAKES = 100_000


def _cmd_hokuyo(args: argparse.Namespace) -> int:
    with HokuyoURG(args.device, baudrate=args.baudrate, timeout_s=args.timeout) as urg:
        info = urg.info()
        scans = [urg.scan()] if args.scans == 1 else urg.scans(args.scans)
        dropped = urg.dropped
    with Outputs() as out:
        write_json(out.stage(args.out), {"sensor": info, "scans": [s.to_dict() for s in scans], "dropped": dropped},
                   indent=None)
    print(f"{len(scans)} scans from {info['parameters'].get('MODL', '?')} ({dropped} dropped) -> {args.out}")
    return 0


def _cmd_velodyne(args: argparse.Namespace) -> int:
    suffix = args.out.suffix.lower()
    if suffix not in (".json", ".ply"):
        raise InvalidInputError(f"lidar velodyne: --out must end in .json or .ply, got {args.out}")
    if args.pcap is not None:
        dev = VelodyneHDL32.from_pcap(args.pcap)
    else:
        dev = VelodyneHDL32(port=args.port, host=args.host, timeout_s=args.timeout)
    with dev:
        turns = dev.turns(args.turns)
        dropped = dev.dropped
    if not turns:
        raise InvalidInputError(f"lidar velodyne: {args.pcap} holds no full HDL-32E turn")
    with Outputs() as out:
        if suffix == ".ply":
            PointCloud(np.vstack([t.points for t in turns])).write(out.stage(args.out))
        else:
            write_json(out.stage(args.out), {"turns": [t.to_dict() for t in turns], "dropped": dropped}, indent=None)
    print(f"{len(turns)} turns, {sum(len(t) for t in turns)} points ({dropped} malformed packets) -> {args.out}")
    return 0


def add_lidar_parser(sub: argparse._SubParsersAction) -> None:
    """Adds ``lidar hokuyo`` and ``lidar velodyne`` to the CLI's subcommands."""
    p = sub.add_parser("lidar", help="read a real Hokuyo URG-04LX or Velodyne HDL-32E (or a pcap capture)")
    dev = p.add_subparsers(dest="lidar", required=True)

    h = dev.add_parser("hokuyo", help="scans of a URG-04LX on SCIP 2.0 (serial device)")
    h.add_argument("--device", required=True, help="serial device, e.g. /dev/ttyACM0")
    h.add_argument("--baudrate", type=int, default=115200, help="RS-232 rate (USB ignores it)")
    h.add_argument("--scans", type=count_arg(1, MAX_TAKES, "--scans", "held in memory"), default=1, metavar="N", help="scans to take (N > 1: MD stream)")
    h.add_argument("--timeout", type=float, default=1.0, metavar="S", help="bound of every wait (s)")
    h.add_argument("--out", required=True, type=Path, help="output .json")
    h.set_defaults(func=_cmd_hokuyo)

    v = dev.add_parser("velodyne", help="full turns of an HDL-32E from UDP or a pcap capture")
    src = v.add_mutually_exclusive_group(required=True)
    src.add_argument("--port", type=int, default=None, help="UDP port to listen on (the device sends to 2368)")
    src.add_argument("--pcap", type=Path, default=None, help="replay this libpcap capture instead")
    v.add_argument("--host", default="0.0.0.0", help="address to listen on (default every interface)")
    v.add_argument("--turns", type=count_arg(1, MAX_TAKES, "--turns", "held in memory"), default=1, metavar="N", help="full turns to take")
    v.add_argument("--timeout", type=float, default=1.0, metavar="S", help="bound of every wait (s)")
    v.add_argument("--out", required=True, type=Path, help="output .json or .ply (sensor frame)")
    v.set_defaults(func=_cmd_velodyne)
