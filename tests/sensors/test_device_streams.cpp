// Device streams (issue 10): source URIs, the line rules, the readers for a pty, UDP, a pipe and
// a file, and `busride emulate-device` read back through them. Behaviour only (values, counts,
// line numbers, outcomes): no verdict depends on timing. Every socket is on 127.0.0.1.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <pty.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "busride/common/error.hpp"
#include "busride/sensors/csv_line.hpp"
#include "busride/sensors/device_emulator.hpp"
#include "busride/sensors/posix_fd.hpp"
#include "busride/sensors/sample_stream.hpp"
#include "busride/sensors/sensor_source.hpp"

namespace busride::sensors {
namespace {

namespace fs = std::filesystem;
const std::string busride_exe = BUSRIDE_BINARY_DIR "/orchestrator/busride";
constexpr common::time_ns second = common::ns_per_second;

// A scratch folder under the build tree, removed with everything in it on destruction.
struct scratch_dir {
  fs::path path;
  explicit scratch_dir(const std::string& name)
      : path(fs::path(BUSRIDE_BINARY_DIR) / "tests" / "sensors_scratch" /
             (name + "_" + std::to_string(::getpid()))) {
    fs::create_directories(path);
  }
  ~scratch_dir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A recording: time_s plus two channels, n rows at 1 kHz, values with all 17 digits.
std::string recording_text(int n) {
  std::string out = "time_s,row3.floor.acc_z,row3.floor.acc_x\n";
  char buf[128];
  for (int i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%.3f,%.17g,%.17g\n", i / 1000.0, std::sin(0.37 * i) * 2.5,
                  0.001 * i * i - 3.0);
    out += buf;
  }
  return out;
}

// Reads every sample of a stream until it ends or `want` samples arrived (deadline: 30 s, a
// guard against a hang, not a verdict).
// `silence`: a shorter wait per sample, for streams whose data is all buffered already.
std::vector<sample_line> read_samples(sample_stream& s, std::size_t want, read_result* last,
                                      common::time_ns silence = 30 * second) {
  std::vector<sample_line> out;
  const common::time_ns deadline = monotonic_now() + 30 * second;
  while (out.size() < want) {
    read_result r = s.next(std::min(deadline, monotonic_now() + silence));
    if (r.status != read_status::sample) {
      if (last) *last = r;
      break;
    }
    out.push_back(std::move(r.sample));
  }
  return out;
}

void expect_same_samples(const std::vector<sample_line>& got,
                         const std::vector<sample_line>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].time, want[i].time) << "sample " << i;
    EXPECT_EQ(got[i].values, want[i].values) << "sample " << i;
  }
}

void write_all(int fd, const std::string& s) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::write(fd, s.data() + off, s.size() - off);
    ASSERT_GT(n, 0) << std::strerror(errno);
    off += static_cast<std::size_t>(n);
  }
}

// A pseudo-terminal pair; both ends are closed on destruction.
struct pty_pair {
  unique_fd master, slave;
  std::string slave_path;
  pty_pair() {
    int m = -1, s = -1;
    char name[256] = {};
    if (::openpty(&m, &s, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    master.reset(m);
    slave.reset(s);
    slave_path = name;
  }
};

// A `busride` child process; killed and reaped on destruction if still running.
struct child_process {
  pid_t pid = -1;
  child_process(const std::vector<std::string>& args, const fs::path& log, int stdout_fd = -1) {
    std::vector<std::string> argv{busride_exe};
    argv.insert(argv.end(), args.begin(), args.end());
    std::vector<char*> c;
    for (auto& a : argv) c.push_back(a.data());
    c.push_back(nullptr);
    pid = ::fork();
    if (pid == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(stdout_fd >= 0 ? stdout_fd : fd, 1);
      ::dup2(fd, 2);
      ::execv(c[0], c.data());
      ::_exit(127);
    }
  }
  // Exit code, or 128 + signal; -1 when it had to be killed after the guard timeout.
  int wait(int guard_s = 60) {
    const common::time_ns deadline = monotonic_now() + guard_s * second;
    int status = 0;
    while (pid > 0) {
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        pid = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      if (monotonic_now() > deadline) break;
      ::usleep(2000);
    }
    kill_now();
    return -1;
  }
  void kill_now() {
    if (pid <= 0) return;
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    pid = -1;
  }
  ~child_process() { kill_now(); }
};

// A UDP sender on loopback.
struct udp_sender {
  unique_fd fd{::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0)};
  sockaddr_in to{};
  explicit udp_sender(std::uint16_t port) {
    to.sin_family = AF_INET;
    to.sin_port = htons(port);
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  }
  void send(const std::string& d) {
    ASSERT_EQ(::sendto(fd.get(), d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to),
                       sizeof to),
              static_cast<ssize_t>(d.size()));
  }
};

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const common::input_error& e) {
    return e.what();
  }
  return "(no input_error)";
}

