#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""A total-field magnetometer on a serial line, written independently of the harness's reader, for its tests.

It opens a pseudo-terminal, prints "READY <slave path>" on stdout, and sends one reading per period on the master
side, as a precession or Overhauser instrument does: it counts |B| over its whole period (the count window is the
period) and sends the window's mean when the window ends, GEM-style "SEQ FIELD QUALITY\\r\\n" (field in the unit
chosen, quality 99 locked, 00 no lock).

The field it sees is either
  * set by commands on stdin (one per line): "F <nT>" changes it at once, "Q <n>" the quality sent,
    "UNIT nT|uT" the unit, "RAW <text>" sends <text> as a line once, "SPLIT <ms>" sends each later line in two
    writes that far apart (cut inside the field, as a UART delivers a line in pieces; "HALF" on stdout after
    each first half), "STEP <nT>" changes the field at the middle of the current window and says "STEPPED" on
    stdout (the window then straddles the change), "QUIT" ends;
  * or, with --cage FILE --modbus HOST:PORT, the field of that cage: B = C·I + A with the configuration's C and A
    (C scaled by --scale, a cage that differs from its file), I each supply's measured output current read over
    Modbus TCP (register 11, RD6006: 1000 counts per A) signed by its polarity relays (coils of the relay board),
    sampled every 20 ms over the window.
