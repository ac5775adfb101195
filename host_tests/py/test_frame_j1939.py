"""SAE J1939 profile (PGN 61482 Angular Rate Information) of the C codec, checked by two
independent implementations: cantools with tools/gyrosim/can/gyrokit_j1939.dbc decodes the
signals (and encodes the same values to the same bytes), and the can-j1939 package (PyPI,
pinned in tools/requirements.txt) splits the 29-bit identifiers into priority, PGN and
source address. The bridge's ``stream --profile j1939`` is decoded by ``listen``."""

import random

import pytest

from gyrosim import binding
from gyrosim.can import c as cf, load_j1939_dbc

j1939 = pytest.importorskip("j1939", reason="can-j1939 (tools/requirements.txt) not installed")

DB = load_j1939_dbc()
MSG = DB.get_message_by_name("GK_J1939_ARI")
S = binding.status_codes("double")
NAMES = {"pitch": "ARI_PitchRate", "roll": "ARI_RollRate", "yaw": "ARI_YawRate"}
FOMS = {"pitch": "ARI_PitchFom", "roll": "ARI_RollFom", "yaw": "ARI_YawFom"}


def test_dbc_is_a_j1939_database():
    assert MSG.protocol == "j1939"
    assert MSG.is_extended_frame
    assert DB.dbc.attributes["ProtocolType"].value == "J1939"
    assert MSG.dbc.attributes["VFrameFormat"].value == 3  # J1939PG
    pgn = j1939.ParameterGroupNumber()
    pgn.from_message_id(j1939.MessageId(can_id=MSG.frame_id))
    assert pgn.value == 61482


@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize("prio,sa", [(3, 0x80), (0, 0x00), (7, 0xFD), (6, 0xE2), (2, 0x31)])
def test_identifier_checked_by_can_j1939(real, prio, sa):
    codec = cf.J1939Codec(real, priority=prio, source_address=sa)
    st, fr = codec.pack([1.0])
    assert st == S["GK_OK"] and fr.extended and fr.dlc == 8
    mid = j1939.MessageId(can_id=fr.id)
    assert (mid.priority, mid.parameter_group_number, mid.source_address) == (prio, 61482, sa)
    pgn = j1939.ParameterGroupNumber()
    pgn.from_message_id(mid)
    assert (pgn.data_page, pgn.pdu_format, pgn.pdu_specific) == (0, 0xF0, 0x2A)
    assert pgn.is_pdu2_format  # broadcast: no destination address


@pytest.mark.parametrize("prio,sa", [(8, 0), (3, 254), (3, 255)])
def test_identifier_config_rejected(prio, sa):
    with pytest.raises(binding.GkError):
        cf.J1939Codec("double", priority=prio, source_address=sa)


def _cantools_frame(values: dict, foms: dict, latency: int) -> bytes:
    sig = {"ARI_Unused": 3, "ARI_Latency": latency * 0.5}
    for k in NAMES:
        if k in values:
            sig[NAMES[k]] = values[k]
            sig[FOMS[k]] = foms[k]
        else:  # not available: raw 0xFFFF (outside the DBC's physical range)
            sig[NAMES[k]] = 0xFFFF * 0.0078125 - 250.0
            sig[FOMS[k]] = 3
    return MSG.encode(sig, scaling=True, strict=False)


@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize("fields", [("yaw",), ("pitch",), ("roll", "pitch", "yaw"),
                                    ("yaw", None, "roll")])
def test_signals_match_cantools(real, fields):
    rng = random.Random(hash(fields) & 0xFFFF)
    codec = cf.J1939Codec(real, latency=10, fields=fields)
    for _ in range(200):
        # multiples of 1/128 deg/s inside the range: exact in both real types
        rates = [rng.randrange(0, 0xFB00) / 128.0 - 250.0 for _ in range(3)]
        foms = [rng.randrange(0, 4) for _ in range(3)]
        st, fr = codec.pack(rates, foms)
        assert st == S["GK_OK"]
        values = {f: rates[i] for i, f in enumerate(fields) if f is not None}
        fo = {f: foms[i] for i, f in enumerate(fields) if f is not None}
        assert fr.data == _cantools_frame(values, fo, 10)
        dec = MSG.decode(fr.data, decode_choices=False)
        for f, v in values.items():
            assert dec[NAMES[f]] == v
            assert dec[FOMS[f]] == fo[f]
        for f in set(NAMES) - set(values):
            assert dec[FOMS[f]] == 3
            assert fr.data[2 * list(NAMES).index(f):][:2] == b"\xff\xff"
        assert dec["ARI_Latency"] == 5.0
        st2, back = codec.unpack(fr.id, fr.data)
        assert st2 == S["GK_OK"]
        for f, v in values.items():
            assert back[f] == v


def test_off_grid_rounding_matches_cantools():
    codec = cf.J1939Codec("double")
    rng = random.Random(5)
    for _ in range(500):
        v = rng.uniform(-250.0, 251.99)
        st, fr = codec.pack([v], [0])
        assert st == S["GK_OK"]
        want = MSG.encode({"ARI_PitchRate": 0xFFFF * 0.0078125 - 250.0,
                           "ARI_RollRate": 0xFFFF * 0.0078125 - 250.0, "ARI_YawRate": v,
                           "ARI_PitchFom": 3, "ARI_RollFom": 3, "ARI_YawFom": 0,
                           "ARI_Unused": 3, "ARI_Latency": 127.5}, strict=False)
        assert fr.data == want, v


def test_saturation_degrades_fom():
    codec = cf.J1939Codec("double")
    st, fr = codec.pack([1000.0], [0])
    assert st == S["GK_W_SATURATED"]
    dec = MSG.decode(fr.data, decode_choices=False)
    assert dec["ARI_YawRate"] == 251.9921875 and dec["ARI_YawFom"] == 1


def test_unpack_rejects_other_pgns():
    codec = cf.J1939Codec("double")
    st, _ = codec.unpack(0x0CF02980, bytes(8))  # PGN 61481
    assert st == S["GK_E_ID"]
    st, _ = codec.unpack(0x0CF02A80, bytes(8), extended=False)
    assert st == S["GK_E_ID"]
    st, _ = codec.unpack(0x0CF02A80, bytes(7))
    assert st == S["GK_E_DLC"]


def test_stream_profile_j1939_decoded_by_listen(tmp_path, capsys):
    from gyrosim.can import cli

    log = tmp_path / "j.log"
    rc = cli.stream_main(["--model", "tfg", "--interface", "virtual", "--channel", "j1939t",
                          "--duration", "0.2", "--fast", "--quiet", "--profile", "j1939",
                          "--j1939-sa", "0x42", "--j1939-priority", "2",
                          "--j1939-field", "pitch", "--log", str(log)])
    assert rc == 0
    js = tmp_path / "s.json"
    capsys.readouterr()
    assert cli.listen_main(["--file", str(log), "--json", str(js)]) == 0
    import json

    s = json.loads(js.read_text())
    assert s["j1939_frames"] == 200 and s["received"] == 200
    ids = {int(k) for k in s["per_id"]}
    assert len(ids) == 1
    mid = j1939.MessageId(can_id=ids.pop())
    assert (mid.priority, mid.parameter_group_number, mid.source_address) == (2, 61482, 0x42)
    lo, hi = s["ranges"]["ARI_PitchRate"]
    assert 0.0 < lo and 90.0 < hi < 115.0  # the TFG demo input is 100 deg/s
    assert "ARI_YawRate" not in s["ranges"]  # not available
    assert s["j1939_not_available"] == 400
