//! Every test vector of nxt-protocol.md §3: each request byte for byte (as
//! our encoder makes it), each reply decoded to the documented values, and
//! the emulated brick answering each request with the documented bytes.

use nxt::protocol::{
    decode_reply, frame_bt, Command, DeviceInfo, FirmwareVersion, InputPort, InputValues,
    OutputMode, OutputPort, OutputSetting, OutputState, RegulationMode, Reply, RunState,
    SensorMode, SensorType, Status,
};
use nxt::{BrickConfig, EmulatedBrick, NxtError, Physical, StaticBody};
use robot::Color;

/// Parse the document's hex notation (`06 00 | 80 03 …`).
fn hex(s: &str) -> Vec<u8> {
    s.split_whitespace()
        .filter(|w| *w != "|")
        .map(|w| u8::from_str_radix(w, 16).expect("hex byte"))
        .collect()
}

/// The Bluetooth frame of a command (reply wanted or not).
fn bt(c: &Command, reply: bool) -> Vec<u8> {
    frame_bt(&c.encode(reply).unwrap())
}

/// Strip the Bluetooth length prefix of a documented frame, checking it.
fn unframe(frame: &[u8]) -> Vec<u8> {
    let len = u16::from_le_bytes([frame[0], frame[1]]) as usize;
    assert_eq!(len, frame.len() - 2, "length prefix of {frame:02x?}");
    frame[2..].to_vec()
}

fn decode(c: &Command, reply_frame: &str) -> Result<Reply, NxtError> {
    decode_reply(c, &unframe(&hex(reply_frame)))
}

fn motor(port: OutputPort, power: i8, mode: u8, reg: u8, turn: i8, run: u8) -> Command {
    Command::SetOutputState(OutputSetting {
        port,
        power,
        mode: OutputMode(mode),
        regulation: RegulationMode(reg),
        turn_ratio: turn,
        run_state: RunState(run),
        tacho_limit: 0,
    })
}

/// An emulated brick with the vectors' sensors: touch pressed on 1, colour
/// sensor over green on 3, ultrasonic seeing 42 cm on 4; I2C reads ready at
/// the first status poll, as in the vectors.
fn brick() -> EmulatedBrick<StaticBody> {
    let body = StaticBody::new([
        Physical::Touch { pressed: true },
        Physical::Nothing,
        Physical::Floor(Color::Green),
        Physical::Sonar { cm: 42 },
    ]);
    let config = BrickConfig {
        i2c_pending_polls: 0,
        i2c_ms: 0,
        ..BrickConfig::default()
    };
    EmulatedBrick::with_config(body, config)
}

/// Hand a documented request frame to the emulator; its reply framed.
fn ask(b: &mut EmulatedBrick<StaticBody>, request_frame: &str) -> Option<Vec<u8>> {
    b.handle(&unframe(&hex(request_frame)))
        .map(|r| frame_bt(&r))
}

// --- 3.1 Motors -----------------------------------------------------------

#[test]
fn m1_play_tone() {
    let c = Command::PlayTone {
        freq_hz: 440,
        duration_ms: 500,
    };
    assert_eq!(bt(&c, false), hex("06 00 | 80 03 b8 01 f4 01"));
    assert_eq!(ask(&mut brick(), "06 00 | 80 03 b8 01 f4 01"), None);
}

#[test]
fn m2_motor_b_75_regulated() {
    let c = motor(OutputPort::B, 75, 0x05, 1, 0, 0x20);
    assert_eq!(
        bt(&c, false),
        hex("0c 00 | 80 04 01 4b 05 01 00 20 00 00 00 00")
    );
    // The same through the typed constructor's fields.
    let Command::SetOutputState(s) = c else {
        unreachable!()
    };
    assert_eq!(s.mode, OutputMode::MOTOR_ON | OutputMode::REGULATED);
    assert_eq!(s.regulation, RegulationMode::MOTOR_SPEED);
    assert_eq!(s.run_state, RunState::RUNNING);
}