TEST(SensorSource, ParsesEveryKind) {
  const auto f = parse_sensor_source("file:rec/a.csv", "--sensor");
  EXPECT_EQ(f.kind, device_kind::file);
  EXPECT_EQ(f.path, "rec/a.csv");
  const auto s = parse_sensor_source("serial:/dev/ttyUSB0@921600", "--sensor");
  EXPECT_EQ(s.kind, device_kind::serial);
  EXPECT_EQ(s.path, "/dev/ttyUSB0");
  EXPECT_EQ(s.baud, 921600);
  EXPECT_EQ(parse_sensor_source("serial:/dev/ttyS0", "--sensor").baud, default_baud);
  const auto u = parse_sensor_source("udp:127.0.0.1:5005", "--sensor");
  EXPECT_EQ(u.kind, device_kind::udp);
  EXPECT_EQ(u.host, "127.0.0.1");
  EXPECT_EQ(u.port, 5005);
  EXPECT_EQ(u.to_string(), "udp:127.0.0.1:5005");
  EXPECT_EQ(parse_sensor_source("stdin", "--sensor").kind, device_kind::standard_stream);
  EXPECT_EQ(parse_device_sink("stdout", "--to").kind, device_kind::standard_stream);
  for (int b : {9600, 115200, 460800, 921600}) {
    const auto r = parse_sensor_source("serial:/dev/x@" + std::to_string(b), "--sensor");
    EXPECT_EQ(r.baud, b);
  }
}

TEST(SensorSource, BadUrisNameTheOptionAndTheText) {
  const std::string baud =
      error_of([] { parse_sensor_source("serial:/dev/x@12345", "--sensor floor:row3"); });
  EXPECT_NE(baud.find("--sensor floor:row3 'serial:/dev/x@12345'"), std::string::npos) << baud;
  EXPECT_NE(baud.find("unsupported baud rate 12345"), std::string::npos) << baud;
  EXPECT_NE(baud.find("921600"), std::string::npos) << baud;  // the list of supported rates
  EXPECT_NE(error_of([] {
              parse_sensor_source("tcp:1.2.3.4:5", "--sensor");
            }).find("unknown scheme 'tcp'"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sensor_source("udp:localhost", "--sensor"); }).find("HOST:PORT"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sensor_source("udp:127.0.0.1:70000", "--sensor"); }).find("70000"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sensor_source("file:", "--sensor"); }).find("needs a path"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sensor_source("serial:@9600", "--sensor"); }).find("device path"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sensor_source("stdout", "--sensor"); }).find("no scheme"),
            std::string::npos);
  EXPECT_NE(
      error_of([] { parse_device_sink("udp:127.0.0.1:0", "--to"); }).find("port other than 0"),
      std::string::npos);
}

