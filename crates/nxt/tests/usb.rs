//! USB without a brick: opening gives a typed error, never a panic. (With
//! an NXT plugged in, the brick must answer GET FIRMWARE VERSION.)

use nxt::{Brick, NxtError, Usb};

#[test]
fn usb_without_a_brick_is_a_typed_error() {
    match Usb::open(0) {
        Err(NxtError::Usb(msg)) => assert!(!msg.is_empty()),
        Err(other) => panic!("expected a USB error, got {other:?}"),
        Ok(usb) => {
            let mut brick = Brick::new(usb);
            brick.firmware_version().expect("a brick on USB answers");
        }
    }
    // A brick number that cannot exist.
    assert!(matches!(Usb::open(usize::MAX), Err(NxtError::Usb(_))));
}
