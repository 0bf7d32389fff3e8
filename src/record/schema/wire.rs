//! The protobuf wire format where the derive does not do what the recording needs: repeated
//! doubles written packed.

/// A repeated double field written packed (one tag and length, then the values), as proto3
/// packs repeated scalars by default; the derive writes each value with its own tag. Readers
/// accept both; packed is 8 bytes a value instead of 9 and decodes in one pass.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Packed(pub Vec<f64>);

impl std::ops::Deref for Packed {
    type Target = Vec<f64>;
    fn deref(&self) -> &Vec<f64> {
        &self.0
    }
}

impl std::ops::DerefMut for Packed {
    fn deref_mut(&mut self) -> &mut Vec<f64> {
        &mut self.0
    }
}

impl foxglove::protobuf::ProtobufField for Packed {
    fn field_type() -> foxglove::prost_types::field_descriptor_proto::Type {
        foxglove::prost_types::field_descriptor_proto::Type::Double
    }

    fn wire_type() -> u32 {
        2 // length-delimited
    }

    fn repeating() -> bool {
        true
    }

    fn write_tagged(&self, field_number: u32, buf: &mut impl bytes::BufMut) {
        // proto3: an empty repeated field is not written.
        if self.0.is_empty() {
            return;
        }
        put_varint(u64::from((field_number << 3) | Self::wire_type()), buf);
        self.write(buf);
    }

    fn write(&self, buf: &mut impl bytes::BufMut) {
        put_varint(8 * self.0.len() as u64, buf);
        for v in &self.0 {
            buf.put_f64_le(*v);
        }
    }

    fn encoded_len(&self) -> usize {
        let n = 8 * self.0.len();
        foxglove::protobuf::encoded_len_varint(n as u64) + n
    }

    fn encoded_len_tagged(&self, field_number: u32) -> usize {
        if self.0.is_empty() {
            return 0;
        }
        let tag = u64::from((field_number << 3) | Self::wire_type());
        foxglove::protobuf::encoded_len_varint(tag) + self.encoded_len()
    }
}

/// Protobuf's base-128 varint.
fn put_varint(mut v: u64, buf: &mut impl bytes::BufMut) {
    while v >= 0x80 {
        buf.put_u8((v as u8) | 0x80);
        v >>= 7;
    }
    buf.put_u8(v as u8);
}
