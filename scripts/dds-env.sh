# Sourced by every script that may start a DDS process: points both vendors at the shipped
# loopback-only profiles, so nothing discovers or sends beyond 127.0.0.1 (the network rule).
_busride_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export CYCLONEDDS_URI="file://$_busride_root/configs/dds/cyclonedds-loopback.xml"
export FASTRTPS_DEFAULT_PROFILES_FILE="$_busride_root/configs/dds/fastdds-loopback.xml"
export FASTDDS_DEFAULT_PROFILES_FILE="$FASTRTPS_DEFAULT_PROFILES_FILE"
unset _busride_root
