"""Kernel receive-queue drops, host side. The SocketCAN cases (a slow C receiver, a slow python
listener on vcan0) run in the qemu guest test (host_tests/vcan/); here: the python reader of
the drop counter (getsockopt SO_MEMINFO, the same per-socket counter SO_RXQ_OVFL reports)
counts exactly the datagrams a full queue refused (a UDP socket on the loopback: no vcan
needed), and listen states that a bus without such a counter cannot report drops."""

import socket

import pytest

from gyrosim.can import bridge, cli


class _Bus:
    def __init__(self, sock):
        self.socket = sock


def test_drop_counter_counts_refused_frames():
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        rx.bind(("127.0.0.1", 0))
        rx.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1)  # the kernel's minimum
        bus = _Bus(rx)
        if bridge.kernel_drops(bus) is None:
            pytest.skip("SO_MEMINFO not available on this kernel")
        assert bridge.kernel_drops(bus) == 0
        n = 300
        for _ in range(n):
            tx.sendto(b"x" * 200, rx.getsockname())
        rx.setblocking(False)
        got = 0
        while True:
            try:
                rx.recv(512)
                got += 1
            except BlockingIOError:
                break
        drops = bridge.kernel_drops(bus)
        assert drops > 0
        assert got + drops == n
    finally:
        rx.close()
        tx.close()


def test_no_socket_no_count():
    assert bridge.kernel_drops(object()) is None


def test_listen_states_when_drops_cannot_be_read(capsys):
    rc = cli.listen_main(["--interface", "virtual", "--channel", "kd", "--duration", "0.1",
                          "--quiet"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "kernel drops      unknown: the VirtualBus interface exposes no receive-queue " \
           "drop counter" in out
