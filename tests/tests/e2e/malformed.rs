//! A coordinator answers a request it cannot decode with INVALID_ARGUMENT (the sender's bad
//! input), and keeps serving.

use super::cluster::{self, Coordinator};
use tonic::codec::{BufferSettings, Codec, DecodeBuf, Decoder, EncodeBuf, Encoder};
use tonic::{Code, Status};

/// Sends raw bytes as a message, and reads the answer's bytes.
#[derive(Clone, Copy, Default)]
struct Raw;

impl Codec for Raw {
    type Encode = Vec<u8>;
    type Decode = Vec<u8>;
    type Encoder = Raw;
    type Decoder = Raw;
    fn encoder(&mut self) -> Raw {
        Raw
    }
    fn decoder(&mut self) -> Raw {
        Raw
    }
}

impl Encoder for Raw {
    type Item = Vec<u8>;
    type Error = Status;
    fn encode(&mut self, item: Vec<u8>, buf: &mut EncodeBuf<'_>) -> Result<(), Status> {
        use tonic::codegen::Bytes;
        bytes::BufMut::put(buf, Bytes::from(item));
        Ok(())
    }
    fn buffer_settings(&self) -> BufferSettings {
        BufferSettings::default()
    }
}

impl Decoder for Raw {
    type Item = Vec<u8>;
    type Error = Status;
    fn decode(&mut self, buf: &mut DecodeBuf<'_>) -> Result<Option<Vec<u8>>, Status> {
        use bytes::Buf;
        Ok(Some(buf.copy_to_bytes(buf.remaining()).to_vec()))
    }
    fn buffer_settings(&self) -> BufferSettings {
        BufferSettings::default()
    }
}

#[test]
fn an_undecodable_request_is_an_invalid_argument() {
    let dir = tempfile::tempdir().expect("temp dir");
    let coordinator = Coordinator::start(&dir.path().join("store"), "127.0.0.1:0", &[]);
    let rt = cluster::runtime();
    rt.block_on(async {
        let channel = tonic::transport::Endpoint::from_shared(coordinator.url())
            .expect("url")
            .connect()
            .await
            .expect("connects");
        let mut grpc = tonic::client::Grpc::new(channel);
        grpc.ready().await.expect("ready");
        // A length-delimited field whose length runs past the end of the message.
        let path = tonic::codegen::http::uri::PathAndQuery::from_static("/arlequin.v1.Jobs/Get");
        let status = grpc
            .unary(tonic::Request::new(vec![0x0a, 0x7f, 0x01]), path, Raw)
            .await
            .expect_err("refused");
        assert_eq!(status.code(), Code::InvalidArgument, "{status:?}");
        assert!(
            status.message().contains("malformed protobuf message"),
            "{status:?}"
        );
        // It keeps serving.
        let mut client = cluster::client(&coordinator.url()).await;
        let jobs = client
            .list(proto::v1::ListRequest {})
            .await
            .expect("list")
            .into_inner();
        assert!(jobs.jobs.is_empty());
    });
}
