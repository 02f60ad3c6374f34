//! Property tests: the decoders and the emulator never panic, whatever the
//! bytes, and encoding round-trips through the brick-side decoder.

use nxt::protocol::{
    decode_reply, encode_reply_payload, frame_bt, reply_len, reply_telegram, Command, Deframer,
    InputPort, OutputPort, OutputSetting, Reply, SensorMode, SensorType, Status,
};
use nxt::{EmulatedBrick, StaticBody};
use proptest::prelude::*;

fn any_command() -> impl Strategy<Value = Command> {
    let port = any::<u8>();
    prop_oneof![
        Just(Command::StopProgram),
        Just(Command::GetBatteryLevel),
        Just(Command::KeepAlive),
        Just(Command::StopSoundPlayback),
        Just(Command::GetCurrentProgramName),
        Just(Command::GetFirmwareVersion),
        Just(Command::GetDeviceInfo),
        "[a-z]{0,19}".prop_map(|file| Command::StartProgram { file }),
        (any::<bool>(), "[a-z]{0,19}")
            .prop_map(|(looping, file)| Command::PlaySoundFile { looping, file }),
        (any::<u16>(), any::<u16>()).prop_map(|(freq_hz, duration_ms)| Command::PlayTone {
            freq_hz,
            duration_ms
        }),
        (port, any::<i8>(), any::<u32>()).prop_map(|(p, power, limit)| {
            Command::SetOutputState(OutputSetting::run(OutputPort(p), power, limit))
        }),
        (port, any::<u8>(), any::<u8>()).prop_map(|(p, t, m)| Command::SetInputMode {
            port: InputPort(p),
            sensor_type: SensorType(t),
            mode: SensorMode(m),
        }),
        port.prop_map(|p| Command::GetOutputState {
            port: OutputPort(p)
        }),
        port.prop_map(|p| Command::GetInputValues { port: InputPort(p) }),
        port.prop_map(|p| Command::ResetInputScaledValue { port: InputPort(p) }),
        port.prop_map(|p| Command::LsGetStatus { port: InputPort(p) }),
        port.prop_map(|p| Command::LsRead { port: InputPort(p) }),
        (any::<u8>(), proptest::collection::vec(1u8..=255, 0..=58))
            .prop_map(|(inbox, data)| Command::MessageWrite { inbox, data }),
        (port, any::<bool>()).prop_map(|(p, relative)| Command::ResetMotorPosition {
            port: OutputPort(p),
            relative
        }),
        (
            port,
            proptest::collection::vec(any::<u8>(), 0..=16),
            0u8..=16
        )
            .prop_map(|(p, tx, rx_len)| Command::LsWrite {
                port: InputPort(p),
                tx,
                rx_len
            }),
        (any::<u8>(), any::<u8>(), any::<bool>()).prop_map(|(r, l, remove)| {
            Command::MessageRead {
                remote_inbox: r,
                local_inbox: l,
                remove,
            }
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// The reply decoder never panics on arbitrary bytes.
    #[test]
    fn decode_reply_never_panics(c in any_command(), bytes in proptest::collection::vec(any::<u8>(), 0..80)) {
        let _ = decode_reply(&c, &bytes);
    }

    /// Nor on bytes that look almost right: a reply header with the right
    /// opcode and a success status, followed by anything.
    #[test]
    fn decode_reply_never_panics_on_plausible_replies(c in any_command(), tail in proptest::collection::vec(any::<u8>(), 0..70)) {
        let mut t = vec![0x02, c.opcode(), 0x00];
        t.extend_from_slice(&tail);
        match decode_reply(&c, &t) {
            Ok(_) => prop_assert_eq!(Some(t.len()), reply_len(c.opcode())),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    /// The brick-side request decoder and the emulator never panic.
    #[test]
    fn emulator_never_panics(telegrams in proptest::collection::vec(proptest::collection::vec(any::<u8>(), 0..70), 1..20), step in 0u64..500) {
        let mut b = EmulatedBrick::new(StaticBody::default());
        for (i, t) in telegrams.iter().enumerate() {
            let _ = Command::decode(t);
            b.advance(i as u64 * step);
            if let Some(reply) = b.handle(t) {
                prop_assert!(reply.len() >= 3 && reply.len() <= 64);
                prop_assert_eq!(reply[0], 0x02);
            }
        }
    }

    /// Whatever the emulator answers to a well-formed command, the PC-side
    /// decoder accepts it or gives a typed status error.
    #[test]
    fn emulator_replies_decode(commands in proptest::collection::vec(any_command(), 1..20)) {
        let mut b = EmulatedBrick::new(StaticBody::default());
        for (i, c) in commands.iter().enumerate() {
            b.advance(i as u64 * 100);
            let t = c.encode(true).unwrap();
            let reply = b.handle(&t).expect("a reply was asked for");
            match decode_reply(c, &reply) {
                Ok(_) => {}
                Err(e) => prop_assert!(e.status().is_some(), "{:?} gave {}", c, e),
            }
        }
    }

    /// Encoding and the brick-side decoding round-trip.
    #[test]
    fn requests_round_trip(c in any_command(), reply in any::<bool>()) {
        let t = c.encode(reply).unwrap();
        prop_assert!(t.len() <= 64);
        let r = Command::decode(&t).unwrap();
        prop_assert_eq!(r.command, c);
        prop_assert_eq!(r.reply, reply);
    }

    /// Reply payloads round-trip through the PC-side decoder.
    #[test]
    fn battery_and_keepalive_round_trip(mv in any::<u16>(), ms in any::<u32>()) {
        let t = reply_telegram(0x0B, Status::SUCCESS, &encode_reply_payload(&Reply::BatteryLevel { millivolts: mv }));
        prop_assert_eq!(decode_reply(&Command::GetBatteryLevel, &t).unwrap(), Reply::BatteryLevel { millivolts: mv });
        let t = reply_telegram(0x0D, Status::SUCCESS, &encode_reply_payload(&Reply::KeepAlive { sleep_timeout_ms: ms }));
        prop_assert_eq!(decode_reply(&Command::KeepAlive, &t).unwrap(), Reply::KeepAlive { sleep_timeout_ms: ms });
    }

    /// The deframer never panics, and finds every telegram of a clean stream
    /// whatever the chunking.
    #[test]
    fn deframer_handles_any_chunking(telegrams in proptest::collection::vec(proptest::collection::vec(any::<u8>(), 1..=64), 0..10), cut in 1usize..20, garbage in proptest::collection::vec(any::<u8>(), 0..100)) {
        let mut d = Deframer::new();
        d.push(&garbage);
        while d.next_telegram().is_some() {}
        d.clear();
        let stream: Vec<u8> = telegrams.iter().flat_map(|t| frame_bt(t)).collect();
        let mut got = Vec::new();
        for chunk in stream.chunks(cut) {
            d.push(chunk);
            while let Some(t) = d.next_telegram() {
                got.push(t.unwrap());
            }
        }
        prop_assert_eq!(got, telegrams);
    }
}