#[test]
fn m3_get_output_state_after_m2() {
    let c = Command::GetOutputState {
        port: OutputPort::B,
    };
    assert_eq!(bt(&c, true), hex("03 00 | 00 06 01"));
    let reply =
        "19 00 | 02 06 00 01 4b 05 01 00 20 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00";
    assert_eq!(
        decode(&c, reply).unwrap(),
        Reply::OutputState(OutputState {
            setting: OutputSetting {
                port: OutputPort::B,
                power: 75,
                mode: OutputMode(0x05),
                regulation: RegulationMode::MOTOR_SPEED,
                turn_ratio: 0,
                run_state: RunState::RUNNING,
                tacho_limit: 0,
            },
            tacho_count: 0,
            block_tacho_count: 0,
            rotation_count: 0,
        })
    );
    let mut b = brick();
    assert_eq!(
        ask(&mut b, "0c 00 | 80 04 01 4b 05 01 00 20 00 00 00 00"),
        None
    );
    assert_eq!(ask(&mut b, "03 00 | 00 06 01"), Some(hex(reply)));
}

#[test]
fn m4_motor_run_regulated() {
    // Motor(B).run(75, regulated=True) sends the same telegram as M2.
    let c = Command::SetOutputState(OutputSetting {
        tacho_limit: 0,
        ..OutputSetting::run(OutputPort::B, 75, 0)
    });
    // Our `run` also sets BRAKE; nxt-python's run() does not.
    assert_eq!(
        bt(&c, false),
        hex("0c 00 | 80 04 01 4b 07 01 00 20 00 00 00 00")
    );
    let c = motor(OutputPort::B, 75, 0x05, 1, 0, 0x20);
    assert_eq!(
        bt(&c, false),
        hex("0c 00 | 80 04 01 4b 05 01 00 20 00 00 00 00")
    );
}

#[test]
fn m5_motor_c_minus_50_unregulated() {
    let c = motor(OutputPort::C, -50, 0x01, 1, 0, 0x20);
    assert_eq!(
        bt(&c, false),
        hex("0c 00 | 80 04 02 ce 01 01 00 20 00 00 00 00")
    );
}

#[test]
fn m6_brake() {
    let c = Command::SetOutputState(OutputSetting::brake(OutputPort::B));
    assert_eq!(
        bt(&c, false),
        hex("0c 00 | 80 04 01 00 07 01 00 20 00 00 00 00")
    );
}

#[test]
fn m7_idle() {
    let c = Command::SetOutputState(OutputSetting::coast(OutputPort::B));
    assert_eq!(
        bt(&c, false),
        hex("0c 00 | 80 04 01 00 00 00 00 00 00 00 00 00")
    );
}

#[test]
fn m8_synchronized_motors() {
    let mut b = brick();
    for (port, frame) in [
        (OutputPort::B, "04 00 | 00 0a 01 01"),
        (OutputPort::C, "04 00 | 00 0a 02 01"),
    ] {
        let c = Command::ResetMotorPosition {
            port,
            relative: true,
        };
        assert_eq!(bt(&c, true), hex(frame));
        assert_eq!(decode(&c, "03 00 | 02 0a 00").unwrap(), Reply::Ack);
        assert_eq!(ask(&mut b, frame), Some(hex("03 00 | 02 0a 00")));
    }
    assert_eq!(
        bt(&motor(OutputPort::B, 75, 0x05, 2, 0, 0x20), false),
        hex("0c 00 | 80 04 01 4b 05 02 00 20 00 00 00 00")
    );
    assert_eq!(
        bt(&motor(OutputPort::C, 75, 0x05, 2, 0, 0x20), false),
        hex("0c 00 | 80 04 02 4b 05 02 00 20 00 00 00 00")
    );
}

#[test]
fn m9_synchronized_turn_ratio() {
    assert_eq!(
        bt(&motor(OutputPort::C, 60, 0x05, 2, 50, 0x20), false),
        hex("0c 00 | 80 04 02 3c 05 02 32 20 00 00 00 00")
    );
    assert_eq!(
        bt(&motor(OutputPort::B, 60, 0x05, 2, 50, 0x20), false),
        hex("0c 00 | 80 04 01 3c 05 02 32 20 00 00 00 00")
    );
}

#[test]
fn m10_m11_reset_motor_position() {
    let c = Command::ResetMotorPosition {
        port: OutputPort::B,
        relative: true,
    };
    assert_eq!(bt(&c, true), hex("04 00 | 00 0a 01 01"));
    let c = Command::ResetMotorPosition {
        port: OutputPort::A,
        relative: false,
    };
    assert_eq!(bt(&c, true), hex("04 00 | 00 0a 00 00"));
    assert_eq!(decode(&c, "03 00 | 02 0a 00").unwrap(), Reply::Ack);
    assert_eq!(
        ask(&mut brick(), "04 00 | 00 0a 00 00"),
        Some(hex("03 00 | 02 0a 00"))
    );
}

