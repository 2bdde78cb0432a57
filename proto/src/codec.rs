//! The protobuf codec of the generated services: prost's, except that a message that cannot be
//! decoded is an INVALID_ARGUMENT (the sender's bad input), not prost's INTERNAL (which reads as
//! a fault of the side that received it).

use tonic::codec::{BufferSettings, Codec, DecodeBuf, Decoder};
use tonic::{Code, Status};
use tonic_prost::{ProstCodec, ProstDecoder, ProstEncoder};

/// [`ProstCodec`] with decoding errors as INVALID_ARGUMENT.
#[derive(Debug)]
pub struct ArlequinCodec<T, U>(ProstCodec<T, U>);

impl<T, U> Default for ArlequinCodec<T, U> {
    fn default() -> Self {
        ArlequinCodec(ProstCodec::default())
    }
}

impl<T, U> Codec for ArlequinCodec<T, U>
where
    T: prost::Message + Send + 'static,
    U: prost::Message + Default + Send + 'static,
{
    type Encode = T;
    type Decode = U;
    type Encoder = ProstEncoder<T>;
    type Decoder = ArlequinDecoder<U>;

    fn encoder(&mut self) -> Self::Encoder {
        self.0.encoder()
    }

    fn decoder(&mut self) -> Self::Decoder {
        ArlequinDecoder(self.0.decoder())
    }
}

/// [`ProstDecoder`] with decoding errors as INVALID_ARGUMENT.
#[derive(Debug)]
pub struct ArlequinDecoder<U>(ProstDecoder<U>);

impl<U: prost::Message + Default> Decoder for ArlequinDecoder<U> {
    type Item = U;
    type Error = Status;

    fn decode(&mut self, buf: &mut DecodeBuf<'_>) -> Result<Option<U>, Status> {
        self.0.decode(buf).map_err(|s| {
            if s.code() == Code::Internal {
                Status::invalid_argument(format!("malformed protobuf message: {}", s.message()))
            } else {
                s
            }
        })
    }

    fn buffer_settings(&self) -> BufferSettings {
        self.0.buffer_settings()
    }
}