TEST(CsvLine, DeviceTimeIsExactIntegerNanoseconds) {
  common::time_ns t = 0;
  ASSERT_TRUE(parse_seconds_ns("0.001", t));
  EXPECT_EQ(t, 1'000'000);
  ASSERT_TRUE(parse_seconds_ns("12.3456789015", t));
  EXPECT_EQ(t, 12'345'678'902);  // tenth decimal rounds
  ASSERT_TRUE(parse_seconds_ns("-2", t));
  EXPECT_EQ(t, -2 * second);
  ASSERT_TRUE(parse_seconds_ns("1e-3", t));
  EXPECT_EQ(t, 1'000'000);
  ASSERT_TRUE(parse_seconds_ns(".5", t));
  EXPECT_EQ(t, 500'000'000);
  for (const char* bad : {"", "abc", "nan", "1.2.3", "inf", "1e99", "--1"})
    EXPECT_FALSE(parse_seconds_ns(bad, t)) << bad;
}

TEST(CsvLine, HeaderNamesTimeAndChannelsAndRejectsData) {
  const auto h = parse_stream_header("time_s, a ,b\r", "x");
  EXPECT_TRUE(h.has_time);
  EXPECT_EQ(h.channels, (std::vector<std::string>{"a", "b"}));
  const auto c = parse_stream_header("a;b", "x");
  EXPECT_FALSE(c.has_time);
  EXPECT_EQ(c.delimiter, ';');
  EXPECT_NE(error_of([] { parse_stream_header("0.1,2,3", "dev line 1"); }).find("dev line 1"),
            std::string::npos);
  EXPECT_THROW(parse_stream_header("time_s,a,a", "x"), common::input_error);
  EXPECT_THROW(parse_stream_header("time_s", "x"), common::input_error);
  parsed_row row;
  EXPECT_EQ(parse_data_row(h, "0.5,1,2", row), "");
  EXPECT_EQ(*row.time, 500'000'000);
  EXPECT_EQ(row.values, (std::vector<double>{1, 2}));
  EXPECT_EQ(parse_data_row(h, "0.5,1", row), "2 fields, the header has 3");
  EXPECT_EQ(parse_data_row(h, "0.5,1,x", row), "field 3 'x' is not a number");
  EXPECT_EQ(parse_data_row(h, "0.5,nan,1", row), "field 2 is NaN");
  EXPECT_EQ(parse_data_row(h, "0.5,1,-inf", row), "field 3 is infinite");
}

TEST(SerialStream, HeaderAndLinesThroughAPtyAtASetBaudGiveTheFileValues) {
  const scratch_dir scratch("pty");
  const fs::path& dir = scratch.path;
  const std::string text = recording_text(400);
  { std::ofstream(dir / "rec.csv") << text; }
  auto expected_stream =
      open_sample_stream(parse_sensor_source("file:" + (dir / "rec.csv").string(), "t"));
  const auto expected = read_samples(*expected_stream, 1000, nullptr);
  ASSERT_EQ(expected.size(), 400u);

  pty_pair pty;
  auto reader =
      open_sample_stream(parse_sensor_source("serial:" + pty.slave_path + "@460800", "t"));
  termios tio{};
  ASSERT_EQ(::tcgetattr(pty.slave.get(), &tio), 0);
  EXPECT_EQ(::cfgetispeed(&tio), B460800);
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(tio.c_cflag & (PARENB | CSTOPB), 0u);
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO), 0u);

  // Chunks of 50 lines (well within the pty's buffer), each read back before the next is written.
  std::istringstream lines(text);
  std::string line, chunk;
  std::vector<sample_line> got;
  int in_chunk = 0;
  bool header = true;
  auto flush = [&] {
    write_all(pty.master.get(), chunk);
    chunk.clear();
    auto part = read_samples(*reader, static_cast<std::size_t>(in_chunk), nullptr);
    ASSERT_EQ(part.size(), static_cast<std::size_t>(in_chunk));
    got.insert(got.end(), part.begin(), part.end());
    in_chunk = 0;
  };
  while (std::getline(lines, line)) {
    chunk += line + "\n";
    if (header) {
      header = false;
      continue;
    }
    if (++in_chunk == 50) flush();
  }
  if (in_chunk > 0) flush();
  expect_same_samples(got, expected);
  EXPECT_EQ(got.front().time, 0);
  EXPECT_EQ(got.back().time, 399'000'000);
  EXPECT_EQ(got[1].where.line, 3);  // the header is line 1
  EXPECT_DOUBLE_EQ(reader->measured_rate_hz(), 1000.0);
  EXPECT_EQ(reader->counters().received, 400);
  EXPECT_EQ(reader->counters().garbled, 0);
  ASSERT_NE(reader->header(), nullptr);
  EXPECT_EQ(reader->header()->channels,
            (std::vector<std::string>{"row3.floor.acc_z", "row3.floor.acc_x"}));
}