// --- 3.2 Sensors ----------------------------------------------------------

fn input_mode(port: InputPort, t: SensorType, m: SensorMode) -> Command {
    Command::SetInputMode {
        port,
        sensor_type: t,
        mode: m,
    }
}

#[test]
fn s1_s2_touch() {
    let c = input_mode(InputPort::S1, SensorType::SWITCH, SensorMode::BOOLEAN);
    assert_eq!(bt(&c, false), hex("05 00 | 80 05 00 01 20"));
    let c = Command::GetInputValues {
        port: InputPort::S1,
    };
    assert_eq!(bt(&c, true), hex("03 00 | 00 07 00"));
    let reply = "10 00 | 02 07 00 00 01 00 01 20 b7 00 b7 00 01 00 b7 00";
    assert_eq!(
        decode(&c, reply).unwrap(),
        Reply::InputValues(InputValues {
            port: InputPort::S1,
            valid: true,
            calibrated: false,
            sensor_type: SensorType::SWITCH,
            mode: SensorMode::BOOLEAN,
            raw: 183,
            normalized: 183,
            scaled: 1,
            calibrated_value: 183,
        })
    );
    let mut b = brick();
    assert_eq!(ask(&mut b, "05 00 | 80 05 00 01 20"), None);
    b.advance(20);
    assert_eq!(ask(&mut b, "03 00 | 00 07 00"), Some(hex(reply)));
}

#[test]
fn s3_s4_color_green() {
    let c = input_mode(InputPort::S3, SensorType::COLOR_FULL, SensorMode::RAW);
    assert_eq!(bt(&c, false), hex("05 00 | 80 05 02 0d 00"));
    let c = Command::GetInputValues {
        port: InputPort::S3,
    };
    assert_eq!(bt(&c, true), hex("03 00 | 00 07 02"));
    let reply = "10 00 | 02 07 00 02 01 00 0d 00 00 00 00 00 03 00 00 00";
    let Reply::InputValues(v) = decode(&c, reply).unwrap() else {
        panic!("not input values")
    };
    assert!(v.valid);
    assert_eq!(v.sensor_type, SensorType::COLOR_FULL);
    assert_eq!(Color::from_number(v.scaled as u8), Some(Color::Green));
    let mut b = brick();
    assert_eq!(ask(&mut b, "05 00 | 80 05 02 0d 00"), None);
    assert_eq!(ask(&mut b, "05 00 | 80 05 02 0d 00"), None);
    b.advance(400);
    assert_eq!(ask(&mut b, "03 00 | 00 07 02"), Some(hex(reply)));
}

#[test]
fn s5_s6_s7_s8_other_modes() {
    assert_eq!(
        bt(
            &input_mode(InputPort::S3, SensorType::COLOR_RED, SensorMode::RAW),
            false
        ),
        hex("05 00 | 80 05 02 0e 00")
    );
    assert_eq!(
        bt(
            &input_mode(InputPort::S3, SensorType::COLOR_NONE, SensorMode::RAW),
            false
        ),
        hex("05 00 | 80 05 02 11 00")
    );
    assert_eq!(
        bt(
            &input_mode(
                InputPort::S2,
                SensorType::LIGHT_ACTIVE,
                SensorMode::PCT_FULL_SCALE
            ),
            false
        ),
        hex("05 00 | 80 05 01 05 80")
    );
    let c = Command::ResetInputScaledValue {
        port: InputPort::S1,
    };
    assert_eq!(bt(&c, true), hex("03 00 | 00 08 00"));
    assert_eq!(decode(&c, "03 00 | 02 08 00").unwrap(), Reply::Ack);
    assert_eq!(
        ask(&mut brick(), "03 00 | 00 08 00"),
        Some(hex("03 00 | 02 08 00"))
    );
}

// --- 3.3 Ultrasonic on port 4 ----------------------------------------------

