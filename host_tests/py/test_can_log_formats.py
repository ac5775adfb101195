"""python-can log formats of the bridge: ``stream --log FILE`` writes with python-can's writer
for the extension, ``listen --file FILE`` reads with its reader. For each format the frames
written by stream (native and J1939 profiles) are read back by python-can's reader and by
listen: identical IDs, extended flags, data and order, and for .log the candump -L lines the
SocketCAN guest test's checker parses (host_tests/vcan/check_records.py: third field
``ID#HEX``)."""

import importlib.util
import json
import re

import pytest

from gyrosim.can import bridge, cli

FORMATS = [".log", ".asc", ".blf", ".csv", ".trc",
           pytest.param(".mf4", marks=pytest.mark.skipif(
               importlib.util.find_spec("asammdf") is None, reason="asammdf not installed"))]


def _stream(tmp_path, ext, profile, name):
    path = tmp_path / f"{name}{ext}"
    rc = cli.stream_main(["--model", "fm", "--interface", "virtual", "--channel", name,
                          "--duration", "0.2", "--fast", "--quiet", "--profile", profile,
                          "--log", str(path)])
    assert rc == 0
    return path


def _reference_frames(profile):
    """The frames stream sends, captured on the bus itself (a second virtual bus)."""
    import can

    rx = can.Bus(interface="virtual", channel="ref-" + profile, receive_own_messages=False)
    try:
        rc = cli.stream_main(["--model", "fm", "--interface", "virtual", "--channel",
                              "ref-" + profile, "--duration", "0.2", "--fast", "--quiet",
                              "--profile", profile])
        assert rc == 0
        out = []
        while True:
            m = rx.recv(timeout=0.2)
            if m is None:
                break
            out.append((m.arbitration_id, m.is_extended_id, bytes(m.data)))
        return out
    finally:
        rx.shutdown()


@pytest.mark.parametrize("profile", ["native", "j1939"])
@pytest.mark.parametrize("ext", FORMATS)
def test_round_trip(tmp_path, capsys, ext, profile):
    path = _stream(tmp_path, ext, profile, f"rt{profile}")
    want = _reference_frames(profile)
    assert len(want) == (402 if profile == "native" else 200)  # 200 + 200 + 2 status
    got = [(cid, ext_, data) for _, cid, data, ext_ in bridge.read_log(str(path))]
    assert got == want
    js = tmp_path / "s.json"
    capsys.readouterr()
    assert cli.listen_main(["--file", str(path), "--json", str(js)]) == 0
    s = json.loads(js.read_text())
    assert s["received"] == len(want)
    assert s["unknown_id"] == s["crc_errors"] == s["dlc_errors"] == 0
    if profile == "native":
        assert s["lost"] == s["repeated"] == s["out_of_order"] == 0
    else:
        assert s["j1939_frames"] == len(want)


def test_candump_lines_match_the_guest_checker(tmp_path):
    path = _stream(tmp_path, ".log", "native", "cd")
    want = _reference_frames("native")
    line = re.compile(r"^\(\d+\.\d{6}\) cd ([0-9A-F]{3}|[0-9A-F]{8})#([0-9A-F]*) T$")
    fields = []
    for ln in path.read_text().splitlines():
        assert line.match(ln), ln
        fields.append(ln.split()[2])  # what check_records.py compares with candump's record
    assert fields == [f"{cid:03X}#{data.hex().upper()}" for cid, _, data in want]


@pytest.mark.parametrize("name", ["junk.blf", "junk.log", "junk.csv"])
def test_unreadable_logs_are_one_line_errors(tmp_path, capsys, name):
    """(python-can's ASC reader skips lines it does not recognise: a junk .asc reads as an
    empty log, which listen reports as 0 frames.)"""
    p = tmp_path / name
    p.write_bytes(b"\x00\x01garbage\nnot a log (x) y#z\n" * 3)
    rc = cli.listen_main(["--file", str(p)])
    err = capsys.readouterr().err
    assert rc == 2, err
    assert "Traceback" not in err and err.count("\n") == 1


def test_unknown_extension_refused(tmp_path, capsys):
    rc = cli.stream_main(["--model", "fm", "--interface", "virtual", "--channel", "u",
                          "--duration", "0.1", "--fast", "--quiet", "--log",
                          str(tmp_path / "x.pcap")])
    assert rc == 2
    assert "unknown log format" in capsys.readouterr().err
