"""Sabertooth Simplified Serial: servo angles to motor bytes and back."""

from __future__ import annotations

import pytest

from rowpilot.core.wire import sabertooth_simple as st


@pytest.mark.parametrize("angle", [85, 88, 90, 92, 95])
def test_deadband_around_90_is_stop_including_the_rest_command_95(angle):
    assert st.servo_to_byte(angle, 1) == 64
    assert st.servo_to_byte(angle, 2) == 192


def test_full_scale_and_direction():
    assert st.servo_to_byte(0, 1) == 127  # lower angle = forward = 127 on motor 1
    assert st.servo_to_byte(180, 1) == 1
    assert st.servo_to_byte(0, 2) == 255
    assert st.servo_to_byte(180, 2) == 128
    assert st.servo_to_byte(70, 1) == 64 + 14
    assert st.servo_to_byte(70, 1, lower_is_forward=False) == 64 - 14


def test_speed_is_proportional_to_the_distance_from_90_outside_the_deadband():
    assert st.servo_to_byte(84, 1) == 64 + 4  # 6 * 63 / 90 = 4.2
    assert st.servo_to_byte(96, 2) == 192 - 4
    assert st.servo_to_byte(84, 1, deadband=6) == 64
    assert st.servo_to_byte(89, 1, deadband=0) == 65


def test_bytes_decode_as_the_controller_reads_them():
    assert st.byte_to_speed(0) == (None, 0)
    assert st.byte_to_speed(64) == (1, 0)
    assert st.byte_to_speed(127) == (1, 63)
    assert st.byte_to_speed(128) == (2, -64)
    assert st.byte_to_speed(255) == (2, 63)
    for angle in range(0, 181, 7):
        for motor in (1, 2):
            m, speed = st.byte_to_speed(st.servo_to_byte(angle, motor))
            assert m == motor and (speed > 0) == (angle < 85) and (speed < 0) == (angle > 95)


def test_motor_number_is_checked():
    with pytest.raises(ValueError):
        st.servo_to_byte(90, 3)


def test_speed_to_servo_inverts_the_mapping_outside_the_deadband():
    for angle in list(range(0, 85)) + list(range(96, 181)):
        for motor in (1, 2):
            _, speed = st.byte_to_speed(st.servo_to_byte(angle, motor))
            assert abs(st.speed_to_servo(speed, motor) - angle) <= 1.0
    assert st.speed_to_servo(0, 1) == 90
    assert st.speed_to_servo(-64, 2) == 180
