"""Test harness: a few "hosts" as Linux network namespaces on one private switch.

The field rig's PCs sit on one Ethernet switch; here each host is a network namespace
(``lar-<pid>-<k>-a``, ``...-b``, ``...-c``) with one interface ``lar0``, and the switch
is a Linux bridge inside a namespace of its own (``lar-<pid>-<k>-sw``). Each host's
``lar0`` is one end of a veth pair whose other end (``p-a``, ``p-b``, ...) is a port of
the bridge. Both ends are created directly inside their namespaces: no harness interface
ever exists in the machine's own namespace, and nothing links the namespaces to a real
interface.

Addresses: ``198.18.0.1/24``, ``.2``, ``.3`` (198.18.0.0/15 is reserved for benchmarking,
RFC 2544: no real network uses it). Inside a host: ``lo`` up, ``lar0`` up, IPv6 off, the
connected route of the /24 and nothing else -- no default route. With
``multicast=True`` the hosts also get ``224.0.0.0/4 dev lar0`` and the switch floods
multicast like an unmanaged one; with ``multicast=False`` there is no multicast route and
the switch ports do not forward multicast (``mcast_flood off``; broadcast, hence ARP,
still passes): a network without multicast, where only unicast peers work. (The route
alone would not do: Fast DDS names the interface of its multicast sends, which needs no
route, and they would reach the other hosts.) Each host gets
``/etc/netns/<ns>/hosts`` (``ip netns exec`` mounts it over ``/etc/hosts``) naming every
host ``host-a``, ``host-b``, ... so hostnames resolve inside; and its own
``/etc/netns/<ns>/machine-id``, so it looks like a separate PC.

Teardown (:meth:`NetnsHosts.close`, also from ``__exit__`` and the fixture when a test
fails) stops what was started inside, kills anything else still inside the namespaces
(descendants of what we started), deletes the namespaces (the veths go with them) and
their ``/etc/netns`` folders. :func:`remove_stale` does the same for namespaces of an
earlier run of this harness whose pid is dead (it deletes only the names and files; a
process that might still live in such a namespace is not ours to kill, and is cut off
anyway).

Checks that no packet leaves on a real interface: :class:`Sniffer` (an ``AF_PACKET``
socket in the machine's namespace, all interfaces but ``lo``) counts RTPS packets, packets
from or to 198.18.0.0/15 and DDS multicast; :func:`real_tx_packets` reads the kernel's
``tx_packets`` of the real interfaces (unrelated traffic of the machine moves those, so
they are reported, the sniffer is what a test asserts on).

Run as a script it is the sniffer: ``python netns_hosts.py sniff SECONDS [IFACE...]``
prints the counts as JSON (used inside the switch namespace as the sniffer's own check).
"""

from __future__ import annotations

import contextlib
import errno
import ipaddress
import itertools
import json
import os
import re
import select
import shutil
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
import uuid
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["PREFIX", "Host", "NetnsHosts", "Sniffer", "netns_unavailable", "no_leak",
           "real_tx_packets", "remove_stale"]

PREFIX = "lar-"
"""Every namespace of this harness is ``lar-<pid>-<k>-<suffix>``."""
_NAME = re.compile(r"^lar-(\d+)-\d+-[a-z]+$")
SUBNET = ipaddress.ip_network("198.18.0.0/24")
ALLOWED = ipaddress.ip_network("198.18.0.0/15")
IFACE = "lar0"
NETNS_ETC = Path("/etc/netns")
_counter = itertools.count()


def _ip(*args: str, ns: str | None = None, check: bool = True) -> subprocess.CompletedProcess[str]:
    cmd = ["ip", *(["-n", ns] if ns else []), *args]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=30)
    if check and out.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {out.stderr.strip() or out.returncode}")
    return out


def _netns_list() -> list[str]:
    out = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True, timeout=30)
    return [line.split()[0] for line in out.stdout.splitlines() if line.strip()]


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _delete_ns(name: str) -> None:
    _ip("netns", "delete", name, check=False)
    shutil.rmtree(NETNS_ETC / name, ignore_errors=True)


