# dynadog in a container: build, then a slim runtime with the binary and the bundled assets.
#
#   docker build -t REGISTRY/dynadog:TAG .
#   docker push REGISTRY/dynadog:TAG
#   docker run --rm -v "$PWD/out:/out" REGISTRY/dynadog:TAG dynadog generate --out /out/demo --count 16
#
# The binary looks for assets/ (model file, clips, background photos) in its working directory,
# then in the folder it was built in (CARGO_MANIFEST_DIR). Both stages use /opt/dynadog, so the
# image finds them from any working directory.
#
# On x86-64 the build targets AVX2 (.cargo/config.toml); for nodes without it, pass for
# instance --build-arg DYNADOG_RUSTFLAGS="-C target-cpu=x86-64" (a baseline build, whose
# images are the same as the AVX2 build's).

FROM rust:1-bookworm AS build
ARG DYNADOG_RUSTFLAGS=""
WORKDIR /opt/dynadog
COPY . .
# An empty RUSTFLAGS would replace the config's flags, so it is set only when asked for.
RUN if [ -n "$DYNADOG_RUSTFLAGS" ]; then export RUSTFLAGS="$DYNADOG_RUSTFLAGS"; fi \
    && cargo build --release --locked \
    && strip --strip-debug target/release/dynadog

FROM debian:bookworm-slim
COPY --from=build /opt/dynadog/target/release/dynadog /usr/local/bin/dynadog
COPY --from=build /opt/dynadog/assets /opt/dynadog/assets
WORKDIR /opt/dynadog
CMD ["dynadog", "--help"]