TEST(SerialStream, AClosedPtyMasterEndsTheStreamNamingTheDevice) {
  pty_pair pty;
  auto reader =
      open_sample_stream(parse_sensor_source("serial:" + pty.slave_path + "@921600", "t"));
  write_all(pty.master.get(), "time_s,a\n0,1\n0.001,2\n0.002,3");  // the last line is cut off
  const auto got = read_samples(*reader, 2, nullptr);
  ASSERT_EQ(got.size(), 2u);
  pty.master.reset();  // unplugged
  const auto r = reader->next(monotonic_now() + 10 * second);
  EXPECT_EQ(r.status, read_status::end_of_stream) << r.message;
  EXPECT_NE(r.message.find("serial:" + pty.slave_path + "@921600"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("hung up"), std::string::npos) << r.message;
  EXPECT_EQ(reader->next(monotonic_now()).status, read_status::end_of_stream);  // and stays ended
  // The cut-off line never becomes a sample: a truncated number would still parse.
  EXPECT_EQ(reader->counters().delivered, 2);
}

TEST(SerialStream, AMissingDeviceOrANonTerminalIsBadInputNamingIt) {
  EXPECT_NE(error_of([] {
              open_sample_stream(parse_sensor_source("serial:/dev/busride-none@9600", "t"));
            }).find("serial:/dev/busride-none@9600"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              open_sample_stream(parse_sensor_source("serial:/dev/null", "t"));
            }).find("not a serial line"),
            std::string::npos);
}

TEST(ByteStream, GarbledLinesAreCountedWithTheirLineNumbersAndTheRestIsRead) {
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  unique_fd write_end(p[1]);
  auto reader = adopt_byte_stream(unique_fd(p[0]), "pipe");
  write_all(write_end.get(),
            "# a comment\n"                        // 1
            "time_s,a,b\n"                         // 2 header
            "0.000,1,2\n"                          // 3
            "0.001,1\n"                            // 4 field count
            "\n"                                   // 5 blank
            "0.002,x,2\r\n"                        // 6 not a number
            "0.003,nan,2\n"                        // 7 NaN
            "0.004,5,6\n"                          // 8
            "0.004,7,8\n"                          // 9 time does not advance: dropped
                + std::string(5000, '9') + "\n" +  // 10 too long
                "0.005,9,10\n");                   // 11
  write_end.reset();
  read_result end;
  const auto got = read_samples(*reader, 100, &end);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].values, (std::vector<double>{1, 2}));
  EXPECT_EQ(got[1].values, (std::vector<double>{5, 6}));
  EXPECT_EQ(got[1].where.line, 8);
  EXPECT_EQ(got[2].values, (std::vector<double>{9, 10}));
  EXPECT_EQ(got[2].where.line, 11);
  EXPECT_EQ(end.status, read_status::end_of_stream);
  const auto& c = reader->counters();
  EXPECT_EQ(c.received, 8);
  EXPECT_EQ(c.garbled, 4);
  EXPECT_EQ(c.dropped, 1);
  EXPECT_EQ(c.delivered, 3);
  const auto& pr = reader->problems();
  ASSERT_EQ(pr.size(), 5u);
  const std::vector<std::int64_t> lines{4, 6, 7, 9, 10};
  for (std::size_t i = 0; i < pr.size(); ++i) EXPECT_EQ(pr[i].where.line, lines[i]) << pr[i].reason;
  EXPECT_EQ(pr[0].reason, "2 fields, the header has 3");
  EXPECT_EQ(pr[3].kind, problem_kind::dropped);
  EXPECT_NE(pr[4].reason.find("longer than"), std::string::npos);
}