def remove_stale(prefix: str = PREFIX) -> list[str]:
    """Delete this harness' namespaces (and ``/etc/netns`` folders) whose creating pid
    is dead: leftovers of a crashed run. Returns the names removed."""
    gone = []
    names = set(_netns_list())
    if NETNS_ETC.is_dir():
        names |= {p.name for p in NETNS_ETC.iterdir()}
    for name in sorted(names):
        m = _NAME.match(name)
        if not name.startswith(prefix) or m is None or _pid_alive(int(m.group(1))):
            continue
        _delete_ns(name)
        gone.append(name)
    return gone


def netns_unavailable() -> str | None:
    """None when this process may create network namespaces, else a one-line reason."""
    if shutil.which("ip") is None:
        return "no 'ip' command (iproute2) on PATH"
    probe = f"{PREFIX}{os.getpid()}-{next(_counter)}-probe"
    out = _ip("netns", "add", probe, check=False)
    if out.returncode != 0:
        return f"cannot create a network namespace: {out.stderr.strip() or 'refused'}"
    _delete_ns(probe)
    return None


def _stop(proc: subprocess.Popen[bytes]) -> None:
    """SIGINT, wait, SIGTERM, wait, SIGKILL (as ``ros2 launch`` stops a node)."""
    for sig, wait in ((signal.SIGINT, 3.0), (signal.SIGTERM, 2.0), (signal.SIGKILL, 2.0)):
        if proc.poll() is not None:
            return
        with contextlib.suppress(ProcessLookupError):
            proc.send_signal(sig)
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=wait)


@dataclass(frozen=True)
class Host:
    """One host: its namespace, address, hostname and interface (``lar0``)."""

    ns: str
    ip: str
    hostname: str
    port: str  # its port on the switch (in the switch namespace)
    iface: str = IFACE


