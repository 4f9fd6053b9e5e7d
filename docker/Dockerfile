# A Debian 12 image with busride built; the same setup script as a bare machine.
#   docker build -f docker/Dockerfile -t busride .
#   docker run --rm busride busride modes --preset county29
FROM debian:12
RUN apt-get update && apt-get install -y --no-install-recommends sudo ca-certificates && rm -rf /var/lib/apt/lists/*
WORKDIR /opt/busride
COPY . .
RUN bash scripts/setup.sh /opt/busride/build  # installs /usr/local/bin/busride
# DDS processes in the container stay on loopback, like everywhere else.
ENV CYCLONEDDS_URI=file:///opt/busride/configs/dds/cyclonedds-loopback.xml \
    FASTRTPS_DEFAULT_PROFILES_FILE=/opt/busride/configs/dds/fastdds-loopback.xml
CMD ["busride", "--help"]