TEST(ByteStream, WithoutATimeColumnSamplesCarryTheirArrivalTime) {
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  unique_fd write_end(p[1]);
  auto reader = adopt_byte_stream(unique_fd(p[0]), "pipe");
  const common::time_ns before = monotonic_now();
  write_all(write_end.get(), "acc_z\n0.5\n");
  auto first = read_samples(*reader, 1, nullptr);
  write_all(write_end.get(), "0.25\n");
  auto second_ = read_samples(*reader, 1, nullptr);
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(second_.size(), 1u);
  EXPECT_FALSE(reader->header()->has_time);
  EXPECT_EQ(first[0].time, first[0].arrival);
  EXPECT_GE(first[0].time, before);
  EXPECT_GE(second_[0].time, first[0].time);
  EXPECT_EQ(second_[0].values, std::vector<double>{0.25});
}

TEST(ByteStream, AStreamWithoutHeaderIsBadInputNamingTheLine) {
  int p[2];
  ASSERT_EQ(::pipe(p), 0);
  unique_fd write_end(p[1]);
  auto reader = adopt_byte_stream(unique_fd(p[0]), "pipe");
  write_all(write_end.get(), "0.0,1\n");
  const std::string e = error_of([&] { reader->next(monotonic_now() + 10 * second); });
  EXPECT_NE(e.find("pipe line 1"), std::string::npos) << e;
}

TEST(UdpStream, SeveralLinesPerDatagramWithDatagramNumbersForGarbledLines) {
  auto reader = open_sample_stream(parse_sensor_source("udp:127.0.0.1:0", "t"));
  const std::uint16_t port = bound_udp_port(*reader);
  ASSERT_NE(port, 0);
  EXPECT_EQ(reader->name(), "udp:127.0.0.1:" + std::to_string(port));
  udp_sender tx(port);
  tx.send("time_s,a,b\n0.000,1,2\n0.001,3,4\n");
  tx.send("0.002,5,6\n0.003,7,8\n0.004,9,10");  // last line without '\n'
  tx.send("0.005,11,12\n0.006,oops,14\n0.007,15,16\n");
  const auto got = read_samples(*reader, 7, nullptr);
  ASSERT_EQ(got.size(), 7u);
  for (std::size_t i = 0; i < got.size(); ++i) {
    const double v = i < 6 ? 2.0 * i + 1 : 2.0 * (i + 1) + 1;  // 0.006 is garbled
    EXPECT_EQ(got[i].values[0], v) << i;
  }
  EXPECT_EQ(got[6].time, 7'000'000);
  EXPECT_EQ(got[6].where.datagram, 3);
  EXPECT_EQ(got[6].where.line, 3);
  EXPECT_EQ(reader->counters().datagrams, 3);
  EXPECT_EQ(reader->counters().garbled, 1);
  ASSERT_EQ(reader->problems().size(), 1u);
  EXPECT_EQ(reader->problems()[0].where.to_string(), "datagram 3 line 2");
}

TEST(UdpStream, ASilentSourceTimesOutNamingIt) {
  auto reader = open_sample_stream(parse_sensor_source("udp:127.0.0.1:0", "t"));
  const auto r = reader->next(monotonic_now() + second / 20);
  EXPECT_EQ(r.status, read_status::timeout);
  EXPECT_NE(r.message.find(reader->name()), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("nothing received yet"), std::string::npos) << r.message;
  // After data, silence is still a timeout, not an end: UDP has no end.
  udp_sender tx(bound_udp_port(*reader));
  tx.send("time_s,a\n0,1\n");
  ASSERT_EQ(reader->next(monotonic_now() + 10 * second).status, read_status::sample);
  const auto again = reader->next(monotonic_now() + second / 20);
  EXPECT_EQ(again.status, read_status::timeout);
  EXPECT_NE(again.message.find("datagram 1 line 2"), std::string::npos) << again.message;
}