"""
import argparse
import math
import os
import random
import select
import socket
import struct
import sys
import time
import tomllib
import tty


class ModbusTcp:
    """Function codes 0x01 (read coils) and 0x03 (read holding registers), nothing else."""

    def __init__(self, host, port):
        self.sock = socket.create_connection((host, port), timeout=2)
        self.tid = 0

    def _ask(self, unit, pdu):
        self.tid = (self.tid + 1) & 0xFFFF
        self.sock.sendall(struct.pack(">HHHB", self.tid, 0, len(pdu) + 1, unit) + pdu)
        head = self._exactly(7)
        tid, _, length, _ = struct.unpack(">HHHB", head)
        body = self._exactly(length - 1)
        if tid != self.tid or body[0] & 0x80:
            raise RuntimeError(f"modbus reply {body!r} to transaction {self.tid}")
        return body

    def _exactly(self, n):
        data = b""
        while len(data) < n:
            chunk = self.sock.recv(n - len(data))
            if not chunk:
                raise RuntimeError("modbus connection closed")
            data += chunk
        return data

    def registers(self, unit, address, count):
        body = self._ask(unit, struct.pack(">BHH", 3, address, count))
        return list(struct.unpack(f">{count}H", body[2:2 + 2 * count]))

    def coils(self, unit, address, count):
        body = self._ask(unit, struct.pack(">BHH", 1, address, count))
        return [(body[2 + i // 8] >> (i % 8)) & 1 for i in range(count)]


def unit_of(connection):
    return int(connection.split("unit=")[1])


class CageField:
    def __init__(self, cage_file, modbus, scale):
        with open(cage_file, "rb") as f:
            cfg = tomllib.load(f)
        self.matrix = [[v * scale for v in row] for row in cfg["coil"]["matrix_uT_per_A"]]
        self.ambient = cfg["coil"]["ambient_uT"]
        self.axes = [cfg["axes"][a] for a in ("x", "y", "z")]
        board = next(iter(cfg["relay_boards"].values()))
        self.board_unit = unit_of(board["connection"])
        host, port = modbus.rsplit(":", 1)
        self.bus = ModbusTcp(host, int(port))

    def magnitude_uT(self):
        relays = self.bus.coils(self.board_unit, 0, 16)
        currents = []
        for axis in self.axes:
            amps = self.bus.registers(unit_of(axis["connection"]), 11, 1)[0] / 1000.0
            on = self.bus.registers(unit_of(axis["connection"]), 18, 1)[0]
            pos = all(relays[r] for r in axis["relay_positive"])
            neg = all(relays[r] for r in axis["relay_negative"])
            currents.append(amps * (1 if pos else -1 if neg else 0) * (1 if on else 0))
        b = [sum(self.matrix[r][c] * currents[c] for c in range(3)) + self.ambient[r] for r in range(3)]
        return math.sqrt(sum(x * x for x in b))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--rate", type=float, required=True, help="readings per second")
    p.add_argument("--cage")
    p.add_argument("--modbus")
    p.add_argument("--scale", type=float, default=1.0)
    p.add_argument("--noise-nT", type=float, default=0.0)
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args()
    rng = random.Random(args.seed)

    master, slave = os.openpty()
    tty.setraw(slave)  # no echo: nothing the harness does to the port comes back to us
    # The slave stays open here: written lines wait in the line discipline until the harness opens the port.
    print(f"READY {os.ttyname(slave)}", flush=True)

    cage = CageField(args.cage, args.modbus, args.scale) if args.cage else None
    period = 1.0 / args.rate
    field_nT, quality, unit, split_s = 48000.0, 99, "nT", 0.0
    step_to = None
    seq = 0
    window_start = time.monotonic()
    # The window's integral: (time, field) changes inside it, or samples of the cage's field.
    acc, last_t, last_f = 0.0, window_start, None

    def current_field_nT():
        return cage.magnitude_uT() * 1000.0 if cage else field_nT

    last_f = current_field_nT()
    stdin_open = True
    commands = []  # read from fd 0 directly: a buffered readline() would hide lines from select()
    pending = b""
    while True:
        now = time.monotonic()
        end = window_start + period
        mid = window_start + period / 2
        if step_to is not None and now >= mid:
            acc += last_f * (now - last_t)
            last_t = now
            field_nT, step_to = step_to, None
            last_f = current_field_nT()
            print("STEPPED", flush=True)
            continue
        wait = max(0.0, min(end - now, 0.02 if cage else end - now))
        if step_to is not None:
            wait = min(wait, max(0.0, mid - now))
        ready = [] if commands else select.select([0] if stdin_open else [], [], [], wait)[0]
        now = time.monotonic()
        if ready:
            chunk = os.read(0, 4096)
            if not chunk:
                stdin_open = False
                continue
            pending += chunk
            *lines, pending = pending.split(b"\n")
            commands += [line.decode() for line in lines]
            continue
        if commands:
            word, _, rest = commands.pop(0).strip().partition(" ")
            acc += last_f * (now - last_t)
            last_t = now
            if word == "F":
                field_nT = float(rest)
            elif word == "Q":
                quality = int(rest)
            elif word == "UNIT":
                unit = rest
            elif word == "SPLIT":
                split_s = float(rest) / 1000.0
            elif word == "STEP":
                step_to = float(rest)
            elif word == "RAW":
                os.write(master, (rest + "\r\n").encode())
            elif word == "QUIT":
                return
            last_f = current_field_nT()
            continue
        t = min(now, end)
        acc += last_f * (t - last_t)
        last_t = t
        if now < end:
            if cage:
                last_f = current_field_nT()
            continue
        mean = acc / period + rng.gauss(0.0, args.noise_nT) if args.noise_nT > 0 else acc / period
        seq += 1
        value = mean if unit == "nT" else mean / 1000.0
        text = f"{seq:06d} {value:.3f} {quality:02d}\r\n" if abs(value) < 1e12 else f"{seq:06d} {value:g} {quality:02d}\r\n"
        if split_s > 0:
            cut = text.index(" ") + 4  # inside the field
            os.write(master, text[:cut].encode())
            print("HALF", flush=True)
            time.sleep(split_s)
            os.write(master, text[cut:].encode())
        else:
            os.write(master, text.encode())
        window_start = end
        acc, last_t = 0.0, end
        last_f = current_field_nT()


if __name__ == "__main__":
    try:
        main()
    except (BrokenPipeError, KeyboardInterrupt):
        pass
    except (OSError, RuntimeError) as e:  # the simulated cage went away at the end of a test
        print(f"scalar_instrument.py: {e}", file=sys.stderr)