@dataclass
class NetnsHosts:
    """``n`` hosts (2 or 3) on one private switch; see the module docstring.

    Use as a context manager (or call :meth:`close`); :meth:`popen` starts a command in a
    host and returns its ``Popen``.
    """

    n: int = 2
    multicast: bool = False
    prefix: str = PREFIX
    hosts: list[Host] = field(default_factory=list)
    switch: str = ""
    procs: list[subprocess.Popen[bytes]] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not 2 <= self.n <= 3:
            raise ValueError(f"2 or 3 hosts, got {self.n}")
        base = f"{self.prefix}{os.getpid()}-{next(_counter)}"
        self.switch = f"{base}-sw"
        try:
            self._build(base)
        except BaseException:
            self.close()
            raise

    # -- set-up / tear-down ---------------------------------------------------------------
    def _namespaces(self) -> list[str]:
        return [h.ns for h in self.hosts] + ([self.switch] if self.switch else [])

    def _build(self, base: str) -> None:
        letters = "abc"[: self.n]
        addrs = list(SUBNET.hosts())
        self.hosts = [Host(f"{base}-{c}", str(addrs[i]), f"host-{c}", f"p-{c}")
                      for i, c in enumerate(letters)]
        hosts_file = "127.0.0.1 localhost\n" + "".join(
            f"{h.ip} {h.hostname}\n" for h in self.hosts)
        for ns in self._namespaces():
            _ip("netns", "add", ns)
            _ip("link", "set", "lo", "up", ns=ns)
            subprocess.run(["ip", "netns", "exec", ns, "sysctl", "-q", "-w",
                            "net.ipv6.conf.all.disable_ipv6=1"], check=True, timeout=30,
                           capture_output=True)
        _ip("link", "add", "br0", "type", "bridge", ns=self.switch)
        # no IGMP snooping: the bridge floods multicast like a plain unmanaged switch
        _ip("link", "set", "br0", "type", "bridge", "mcast_snooping", "0", ns=self.switch)
        _ip("link", "set", "br0", "up", ns=self.switch)
        for h in self.hosts:
            _ip("link", "add", "name", h.iface, "netns", h.ns, "type", "veth", "peer",
                "name", h.port, "netns", self.switch)
            _ip("link", "set", h.port, "master", "br0", ns=self.switch)
            if not self.multicast:  # a switch that drops multicast (broadcast, ARP, pass)
                _ip("link", "set", h.port, "type", "bridge_slave", "mcast_flood", "off",
                    ns=self.switch)
            _ip("link", "set", h.port, "up", ns=self.switch)
            _ip("addr", "add", f"{h.ip}/{SUBNET.prefixlen}", "dev", h.iface, ns=h.ns)
            _ip("link", "set", h.iface, "up", ns=h.ns)
            if self.multicast:
                _ip("route", "add", "224.0.0.0/4", "dev", h.iface, ns=h.ns)
            etc = NETNS_ETC / h.ns
            etc.mkdir(parents=True, exist_ok=True)
            (etc / "hosts").write_text(hosts_file)
            (etc / "hostname").write_text(h.hostname + "\n")
            (etc / "machine-id").write_text(uuid.uuid4().hex + "\n")
        self._check_isolated()

    def _check_isolated(self) -> None:
        """Refuse to go on unless every host's routes are the /24 (and multicast)."""
        for h in self.hosts:
            routes = _ip("-4", "route", "show", "table", "all", ns=h.ns).stdout
            for line in routes.splitlines():
                dst = line.split()[0]
                if dst in ("local", "broadcast", "multicast"):
                    dst = line.split()[1]
                if dst == "default":
                    raise RuntimeError(f"{h.ns}: a default route: {line}")
                net = ipaddress.ip_network(dst, strict=False)
                if not (net.subnet_of(ALLOWED) or net.is_loopback
                        or (self.multicast and net == ipaddress.ip_network("224.0.0.0/4"))):
                    raise RuntimeError(f"{h.ns}: a route outside the harness: {line}")

    def close(self) -> None:
        """Stop everything started inside, delete the namespaces and their files."""
        for p in self.procs:
            _stop(p)
        for ns in self._namespaces():  # whatever our processes left behind in there
            out = subprocess.run(["ip", "netns", "pids", ns], capture_output=True,
                                 text=True, timeout=30)
            for pid in (int(x) for x in out.stdout.split()):
                with contextlib.suppress(ProcessLookupError):
                    os.kill(pid, signal.SIGKILL)
        for ns in self._namespaces():
            _delete_ns(ns)
        self.procs.clear()

    def __enter__(self) -> NetnsHosts:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- running things -------------------------------------------------------------------
    def host(self, which: int | str) -> Host:
        """A host by index (0, 1, 2) or letter (``"a"``)."""
        return self.hosts["abc".index(which) if isinstance(which, str) else which]

    def popen(self, which: int | str, argv: Sequence[str], env: Mapping[str, str] | None = None,
              **kw: object) -> subprocess.Popen[bytes]:
        """Start ``argv`` inside a host (``ip netns exec NS argv``); stopped by
        :meth:`close` if still running."""
        h = self.host(which)
        p = subprocess.Popen(["ip", "netns", "exec", h.ns, *argv],  # type: ignore[call-overload]
                             env=None if env is None else dict(env), **kw)
        self.procs.append(p)
        return p

    def run(self, which: int | str, argv: Sequence[str],
            timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
        """Run ``argv`` inside a host to its end; its output as text."""
        return subprocess.run(["ip", "netns", "exec", self.host(which).ns, *argv],
                              capture_output=True, text=True, timeout=timeout)

    # -- the network ----------------------------------------------------------------------
    def set_link(self, which: int | str, up: bool) -> None:
        """Unplug (``up=False``) or plug back a host's cable: its switch port down/up."""
        _ip("link", "set", self.host(which).port, "up" if up else "down", ns=self.switch)

    def port_counters(self) -> dict[str, dict[str, int]]:
        """``tx_packets``/``rx_packets``/``tx_bytes`` of every host's ``lar0``."""
        out: dict[str, dict[str, int]] = {}
        for h in self.hosts:
            res = self.run(h.ns[-1], ["cat", *(f"/sys/class/net/{h.iface}/statistics/{k}"
                                               for k in ("tx_packets", "rx_packets",
                                                         "tx_bytes"))])
            tx, rx, txb = (int(v) for v in res.stdout.split())
            out[h.hostname] = {"tx_packets": tx, "rx_packets": rx, "tx_bytes": txb}
        return out

    def reachable(self, src: int | str, dst: int | str, timeout: float = 2.0) -> bool:
        """Whether ``src`` reaches ``dst`` now: a TCP connect to a closed port (9) of
        ``dst`` is refused (reachable) or fails (no answer, no route)."""
        code = ("import socket,sys\n"
                "try: socket.create_connection((sys.argv[1], 9), timeout=float(sys.argv[2]))\n"
                "except ConnectionRefusedError: sys.exit(0)\n"
                "except OSError: sys.exit(1)\n"
                "sys.exit(0)")
        out = self.run(src, [sys.executable, "-c", code, self.host(dst).ip, str(timeout)],
                       timeout=timeout + 30)
        return out.returncode == 0

    def sniff(self, seconds: float) -> subprocess.Popen[bytes]:
        """A :class:`Sniffer` on every switch port for ``seconds`` (a process in the
        switch namespace; its stdout is the JSON of the counts)."""
        p = subprocess.Popen(["ip", "netns", "exec", self.switch, sys.executable, __file__,
                              "sniff", str(seconds)], stdout=subprocess.PIPE)
        self.procs.append(p)
        return p


# -- the machine's real interfaces ------------------------------------------------------
def real_interfaces() -> list[str]:
    """Interfaces of this (the machine's) namespace other than ``lo`` and the harness'."""
    return sorted(n for n in os.listdir("/sys/class/net")
                  if n != "lo" and not n.startswith(("lar0", "p-", PREFIX)))


def real_tx_packets() -> dict[str, int]:
    """``tx_packets`` of every real interface (:func:`real_interfaces`)."""
    return {n: int(Path(f"/sys/class/net/{n}/statistics/tx_packets").read_text())
            for n in real_interfaces()}


_ETH_P_ALL = 0x0003
_SOL_PACKET, _PACKET_STATISTICS = 263, 6  # <linux/if_packet.h>: struct tpacket_stats
_PACKET_OUTGOING = 4
_DDS_MULTICAST = ipaddress.ip_address("239.255.0.1")


def classify(frame: bytes) -> set[str]:
    """What an Ethernet frame is, of what the harness watches for: ``"ipv4"``, ``"rtps"``
    (UDP whose payload starts with ``RTPS``), ``"harness_addr"`` (from or to
    198.18.0.0/15), ``"dds_multicast"`` (to 239.255.0.1), ``"rtps_to_<address>"``."""
    kinds: set[str] = set()
    if len(frame) < 34 or frame[12:14] != b"\x08\x00":
        return kinds
    kinds.add("ipv4")
    ihl = (frame[14] & 0x0F) * 4
    proto = frame[23]
    src, dst = (ipaddress.ip_address(frame[26:30]), ipaddress.ip_address(frame[30:34]))
    if src in ALLOWED or dst in ALLOWED:
        kinds.add("harness_addr")
    if dst == _DDS_MULTICAST:
        kinds.add("dds_multicast")
    udp = 14 + ihl
    if proto == 17 and frame[udp + 8: udp + 12] == b"RTPS":
        kinds.update(("rtps", f"rtps_to_{dst}"))
    return kinds


def rtps_sender(frame: bytes) -> tuple[str, str] | None:
    """``(destination address, sender's GUID prefix in hex)`` of an RTPS frame, else None.
    The GUID prefix names the sending DDS participant (one per ROS process)."""
    if "rtps" not in classify(frame):
        return None
    udp = 14 + (frame[14] & 0x0F) * 4
    return str(ipaddress.ip_address(frame[30:34])), frame[udp + 16: udp + 28].hex()


class Sniffer:
    """Count frames on the interfaces of this namespace (all but ``lo`` present at the
    start, or ``ifaces``) from :meth:`start` to :meth:`stop`: per kind (:func:`classify`)
    and direction (``"out_rtps"``), and the same per interface (``"eth0:out_rtps"``); and
    ``"senders_to_<address>"``: how many distinct DDS participants sent RTPS there.

    One ``AF_PACKET`` socket per interface (bound to it: the loopback traffic of
    everything else on the machine never reaches the sniffer) sees every frame the kernel
    sends or receives there, unrelated traffic included: what a test asserts is that none
    of it is RTPS or harness-addressed, and that the kernel dropped none before the
    sniffer read it (``"dropped"``)."""

    def __init__(self, ifaces: Sequence[str] | None = None) -> None:
        names = list(ifaces) if ifaces else sorted(
            n for n in os.listdir("/sys/class/net") if n != "lo")
        self.counts: dict[str, int] = {}
        self._senders: dict[str, set[str]] = {}
        self._socks: dict[socket.socket, str] = {}
        try:
            for name in names:
                sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW,
                                     socket.htons(_ETH_P_ALL))
                self._socks[sock] = name
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
                sock.bind((name, _ETH_P_ALL))
        except BaseException:
            self._close()
            raise
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def start(self) -> Sniffer:
        self._thread.start()
        return self

    def _loop(self) -> None:
        while not self._stop.is_set():
            ready, _, _ = select.select(list(self._socks), [], [], 0.2)
            for sock in ready:
                try:
                    frame, addr = sock.recvfrom(65535)
                except OSError as exc:  # e.g. ENETDOWN once for an interface going down
                    key = f"{self._socks[sock]}:error {errno.errorcode.get(exc.errno or 0)}"
                    self.counts[key] = self.counts.get(key, 0) + 1
                    continue
                self._count(self._socks[sock], addr[2], frame)

    def _count(self, iface: str, pkttype: int, frame: bytes) -> None:
        way = "out" if pkttype == _PACKET_OUTGOING else "in"
        if (sender := rtps_sender(frame)) is not None:
            self._senders.setdefault(sender[0], set()).add(sender[1])
        for kind in ("frames", *classify(frame)):
            for key in (f"{way}_{kind}", f"{iface}:{way}_{kind}"):
                self.counts[key] = self.counts.get(key, 0) + 1

    def _close(self) -> int:
        dropped = 0
        for sock in self._socks:
            with contextlib.suppress(OSError):
                dropped += struct.unpack("II", sock.getsockopt(_SOL_PACKET,
                                                               _PACKET_STATISTICS, 8))[1]
            sock.close()
        return dropped

    def stop(self) -> dict[str, int]:
        """The counts; ``"dropped"``: frames the kernel could not queue to the sockets
        (uncounted ones: a test must see 0 to trust a zero)."""
        self._stop.set()
        self._thread.join(timeout=5)
        dropped = self._close()
        return {**self.counts, "dropped": dropped,
                **{f"senders_to_{dst}": len(g) for dst, g in self._senders.items()}}