#[test]
fn u1_to_u5_distance_read() {
    let mut b = brick();
    let u1 = input_mode(InputPort::S4, SensorType::LOWSPEED_9V, SensorMode::RAW);
    assert_eq!(bt(&u1, false), hex("05 00 | 80 05 03 0b 00"));
    assert_eq!(ask(&mut b, "05 00 | 80 05 03 0b 00"), None);
    b.advance(100);

    let u2 = Command::LsWrite {
        port: InputPort::S4,
        tx: vec![0x02, 0x41, 0x02],
        rx_len: 0,
    };
    assert_eq!(bt(&u2, true), hex("08 00 | 00 0f 03 03 00 02 41 02"));
    assert_eq!(decode(&u2, "03 00 | 02 0f 00").unwrap(), Reply::Ack);
    assert_eq!(
        ask(&mut b, "08 00 | 00 0f 03 03 00 02 41 02"),
        Some(hex("03 00 | 02 0f 00"))
    );

    let u3 = Command::LsWrite {
        port: InputPort::S4,
        tx: vec![0x02, 0x42],
        rx_len: 1,
    };
    assert_eq!(bt(&u3, true), hex("07 00 | 00 0f 03 02 01 02 42"));
    assert_eq!(
        ask(&mut b, "07 00 | 00 0f 03 02 01 02 42"),
        Some(hex("03 00 | 02 0f 00"))
    );

    let u4 = Command::LsGetStatus {
        port: InputPort::S4,
    };
    assert_eq!(bt(&u4, true), hex("03 00 | 00 0e 03"));
    assert_eq!(
        decode(&u4, "04 00 | 02 0e 00 01").unwrap(),
        Reply::LsStatus { bytes_ready: 1 }
    );
    assert_eq!(
        ask(&mut b, "03 00 | 00 0e 03"),
        Some(hex("04 00 | 02 0e 00 01"))
    );

    let u5 = Command::LsRead {
        port: InputPort::S4,
    };
    assert_eq!(bt(&u5, true), hex("03 00 | 00 10 03"));
    let reply = "14 00 | 02 10 00 01 2a 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00";
    assert_eq!(
        decode(&u5, reply).unwrap(),
        Reply::LsRead { data: vec![42] }
    );
    assert_eq!(ask(&mut b, "03 00 | 00 10 03"), Some(hex(reply)));
}

#[test]
fn u6_read_version() {
    let c = Command::LsWrite {
        port: InputPort::S4,
        tx: vec![0x02, 0x00],
        rx_len: 8,
    };
    assert_eq!(bt(&c, true), hex("07 00 | 00 0f 03 02 08 02 00"));
    let status = Command::LsGetStatus {
        port: InputPort::S4,
    };
    assert_eq!(
        decode(&status, "04 00 | 02 0e 00 08").unwrap(),
        Reply::LsStatus { bytes_ready: 8 }
    );
    let read = Command::LsRead {
        port: InputPort::S4,
    };
    let reply = "14 00 | 02 10 00 08 56 31 2e 30 00 00 00 00 00 00 00 00 00 00 00 00";
    assert_eq!(
        decode(&read, reply).unwrap(),
        Reply::LsRead {
            data: b"V1.0\0\0\0\0".to_vec()
        }
    );
    let mut b = brick();
    ask(&mut b, "05 00 | 80 05 03 0b 00");
    b.advance(100);
    assert_eq!(
        ask(&mut b, "07 00 | 00 0f 03 02 08 02 00"),
        Some(hex("03 00 | 02 0f 00"))
    );
    assert_eq!(
        ask(&mut b, "03 00 | 00 0e 03"),
        Some(hex("04 00 | 02 0e 00 08"))
    );
    assert_eq!(ask(&mut b, "03 00 | 00 10 03"), Some(hex(reply)));
}

#[test]
fn u7_pending_and_u8_bus_error() {
    let c = Command::LsGetStatus {
        port: InputPort::S4,
    };
    let e = decode(&c, "04 00 | 02 0e 20 00").unwrap_err();
    assert_eq!(e.status(), Some(Status::PENDING));
    assert!(
        e.to_string().contains("pending communication transaction"),
        "{e}"
    );
    let e = decode(&c, "04 00 | 02 0e dd 00").unwrap_err();
    assert_eq!(e.status(), Some(Status::BUS_ERROR));
    assert!(e.to_string().contains("communication bus error"), "{e}");

    // The emulator: pending once (default configuration), and a bus error
    // when nothing answers at the I2C address.
    let mut b = EmulatedBrick::new(StaticBody::default());
    ask(&mut b, "05 00 | 80 05 03 0b 00");
    b.advance_firmware(100);
    ask(&mut b, "07 00 | 00 0f 03 02 01 02 42");
    assert_eq!(
        ask(&mut b, "03 00 | 00 0e 03"),
        Some(hex("04 00 | 02 0e 20 00"))
    );
    assert_eq!(
        ask(&mut b, "03 00 | 00 0e 03"),
        Some(hex("04 00 | 02 0e 00 01"))
    );
    ask(&mut b, "03 00 | 00 10 03");
    // Wrong I2C address 0x04: no device answers.
    ask(&mut b, "07 00 | 00 0f 03 02 01 04 42");
    assert_eq!(
        ask(&mut b, "03 00 | 00 0e 03"),
        Some(hex("04 00 | 02 0e dd 00"))
    );
}