TEST(UdpStream, AnAddressInUseIsBadInputNamingTheUri) {
  auto first = open_sample_stream(parse_sensor_source("udp:127.0.0.1:0", "t"));
  const std::string uri = "udp:127.0.0.1:" + std::to_string(bound_udp_port(*first));
  const std::string e = error_of([&] { open_sample_stream(parse_sensor_source(uri, "t")); });
  EXPECT_NE(e.find(uri), std::string::npos) << e;
}

// --- busride emulate-device -------------------------------------------------------------------

struct emulator_fixture : ::testing::Test {
  std::optional<scratch_dir> scratch;
  fs::path dir;
  fs::path rec;
  std::vector<sample_line> expected;
  void SetUp() override {
    scratch.emplace(::testing::UnitTest::GetInstance()->current_test_info()->name());
    dir = scratch->path;
    rec = dir / "rec.csv";
    std::ofstream(rec) << recording_text(300);
    auto s = open_sample_stream(parse_sensor_source("file:" + rec.string(), "t"));
    expected = read_samples(*s, 1000, nullptr);
    ASSERT_EQ(expected.size(), 300u);
  }
};

TEST_F(emulator_fixture, IntoAPtyReadsBackEqualToTheFile) {
  pty_pair pty;  // the test keeps the slave open too, so the emulator's exit is no hang-up
  set_nonblocking(pty.master.get(), "pty master");
  child_process emu({"emulate-device", "--from", rec.string(), "--to",
                     "serial:" + pty.slave_path + "@921600", "--rate-hz", "3000"},
                    dir / "emu.log");
  auto reader = adopt_byte_stream(std::move(pty.master), "pty master");
  const auto got = read_samples(*reader, expected.size(), nullptr);
  EXPECT_EQ(emu.wait(), 0) << slurp(dir / "emu.log");
  expect_same_samples(got, expected);
  EXPECT_TRUE(reader->header()->has_time);
  EXPECT_EQ(reader->counters().garbled, 0);
  EXPECT_NE(slurp(dir / "emu.log").find("300 lines (0 garbled)"), std::string::npos);
}

TEST_F(emulator_fixture, IntoUdpReadsBackEqualToTheFile) {
  auto reader = open_sample_stream(parse_sensor_source("udp:127.0.0.1:0", "t"));
  child_process emu({"emulate-device", "--from", rec.string(), "--to",
                     "udp:127.0.0.1:" + std::to_string(bound_udp_port(*reader)), "--rate-hz",
                     "3000", "--lines-per-write", "4"},
                    dir / "emu.log");
  const auto got = read_samples(*reader, expected.size(), nullptr);
  EXPECT_EQ(emu.wait(), 0) << slurp(dir / "emu.log");
  expect_same_samples(got, expected);
  EXPECT_EQ(reader->counters().datagrams, 1 + 75);  // the header, then 300 lines by 4
}

