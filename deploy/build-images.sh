#!/usr/bin/env bash
# Builds the static arlequin binaries on the host, fills deploy/dist/ and builds the two images from deploy/Dockerfile.prebuilt.
#
# Usage: deploy/build-images.sh   (prefix with `nice -n 10` to keep a shared machine responsive)
# Environment:
#   ARLEQUIN_COORDINATOR_IMAGE  tag of the coordinator image (default arlequin-coordinator:local)
#   ARLEQUIN_WORKER_IMAGE       tag of the worker image      (default arlequin-worker:local)
#   CARGO_TARGET_DIR            cargo's target directory     (default <repository>/target)
#   ARLEQUIN_STRIP              1 (default): strip debug info from the packaged copies; 0: keep it
#   ARLEQUIN_SKIP_CARGO         1: package the binaries already built, without running cargo
set -euo pipefail

deploy_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo_dir="$(cd "$deploy_dir/.." && pwd)"
coordinator_image="${ARLEQUIN_COORDINATOR_IMAGE:-arlequin-coordinator:local}"
worker_image="${ARLEQUIN_WORKER_IMAGE:-arlequin-worker:local}"
target_dir="${CARGO_TARGET_DIR:-$repo_dir/target}"
triple=x86_64-unknown-linux-gnu
release_dir="$target_dir/$triple/release"
dist="$deploy_dir/dist"

if [[ "$(uname -m)" != x86_64 ]]; then
    echo "build-images.sh: this script builds x86_64 binaries; on $(uname -m) use deploy/Dockerfile" >&2
    exit 2
fi

if [[ "${ARLEQUIN_SKIP_CARGO:-0}" != 1 ]]; then
    echo "==> building static binaries (target $triple, crt-static) in $target_dir"
    # The explicit --target keeps RUSTFLAGS off the build scripts and proc macros, which must
    # stay dynamically linked host programs.
    (cd "$repo_dir" && CARGO_TARGET_DIR="$target_dir" RUSTFLAGS="-C target-feature=+crt-static" \
        cargo build --release --locked --target "$triple" -p coordinator -p worker)
fi

for bin in arlequin arlequin-worker; do
    if [[ ! -x "$release_dir/$bin" ]]; then
        echo "build-images.sh: $release_dir/$bin is missing" >&2
        exit 1
    fi
    # A dynamically linked binary would not start in a scratch image.
    if ! file -L "$release_dir/$bin" | grep -q 'static'; then
        echo "build-images.sh: $release_dir/$bin is not statically linked:" >&2
        file -L "$release_dir/$bin" >&2
        exit 1
    fi
done

echo "==> filling $dist"
rm -rf "$dist"
mkdir -p "$dist/empty"
for bin in arlequin arlequin-worker; do
    if [[ "${ARLEQUIN_STRIP:-1}" == 1 ]] && command -v strip >/dev/null; then
        strip --strip-debug -o "$dist/$bin" "$release_dir/$bin"
    else
        cp "$release_dir/$bin" "$dist/$bin"
    fi
    chmod 0755 "$dist/$bin"
done
ls -l "$dist"

echo "==> building $coordinator_image and $worker_image"
docker build -q -f "$deploy_dir/Dockerfile.prebuilt" --target coordinator -t "$coordinator_image" "$dist"
docker build -q -f "$deploy_dir/Dockerfile.prebuilt" --target worker -t "$worker_image" "$dist"
docker image ls --format '{{.Repository}}:{{.Tag}}  {{.Size}}' | grep -F -e "$coordinator_image" -e "$worker_image" || true
