"""Captures every frame on a network interface for a while (a raw AF_PACKET
socket: tcpdump is not needed) and writes them, each preceded by its length
as 4 bytes little-endian, to a file. Run inside the interface's namespace,
as root.

    link_capture.py IFACE SECONDS OUT
"""
import socket
import struct
import sys
import time

iface, seconds, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]
ETH_P_ALL = 0x0003
s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
s.bind((iface, 0))
s.settimeout(0.2)
end = time.monotonic() + seconds
frames = 0
with open(out, "wb") as f:
    while time.monotonic() < end:
        try:
            frame = s.recv(65535)
        except socket.timeout:
            continue
        f.write(struct.pack("<I", len(frame)) + frame)
        frames += 1
print(f"{frames} frames on {iface} in {seconds:g} s", file=sys.stderr)