TEST_F(emulator_fixture, GarbleEveryAndStopAfterAreCountedWithLineNumbers) {
  auto reader = open_sample_stream(parse_sensor_source("udp:127.0.0.1:0", "t"));
  child_process emu({"emulate-device", "--from", rec.string(), "--to",
                     "udp:127.0.0.1:" + std::to_string(bound_udp_port(*reader)), "--rate-hz",
                     "3000", "--garble-every", "7", "--stop-after", "50"},
                    dir / "emu.log");
  EXPECT_EQ(emu.wait(), 0) << slurp(dir / "emu.log");
  read_result last;
  // The emulator has exited: every datagram is in the socket's buffer, so silence is the end.
  const auto got = read_samples(*reader, 1000, &last, second / 5);
  EXPECT_EQ(last.status, read_status::timeout);
  EXPECT_EQ(got.size(), 50u - 7u);
  EXPECT_EQ(reader->counters().received, 50);
  EXPECT_EQ(reader->counters().garbled, 7);
  ASSERT_EQ(reader->problems().size(), 7u);
  // Data line j is in datagram j + 1 (the header is datagram 1).
  for (std::size_t i = 0; i < 7; ++i)
    EXPECT_EQ(reader->problems()[i].where.datagram, static_cast<std::int64_t>(7 * (i + 1) + 1));
  EXPECT_NE(slurp(dir / "emu.log").find("50 lines (7 garbled)"), std::string::npos)
      << slurp(dir / "emu.log");
}

TEST_F(emulator_fixture, ToStdoutPlaysTheFileAndAClosedReaderIsAWriteError) {
  // Into a pipe: the output is the file (header, then the rows as written).
  {
    int p[2];
    ASSERT_EQ(::pipe(p), 0);
    unique_fd read_end(p[0]), write_end(p[1]);
    child_process emu({"emulate-device", "--from", rec.string(), "--to", "stdout", "--rate-hz",
                       "5000", "--quiet"},
                      dir / "emu.log", write_end.get());
    write_end.reset();
    auto reader = adopt_byte_stream(std::move(read_end), "emulator stdout");
    read_result end;
    const auto got = read_samples(*reader, 1000, &end);
    EXPECT_EQ(end.status, read_status::end_of_stream) << end.message;
    EXPECT_EQ(emu.wait(), 0) << slurp(dir / "emu.log");
    expect_same_samples(got, expected);
  }
  // Into a pipe nobody reads any more: exit 1 with the reason.
  {
    int p[2];
    ASSERT_EQ(::pipe(p), 0);
    unique_fd read_end(p[0]), write_end(p[1]);
    read_end.reset();
    child_process emu({"emulate-device", "--from", rec.string(), "--to", "stdout"},
                      dir / "emu_closed.log", write_end.get());
    write_end.reset();
    EXPECT_EQ(emu.wait(), 1);
    const std::string log = slurp(dir / "emu_closed.log");
    EXPECT_NE(log.find("stdout: write failed: Broken pipe"), std::string::npos) << log;
  }
}

TEST_F(emulator_fixture, BadInputExitsTwoWithANamedMessage) {
  struct bad_case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<bad_case> cases{
      {{"--from", (dir / "none.csv").string(), "--to", "stdout"}, "none.csv: cannot open"},
      {{"--from", rec.string(), "--to", "udp:127.0.0.1"}, "--to 'udp:127.0.0.1'"},
      {{"--from", rec.string(), "--to", "serial:/dev/null@9600"}, "not a serial line"},
      {{"--from", rec.string(), "--to", "serial:/dev/x@1234"}, "unsupported baud rate 1234"},
      {{"--from", rec.string(), "--to", "stdout", "--rate-hz", "-1"}, "--rate-hz"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args{"emulate-device"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    child_process emu(args, dir / "bad.log");
    EXPECT_EQ(emu.wait(), 2) << c.message;
    const std::string log = slurp(dir / "bad.log");
    EXPECT_NE(log.find(c.message), std::string::npos) << log;
  }
  // A garbled recording names its line.
  std::ofstream(dir / "garbled.csv") << "time_s,a\n0,1\n0.001,zz\n";
  child_process emu({"emulate-device", "--from", (dir / "garbled.csv").string(), "--to", "stdout"},
                    dir / "bad.log");
  EXPECT_EQ(emu.wait(), 2);
  EXPECT_NE(slurp(dir / "bad.log").find("garbled.csv:3: field 2 'zz' is not a number"),
            std::string::npos)
      << slurp(dir / "bad.log");
}

}  // namespace
}  // namespace busride::sensors
