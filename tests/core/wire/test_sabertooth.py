"""Sabertooth Packetized Serial: frames, checksums, the timeout setting, the servo mapping, and the parser."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as hs

from rowpilot.core.wire import sabertooth as st


def test_the_manuals_example_packet():
    # Sabertooth 2x25 manual, figure 7.1: address 130, drive forward motor 1, speed 64 -> checksum 66.
    assert st.frame(130, 0, 64) == bytes((130, 0, 64, 66))


def test_checksum_is_the_low_seven_bits_of_the_sum():
    assert st.checksum(128, 14, 5) == (128 + 14 + 5) & 0x7F == 19
    assert st.checksum(135, 127, 127) == (135 + 254) & 0x7F


@pytest.mark.parametrize("address, command, data", [(127, 0, 0), (136, 0, 0), (128, 128, 0), (128, 0, 128), (128, -1, 0)])
def test_frames_outside_the_protocol_are_refused(address, command, data):
    with pytest.raises(ValueError):
        st.frame(address, command, data)


def test_motor_frames_use_the_independent_commands():
    assert st.motor_frame(128, 1, 28) == st.frame(128, 0, 28)  # motor 1 forward
    assert st.motor_frame(128, 1, -28) == st.frame(128, 1, 28)  # motor 1 backward
    assert st.motor_frame(129, 2, 127) == st.frame(129, 4, 127)  # motor 2 forward
    assert st.motor_frame(129, 2, -127) == st.frame(129, 5, 127)  # motor 2 backward
    assert st.motor_frame(128, 2, 500) == st.frame(128, 4, 127)  # clipped to full speed
    assert st.stop_frames(128) == bytes((128, 0, 0, 0, 128, 4, 0, 4))
    with pytest.raises(ValueError):
        st.motor_frame(128, 3, 0)


@pytest.mark.parametrize("seconds, units", [(0.5, 5), (0.3, 3), (0.1, 1), (0.45, 5), (0.05, 1), (0, 0), (12.7, 127)])
def test_the_timeout_is_set_in_100_ms_units_rounded_up(seconds, units):
    assert st.timeout_frame(128, seconds) == st.frame(128, st.SERIAL_TIMEOUT, units)


def test_a_timeout_the_controller_cannot_hold_is_refused():
    with pytest.raises(ValueError):
        st.timeout_frame(128, 12.8)


@pytest.mark.parametrize("angle", [85, 88, 90, 92, 95])
def test_deadband_around_90_is_stop_including_the_rest_command_95(angle):
    assert st.servo_to_speed(angle) == 0


def test_speed_is_proportional_to_the_distance_from_90_and_lower_angles_go_forward():
    assert st.servo_to_speed(70) == 28  # 20 * 127 / 90 = 28.2
    assert st.servo_to_speed(110) == -28
    assert st.servo_to_speed(0) == 127 and st.servo_to_speed(180) == -127
    assert st.servo_to_speed(84) == 8  # 6 * 127 / 90 = 8.47
    assert st.servo_to_speed(84, deadband=6) == 0
    assert st.servo_to_speed(70, lower_is_forward=False) == -28
    assert st.servo_to_speed(-40) == 127  # beyond full scale is clipped


def test_speed_to_servo_inverts_the_mapping_outside_the_deadband():
    for angle in list(range(0, 85)) + list(range(96, 181)):
        assert abs(st.speed_to_servo(st.servo_to_speed(angle)) - angle) <= 0.5
    assert st.speed_to_servo(0) == 90


def test_seven_bit_commands_map_onto_the_same_scale():
    assert st.seven_bit_to_speed(0) == -127 and st.seven_bit_to_speed(64) == 0 and st.seven_bit_to_speed(127) == 127


def test_the_parser_ignores_everything_before_the_autobaud_byte():
    p = st.PacketParser()
    assert p.feed(st.frame(128, 0, 50)) == []
    assert p.before_autobaud == 4 and not p.bauded
    assert p.feed(bytes((st.AUTOBAUD,)) + st.frame(128, 0, 50)) == [st.Packet(128, 0, 50)]


def test_the_parser_drops_bad_checksums_and_resyncs_after_noise():
    p = st.PacketParser()
    bad = bytes((128, 0, 50, 51))
    stream = bytes((st.AUTOBAUD,)) + bad + b"\x01\x02" + bytes((128, 4)) + st.frame(128, 4, 9) + bytes((st.AUTOBAUD,)) + st.frame(129, 1, 3)
    assert p.feed(stream) == [st.Packet(128, 4, 9), st.Packet(129, 1, 3)]
    assert p.bad_checksum == 1 and p.stray == 2 and p.truncated == 1  # the 2-byte start cut short by a new address


@given(hs.lists(hs.tuples(hs.integers(128, 135), hs.integers(0, 127), hs.integers(0, 127)), max_size=20), hs.data())
def test_any_chunking_gives_the_same_packets(packets, data):
    stream = bytes((st.AUTOBAUD,)) + b"".join(st.frame(*p) for p in packets)
    cuts = sorted(data.draw(hs.lists(hs.integers(0, len(stream)), max_size=10)))
    parser = st.PacketParser()
    out = []
    for a, b in zip([0] + cuts, cuts + [len(stream)]):
        out += parser.feed(stream[a:b])
    assert out == [st.Packet(*p) for p in packets]
    assert parser.bad_checksum == parser.truncated == parser.stray == 0


@given(hs.binary(max_size=400))
def test_random_bytes_never_raise_and_every_packet_out_is_four_contiguous_bytes_with_a_good_checksum(noise):
    parser = st.PacketParser(bauded=True)
    for packet in parser.feed(noise):
        assert packet.address >= 128 and packet.command < 128 and packet.data < 128
        assert bytes((packet.address, packet.command, packet.data, st.checksum(packet.address, packet.command, packet.data))) in noise
