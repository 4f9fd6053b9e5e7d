// DDS Security (issue 14) at the transport: credentials made by write_run_credentials (a CA of the
// run's own, OpenSSL) are checked by the openssl command itself; with them a participant of
// either vendor exchanges samples with another process of the run (authentication, access control
// and encryption on). A participant WITHOUT the run's credentials — none at all, or a certificate
// of another CA under a run identity's name — is a real process (test_dds_intruder) on the same
// domain that reads every topic and injects metrics: it reads nothing, its writers match no
// reader, and nothing it injects arrives. The same intruder against the same participant without
// security reads and injects, so the checks can fail. Two vendors' secure participants never
// match: why `busride run --secure` refuses mixed vendors up front.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "busride/dds/security.hpp"
#include "busride/dds/transport.hpp"
#include "child_process.hpp"
#include "skip_or_fail.hpp"

namespace dds = busride::dds;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

const std::string run_id = "secure-test-run";

std::string capture(const std::string& cmd) {
  std::string out;
  if (FILE* f = ::popen((cmd + " 2>&1").c_str(), "r")) {
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
    ::pclose(f);
  }
  return out;
}

fs::path scratch(const std::string& name) {
  const auto d =
      fs::temp_directory_path() / ("busride-sec-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  fs::permissions(d, fs::perms::owner_all);
  return d;
}

// Two CAs: the run's (identities of the test and its legitimate peer) and a stranger's, which
// issues a certificate with the peer's very name.
struct credentials {
  fs::path run = scratch("run"), foreign = scratch("foreign");
  int domain;
  explicit credentials(int d) : domain(d) {
    dds::write_run_credentials(run, domain, {"genuine", "peer"});
    dds::write_run_credentials(foreign, domain, {"peer"});
  }
  ~credentials() {
    std::error_code ec;
    fs::remove_all(run, ec);
    fs::remove_all(foreign, ec);
  }
};

struct intruder_result {
  int rc = -1;
  long read = -1, forged = -1;
  int matched = -1;
  std::string output;
};

// Runs test_dds_intruder (a separate process) for `seconds` while `during` runs here.
template <class F>
intruder_result run_intruder(const std::vector<std::string>& args, double seconds, F during) {
  const fs::path out =
      fs::temp_directory_path() / ("busride-sec-intruder-" + std::to_string(::getpid()) + ".txt");
  std::vector<std::string> argv{BUSRIDE_DDS_INTRUDER, "--seconds", std::to_string(seconds)};
  argv.insert(argv.end(), args.begin(), args.end());
  const auto ch = busride::test::spawn(std::move(argv), out);
  during();
  intruder_result r;
  r.rc = busride::test::wait_for(
      ch, std::chrono::milliseconds(static_cast<long>(1000 * (seconds + 20))));
  r.output = busride::test::slurp(out);
  fs::remove(out);
  std::smatch m;
  if (std::regex_search(r.output, m, std::regex(R"(read=(\d+) forged=(\d+) matched=(\d+))"))) {
    r.read = std::stol(m[1]);
    r.forged = std::stol(m[2]);
    r.matched = std::stoi(m[3]);
  }
  return r;
}

// The run's participant: writes a metric of the run every 20 ms and counts the injected metrics
// (scenario "forged") it receives, for `seconds`.
struct genuine_side {
  long injected_received = 0;
  long written = 0;
  void operator()(dds::participant& p, double seconds) {
    auto out = p.create_writer<dds::metric>(dds::topic::metric, dds::qos_kind::control);
    auto in = p.create_reader<dds::metric>(dds::topic::metric, dds::qos_kind::control);
    const dds::metric m{run_id, "genuine", "row3", "head", "a_w", 0.5, "m/s^2"};
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      out.write(m);
      ++written;
      // At a run's pace, not flat out: this reader also gets the participant's own samples, so a
      // wait for data returns at once, and a Fast DDS 2.9 KEEP_ALL writer then fills its history
      // with holes that each heartbeat walks one sequence number at a time (fastdds_backend.cpp):
      // a few hundred thousand samples in 4 s made one CI run's teardown spin for minutes.
      std::this_thread::sleep_for(1ms);
      std::vector<dds::metric> got;
      in.take(got);
      for (const auto& g : got)
        if (g.scenario == "forged") ++injected_received;
    }
  }
};

int domain_for(int offset) {
  return dds::pick_domain_id(static_cast<std::uint64_t>(::getpid()) * 7 + offset);
}

}  // namespace

