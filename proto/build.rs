//! Compiles `proto/arlequin/v1/arlequin.proto` with protox (no system protoc) into tonic code.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let fds = protox::compile(["arlequin/v1/arlequin.proto"], ["proto"])?;
    tonic_prost_build::configure()
        .build_server(true)
        .build_client(true)
        // Undecodable messages are INVALID_ARGUMENT, not INTERNAL (see src/codec.rs).
        .codec_path("crate::codec::ArlequinCodec")
        .compile_fds(fds)?;
    // compile_fds does not emit it itself.
    println!("cargo:rerun-if-changed=proto");
    Ok(())
}
