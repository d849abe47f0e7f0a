# One image with every cellplan executable: the services share most of their libraries (protobuf,
# ZeroMQ, FCL, OMPL), so one build stage and one runtime layer serve all four and the client; each
# compose service just runs a different command. libjs-three is build-time only: `cellplan view`
# embeds three.js in the binary.
FROM debian:bookworm AS build
RUN apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      build-essential cmake ninja-build ccache pkg-config protobuf-compiler libprotobuf-dev \
      libzmq3-dev cppzmq-dev libeigen3-dev libfcl-dev libompl-dev libboost-serialization-dev \
      libboost-filesystem-dev libboost-system-dev libboost-program-options-dev libspdlog-dev \
      libfmt-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libassimp-dev liburdfdom-dev libqhull-dev \
      libjs-three \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCELLPLAN_BUILD_TESTS=OFF -DCELLPLAN_BUILD_BENCH=OFF \
    && cmake --build /build --target cellplan-ik cellplan-seq cellplan-path cellplan-gateway cellplan

FROM debian:bookworm-slim AS runtime
RUN apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libprotobuf32 libzmq5 libfcl0.7 libompl16 libboost-serialization1.74.0 \
      libboost-filesystem1.74.0 libboost-system1.74.0 libspdlog1.10 libfmt9 libyaml-cpp0.7 \
      libassimp5 libccd2 liboctomap1.9 libqhull-r8.0 liburdfdom-model3.0 libconsole-bridge1.0 \
      libtinyxml2.6.2v5 \
    && rm -rf /var/lib/apt/lists/*
COPY --from=build /build/bin/cellplan-ik /build/bin/cellplan-seq /build/bin/cellplan-path \
                  /build/bin/cellplan-gateway /build/bin/cellplan /usr/local/bin/
COPY deploy/demo /opt/cellplan/demo
# The demo cell's real UR5 (URDF, meshes, spheres, pairs), at ../robots from the cell file.
COPY deploy/robots /opt/cellplan/robots
RUN useradd --system --create-home cellplan && mkdir -p /var/cache/cellplan \
    && chown cellplan /var/cache/cellplan
USER cellplan