TEST(DdsSecurity, CredentialsAreWhatOpensslItselfAccepts) {
  BUSRIDE_SKIP_OR_FAIL_IF(capture("command -v openssl").empty() ? "no openssl command to check with"
                                                                : "");
  credentials c(domain_for(0));
  for (const char* id : {"genuine", "peer"}) {
    const auto cert = (c.run / (std::string(id) + ".cert.pem")).string();
    EXPECT_NE(
        capture("openssl verify -CAfile " + (c.run / "ca.pem").string() + " " + cert).find(": OK"),
        std::string::npos);
    EXPECT_NE(capture("openssl x509 -noout -subject -in " + cert).find("CN = " + std::string(id)),
              std::string::npos);
    // The private key is the owner's alone.
    struct stat st {};
    ASSERT_EQ(::stat((c.run / (std::string(id) + ".key.pem")).c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0077, 0u);
  }
  // A certificate of the other CA is not one of the run's.
  EXPECT_EQ(capture("openssl verify -CAfile " + (c.run / "ca.pem").string() + " " +
                    (c.foreign / "peer.cert.pem").string())
                .find(": OK"),
            std::string::npos);
  for (const char* doc : {"governance.p7s", "permissions.p7s"}) {
    const std::string text = capture("openssl smime -verify -in " + (c.run / doc).string() +
                                     " -CAfile " + (c.run / "ca.pem").string());
    EXPECT_NE(text.find("Verification successful"), std::string::npos) << doc << ": " << text;
    EXPECT_NE(text.find("<id>" + std::to_string(c.domain) + "</id>"), std::string::npos) << text;
  }
  const std::string governance =
      capture("openssl smime -verify -in " + (c.run / "governance.p7s").string() + " -CAfile " +
              (c.run / "ca.pem").string());
  EXPECT_NE(governance.find("<allow_unauthenticated_participants>false"), std::string::npos);
  EXPECT_NE(governance.find("<rtps_protection_kind>ENCRYPT"), std::string::npos);
  EXPECT_NE(governance.find("<data_protection_kind>ENCRYPT"), std::string::npos);
}

TEST(DdsSecurity, MissingCredentialsAreNamed) {
  credentials c(domain_for(1));
  try {
    dds::credentials_of(c.run, "vehicle");
    FAIL() << "no error for an identity the run has no certificate for";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("vehicle.cert.pem"), std::string::npos) << e.what();
  }
}

class DdsSecurityVendor : public ::testing::TestWithParam<const char*> {};

TEST_P(DdsSecurityVendor, OnlyTheRunsCredentialsReadOrWrite) {
  const dds::vendor v = dds::parse_vendor(GetParam());
  const int domain = domain_for(v == dds::vendor::fast ? 2 : 3);
  credentials c(domain);
  const std::vector<std::string> base{"--dds", GetParam(), "--domain", std::to_string(domain),
                                      "--run", run_id,     "--forge",  "--inject"};
  auto with = [&](std::vector<std::string> extra) {
    auto a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const double seconds = 4.0;

  {  // Control: without security the same intruder reads the run and gets its samples in.
    auto p = dds::make_participant(v, domain, "genuine@" + run_id);
    genuine_side g;
    const auto r = run_intruder(base, seconds, [&] { g(*p, seconds); });
    EXPECT_GT(r.read, 0) << r.output;
    EXPECT_GT(r.matched, 0) << r.output;
    EXPECT_GT(g.injected_received, 0);
  }
  dds::participant_options secure;
  secure.security = dds::credentials_of(c.run, "genuine");
  {  // The run's own peer, with the run's credentials: reads (security works end to end).
    auto p = dds::make_participant(v, domain, "genuine@" + run_id, secure);
    genuine_side g;
    const auto r = run_intruder(with({"--credentials", c.run.string(), "--identity", "peer"}),
                                seconds, [&] { g(*p, seconds); });
    EXPECT_EQ(r.rc, 0) << r.output;
    EXPECT_GT(r.read, 0) << r.output;
    EXPECT_GT(g.injected_received, 0) << "the run's own peer could not write";
  }
  {  // No credentials at all.
    auto p = dds::make_participant(v, domain, "genuine@" + run_id, secure);
    genuine_side g;
    const auto r = run_intruder(base, seconds, [&] { g(*p, seconds); });
    EXPECT_EQ(r.rc, 0) << r.output;
    EXPECT_EQ(r.read, 0) << r.output;
    EXPECT_EQ(r.matched, 0) << r.output;
    EXPECT_GT(r.forged, 0) << r.output;  // it did try
    EXPECT_EQ(g.injected_received, 0);
    EXPECT_GT(g.written, 0);
  }
  {  // A certificate with the peer's name, from another CA.
    auto p = dds::make_participant(v, domain, "genuine@" + run_id, secure);
    genuine_side g;
    const auto r = run_intruder(with({"--credentials", c.foreign.string(), "--identity", "peer"}),
                                seconds, [&] { g(*p, seconds); });
    EXPECT_EQ(r.read, 0) << r.output;
    EXPECT_EQ(r.matched, 0) << r.output;
    EXPECT_EQ(g.injected_received, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(BothVendors, DdsSecurityVendor, ::testing::Values("fast", "cyclone"));

TEST(DdsSecurity, SecureParticipantsOfTheTwoVendorsDoNotMatch) {
  // Measured on Debian 12's Fast DDS 2.9 and Cyclone 0.10 with the same run credentials: the
  // handshake never completes, so nothing is exchanged. `busride run --secure` refuses a mixed
  // run for this reason; if this test ever fails, the vendors interoperate and the refusal can go.
  const int domain = domain_for(4);
  credentials c(domain);
  dds::participant_options secure;
  secure.security = dds::credentials_of(c.run, "genuine");
  auto p = dds::make_participant(dds::vendor::fast, domain, "genuine@" + run_id, secure);
  genuine_side g;
  const auto r =
      run_intruder({"--dds", "cyclone", "--domain", std::to_string(domain), "--run", run_id,
                    "--inject", "--credentials", c.run.string(), "--identity", "peer"},
                   5.0, [&] { g(*p, 5.0); });
  EXPECT_EQ(r.read, 0) << r.output;
  EXPECT_EQ(g.injected_received, 0);
}