// --- 3.4 Brick / system -----------------------------------------------------

#[test]
fn b1_battery() {
    let c = Command::GetBatteryLevel;
    assert_eq!(bt(&c, true), hex("02 00 | 00 0b"));
    assert_eq!(
        decode(&c, "05 00 | 02 0b 00 bb 1f").unwrap(),
        Reply::BatteryLevel { millivolts: 8123 }
    );
    assert_eq!(
        ask(&mut brick(), "02 00 | 00 0b"),
        Some(hex("05 00 | 02 0b 00 bb 1f"))
    );
}

#[test]
fn b2_keep_alive() {
    let c = Command::KeepAlive;
    assert_eq!(bt(&c, true), hex("02 00 | 00 0d"));
    assert_eq!(
        decode(&c, "07 00 | 02 0d 00 c0 27 09 00").unwrap(),
        Reply::KeepAlive {
            sleep_timeout_ms: 600_000
        }
    );
    assert_eq!(
        ask(&mut brick(), "02 00 | 00 0d"),
        Some(hex("07 00 | 02 0d 00 c0 27 09 00"))
    );
}

#[test]
fn b3_message_write() {
    let c = Command::MessageWrite {
        inbox: 1,
        data: b"go".to_vec(),
    };
    assert_eq!(bt(&c, true), hex("07 00 | 00 09 01 03 67 6f 00"));
    assert_eq!(decode(&c, "03 00 | 02 09 00").unwrap(), Reply::Ack);
    let mut b = brick();
    b.config_mut().program = Some("maze.rxe".into());
    assert_eq!(
        ask(&mut b, "07 00 | 00 09 01 03 67 6f 00"),
        Some(hex("03 00 | 02 09 00"))
    );
}

#[test]
fn b4_firmware_version() {
    let c = Command::GetFirmwareVersion;
    assert_eq!(bt(&c, true), hex("02 00 | 01 88"));
    assert_eq!(
        decode(&c, "07 00 | 02 88 00 7c 01 1d 01").unwrap(),
        Reply::FirmwareVersion(FirmwareVersion {
            protocol_major: 1,
            protocol_minor: 124,
            firmware_major: 1,
            firmware_minor: 29,
        })
    );
    assert_eq!(
        ask(&mut brick(), "02 00 | 01 88"),
        Some(hex("07 00 | 02 88 00 7c 01 1d 01"))
    );
}

#[test]
fn b5_device_info() {
    let c = Command::GetDeviceInfo;
    assert_eq!(bt(&c, true), hex("02 00 | 01 9b"));
    let reply = "21 00 | 02 9b 00 4e 58 54 00 00 00 00 00 00 00 00 00 00 00 00 00 16 53 01 02 03 00 00 00 00 00 c8 af 00 00";
    let Reply::DeviceInfo(d) = decode(&c, reply).unwrap() else {
        panic!("not device info")
    };
    assert_eq!(
        d,
        DeviceInfo {
            name: "NXT".into(),
            bt_address: [0x00, 0x16, 0x53, 0x01, 0x02, 0x03],
            link_quality: [0; 4],
            free_flash: 45000,
        }
    );
    assert_eq!(d.address_string(), "00:16:53:01:02:03");
    assert_eq!(ask(&mut brick(), "02 00 | 01 9b"), Some(hex(reply)));
}

// --- 3.5 USB: the same telegrams, no prefix ----------------------------------

#[test]
fn x1_to_x4_usb() {
    let x1 = motor(OutputPort::B, 75, 0x05, 1, 0, 0x20);
    assert_eq!(
        x1.encode(false).unwrap(),
        hex("80 04 01 4b 05 01 00 20 00 00 00 00")
    );
    let x2 = input_mode(InputPort::S1, SensorType::SWITCH, SensorMode::BOOLEAN);
    assert_eq!(x2.encode(false).unwrap(), hex("80 05 00 01 20"));
    let x3 = Command::GetInputValues {
        port: InputPort::S1,
    };
    assert_eq!(x3.encode(true).unwrap(), hex("00 07 00"));
    let Reply::InputValues(v) =
        decode_reply(&x3, &hex("02 07 00 00 01 00 01 20 b7 00 b7 00 01 00 b7 00")).unwrap()
    else {
        panic!()
    };
    assert_eq!((v.raw, v.scaled), (183, 1));
    let x4 = Command::GetBatteryLevel;
    assert_eq!(x4.encode(true).unwrap(), hex("00 0b"));
    assert_eq!(
        decode_reply(&x4, &hex("02 0b 00 bb 1f")).unwrap(),
        Reply::BatteryLevel { millivolts: 8123 }
    );
}