@contextlib.contextmanager
def no_leak(net: NetnsHosts) -> Iterator[dict[str, object]]:
    """Watch the machine's real interfaces (:class:`Sniffer`, :func:`real_tx_packets`)
    and the switch's ports (:meth:`NetnsHosts.sniff`) while the body runs; then assert
    that the sniffer missed no frame (the kernel's drop count of its socket), that not one
    RTPS frame nor one frame from or to 198.18.0.0/15 showed up on a real interface, and
    that the switch did carry RTPS (the sniffer is not blind). The dict
    yielded gets ``real``, ``switch`` (the counts) and ``real_tx_delta``.

    The kernel's ``tx_packets`` are reported, not asserted: unrelated traffic of the
    machine moves them; what the sniffer classifies is the honest measure."""
    real = Sniffer().start()
    before = real_tx_packets()
    switch = net.sniff(3600.0)
    seen: dict[str, object] = {}
    yield seen
    after = real_tx_packets()
    counts = real.stop()
    switch.send_signal(signal.SIGINT)  # it prints what it counted and ends
    sw = json.loads(switch.communicate(timeout=60)[0] or b"{}")
    seen.update(real=counts, switch=sw,
                real_tx_delta={k: after[k] - before.get(k, 0) for k in after})
    print(json.dumps(seen))
    assert counts["dropped"] == 0, f"the sniffer missed frames: {counts}"
    for way in ("out", "in"):
        for kind in ("rtps", "harness_addr"):
            key = f"{way}_{kind}"
            assert counts.get(key, 0) == 0, f"{key} on a real interface: {counts}"
    assert sw.get("in_rtps", 0) > 0, f"the sniffer saw no RTPS on the switch itself: {sw}"


def _main(argv: list[str]) -> int:
    if len(argv) >= 2 and argv[0] == "sniff":
        s = Sniffer(argv[2:] or None).start()
        with contextlib.suppress(KeyboardInterrupt):
            time.sleep(float(argv[1]))
        print(json.dumps(s.stop()), flush=True)
        return 0
    print("usage: netns_hosts.py sniff SECONDS [IFACE...]", file=sys.stderr)
    return 2


if __name__ == "__main__":
    try:
        sys.exit(_main(sys.argv[1:]))
    except OSError as exc:  # pragma: no cover - e.g. not root
        print(f"sniff: {os.strerror(exc.errno or errno.EPERM)}", file=sys.stderr)
        sys.exit(1)
