#!/usr/bin/env python3
"""Drive cognav's emulated NXT brick with nxt-python, an independent client.

Usage: check_emulator.py PTY [--floor COLOUR] [--distance CM] [--pressed WHICH]

PTY is the path `cognav nxt emulate --pty` printed on its first line. The
emulator must have been started with the same --floor/--distance/--pressed
values (defaults: green, 42, left). nxt-python's own Bluetooth device-file
backend (the one for /dev/rfcommN) connects to the pseudo-terminal, and every
check compares what nxt-python decodes with what the emulator should report.

Exit status 0 when every check passes, 1 on the first failure, 3 when
nxt-python is not installed (`python3 -m pip install nxt-python`).
"""

import argparse
import sys
import time

try:
    import nxt.backend.devfile
    import nxt.error
    import nxt.locator
    import nxt.motor
    import nxt.sensor
    import nxt.sensor.generic
except ImportError as e:  # pragma: no cover
    print(f"nxt-python is not importable ({e}); run: python3 -m pip install nxt-python",
          file=sys.stderr)
    sys.exit(3)


checks = 0


def check(what, got, expected):
    global checks
    if got != expected:
        print(f"FAIL: {what}: nxt-python decoded {got!r}, expected {expected!r}")
        sys.exit(1)
    checks += 1
    print(f"ok: {what}: {got!r}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("pty")
    p.add_argument("--floor", default="green")
    p.add_argument("--distance", type=int, default=42)
    p.add_argument("--pressed", default="left", choices=["none", "left", "right", "both"])
    args = p.parse_args()

    brick = nxt.locator.find(backends=["devfile"], filename=args.pty, config=None)
    print(f"connected to {args.pty}")

    # The brick itself.
    check("firmware version", brick.get_firmware_version(), ((1, 124), (1, 29)))
    name, host, signal, flash = brick.get_device_info()
    check("device name", name, "NXT")
    check("Bluetooth address", host, "00:16:53:01:02:03")
    check("free flash", flash, 45000)
    check("battery level (mV)", brick.get_battery_level(), 8123)
    check("keep-alive sleep timeout (ms)", brick.keep_alive(), 600000)
    brick.play_tone(440, 100)
    try:
        brick.message_write(1, b"go")
        check("MESSAGEWRITE with no program running raises", "no error", "NoActiveProgramError")
    except nxt.error.NoActiveProgramError:
        check("MESSAGEWRITE with no program running raises", "NoActiveProgramError",
              "NoActiveProgramError")
    try:
        brick.get_current_program_name()
        check("GETCURRENTPROGRAMNAME raises", "no error", "NoActiveProgramError")
    except nxt.error.NoActiveProgramError:
        check("GETCURRENTPROGRAMNAME raises", "NoActiveProgramError", "NoActiveProgramError")

    # Touch sensors on ports 1 and 2 (the emulator keeps them invalid for a
    # while after SETINPUTMODE; nxt-python polls until valid).
    left = nxt.sensor.generic.Touch(brick, nxt.sensor.Port.S1)
    right = nxt.sensor.generic.Touch(brick, nxt.sensor.Port.S2)
    check("touch left pressed", left.is_pressed(), args.pressed in ("left", "both"))
    check("touch right pressed", right.is_pressed(), args.pressed in ("right", "both"))
    raw = left.get_input_values()
    check("touch input type", raw.sensor_type, nxt.sensor.Type.SWITCH)
    check("touch input mode", raw.sensor_mode, nxt.sensor.Mode.BOOL)
    check("touch input valid", raw.valid, True)

    # Colour sensor on port 3 (COLORFULL: 400 ms invalid after each mode set).
    colour = nxt.sensor.generic.Color(brick, nxt.sensor.Port.S3)
    expected = nxt.sensor.generic.Color.DetectedColor[args.floor.upper()]
    check("detected colour", colour.get_color(), expected)
    level = colour.get_reflected_light(nxt.sensor.Type.COLOR_RED)
    check("reflected red light is in 0..1023", 0 <= level <= 1023, True)

    # Ultrasonic sensor on port 4: LOWSPEED_9V and the I2C transaction
    # (LSWRITE, LSGETSTATUS until ready, LSREAD); check_compatible reads the
    # sensor's identification registers.
    sonar = nxt.sensor.generic.Ultrasonic(brick, nxt.sensor.Port.S4, check_compatible=True)
    info = sonar.get_sensor_info()
    check("ultrasonic product id", info.product_id, "LEGO")
    check("ultrasonic sensor type", info.sensor_type, "Sonar")
    check("ultrasonic version", info.version, "V1.0")
    sonar.command(nxt.sensor.generic.Ultrasonic.Command.CONTINUOUS_MEASUREMENT)
    check("ultrasonic distance (cm)", sonar.get_distance(), args.distance)
    check("ultrasonic measurement units", sonar.get_measurement_units(), "10E-2m")

    # A motor command: motor B at power 75, speed-regulated.
    motor = nxt.motor.Motor(brick, nxt.motor.Port.B)
    start = motor.get_tacho().tacho_count
    motor.run(75, regulated=True)
    state = brick.get_output_state(nxt.motor.Port.B)
    check("motor B power", state[1], 75)
    check("motor B mode", state[2], nxt.motor.Mode.ON | nxt.motor.Mode.REGULATED)
    check("motor B regulation", state[3], nxt.motor.RegulationMode.SPEED)
    check("motor B run state", state[5], nxt.motor.RunState.RUNNING)
    time.sleep(0.3)
    moved = motor.get_tacho().tacho_count - start
    check("motor B turned forward while running", moved > 0, True)
    motor.brake()
    state = brick.get_output_state(nxt.motor.Port.B)
    check("motor B power after brake", state[1], 0)
    check("motor B mode after brake",
          state[2], nxt.motor.Mode.ON | nxt.motor.Mode.BRAKE | nxt.motor.Mode.REGULATED)
    # A turn by tacho count, as nxt-python does it (polls the tacho).
    before = motor.get_tacho().tacho_count
    motor.turn(-80, 180)
    turned = before - motor.get_tacho().tacho_count
    check("motor B turned back at least 180 degrees", turned >= 180, True)
    brick.reset_motor_position(nxt.motor.Port.B, True)
    check("block tacho count after relative reset",
          brick.get_output_state(nxt.motor.Port.B)[8], 0)
    motor.idle()
    check("motor B power after idle", brick.get_output_state(nxt.motor.Port.B)[1], 0)

    brick.close()
    print(f"all {checks} checks passed")


if __name__ == "__main__":
    main()