// --- 3.6 Derived vectors ---------------------------------------------------------

#[test]
fn derived_vectors_from_the_emulator() {
    let mut b = brick();
    let cases = [
        (
            "0c 00 | 00 04 01 4b 05 01 00 20 00 00 00 00",
            "03 00 | 02 04 00",
        ),
        ("05 00 | 00 05 00 01 20", "03 00 | 02 05 00"),
        ("05 00 | 00 05 07 01 20", "03 00 | 02 05 c0"),
        (
            "03 00 | 00 06 03",
            "19 00 | 02 06 c0 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00",
        ),
        (
            "03 00 | 00 07 04",
            "10 00 | 02 07 c0 00 00 00 00 00 00 00 00 00 00 00 00 00",
        ),
        ("07 00 | 00 09 01 03 67 6f 00", "03 00 | 02 09 ec"),
        ("02 00 | 00 14", "03 00 | 02 14 be"),
    ];
    for (request, reply) in cases {
        assert_eq!(ask(&mut b, request), Some(hex(reply)), "request {request}");
    }
    // All motors off.
    let c = Command::SetOutputState(OutputSetting::coast(OutputPort::ALL));
    assert_eq!(
        bt(&c, false),
        hex("0c 00 | 80 04 ff 00 00 00 00 00 00 00 00 00")
    );
    assert_eq!(
        ask(&mut b, "0c 00 | 80 04 ff 00 00 00 00 00 00 00 00 00"),
        None
    );
    // And the errors decode to typed statuses naming their meaning.
    let e = decode(
        &Command::MessageWrite {
            inbox: 1,
            data: b"go".to_vec(),
        },
        "03 00 | 02 09 ec",
    )
    .unwrap_err();
    assert_eq!(e.status(), Some(Status::NO_ACTIVE_PROGRAM));
    assert_eq!(
        e.to_string(),
        "brick answered MESSAGEWRITE with status 0xEC: no active program"
    );
    let e = decode(
        &Command::GetOutputState {
            port: OutputPort(3),
        },
        "19 00 | 02 06 c0 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00",
    )
    .unwrap_err();
    assert_eq!(e.status(), Some(Status::OUT_OF_RANGE));
}

#[test]
fn decoded_requests_round_trip() {
    // The brick side parses what the PC side encodes.
    let commands = [
        Command::StartProgram {
            file: "maze.rxe".into(),
        },
        Command::StopProgram,
        Command::PlaySoundFile {
            looping: true,
            file: "Woops.rso".into(),
        },
        Command::PlayTone {
            freq_hz: 440,
            duration_ms: 500,
        },
        motor(OutputPort::C, -50, 0x01, 1, 0, 0x20),
        input_mode(InputPort::S4, SensorType::LOWSPEED_9V, SensorMode::RAW),
        Command::GetOutputState {
            port: OutputPort::A,
        },
        Command::GetInputValues {
            port: InputPort::S2,
        },
        Command::ResetInputScaledValue {
            port: InputPort::S1,
        },
        Command::MessageWrite {
            inbox: 3,
            data: b"hello".to_vec(),
        },
        Command::ResetMotorPosition {
            port: OutputPort::B,
            relative: false,
        },
        Command::GetBatteryLevel,
        Command::StopSoundPlayback,
        Command::KeepAlive,
        Command::LsGetStatus {
            port: InputPort::S4,
        },
        Command::LsWrite {
            port: InputPort::S4,
            tx: vec![2, 0x42],
            rx_len: 1,
        },
        Command::LsRead {
            port: InputPort::S4,
        },
        Command::GetCurrentProgramName,
        Command::MessageRead {
            remote_inbox: 10,
            local_inbox: 0,
            remove: true,
        },
        Command::GetFirmwareVersion,
        Command::GetDeviceInfo,
    ];
    for c in commands {
        for reply in [true, false] {
            let t = c.encode(reply).unwrap();
            let r = Command::decode(&t).unwrap();
            assert_eq!(r.command, c);
            assert_eq!(r.reply, reply);
        }
    }
}
